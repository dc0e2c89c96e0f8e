"""The safety interlock: forbidden footholds, instability and bad decisions are refused."""

from __future__ import annotations

from dataclasses import replace
import math

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from hexapod_msgs_py.domain import GaitDecision
from hexapod_msgs_py.legs import index_to_action
from hexapod_planner.actions import TRIPOD_A
from hexapod_planner.model import WalkingModel
from hexapod_sim.execution.backends import KinematicBackend, PyBulletBackend
from hexapod_sim.execution.interlock import SafetyInterlock
from hexapod_sim.execution.walk import decision_from_transition
from hexapod_terrain.grid import Mine
from sim_terrains import flat_terrain, mined_terrain


def tripod_decision(model: WalkingModel) -> GaitDecision:
    state = model.initial_state()
    return decision_from_transition(model, model.step(state, TRIPOD_A), step=0)


def mine_under_r1_landing() -> tuple[WalkingModel, GaitDecision]:
    """Return a model with a mine exactly where a flat-ground tripod step puts R1."""
    flat = WalkingModel(flat_terrain())
    decision = tripod_decision(flat)
    x, y, _ = decision.targets[0]
    model = WalkingModel(mined_terrain([(x, y, 0.03)]))
    return model, decision


def check(model, decision):
    backend = KinematicBackend(model)
    return backend.check(decision)


def test_an_admissible_model_decision_passes():
    model = WalkingModel(flat_terrain())
    verdict = check(model, tripod_decision(model))
    assert verdict.ok and verdict.reason == ''
    assert verdict.margin >= model.geometry.stability_margin


def test_a_target_on_a_mine_is_refused_with_the_reason():
    model, decision = mine_under_r1_landing()
    verdict = check(model, decision)
    assert not verdict.ok and verdict.check == 'foothold'
    assert verdict.reason.startswith('R1 target') and 'mine' in verdict.reason


def test_a_target_in_the_safety_margin_is_refused():
    flat = WalkingModel(flat_terrain())
    decision = tripod_decision(flat)
    x, y, _ = decision.targets[0]
    model = WalkingModel(mined_terrain([(x + 0.05, y, 0.01)]))
    verdict = check(model, decision)
    assert not verdict.ok and 'safety margin' in verdict.reason


def test_losing_static_stability_is_refused():
    model = WalkingModel(flat_terrain())
    decision = tripod_decision(model)
    too_far = replace(decision, body_advance=0.2)
    verdict = check(model, too_far)
    # The tripod's support triangle cannot carry the body a whole workspace from the start.
    assert not verdict.ok and verdict.check == 'stability'
    assert 'static stability' in verdict.reason


@pytest.mark.parametrize('change, check_name', [
    ({'lift': (True,) * 4 + (False,) * 2}, 'support'),
    ({'lift': (True,) * 5}, 'malformed'),
    ({'body_advance': -0.1}, 'malformed'),
    ({'body_advance': float('nan')}, 'malformed'),
])
def test_malformed_or_unsupported_decisions_are_refused(change, check_name):
    model = WalkingModel(flat_terrain())
    verdict = check(model, replace(tripod_decision(model), **change))
    assert not verdict.ok and verdict.check == check_name


def test_a_stance_foot_cannot_move():
    model = WalkingModel(flat_terrain())
    decision = tripod_decision(model)
    targets = list(decision.targets)
    x, y, z = targets[1]  # L1 stands in TRIPOD_A
    targets[1] = (x + 0.1, y, z)
    verdict = check(model, replace(decision, targets=tuple(targets)))
    assert not verdict.ok and verdict.check == 'stance'


def test_an_unreachable_target_is_refused():
    model = WalkingModel(flat_terrain())
    decision = tripod_decision(model)
    interlock = SafetyInterlock(model, stance_tolerance=1.0)
    targets = list(decision.targets)
    x, y, z = targets[0]
    targets[0] = (x + 0.3, y, z)  # a foothold, but far beyond R1's reach
    backend = KinematicBackend(model, interlock=interlock)
    verdict = backend.check(replace(decision, targets=tuple(targets)))
    assert not verdict.ok and verdict.check == 'reach'


def test_refused_decision_moves_nothing_in_either_backend():
    model, decision = mine_under_r1_landing()
    with PyBulletBackend(model) as physics:
        kinematic = KinematicBackend(model)
        for backend in (kinematic, physics):
            feet, body = backend.feet, backend.body_position
            joints, sim_time = backend.joint_positions, backend.sim_time
            outcome = backend.execute(decision)
            assert not outcome.executed
            assert outcome.reason.startswith('interlock: R1 target')
            assert outcome.refused_by == 'foothold'
            assert outcome.body_advance == 0.0
            assert outcome.predicted_advance == decision.body_advance
            assert backend.feet == feet and backend.body_position == body
            assert backend.joint_positions == joints and backend.sim_time == sim_time
            assert not outcome.forbidden_contact and not outcome.mine_contact
            assert backend.stance_index == 0


def test_a_forged_decision_the_model_would_not_make_is_refused_and_moves_nothing():
    model = WalkingModel(flat_terrain())
    backend = KinematicBackend(model)
    # No leg lifts and the body is pushed 0.15 m: reach, support and stability allow it, but
    # the robot would end in a stance the model cannot represent.
    forged = GaitDecision(step=0, stamp_ns=0, lift=(False,) * 6, targets=backend.feet,
                          body_advance=0.15, method='heuristic')
    feet = backend.feet
    outcome = backend.execute(forged)
    assert not outcome.executed and outcome.refused_by == 'model'
    assert 'walking model' in outcome.reason and backend.feet == feet
    assert backend.model_state() is not None


def test_every_admissible_model_transition_passes_the_model_check_along_a_walk():
    model = WalkingModel(mined_terrain([(1.2, 0.55, 0.03), (1.5, 0.7, 0.03)]))
    backend = KinematicBackend(model)
    state = model.initial_state()
    for step in range(12):
        moves = [t for t in model.evaluate_all(state) if t.moved]
        for transition in moves:
            verdict = backend.check(decision_from_transition(model, transition, step=step))
            assert verdict.ok or verdict.check != 'model', verdict.reason
        best = max(moves, key=lambda t: (t.advance, t.foot_progress))
        for advance in (best.advance - model.step_size, best.advance + model.step_size):
            wrong = replace(decision_from_transition(model, best, step=step),
                            body_advance=max(advance, 0.0))
            assert not backend.check(wrong).ok
        assert backend.execute(decision_from_transition(model, best, step=step)).executed
        state = best.next_state


def _diagonal_mine(x: float, y: float, gap: float, radius: float = 0.02,
                   angle: float = 0.7) -> tuple[float, float, float]:
    """Return a mine whose disc edge lies ``gap`` from the edge of a pad centred at (x, y)."""
    distance = 0.02 + gap + radius  # foot radius + gap + mine radius
    return x + distance * math.cos(angle), y + distance * math.sin(angle), radius


def test_a_measured_stance_foot_within_the_metric_margin_is_refused():
    flat = WalkingModel(flat_terrain())
    decision = tripod_decision(flat)
    feet = np.array(flat.feet_points(flat.initial_state()))
    # L1 stands in TRIPOD_A; a mine off its axes 0.012 m from its pad's edge.
    mine = _diagonal_mine(feet[1, 0], feet[1, 1], 0.012)
    model = WalkingModel(mined_terrain([mine]))
    interlock = SafetyInterlock(model)
    body = np.array([flat.start.x, flat.start.y])
    verdict = interlock.check(decision, feet=feet, body_xy=body, yaw=0.0)
    assert not verdict.ok and verdict.check == 'clearance'
    assert verdict.reason.startswith('L1 measured foot') and 'safety margin' in verdict.reason
    assert f'the mine at ({mine[0]:.4f}, {mine[1]:.4f}' in verdict.reason
    # The cells the disc touches count as squares: they come at least as close as the disc.
    assert verdict.clearance <= 0.012 + 1e-9


def test_a_swing_target_short_of_the_metric_margin_is_refused_at_fine_resolution():
    # At 0.01 m the cell pre-filter keeps only 0.01 m beyond the pad; the metric test decides.
    flat = WalkingModel(flat_terrain(cols=300, rows=120, resolution=0.01))
    decision = tripod_decision(flat)
    x, y, _ = decision.targets[0]  # R1 swings in TRIPOD_A
    mine = _diagonal_mine(x, y, 0.016, angle=0.0)
    terrain = flat_terrain(cols=300, rows=120, resolution=0.01)
    terrain.mines = (Mine(*mine),)
    terrain.mark_mines()
    model = WalkingModel(terrain)
    assert model.footholds.grid_ok[terrain.cell_of(x, y)]
    verdict = check(model, decision)
    assert not verdict.ok and verdict.check == 'foothold'
    assert verdict.reason.startswith('R1 target') and 'the mine at' in verdict.reason
    assert 'below the 0.020 m safety margin' in verdict.reason


def test_a_passed_decision_reports_its_smallest_metric_gap():
    flat = WalkingModel(flat_terrain())
    decision = tripod_decision(flat)
    x, y, _ = decision.targets[0]
    model = WalkingModel(mined_terrain([_diagonal_mine(x, y, 0.05)]))
    verdict = check(model, decision)
    assert verdict.ok and verdict.clearance == pytest.approx(0.05, abs=0.02)
    assert verdict.clearance >= model.geometry.safety_margin


@settings(max_examples=80, deadline=None)
@given(steps=st.integers(0, 8), lift=st.integers(0, 63), advance=st.floats(0.0, 0.3),
       nudge=st.sampled_from([0.0, 0.02, -0.02]))
def test_whatever_the_interlock_lets_through_is_a_model_transition(steps, lift, advance, nudge):
    model = _MODEL
    state = model.initial_state()
    for _ in range(steps):
        moves = [t for t in model.evaluate_all(state) if t.moved]
        state = max(moves, key=lambda t: (t.advance, t.foot_progress)).next_state
    backend = KinematicBackend(model)
    backend.reset(state)
    action = lift if lift in model.actions and model.admissible(state, lift) else None
    targets = list(model.feet_points(state))
    if action is not None:
        predicted = model.feet_points(model.step(state, action).next_state)
        targets = [(x + nudge, y, z) if (lift >> leg) & 1 else targets[leg]
                   for leg, (x, y, z) in enumerate(predicted)]
    decision = GaitDecision(step=0, stamp_ns=0, lift=index_to_action(lift), targets=tuple(targets),
                            body_advance=advance, method='heuristic')
    if backend.check(decision).ok:
        # Plain check, independent of the interlock's code: the model makes exactly this step.
        assert action is not None
        transition = model.step(state, action)
        assert abs(transition.advance - advance) <= model.step_size / 2 + 1e-6
        assert abs(nudge) <= model.step_size


_MODEL = WalkingModel(mined_terrain([(1.3, 0.4, 0.03), (1.6, 0.75, 0.03)]))
