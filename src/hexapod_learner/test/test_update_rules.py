"""Each update rule and schedule against values computed by hand on a tiny terrain."""

import math

import pytest

from hexapod_learner.episode import run_episode
from hexapod_learner.policies.heuristic import HeuristicPolicy
from hexapod_learner.policies.qlearning import (boltzmann_probabilities, learning_rate, q_target,
                                                QLearningConfig, QLearningPolicy, temperature)
from hexapod_learner.policies.stochastic import (exploration_rate, StochasticConfig,
                                                 StochasticQPolicy)
from hexapod_learner.policy import cache_for
from hexapod_learner.tables import QTable
from hexapod_planner.actions import TRIPOD_A
from learner_terrains import flat, model_of, walled


def test_learning_rate_temperature_and_epsilon_schedules():
    assert learning_rate(0.5, 10.0, 0) == 0.5
    assert learning_rate(0.5, 10.0, 10) == pytest.approx(0.25)
    assert learning_rate(0.5, 10.0, 30) == pytest.approx(0.125)
    kwargs = {'temperature0': 0.2, 'temperature_min': 0.01, 'temperature_decay': 0.5}
    assert temperature(0, **kwargs) == 0.2
    assert temperature(1, **kwargs) == pytest.approx(0.1)
    assert temperature(3, **kwargs) == pytest.approx(0.025)
    assert temperature(5, **kwargs) == 0.01  # floor Lmin (0.2 / 32 = 0.00625 < 0.01)
    assert exploration_rate(0.4, 20.0, 0) == 0.4
    assert exploration_rate(0.4, 20.0, 20) == pytest.approx(0.2)
    assert exploration_rate(0.4, 20.0, 60) == pytest.approx(0.1)


def test_boltzmann_probabilities_by_hand():
    # exp(0) : exp(ln 2) = 1 : 2 at any temperature scaled like the values.
    probs = boltzmann_probabilities([0.0, 0.1 * math.log(2.0)], 0.1)
    assert probs == pytest.approx([1 / 3, 2 / 3])
    assert boltzmann_probabilities([0.3, 0.3, 0.1], 0.0) == [0.5, 0.5, 0.0]
    # A huge temperature is uniform.
    assert boltzmann_probabilities([0.0, 1.0], 1e9) == pytest.approx([0.5, 0.5])


def test_q_target_terminal_and_not():
    assert q_target(0.1, 0.4, gamma=0.9, terminal=False) == pytest.approx(0.46)
    assert q_target(0.1, 0.4, gamma=0.9, terminal=True) == 0.1


def test_alg2_update_matches_hand_computation():
    model = model_of(flat())
    s0 = model.initial_state()
    step = model.step(s0, TRIPOD_A)
    assert step.advance == pytest.approx(0.1)  # from the centre, the stance stroke is 5 cells
    cache = cache_for(model)
    key, next_key = cache.key(s0), cache.key(step.next_state)
    assert key != next_key
    config = QLearningConfig(alpha0=0.5, n0=10.0, gamma=0.9, seed=0)
    policy = QLearningPolicy(config)
    some_next_move = cache.moves(step.next_state)[0].action
    policy.table.set_entry(next_key, some_next_move, 0.4, 3)
    policy.learn(model, step, step.next_state)
    # Q = 0 + 0.5 * (0.1 + 0.9 * 0.4 - 0) = 0.23
    assert policy.table.value(key, TRIPOD_A) == pytest.approx(0.23)
    assert policy.table.count(key, TRIPOD_A) == 1
    policy.learn(model, step, step.next_state)
    # a = 0.5 * 10 / 11; Q = 0.23 + a * (0.46 - 0.23)
    assert policy.table.value(key, TRIPOD_A) == pytest.approx(0.23 + 0.5 * 10 / 11 * 0.23)
    assert policy.table.count(key, TRIPOD_A) == 2


def test_alg2_target_is_reward_alone_at_the_goal():
    model = model_of(flat(goal_x=0.55))  # the start is at x = 0.5: one 0.1 m step reaches it
    s0 = model.initial_state()
    step = model.step(s0, TRIPOD_A)
    assert model.is_goal(step.next_state)
    policy = QLearningPolicy(QLearningConfig(alpha0=0.5, n0=10.0, gamma=0.9))
    next_key = cache_for(model).key(step.next_state)
    for action in model.actions:
        policy.table.set_entry(next_key, action, 5.0, 1)  # must be ignored: nothing follows
    policy.learn(model, step, step.next_state)
    assert policy.table.value(cache_for(model).key(s0), TRIPOD_A) == pytest.approx(0.05)


def test_deadlock_stance_has_no_value():
    model = model_of(walled())
    episode = run_episode(model, HeuristicPolicy(), max_steps=100)
    assert episode.summary.deadlocked and episode.summary.end_reason == 'deadlock'
    last = episode.states[-1]
    assert model.is_deadlock(last)
    policy = QLearningPolicy()
    for action in model.actions:
        policy.table.set_entry(cache_for(model).key(last), action, 7.0, 1)
    assert policy.updater.next_value(model, last) == (0.0, True)


def test_alg3_explores_every_move_and_updates_each_by_hand():
    model = model_of(flat())
    s0 = model.initial_state()
    cache = cache_for(model)
    policy = StochasticQPolicy(StochasticConfig(alpha0=0.5, n0=10.0, gamma=0.9, depth=1, seed=1))
    decision = policy.decide(model, s0)
    moves = cache.moves(s0)
    assert decision.info['explorations'] == len(moves) == 17
    key = cache.key(s0)
    for move in moves:
        # Each exploration is the first update of its entry: Q = a0 * (c + g * max Q(next)).
        next_best = policy.table.best_value(cache.key(move.next_state),
                                            [t.action for t in cache.moves(move.next_state)])
        if cache.key(move.next_state) == key:
            continue  # aliased to the same key: its max changed during the sweep
        assert policy.table.value(key, move.action) == pytest.approx(
            0.5 * (move.reward + 0.9 * next_best))
        assert policy.table.count(key, move.action) == 1
    # Every first move advances 0.1 m from the centred stance, so Q ties and the exact
    # heuristic's order (foot progress, then lower index) picks the executed move.
    best = max(moves, key=lambda t: (policy.table.value(key, t.action), t.reward,
                                     t.foot_progress, -t.action))
    assert decision.action == best.action


def test_alg3_second_backup_updates_every_exploration_again_by_hand():
    model = model_of(flat())
    s0 = model.initial_state()
    cache = cache_for(model)
    key = cache.key(s0)
    config = StochasticConfig(alpha0=0.5, n0=10.0, gamma=0.9, depth=1, backups=2, seed=1)
    policy = StochasticQPolicy(config)
    decision = policy.decide(model, s0)
    moves = cache.moves(s0)
    assert decision.info['explorations'] == 2 * len(moves)
    checked = 0
    for move in moves:
        if cache.key(move.next_state) == key:
            continue  # aliased to the same key: its max changed during the sweeps
        # One-step explorations leave the next keys at 0, so both updates see c alone:
        # Q1 = 0.5 c, then Q2 = Q1 + (0.5 * 10 / 11) (c - Q1).
        first = 0.5 * move.reward
        assert policy.table.value(key, move.action) == pytest.approx(
            first + 0.5 * 10 / 11 * (move.reward - first))
        assert policy.table.count(key, move.action) == 2
        checked += 1
    assert checked > 0
    with pytest.raises(ValueError, match='backups'):
        StochasticConfig(backups=0)


def test_alg3_partial_explorations_follow_the_count_and_epsilon():
    model = model_of(flat())
    s0 = model.initial_state()
    policy = StochasticQPolicy(StochasticConfig(explorations=3, epsilon0=0.0, depth=1, seed=0))
    decision = policy.decide(model, s0)
    assert decision.info['explorations'] == 3
    assert len(policy.table) == 3
    # epsilon 0: the explorations are greedy, i.e. the heuristic's top three on an empty table.
    ranked = cache_for(model).ranked(s0)
    assert set(policy.table.values[cache_for(model).key(s0)]) == {t.action for t in ranked[:3]}


def test_untrained_q_greedy_is_the_heuristic():
    model = model_of(flat())
    s0 = model.initial_state()
    greedy = QLearningPolicy(QLearningConfig(learning=False)).decide(model, s0)
    assert greedy.action == HeuristicPolicy().decide(model, s0).action


def test_config_validation():
    with pytest.raises(ValueError, match='alpha0'):
        QLearningConfig(alpha0=0.0)
    with pytest.raises(ValueError, match='gamma'):
        QLearningConfig(gamma=1.5)
    with pytest.raises(ValueError, match='temperature_decay'):
        QLearningConfig(temperature_decay=0.0)
    with pytest.raises(ValueError, match='explorations'):
        StochasticConfig(explorations=-1)
    with pytest.raises(ValueError, match='epsilon0'):
        StochasticConfig(epsilon0=2.0)


def test_qtable_reads_unknown_entries_as_q_init():
    table = QTable(q_init=0.25)
    assert table.value(5, 3) == 0.25
    assert table.best_value(5, [1, 2]) == 0.25
    assert table.update(5, 3, 1.0, 0.5) == pytest.approx(0.625)


def test_heuristic_valued_learners_value_the_goal_as_a_steady_walk_at_the_goal_pace():
    model = model_of(flat(goal_x=0.55))
    s0 = model.initial_state()
    step = model.step(s0, TRIPOD_A)
    assert model.is_goal(step.next_state)
    config = QLearningConfig(alpha0=0.5, n0=10.0, gamma=0.9, q_init_mode='heuristic',
                             q_init_pace=0.1, goal_pace=0.2)
    policy = QLearningPolicy(config)
    # The goal is worth 0.2 / (1 - 0.9) = 2.0, more than the steady walk of an untried
    # entry (0.1 / 0.1 = 1.0), so stopping short of the goal does not pay.
    assert policy.updater.next_value(model, step.next_state) == (pytest.approx(2.0), False)
    default = QLearningPolicy(QLearningConfig(gamma=0.9, q_init_mode='heuristic'))
    assert default.updater.next_value(model, step.next_state)[0] == pytest.approx(1.5)
    with pytest.raises(ValueError, match='goal_pace'):
        QLearningConfig(goal_pace=-1.0)
    key = cache_for(model).key(s0)
    initial = 0.1 + 0.9 * 0.1 / (1 - 0.9)
    policy.learn(model, step, step.next_state)
    # Q = Q0 + 0.5 * (0.1 + 0.9 * 2.0 - Q0)
    assert policy.table.value(key, TRIPOD_A) == pytest.approx(
        initial + 0.5 * (0.1 + 0.9 * 2.0 - initial))


def test_alg3_leaves_the_heuristic_only_for_a_clear_gain():
    model = model_of(flat())
    s0 = model.initial_state()
    cache = cache_for(model)
    ranked = cache.ranked(s0)
    key = cache.key(s0)
    for margin, chosen in ((0.0, ranked[1]), (0.05, ranked[0]), (0.02, ranked[1])):
        policy = StochasticQPolicy(StochasticConfig(learning=False, switch_margin=margin,
                                                    q_init_mode='heuristic'))
        base = 0.1 + 0.9 * 0.1 / 0.1
        policy.table.set_entry(key, ranked[0].action, base, 1)
        policy.table.set_entry(key, ranked[1].action, base + 0.03, 1)
        assert policy.decide(model, s0).action == chosen.action, margin
    with pytest.raises(ValueError, match='switch_margin'):
        StochasticConfig(switch_margin=-0.1)
