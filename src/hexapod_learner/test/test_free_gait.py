"""The free formulation: richer moves that stay footholds, stable and within the workspace."""

from hypothesis import given, HealthCheck, settings, strategies as st
import pytest

from hexapod_learner.episode import run_episode
from hexapod_learner.factory import make_policy
from hexapod_learner.formulation import FreeGaitModel, make_model, MOVE_VARIANTS
from hexapod_planner.actions import TRIPOD_A
from hexapod_planner.model import WalkingModel, WalkState
from hexapod_terrain.grid import CellClass
from learner_terrains import flat, random_minefield, standing_minefield


def ditch(x0: float, x1: float):
    """Return a flat terrain with a transverse hole stripe from x0 to x1 (metres)."""
    terrain = flat()
    res = terrain.resolution
    terrain.classes[:, int(round(x0 / res)):int(round(x1 / res))] = CellClass.HOLE
    terrain.name = f'ditch_{x0}_{x1}'
    return terrain


def test_variant_zero_is_the_sources_move_and_the_action_numbers_decode():
    terrain = random_minefield(3, 60)
    source, free = WalkingModel(terrain), make_model(terrain, 'free')
    assert isinstance(free, FreeGaitModel)
    assert free.actions[:len(source.actions)] == source.actions
    assert len(free.actions) == len(source.actions) * len(MOVE_VARIANTS)
    walk = run_episode(source, make_policy('heuristic'), max_steps=15, learn=False)
    for state in walk.states:
        for action in source.actions:
            if source.admissible(state, action):
                assert free.step(state, action).next_state == source.step(state, action).next_state
    mask = TRIPOD_A
    assert free.move_rules(mask + 64 * 4) == (mask, 1, True)
    assert free.move_name(mask + 64 * 4) == f'{source.move_name(mask)}/before_gap/half_shift'
    assert source.move_rules(mask) == (mask, 0, False)


def test_the_heuristic_walks_the_same_in_both_formulations():
    terrain = random_minefield(11, 90)
    walks = [run_episode(make_model(terrain, name), make_policy('heuristic'), max_steps=30,
                         learn=False) for name in ('source', 'free')]
    assert list(walks[0].states) == list(walks[1].states)


def test_landing_rules_before_a_gap_and_mid_workspace():
    plain = FreeGaitModel(flat())
    start = plain.initial_state()
    front = 0  # R1 swings in tripod A
    reach = plain.step(start, TRIPOD_A).next_state.feet[front]
    # A ditch whose near edge lies a few cells short of where R1's foot lands on flat ground,
    # and which ends within R1's reach.
    x0 = plain.foot_point(front, reach - 4)[0]
    model = FreeGaitModel(ditch(x0, x0 + 0.04))
    state = model.initial_state()
    assert state == start
    forward, before, mid = (model.step(state, TRIPOD_A + 64 * rule) for rule in range(3))
    assert model.move_name(before.action).endswith('before_gap')
    for leg in (0, 3, 4):  # R1, L2, R3 swing in tripod A
        assert before.next_state.feet[leg] <= forward.next_state.feet[leg]
        assert mid.next_state.feet[leg] <= forward.next_state.feet[leg]
    valid = model._valid[front]
    landed = before.next_state.feet[front]
    # before_gap stops on the last foothold before the ditch; forward_most crosses it.
    assert valid[landed] and not valid[landed + 1]
    assert forward.next_state.feet[front] > landed + 1
    assert all(not valid[k] for k in range(landed + 1, landed + 3))
    # mid_workspace lands nearest the centre of the workspace after the shift.
    back, fwd = model.workspace_cells[front]
    centre = mid.next_state.body + (back + fwd) // 2
    candidates = [k for k in range(state.feet[front], mid.next_state.body + fwd + 1) if valid[k]
                  and mid.next_state.body + back <= k]
    assert abs(mid.next_state.feet[front] - centre) == min(abs(k - centre) for k in candidates)


def test_a_half_shift_moves_the_body_at_most_half_as_far():
    model = FreeGaitModel(flat())
    state = model.initial_state()
    full = model.step(state, TRIPOD_A)
    half = model.step(state, TRIPOD_A + 64 * 3)
    assert 0 < half.advance <= full.advance / 2 + 1e-9
    assert model.move_rules(TRIPOD_A + 64 * 3) == (TRIPOD_A, 0, True)


def test_moves_reaching_the_same_stance_are_listed_once():
    model = FreeGaitModel(flat())
    state = model.initial_state()
    reached = [t.next_state for t in model.evaluate_all(state)]
    assert len(reached) == len(set(reached))
    # On flat ground most variants land where another move lands.
    assert len(reached) < len([a for a in model.actions if model.admissible(state, a)])


def check_free_walk(model: FreeGaitModel, steps: int) -> None:
    """Walk random free moves and check every stance on the model's own geometry."""
    import random

    rng = random.Random(len(model.actions))
    state = model.initial_state()
    g = model.geometry
    for _ in range(steps):
        moves = [t for t in model.evaluate_all(state) if t.moved]
        if not moves or model.is_goal(state):
            return
        move = rng.choice(moves)
        assert move.margin >= g.stability_margin - 1e-9
        after = move.next_state
        for leg, foot in enumerate(after.feet):
            back, front = model.workspace_cells[leg]
            assert after.body + back <= foot <= after.body + front
            x, y, _ = model.foot_point(leg, foot)
            assert model.footholds.is_foothold(x, y), (leg, foot, model.move_name(move.action))
        assert model.margin(after) >= g.stability_margin - 1e-9
        state = after


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000), count=st.integers(0, 160))
def test_random_free_moves_never_leave_a_foothold_or_the_stability_margin(seed, count):
    model = standing_minefield(seed, count, FreeGaitModel)
    if model is not None:
        check_free_walk(model, 30)


def test_an_unknown_variant_is_refused():
    model = FreeGaitModel(flat())
    with pytest.raises(Exception):
        model.step(model.initial_state(), TRIPOD_A + 64 * len(MOVE_VARIANTS))
    assert not model.admissible(WalkState(model.origin_index, model.initial_state().feet),
                                TRIPOD_A + 64 * len(MOVE_VARIANTS))
