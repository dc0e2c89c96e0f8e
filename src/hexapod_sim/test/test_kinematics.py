"""Leg IK/FK: round trips, reach and joint-limit failures."""

from __future__ import annotations

import numpy as np
import pytest

from hexapod_planner.geometry import Geometry
from hexapod_sim.physics.kinematics import body_to_map, LegKinematics, map_to_body, yaw_matrix


@pytest.fixture
def kinematics() -> LegKinematics:
    return LegKinematics(Geometry())


def test_fk_of_ik_is_the_target_over_the_workspace(kinematics):
    g = kinematics.geometry
    rng = np.random.default_rng(0)
    for _ in range(200):
        feet = kinematics.standing_feet()
        feet[:, 0] += rng.uniform(-g.workspace_length / 2, g.workspace_length / 2, 6)
        feet[:, 1] += rng.uniform(-g.lateral_reach, g.lateral_reach, 6)
        feet[:, 2] += rng.uniform(-0.03, g.lift_height + g.max_step_height, 6)
        angles, ok = kinematics.solve(feet)
        assert ok.all()
        assert np.allclose(kinematics.forward(angles), feet, atol=1e-9)


def test_ik_of_fk_is_the_angles(kinematics):
    rng = np.random.default_rng(3)
    low, high = kinematics.lower, kinematics.upper
    for _ in range(100):
        angles = rng.uniform(low, high, size=(6, 3))
        # The knee-up branch, with the foot outward of the coxa (else the IK's coxa turns round).
        angles[:, 1] = rng.uniform(-0.5, 1.5, 6)
        angles[:, 2] = rng.uniform(-2.3, -0.05, 6)
        solved, ok = kinematics.solve(kinematics.forward(angles))
        assert ok.all()
        assert np.allclose(solved, angles, atol=1e-7)


def test_standing_posture_is_knee_up_and_level(kinematics):
    angles, ok = kinematics.solve(kinematics.standing_feet())
    assert ok.all()
    assert np.allclose(angles[:, 0], 0.0, atol=1e-12)
    assert (angles[:, 1] > 0).all() and (angles[:, 2] < 0).all()


def test_out_of_reach_and_joint_limits_are_reported(kinematics):
    feet = kinematics.standing_feet()
    feet[0, 1] -= 0.3                       # R1 far out sideways
    feet[1, :2] = kinematics.mounts[1, :2] + (0.2, 0.08)  # L1 forward: coxa needs 68 degrees
    solutions = kinematics.inverse(feet)
    assert not solutions[0].ok and 'beyond femur + tibia' in solutions[0].reason
    assert not solutions[1].ok and 'L1_coxa' in solutions[1].reason
    assert all(s.ok and s.reason == '' for s in solutions[2:])
    # The clamped angles stay inside the limits.
    for solution in solutions:
        assert np.all(np.array(solution.angles) >= kinematics.lower - 1e-12)
        assert np.all(np.array(solution.angles) <= kinematics.upper + 1e-12)


def test_frames_round_trip():
    rotation = yaw_matrix(0.7)
    position = np.array([1.0, -2.0, 0.3])
    points = np.random.default_rng(5).normal(size=(6, 3))
    back = map_to_body(body_to_map(points, position=position, rotation=rotation),
                       position=position, rotation=rotation)
    assert np.allclose(back, points)
