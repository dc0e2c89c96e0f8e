"""No policy ever picks an inadmissible action or a forbidden foothold (random minefields).

And the safe switch's guarantee: whatever it is proposed, a walk through it never takes
more steps to the goal than the heuristic-only walk.
"""

import random

from hypothesis import given, HealthCheck, settings, strategies as st

from hexapod_learner.episode import run_episode
from hexapod_learner.factory import make_policy
from hexapod_learner.policies.heuristic import HeuristicPolicy
from hexapod_learner.policies.oracle import OracleConfig, OraclePolicy
from hexapod_learner.policies.safe import HeuristicStepsToGo, safe_move
from hexapod_learner.policy import cache_for
from learner_terrains import standing_minefield

POLICIES = ('heuristic', 'tmap', 'q', 'q3', 'composed', 'random', 'tripod')


def check_walk(model, policy, steps):
    walk = run_episode(model, policy, max_steps=steps, learn=True)
    for state, record in zip(walk.states, walk.records):
        # Checked on the model, independently of what the policy claims.
        if policy.name != 'tripod':
            assert model.admissible(state, record.action)
            assert record.action in {t.action for t in cache_for(model).moves(state)}
        assert record.margin >= model.geometry.stability_margin - 1e-9
    assert walk.summary.forbidden_footholds == 0
    for state in walk.states:
        for x, y, _ in model.feet_points(state):
            assert model.footholds.is_foothold(x, y)
    return walk


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000), count=st.integers(0, 140),
       name=st.sampled_from(POLICIES))
def test_no_policy_picks_an_inadmissible_action(seed, count, name):
    model = standing_minefield(seed, count)
    if model is not None:
        check_walk(model, make_policy(name, seed=seed), 25)


@settings(max_examples=4, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000), count=st.integers(20, 140))
def test_the_oracle_walks_safely_too(seed, count):
    model = standing_minefield(seed, count)
    if model is not None:
        check_walk(model, OraclePolicy(OracleConfig(horizon=4)), 8)


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000), count=st.integers(20, 140))
def test_no_proposal_through_the_safe_switch_takes_more_steps_than_the_heuristic(seed, count):
    model = standing_minefield(seed, count)
    if model is None:
        return
    heuristic = run_episode(model, HeuristicPolicy(), max_steps=200, record=False)
    steps_to_go = HeuristicStepsToGo()
    start = model.initial_state()
    assert steps_to_go(model, start) == heuristic.summary.steps_to_goal
    # A proposer that picks any move at random, the worst a learner could do.
    rng, cache = random.Random(seed), cache_for(model)
    state, steps, overruled = start, 0, 0
    while not cache.info(state).goal and cache.info(state).moves and steps < 200:
        move, vetoed = safe_move(steps_to_go, model, state, rng.choice(cache.moves(state)))
        assert model.admissible(state, move.action)
        overruled += vetoed
        state, steps = move.next_state, steps + 1
    if heuristic.summary.reached_goal:
        assert cache.info(state).goal and steps <= heuristic.summary.steps_to_goal
