"""Issue 10: capped scores, the receding-horizon oracle, fair timing, new schedules and keys."""

import pytest

from hexapod_learner.episode import run_episode
from hexapod_learner.factory import make_policy, save_policy_tables
from hexapod_learner.formulation import make_model, RichKeyModel
from hexapod_learner.policies.composed import summed_area_profile, TerrainComplexity
from hexapod_learner.policies.heuristic import HeuristicPolicy
from hexapod_learner.policies.oracle import best_distance, OracleConfig, OraclePolicy
from hexapod_learner.policies.qlearning import (initial_value, move_value, QLearningConfig,
                                                QLearningPolicy)
from hexapod_learner.policies.stochastic import StochasticConfig, StochasticQPolicy
from hexapod_learner.policy import cache_for, clear_caches
from hexapod_learner.tables import load_tables
from hexapod_learner.tools.evaluate import apply_table
from hexapod_planner.actions import TRIPOD_A
from hexapod_terrain.complexity import terrain_complexity
from learner_terrains import flat, model_of, random_minefield, with_mines


def test_k_step_distance_of_a_walk_is_capped_at_the_goal_line():
    model = model_of(flat())  # 3 m: the goal line is 2.1 m from the start
    summary = run_episode(model, HeuristicPolicy(), max_steps=40, horizon=30).summary
    left = model.goal_x - model.body_pose(model.initial_state()).x
    assert summary.reached_goal and summary.steps_to_goal == summary.steps
    assert summary.distance >= left - 1e-9
    assert summary.distance_in_horizon == pytest.approx(left)


def test_receding_horizon_oracle_replans_every_step_and_never_trails_the_heuristic():
    model = model_of(random_minefield(4, 60))
    heuristic = run_episode(model, HeuristicPolicy(), max_steps=200).summary
    policy = make_policy('horizon_oracle', {'oracle.horizon': 4})
    assert isinstance(policy, OraclePolicy) and policy.config.replan
    summary = run_episode(model, policy, max_steps=200).summary
    assert summary.reached_goal and policy.searches == summary.steps
    assert summary.steps <= heuristic.steps
    # Its first move is the first move of a best K-step plan.
    state = model.initial_state()
    plan = best_distance(model, state, horizon=4)
    first = OraclePolicy(OracleConfig(horizon=4, replan=True)).decide(model, state)
    assert first.action == plan.actions[0]


def test_decision_time_includes_evaluating_the_stance():
    model = model_of(random_minefield(5, 40))
    clear_caches(model)
    cold = run_episode(model, HeuristicPolicy(), max_steps=5).summary
    warm = run_episode(model, HeuristicPolicy(), max_steps=5).summary  # every stance cached
    # A cold stance evaluates 17 actions; a cached one is a dictionary look-up.
    assert cold.decision_time_median > 5 * warm.decision_time_median
    assert cold.decision_time_median > 0


def test_heuristic_initial_value_by_hand():
    config = QLearningConfig(gamma=0.9, q_init_mode='heuristic', q_init_pace=0.1)
    model = model_of(flat())
    step = model.step(model.initial_state(), TRIPOD_A)
    assert step.reward == pytest.approx(0.1)
    # Q0 = c + g * pace / (1 - g) = 0.1 + 0.9 * 0.1 / 0.1 = 1.0
    assert initial_value(config, step) == pytest.approx(1.0)
    assert initial_value(QLearningConfig(q_init=0.3), step) == 0.3


def test_alg2_update_from_the_heuristic_initial_value_by_hand():
    model = model_of(flat(cols=250))
    s0 = model.initial_state()
    step = model.step(s0, TRIPOD_A)
    config = QLearningConfig(alpha0=0.5, n0=10.0, gamma=0.9, q_init_mode='heuristic',
                             q_init_pace=0.1, seed=0)
    policy = QLearningPolicy(config)
    cache = cache_for(model)
    best_next = max(t.reward for t in cache.moves(step.next_state))
    policy.learn(model, step, step.next_state)
    # old = 0.1 + 0.9 * 1 = 1.0; target = 0.1 + 0.9 * (r' + 0.9) with r' the best next reward.
    target = 0.1 + 0.9 * (best_next + 0.9)
    expected = 1.0 + 0.5 * (target - 1.0)
    assert policy.table.value(cache.key(s0), TRIPOD_A) == pytest.approx(expected)
    # An untrained table with heuristic initial values walks like the heuristic.
    fresh = QLearningPolicy(QLearningConfig(q_init_mode='heuristic', learning=False))
    walked = run_episode(model, fresh, max_steps=15).states
    assert walked == run_episode(model, HeuristicPolicy(), max_steps=15).states


def test_per_state_temperature_counts_visits_of_the_key():
    config = QLearningConfig(temperature0=0.2, temperature_min=0.01, temperature_decay=0.5,
                             temperature_schedule='state')
    policy = QLearningPolicy(config)
    policy.decisions = 1000  # the per-decision clock plays no part
    policy.table.set_entry(7, 1, 0.0, 2)
    policy.table.set_entry(7, 2, 0.0, 1)
    assert policy.temperature_at(7) == pytest.approx(0.2 * 0.5 ** 3)
    assert policy.temperature_at(8) == pytest.approx(0.2)  # a key never visited
    with pytest.raises(ValueError, match='temperature_schedule'):
        QLearningConfig(temperature_schedule='sometimes')


def test_one_step_explorations_scored_from_the_table_evaluate_no_successor():
    model = model_of(flat())
    s0 = model.initial_state()
    config = StochasticConfig(depth=1, alpha0=1.0, gamma=0.9, q_init_mode='heuristic',
                              q_init_pace=0.1, successor_evaluation=False, seed=0)
    policy = StochasticQPolicy(config)
    cache = cache_for(model)
    decision = policy.decide(model, s0)
    for move in cache.moves(s0):
        assert not cache.known(move.next_state)
        # An unknown successor is worth the steady pace: Q = c + 0.9 * 0.1 / 0.1.
        assert move_value(policy.table, cache.key(s0), move, config) == pytest.approx(
            move.reward + 0.9)
    assert decision.action == HeuristicPolicy().decide(model, s0).action


def test_summed_area_profile_equals_the_direct_measure():
    terrain = with_mines([(1.2, 0.3, 0.05), (1.6, 0.9, 0.04), (2.0, 0.6, 0.06)])
    model = model_of(terrain)
    profile = summed_area_profile(model, ahead=0.8, half_width=0.45, margin_cells=1,
                                  foot_radius=0.02, max_foot_roughness=0.03)
    for body in range(model.origin_index, max(profile), 7):
        state = type(model.initial_state())(body, ())
        assert profile[body] == pytest.approx(terrain_complexity(
            terrain, model.body_pose(state), ahead=0.8, half_width=0.45), abs=1e-12)
    measure = TerrainComplexity()
    measure.prepare(model)
    assert measure(model, model.initial_state()) == profile[model.origin_index]


def test_rich_key_tells_apart_stances_the_source_key_merges():
    terrain = with_mines([(1.3, 0.3, 0.04), (1.9, 0.9, 0.04)])
    source, rich = make_model(terrain, 'source'), make_model(terrain, 'rich')
    assert isinstance(rich, RichKeyModel)
    states = run_episode(source, HeuristicPolicy(), max_steps=20).states
    assert states == run_episode(rich, HeuristicPolicy(), max_steps=20).states  # same moves
    source_keys = {source.key(s) for s in states}
    rich_keys = {rich.key(s) for s in states}
    assert len(rich_keys) >= len(source_keys)
    # The gap features by hand: a foot 3 cells before a missing foothold of 4 cells.
    rich._valid[0][10:] = [True] * (rich.track_length - 10)
    rich._valid[0][13:17] = [False] * 4
    assert rich.next_gap(0, 10) == (3, 4)
    assert rich.next_gap(0, 17)[1] == 0  # nothing missing within the look-ahead


def test_table_files_restore_the_exploration_schedule(tmp_path):
    model = model_of(flat())
    policy = make_policy('q', seed=0)
    run_episode(model, policy, max_steps=5, learn=True)
    assert policy.decisions == 5
    path = save_policy_tables(tmp_path / 'q.table', policy, model)
    fresh = make_policy('q', seed=0)
    apply_table(fresh, load_tables(path))
    assert fresh.decisions == 5 and fresh.temperature == policy.temperature


def test_a_rich_table_is_refused_by_a_source_model(tmp_path):
    from hexapod_learner.factory import load_policy_tables
    from hexapod_learner.tables import TableMismatchError

    terrain = flat()
    rich = make_model(terrain, 'rich')
    policy = make_policy('q3', {'stochastic.depth': 1}, seed=0)
    run_episode(rich, policy, max_steps=3, learn=True)
    path = save_policy_tables(tmp_path / 'rich.table', policy, rich)
    with pytest.raises(TableMismatchError, match='rich'):
        load_policy_tables(path, make_policy('q3'), make_model(terrain, 'source'))
    load_policy_tables(path, make_policy('q3'), make_model(terrain, 'rich'))
