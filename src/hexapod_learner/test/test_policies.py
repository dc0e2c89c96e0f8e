"""Composed controller, baselines, the factory and the episode runner."""

import json

import pytest

from hexapod_learner.episode import run_episode
from hexapod_learner.factory import canonical_name, make_policy, POLICY_NAMES
from hexapod_learner.policies.baselines import (RandomConfig, RandomPolicy, TripodConfig,
                                                TripodPolicy)
from hexapod_learner.policies.composed import ComposedConfig, ComposedPolicy, TerrainComplexity
from hexapod_learner.policies.heuristic import HeuristicPolicy
from hexapod_learner.policy import cache_for, Decision, Policy
from hexapod_msgs_py.domain import METHODS
from hexapod_planner.actions import TRIPOD_A, TRIPOD_B
from learner_terrains import flat, model_of, random_minefield, walled, with_mines


def test_factory_builds_every_name_and_alias():
    for name in POLICY_NAMES + ('q', 'q3'):
        policy = make_policy(name, seed=0)
        assert isinstance(policy, Policy)
    assert canonical_name('Q') == 'qlearning' and canonical_name('q3') == 'stochastic'
    with pytest.raises(ValueError, match='unknown policy'):
        make_policy('sarsa')
    policy = make_policy('q', {'qlearning.alpha0': 0.3, 'qlearning': {'gamma': 0.5}})
    assert policy.config.alpha0 == 0.3 and policy.config.gamma == 0.5


def test_composed_records_the_method_of_each_decision():
    model = model_of(flat())
    basic = ComposedPolicy(complexity=lambda m, s: 0.0)
    first = run_episode(model, basic, max_steps=5, learn=True)
    # Flat ground repeats its keys: later stances of the first walk may hit already.
    assert first.records[0].method == 'heuristic'
    assert {r.method for r in first.records} <= {'heuristic', 'tmap'}
    second = run_episode(model, basic, max_steps=5, learn=True)
    assert {r.method for r in second.records} == {'tmap'}
    complex_ = ComposedPolicy(ComposedConfig(safe_switch=False), complexity=lambda m, s: 1.0)
    walked = run_episode(model, complex_, max_steps=5, learn=True)
    assert {r.method for r in walked.records} == {'qlearning'}
    assert all(r.info['complexity'] == 1.0 for r in walked.records)
    # The safe switch makes the heuristic's move where the learner's would lose a step.
    guarded = run_episode(model, ComposedPolicy(complexity=lambda m, s: 1.0), max_steps=5,
                          learn=True)
    assert {r.method for r in guarded.records} <= {'qlearning', 'heuristic'}
    assert all(r.info.get('overruled') == 'qlearning' for r in guarded.records
               if r.method == 'heuristic')
    # A threshold in the middle of a course splits it (complexity grows along x here).
    split = ComposedPolicy(ComposedConfig(complexity_threshold=0.5, safe_switch=False),
                           complexity=lambda m, s: m.body_distance(s) / 1.0)
    walked = run_episode(model, split, max_steps=10, learn=True)
    methods = [r.method for r in walked.records]
    assert methods[0] == 'heuristic' and methods[-1] == 'qlearning'
    assert set(methods) <= set(METHODS)


class WorstMoveLearner:
    """A learner whose table misleads it as much as a table can: it proposes the worst move."""

    learning = False

    def decide(self, model, state):
        """Propose the move the heuristic ranks last."""
        move = cache_for(model).info(state).ranked[-1]
        return Decision(move.action, 'qlearning', move, {})

    def learn(self, model, transition, next_state):
        """Learn nothing."""

    def reset(self):
        """Keep nothing per walk."""


def test_the_safe_switch_keeps_a_misled_learner_from_losing_steps():
    model = model_of(random_minefield(3, 60, keep_clear=0.8))
    heuristic = run_episode(model, HeuristicPolicy(), max_steps=80).summary.steps_to_goal
    walks = {}
    for safe in (False, True):
        policy = ComposedPolicy(ComposedConfig(safe_switch=safe), learner=WorstMoveLearner(),
                                complexity=lambda m, s: 1.0)
        walks[safe] = run_episode(model, policy, max_steps=80).summary
    assert walks[False].steps_to_goal is None or walks[False].steps_to_goal > heuristic
    assert walks[True].steps_to_goal <= heuristic
    assert walks[True].forbidden_footholds == 0


@pytest.mark.parametrize('spec, seed', [('ditches:length=2.5', 1), ('ditches:length=2.5', 3),
                                        ('clusters:length=2.5', 0), ('holes:length=2.5', 6)])
def test_the_composed_walk_never_takes_more_steps_than_the_heuristic(spec, seed):
    # Training seeds, the suite's learner settings, learning online from an empty table.
    from hexapod_learner.formulation import make_model
    from hexapod_learner.tools.suite import LEARNER_SETTINGS, suite_config
    from hexapod_terrain.generators import load_terrain_arg

    terrain = load_terrain_arg(spec, seed=seed)
    heuristic = run_episode(make_model(terrain, 'rich'), HeuristicPolicy(), max_steps=80)
    policy = make_policy('composed', suite_config(LEARNER_SETTINGS), seed=0)
    walk = run_episode(make_model(terrain, 'rich'), policy, max_steps=80, learn=True)
    assert walk.summary.reached_goal
    assert walk.summary.steps_to_goal <= heuristic.summary.steps_to_goal


def test_composed_uses_the_terrain_complexity_measure():
    model = model_of(random_minefield(1, 120, keep_clear=1.6))
    measure = TerrainComplexity()
    start = model.initial_state()
    assert measure(model, start) < 0.05  # the first metre is clear
    policy = ComposedPolicy(ComposedConfig(complexity_threshold=0.05))
    walked = run_episode(model, policy, max_steps=40, learn=True)
    methods = {r.method for r in walked.records}
    assert 'heuristic' in methods and 'qlearning' in methods
    assert walked.summary.forbidden_footholds == 0


def test_composed_runtime_configuration():
    policy = ComposedPolicy()
    policy.configure(complexity_threshold=0.3, alpha0=0.2)
    assert policy.config.complexity_threshold == 0.3
    assert policy.learner.config.alpha0 == 0.2
    with pytest.raises(ValueError, match='alpha0'):
        policy.configure(alpha0=3.0)


def test_the_factory_gives_the_composed_learner_its_own_exploration_settings():
    policy = make_policy('composed', {'stochastic.depth': 11, 'stochastic.explorations': 17,
                                      'stochastic.epsilon0': 0.5,
                                      'stochastic.q_init_mode': 'constant',
                                      'stochastic.backups': 3,
                                      'composed.learner_backups': 2,
                                      'composed.exploration_depth': 5,
                                      'composed.explorations': 2,
                                      'composed.exploration_epsilon0': 0.1,
                                      'composed.switch_margin': 0.07})
    learner = policy.learner.config
    assert (learner.depth, learner.explorations, learner.epsilon0) == (5, 2, 0.1)
    assert learner.switch_margin == 0.07 and learner.q_init_mode == 'heuristic'
    assert learner.alpha0 == ComposedConfig().learner_alpha0 and learner.backups == 2
    # Alg. 3 on its own keeps its section's values.
    alone = make_policy('q3', {'stochastic.depth': 11, 'stochastic.backups': 3,
                               'composed.exploration_depth': 5})
    assert alone.config.depth == 11 and alone.config.switch_margin == 0.0
    assert alone.config.backups == 3
    for bad in ({'explorations': -1}, {'exploration_epsilon0': 1.5}, {'switch_margin': -0.1},
                {'learner_q_init_mode': 'optimistic'}, {'learner_backups': 0}):
        with pytest.raises(ValueError, match=next(iter(bad))):
            ComposedConfig(**bad)


def test_the_composed_learner_explores_a_few_moves_a_few_steps_deep():
    model = model_of(random_minefield(5, 90, keep_clear=0.8))
    policy = make_policy('composed', {'composed.complexity_threshold': 0.0}, seed=0)
    walked = run_episode(model, policy, max_steps=12, learn=True)
    made = [r.info['explorations'] for r in walked.records if r.method == 'qlearning']
    assert made and all(0 < m <= 4 * 4 for m in made)
    assert walked.summary.forbidden_footholds == 0


def test_tripod_fails_on_a_mine_where_the_free_gait_goes_on():
    # The first tripod (R1, L2, R3) puts R1 at the front of its workspace after a 0.1 m
    # shift: x = 0.5 + 0.1 + 0.4, y = 0.6 - 0.3.  A mine there stops the cyclic gait.
    terrain = with_mines([(1.0, 0.3, 0.03)])
    model = model_of(terrain)
    s0 = model.initial_state()
    tripod = TripodPolicy()
    decision = tripod.decide(model, s0)
    assert decision.transition is None
    assert decision.info['reason'].startswith('forbidden foothold: R1')
    walk = run_episode(model, TripodPolicy(), max_steps=20)
    assert walk.summary.steps == 0 and walk.summary.end_reason.startswith('forbidden foothold')
    free = run_episode(model, HeuristicPolicy(), max_steps=20)
    # The free gait walks past the mine to the goal line, 2.0 m from the start.
    assert free.summary.reached_goal and free.summary.distance >= 2.0 - 1e-9
    assert free.summary.forbidden_footholds == 0


def test_tripod_alternates_on_flat_ground():
    model = model_of(flat())
    walk = run_episode(model, TripodPolicy(), max_steps=6)
    assert [r.action for r in walk.records] == [TRIPOD_A, TRIPOD_B] * 3
    adaptive = run_episode(model, TripodPolicy(TripodConfig(fixed_footholds=False)),
                           max_steps=6)
    assert [r.action for r in adaptive.records] == [TRIPOD_A, TRIPOD_B] * 3
    assert walk.summary.distance == pytest.approx(1.1)


def test_tripod_deadlocks_before_a_wall():
    walk = run_episode(model_of(walled()), TripodPolicy(TripodConfig(fixed_footholds=False)),
                       max_steps=50)
    assert not walk.summary.reached_goal
    assert walk.summary.end_reason in ('deadlock', 'unstable: the tripod is not admissible '
                                       'in this stance') or walk.summary.end_reason.startswith(
                                           'forbidden')


def test_random_policy_is_seeded_and_admissible():
    model = model_of(random_minefield(2, 60))
    a = run_episode(model, RandomPolicy(RandomConfig(seed=4)), max_steps=15)
    b = run_episode(model, RandomPolicy(RandomConfig(seed=4)), max_steps=15)
    assert [r.action for r in a.records] == [r.action for r in b.records]
    for state, record in zip(a.states, a.records):
        assert model.admissible(state, record.action)


def test_episode_records_and_summary():
    model = model_of(flat(cols=250))
    lines = []
    walk = run_episode(model, HeuristicPolicy(), max_steps=12, horizon=11,
                       on_step=lambda r: lines.append(json.dumps(r.to_json())))
    summary = walk.summary
    assert summary.steps == 12 and summary.end_reason == 'max_steps'
    assert summary.distance_in_horizon == pytest.approx(2.1)
    assert summary.distance == pytest.approx(2.3)
    assert summary.forbidden_footholds == 0
    assert summary.min_margin >= model.geometry.stability_margin - 1e-9
    assert summary.methods == {'heuristic': 12}
    first = walk.records[0]
    assert len(first.levels) == 12 and len(first.targets) == 6 and len(first.feet) == 6
    assert first.action_name.count('+') >= 0 and first.body_after[0] > first.body_before[0]
    assert first.targets == model.feet_points(walk.states[1])
    assert len(lines) == 12 and json.loads(lines[0])['method'] == 'heuristic'
    json.dumps(summary.to_json())


def test_episode_stops_at_goal_and_in_deadlock():
    goal = run_episode(model_of(flat(goal_x=1.2)), HeuristicPolicy(), max_steps=100)
    assert goal.summary.reached_goal and goal.summary.end_reason == 'goal'
    assert goal.summary.distance_to_goal == 0.0
    stuck = run_episode(model_of(walled()), HeuristicPolicy(), max_steps=500)
    assert stuck.summary.deadlocked and stuck.summary.steps < 100


class StandStill:
    """A broken policy that answers with a step that changes nothing."""

    name = 'standstill'

    def decide(self, model, state):
        move = model.step(state, model.actions[0])
        still = type(move)(action=move.action, state=state, next_state=state, advance=0.0,
                           reward=0.0, margin=move.margin, foot_progress=0.0)
        return Decision(move.action, 'heuristic', still)

    def learn(self, model, transition, next_state):
        pass

    def reset(self):
        pass


def test_episode_never_loops_on_a_step_that_changes_nothing():
    walk = run_episode(model_of(flat()), StandStill(), max_steps=1000)
    assert walk.summary.end_reason == 'no_progress' and walk.summary.steps == 0
