"""Joint trajectories of executed steps: inside the URDF's limits, feet on the footholds."""

from __future__ import annotations

from xml.etree import ElementTree

import numpy as np
import pytest

from hexapod_learner.policy import best_by_heuristic
from hexapod_msgs_py.domain import GaitDecision
from hexapod_msgs_py.legs import index_to_action
from hexapod_planner.model import WalkingModel
from hexapod_sim.execution.backends import KinematicBackend
from hexapod_sim.execution.joint_trajectory import FeedbackWait, sample_joint_trajectory, step_plan
from hexapod_sim.physics.kinematics import body_to_map, JOINT_NAMES, yaw_matrix
from hexapod_sim.physics.urdf import urdf_string
from hexapod_terrain.generators import generate


def _urdf_limits() -> dict[str, tuple[float, float, float]]:
    robot = ElementTree.fromstring(urdf_string())
    return {joint.get('name'): (float(joint.find('limit').get('lower')),
                                float(joint.find('limit').get('upper')),
                                float(joint.find('limit').get('velocity')))
            for joint in robot.findall('joint') if joint.get('type') == 'revolute'}


def _walk(spec: str, seed: int, steps: int):
    """Yield (backend before the step, decision) for a heuristic walk on the kinematic backend."""
    model = WalkingModel(generate(spec, seed=seed))
    backend = KinematicBackend(model)
    state = model.initial_state()
    for step in range(steps):
        moves = tuple(t for t in model.evaluate_all(state) if t.moved)
        if not moves:
            return
        t = best_by_heuristic(moves)
        decision = GaitDecision(step=step, stamp_ns=step + 1, lift=index_to_action(t.action),
                                targets=model.feet_points(t.next_state), body_advance=t.advance,
                                method='heuristic', margin=t.margin)
        yield model, backend, decision
        assert backend.execute(decision).executed
        state = t.next_state


@pytest.mark.parametrize('spec,seed', [('rough:amplitude=0.03,length=2.0', 3),
                                       ('minefield:length=2.5,density=4', 7)])
def test_points_stay_in_limits_and_replay_onto_the_decided_footholds(spec, seed):
    limits = _urdf_limits()
    assert set(limits) == set(JOINT_NAMES)
    lower = np.array([limits[name][0] for name in JOINT_NAMES])
    upper = np.array([limits[name][1] for name in JOINT_NAMES])
    velocity = np.array([limits[name][2] for name in JOINT_NAMES])
    checked = 0
    for model, backend, decision in _walk(spec, seed, 12):
        plan = step_plan(model, decision, feet=backend.feet, body=backend.body_position,
                         yaw=backend.body_rpy[2])
        trajectory = sample_joint_trajectory(backend.kinematics, plan, duration=1.0)
        assert trajectory.joint_names == JOINT_NAMES
        assert trajectory.unreachable == ()
        assert np.all(np.diff(trajectory.times) > 0) and trajectory.times[-1] == 1.0
        assert np.all(trajectory.positions >= lower - 1e-9)
        assert np.all(trajectory.positions <= upper + 1e-9)
        assert np.all(np.isfinite(trajectory.velocities))
        assert np.all(np.abs(trajectory.velocities) <= velocity)
        pad = np.array([0.0, 0.0, model.geometry.foot_radius])
        lift = np.array(decision.lift)
        for k, phase in enumerate(trajectory.times / trajectory.times[-1]):
            centres = backend.kinematics.forward(trajectory.positions[k].reshape(6, 3))
            feet = body_to_map(centres, position=plan.body_at(phase),
                               rotation=yaw_matrix(plan.yaw_at(phase))) - pad
            # Stance feet stay on their footholds all through the step.
            assert np.abs(feet[~lift] - np.array(backend.feet)[~lift]).max() < 2e-3
        # The last point puts every foot on its decided foothold.
        assert np.abs(feet - np.array(decision.targets)[:, :] * lift[:, None]
                      - np.array(backend.feet) * ~lift[:, None]).max() < 2e-3
        checked += 1
    assert checked >= 8


def test_feedback_wait_needs_every_joint_at_the_last_point():
    wait = FeedbackWait([0.1, -0.2], ['a', 'b'], deadline=5.0, tolerance=0.01)
    assert not wait.reached(['a'], [0.1])
    assert not wait.reached(['b', 'a'], [-0.1, 0.1])
    assert wait.worst == pytest.approx(0.1)
    assert wait.reached(['b', 'a', 'c'], [-0.205, 0.1, 9.0])
    assert not wait.expired(5.0) and wait.expired(5.01)
