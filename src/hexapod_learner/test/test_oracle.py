"""The oracle: exact on tiny horizons (brute force), never below the heuristic, bound flags."""

import itertools

import pytest

from hexapod_learner.episode import run_episode
from hexapod_learner.policies.heuristic import HeuristicPolicy
from hexapod_learner.policies.oracle import best_distance, OracleConfig, OraclePolicy
from hexapod_learner.policy import cache_for
from learner_terrains import flat, model_of, random_minefield


def brute_force(model, state, horizon):
    """Return the best distance over every sequence of moves (no de-duplication)."""
    cache = cache_for(model)
    best = 0.0
    frontier = [state]
    for _ in range(horizon):
        nxt = []
        for current in frontier:
            if model.is_goal(current):
                continue
            for move in cache.moves(current):
                nxt.append(move.next_state)
                best = max(best, model.distance(move.next_state.body) - model.distance(state.body))
        frontier = nxt
    return best


@pytest.mark.parametrize('seed,count', [(0, 0), (1, 30), (2, 60), (5, 90)])
def test_equals_brute_force_on_a_tiny_horizon(seed, count):
    model = model_of(random_minefield(seed, count))
    state = model.initial_state()
    for _ in range(4):  # start a few steps into the field as well
        state = HeuristicPolicy().decide(model, state).transition.next_state
    result = best_distance(model, state, horizon=3)
    assert result.exact
    assert result.distance == pytest.approx(brute_force(model, state, 3))
    # The returned actions replay to the returned distance.
    current = state
    for action in result.actions:
        current = model.step(current, action).next_state
    assert model.distance(current.body) - model.distance(state.body) == pytest.approx(
        result.distance)
    assert result.states[-1] == current


def test_all_sequences_of_two_steps_by_enumeration():
    model = model_of(random_minefield(4, 50))
    state = model.initial_state()
    best = 0.0
    for a, b in itertools.product(model.actions, repeat=2):
        if not model.admissible(state, a):
            continue
        middle = model.step(state, a).next_state
        best = max(best, model.distance(middle.body) - model.distance(state.body))
        if model.admissible(middle, b):
            end = model.step(middle, b).next_state
            best = max(best, model.distance(end.body) - model.distance(state.body))
    assert best_distance(model, state, horizon=2).distance == pytest.approx(best)


@pytest.mark.parametrize('seed', range(4))
def test_never_below_the_heuristic(seed):
    model = model_of(random_minefield(10 + seed, 70))
    result = best_distance(model, model.initial_state(), horizon=6)
    walked = run_episode(model, HeuristicPolicy(), max_steps=6).summary.distance
    assert result.distance >= walked - 1e-9


def test_flat_ground_is_the_tripod_pace():
    model = model_of(flat(cols=250))
    result = best_distance(model, model.initial_state(), horizon=11)
    assert result.exact and result.distance == pytest.approx(2.1)  # 0.1 then 0.2 per step


def test_distance_is_capped_at_the_goal_line_and_fewest_steps_win():
    # 3 m flat ground: the goal line is 2.1 m from the start, so 11 steps would overshoot it.
    model = model_of(flat())
    start = model.initial_state()
    left = model.goal_x - model.body_pose(start).x
    result = best_distance(model, start, horizon=11)
    assert result.reached_goal
    assert result.distance == pytest.approx(left)
    # No shorter walk reaches the goal: one step fewer falls short.
    shorter = best_distance(model, start, horizon=len(result.actions) - 1)
    assert not shorter.reached_goal and shorter.distance < left


def test_beam_and_pruning_are_marked_as_bounds():
    model = model_of(random_minefield(2, 60))
    s0 = model.initial_state()
    exact = best_distance(model, s0, horizon=5)
    beam = best_distance(model, s0, horizon=5, max_states=3)
    assert not beam.exact and beam.distance <= exact.distance + 1e-9
    pruned = best_distance(model, s0, horizon=5, prune_dominated=True)
    assert pruned.distance <= exact.distance + 1e-9
    assert pruned.exact == (pruned.level_sizes == exact.level_sizes)


def test_oracle_policy_walks_the_oracle_distance():
    model = model_of(random_minefield(7, 60))
    policy = OraclePolicy(OracleConfig(horizon=5))
    walked = run_episode(model, policy, max_steps=5).summary.distance
    assert walked == pytest.approx(best_distance(model, model.initial_state(),
                                                 horizon=5).distance)
    assert policy.searches == 1
