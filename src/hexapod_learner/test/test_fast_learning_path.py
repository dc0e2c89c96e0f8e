"""The fast path of the model and the learners against the reference path, step by step.

``WalkingModel(..., fast_evaluation=False)`` runs the reference path: stances evaluated action
by action, the table key from the levels, and the learners' per-stance memo, greedy moves and
successor values as before the fast path.  With the same seeds both paths must make the same
decisions and learn the same tables, entry by entry (values compared with ``==``).
"""

from hypothesis import given, HealthCheck, settings, strategies as st
import pytest

from hexapod_learner.config import LearnerConfig
from hexapod_learner.episode import run_episode
from hexapod_learner.factory import make_policy
from hexapod_learner.formulation import make_model
from hexapod_learner.policies.qlearning import QLearningConfig, QLearningPolicy
from hexapod_learner.policies.stochastic import StochasticConfig, StochasticQPolicy
from hexapod_learner.policy import cache_for
from hexapod_learner.tables import QTable
from hexapod_learner.tools.suite import LEARNER_SETTINGS
from hexapod_planner import jit
from hexapod_planner.model import WalkingModel
from hexapod_terrain.generators import generate
from hexapod_terrain.grid import TerrainError
from learner_terrains import random_minefield


def walk_both(terrain, make, *, max_steps: int, passes: int = 1,
              paths=({'fast_evaluation': False}, {})):
    """Walk a fresh policy ``passes`` times on each path; return (stances, decisions, rows).

    ``paths`` are the model settings of the paths: by default the reference and the fast
    path (compiled where numba is on).
    """
    answers = []
    footholds = None  # one foothold map, an input the paths share (not a path of their own)
    for options in paths:
        model = make_model(terrain, 'source', footholds=footholds, **options)
        footholds = model.footholds
        policy = make()
        walks = []
        for _ in range(passes):
            episode = run_episode(model, policy, max_steps=max_steps, learn=True, record=True,
                                  check_footholds=False)
            walks.append((episode.states, [(r.action, r.method, r.key) for r in episode.records]))
        rows = {name: list(table.rows()) for name, table in policy.tables.items()}
        answers.append((walks, rows))
    return answers


def test_a_composed_walk_on_a_training_seed_decides_and_learns_the_same_on_both_paths():
    # Suite settings, an empty table learning online, on training seeds of the complex
    # families (never the held-out ones): every step, every decision and every entry.
    # Clusters seed 1: 30 steps to the goal like seed 3, in a third of the generation time.
    config = LearnerConfig().updated(LEARNER_SETTINGS)
    for family, seed in (('ditches', 3), ('clusters', 1)):
        reference, fast = walk_both(
            generate(family, seed=seed),
            lambda: make_policy('composed', config, seed=0, learning=True), max_steps=400)
        assert fast == reference
        (_, decisions), = reference[0]
        assert {method for _, method, _ in decisions} >= {'qlearning'}
        assert reference[1]['q']


def test_the_compiled_and_the_pure_fast_path_walk_and_learn_the_same():
    # A composed walk (suite settings, an empty table learning online) and Alg. 3 passes on
    # training seeds of ditches (clusters' take seconds to generate): the compiled stance
    # kernel against the pure-Python plans, every stance, decision and table entry.
    if not jit.enabled():
        pytest.skip('numba is off (HEXAPOD_JIT=0 or not installed): one path only')
    config = LearnerConfig().updated(LEARNER_SETTINGS)
    paths = ({'compiled': True}, {'compiled': False})
    pure, compiled = walk_both(
        generate('ditches', seed=4),
        lambda: make_policy('composed', config, seed=0, learning=True), max_steps=400,
        paths=paths)
    assert compiled == pure
    assert {method for _, method, _ in pure[0][0][1]} >= {'qlearning'}
    pure, compiled = walk_both(generate('ditches', seed=5),
                               lambda: StochasticQPolicy(StochasticConfig(seed=3)),
                               max_steps=11, passes=3, paths=paths)
    assert compiled == pure
    assert len(pure[1]['q']) > 100


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), mines=st.integers(0, 40),
       heuristic=st.booleans(), epsilon0=st.sampled_from([0.0, 0.5]),
       explorations=st.integers(1, 17), depth=st.integers(1, 6), backups=st.integers(1, 2))
def test_alg3_learns_the_same_table_on_both_paths(seed, mines, heuristic, epsilon0,
                                                  explorations, depth, backups):
    terrain = random_minefield(seed % 10_000, mines)
    config = StochasticConfig(seed=seed % 1000, epsilon0=epsilon0, explorations=explorations,
                              depth=depth, backups=backups,
                              q_init_mode='heuristic' if heuristic else 'constant',
                              alpha0=1.0 if heuristic else 0.5)
    try:
        reference, fast = walk_both(terrain, lambda: StochasticQPolicy(config), max_steps=11,
                                    passes=3)
    except TerrainError:
        return
    assert fast == reference
    assert reference[1]['q']


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), mines=st.integers(0, 40), data=st.data())
def test_the_free_formulations_landing_rules_are_the_same_on_every_path(seed, mines, data):
    # The free formulation's moves (landing rules 1 and 2, the shorter shift) on random
    # walks: the compiled kernel, the pure-Python plans and the reference, transition by
    # transition.
    terrain = random_minefield(seed % 10_000, mines)
    try:
        models = [make_model(terrain, 'free')]
        models += [make_model(terrain, 'free', footholds=models[0].footholds, **options)
                   for options in ({'compiled': False}, {'fast_evaluation': False})]
        state = models[0].initial_state()
    except TerrainError:
        return
    for _ in range(15):
        found = [model.evaluate_all(state) for model in models]
        assert found[0] == found[1] == found[2]
        moves = [t for t in found[2] if t.moved]
        if not moves or models[2].is_goal(state):
            break
        state = moves[data.draw(st.integers(0, len(moves) - 1))].next_state


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), mines=st.integers(0, 40), heuristic=st.booleans())
def test_alg2_learns_the_same_table_on_both_paths(seed, mines, heuristic):
    terrain = random_minefield(seed % 10_000, mines)
    config = QLearningConfig(seed=seed % 1000,
                             q_init_mode='heuristic' if heuristic else 'constant')
    try:
        reference, fast = walk_both(terrain, lambda: QLearningPolicy(config), max_steps=11,
                                    passes=3)
    except TerrainError:
        return
    assert fast == reference


# Ten terrains of sixty stances each (twenty of thirty before): the same 600 stances'
# keys, half the models to build.
@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), mines=st.integers(0, 40), data=st.data())
def test_the_fast_key_is_the_reference_key(seed, mines, data):
    terrain = random_minefield(seed % 10_000, mines)
    fast = WalkingModel(terrain)
    reference = WalkingModel(terrain, fast_evaluation=False, footholds=fast.footholds)
    assert fast._key_parts is not None and reference._key_parts is None
    for _ in range(60):
        body = fast.origin_index + data.draw(st.integers(0, 100))
        # Any foot index near the workspace, footholds or not (the key is defined for all).
        feet = tuple(body + data.draw(st.integers(back - 2, front + 2))
                     for back, front in fast.workspace_cells)
        state = type(fast.initial_state())(body, feet)
        assert fast.key(state) == reference.key(state)
        assert fast.key(state) == fast.discretisation.key(fast.levels(state))


def test_stance_info_ranks_the_moves_as_the_reference():
    terrain = random_minefield(7, 30)
    fast = WalkingModel(terrain)
    reference = WalkingModel(terrain, fast_evaluation=False, footholds=fast.footholds)
    state = fast.initial_state()
    for _ in range(30):
        mine, theirs = cache_for(fast).info(state), cache_for(reference).info(state)
        for name in ('key', 'goal', 'transitions', 'moves', 'ranked', 'actions', 'rewards'):
            assert getattr(mine, name) == getattr(theirs, name)
        assert mine.initial_values(0.5) == [t.reward + 0.5 for t in theirs.ranked]
        if not mine.ranked:
            break
        state = mine.ranked[-1].next_state


@given(updates=st.lists(st.tuples(st.integers(0, 4), st.integers(1, 9),
                                  st.floats(-1, 1), st.booleans(), st.integers(0, 5))))
def test_visits_are_the_sum_of_the_counts(updates):
    table = QTable()
    for key, action, value, overwrite, count in updates:
        if overwrite:
            table.set_entry(key, action, value, count)
        else:
            table.update(key, action, value, 0.5)
    for key in range(5):
        assert table.visits(key) == sum(table.counts.get(key, {}).values())
