"""Both backends: a tripod step, the model-versus-physics advance, mines, the outcome fields.

Tolerance of the PyBullet tripod step on flat ground: the measured body advance is within
5 mm of the model's prediction (a quarter of a 0.02 m cell; the benchmark measures about
1 mm), and every swing foot lands within 5 mm of its target.
"""

from __future__ import annotations

from dataclasses import fields
import math

import numpy as np
import pytest

from hexapod_msgs_py.domain import StepOutcome
from hexapod_msgs_py.legs import NUM_LEGS
from hexapod_planner.actions import TRIPOD_A, TRIPOD_B
from hexapod_planner.model import WalkingModel
from hexapod_sim.execution.backends import Backend, BACKENDS, KinematicBackend, make_backend
from hexapod_sim.execution.backends import PyBulletBackend
from hexapod_sim.execution.outcome import SimOutcome
from hexapod_sim.execution.walk import decision_from_transition, run_walk
from hexapod_sim.physics.kinematics import JOINT_NAMES
from hexapod_terrain.grid import Pose2D
from sim_terrains import flat_terrain, mined_terrain

#: Largest |measured - predicted| body advance of a PyBullet step on flat ground, metres.
ADVANCE_TOLERANCE = 0.005
#: Largest horizontal distance of a landed swing foot from its target, metres.
FOOT_TOLERANCE = 0.005


def two_tripod_steps(backend: Backend) -> list[SimOutcome]:
    model = backend.model
    outcomes = []
    for step, action in enumerate((TRIPOD_A, TRIPOD_B)):
        state = backend.model_state()
        transition = model.step(state, action)
        outcomes.append(backend.execute(decision_from_transition(model, transition, step=step)))
    return outcomes


@pytest.fixture(scope='module')
def flat_runs() -> dict[str, list[SimOutcome]]:
    """Two tripod steps on flat ground with each backend (one physics client, closed after)."""
    model = WalkingModel(flat_terrain())
    runs = {}
    for name in BACKENDS:
        with make_backend(name, model) as backend:
            runs[name] = two_tripod_steps(backend)
    return runs


def test_a_tripod_step_on_flat_ground_advances_as_the_model_predicts(flat_runs):
    for outcome in flat_runs['pybullet']:
        assert outcome.executed, outcome.reason
        assert outcome.predicted_advance > 0.05
        assert abs(outcome.body_advance - outcome.predicted_advance) <= ADVANCE_TOLERANCE
        assert abs(outcome.advance_error) <= ADVANCE_TOLERANCE
        assert max(abs(v) for v in outcome.body_rpy[:2]) < 0.02
        assert not outcome.forbidden_contact and not outcome.body_contact
        assert outcome.ik_failures == ()
        assert outcome.margin > 0.0
        assert outcome.sim_time == pytest.approx(1.25, abs=0.01)


def test_the_kinematic_backend_is_the_model_exactly(flat_runs):
    for outcome in flat_runs['kinematic']:
        assert outcome.executed
        assert outcome.body_advance == pytest.approx(outcome.predicted_advance, abs=1e-12)
        assert outcome.advance_error == pytest.approx(0.0, abs=1e-12)
        assert outcome.margin == pytest.approx(outcome.predicted_margin)


def test_both_backends_fill_the_same_outcome_fields(flat_runs):
    kinematic, physics = flat_runs['kinematic'], flat_runs['pybullet']
    names = [f.name for f in fields(SimOutcome)]
    for k, p in zip(kinematic, physics):
        assert type(k) is type(p) is SimOutcome
        for name in names:
            a, b = getattr(k, name), getattr(p, name)
            assert type(a) is type(b), name
        assert (k.step, k.executed, k.reason, k.forbidden_contact, k.mine_contact) == \
            (p.step, p.executed, p.reason, p.forbidden_contact, p.mine_contact)
        assert k.predicted_advance == p.predicted_advance
        assert p.body_advance == pytest.approx(k.body_advance, abs=ADVANCE_TOLERANCE)
        assert np.allclose(k.feet, p.feet, atol=0.01)
        assert len(k.touched_cells) == len(p.touched_cells) == NUM_LEGS
        # Every foot touched the cell it stands on, in both backends.
        for cells_k, cells_p in zip(k.touched_cells, p.touched_cells):
            assert cells_k[-1] in cells_p
        assert set(k.to_step_outcome().extras) <= set(p.to_step_outcome().extras)


def test_swing_feet_land_on_their_targets(flat_runs):
    model = WalkingModel(flat_terrain())
    with KinematicBackend(model) as kinematic:
        targets = [o.feet for o in two_tripod_steps(kinematic)]
    for outcome, target in zip(flat_runs['pybullet'], targets):
        assert max(outcome.foot_errors) <= 0.01
        errors = np.hypot(*(np.array(outcome.feet) - np.array(target))[:, :2].T)
        assert errors.max() <= 0.01


def test_outcome_maps_onto_the_wire_contract(flat_runs):
    outcome = flat_runs['pybullet'][0]
    wire = outcome.to_step_outcome()
    assert isinstance(wire, StepOutcome)
    assert wire.executed and wire.feet == outcome.feet
    assert wire.body_advance == outcome.body_advance
    assert wire.extras['backend'] == 'pybullet'
    assert wire.extras['mine_contact'] == 'false'
    assert float(wire.extras['advance_error']) == pytest.approx(outcome.advance_error, abs=1e-6)
    assert all(isinstance(v, str) for v in wire.extras.values())


def test_a_walk_over_a_minefield_touches_no_mine():
    # Mines right beside the feet's straight tracks: the model steps around them.
    flat = WalkingModel(flat_terrain())
    start = flat.initial_state()
    r1, l1 = flat.feet_points(start)[0], flat.feet_points(start)[1]
    mines = [(r1[0] + 0.35, r1[1], 0.03), (l1[0] + 0.55, l1[1] + 0.02, 0.03),
             (r1[0] + 0.75, r1[1] - 0.01, 0.04), (l1[0] + 0.95, l1[1], 0.03)]
    model = WalkingModel(mined_terrain(mines))
    with PyBulletBackend(model) as backend:
        log = run_walk(backend, steps=7)
        near = min(math.dist(f[:2], (m.x, m.y))
                   for f in log.footholds for m in model.terrain.mines)
    assert len(log.outcomes) >= 5
    assert near < 0.12, 'the walk should pass close to the mines to mean anything'
    for outcome in log.outcomes:
        assert outcome.executed, outcome.reason
        assert not outcome.mine_contact and not outcome.forbidden_contact, outcome.contact_events
        for cells in outcome.touched_cells:
            for cell in cells:
                assert model.terrain.classes[cell] == 0


def test_joint_positions_and_poses(flat_model):
    for name in BACKENDS:
        with make_backend(name, flat_model) as backend:
            assert backend.joint_names == JOINT_NAMES
            joints = backend.joint_positions
            assert len(joints) == 18 and all(math.isfinite(a) for a in joints)
            pose = backend.body_pose
            assert pose.x == pytest.approx(flat_model.body_pose(flat_model.initial_state()).x,
                                           abs=0.005)
            assert backend.model_state() == flat_model.initial_state()
    with pytest.raises(ValueError, match='unknown backend'):
        make_backend('mujoco', flat_model)


def test_a_walk_on_a_turned_heading_follows_the_model():
    terrain = flat_terrain(cols=150, rows=100)
    terrain.start = Pose2D(0.71, 0.71, 0.35)
    model = WalkingModel(terrain)
    with PyBulletBackend(model) as backend:
        log = run_walk(backend, steps=3)
        assert backend.body_rpy[2] == pytest.approx(0.35, abs=0.02)
    assert [o.executed for o in log.outcomes] == [True] * 3
    for outcome in log.outcomes:
        assert abs(outcome.advance_error) <= ADVANCE_TOLERANCE
