"""Joint trajectories to trajectory_msgs/JointTrajectory: points, timing and bad input."""

from __future__ import annotations

import math

import pytest

from hexapod_msgs_py.conversions.trajectory import joint_trajectory_to_msg

NAMES = ['a', 'b']


def test_points_carry_positions_velocities_and_the_time_from_start():
    msg = joint_trajectory_to_msg(NAMES, [0.0, 0.25, 1.5], [[0, 0.1], [0.2, 0.3], [0.4, 0.5]],
                                  [[0, 0], [1, 1], [0, 0]], stamp_ns=3_000_000_001)
    assert msg.joint_names == NAMES and len(msg.points) == 3
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (3, 1)
    last = msg.points[2]
    assert (last.time_from_start.sec, last.time_from_start.nanosec) == (1, 500_000_000)
    assert list(last.positions) == [0.4, 0.5] and list(msg.points[1].velocities) == [1.0, 1.0]


@pytest.mark.parametrize('times,positions,velocities,match', [
    ([0.0, 0.5], [[0, 0], [math.nan, 0]], [[0, 0], [0, 0]], r'points\[1\]\.positions'),
    ([0.0, math.inf], [[0, 0], [0, 0]], [[0, 0], [0, 0]], r'points\[1\]\.time_from_start'),
    ([0.0, 0.0], [[0, 0], [0, 0]], [[0, 0], [0, 0]], 'point 1 is out of order'),
    ([0.0, 0.5], [[0, 0], [0]], [[0, 0], [0, 0]], 'positions: expected numbers|shape'),
    ([0.0], [[0, 0, 0]], [[0, 0]], r'positions: expected shape \(1, 2\)'),
    ([], [], [], 'at least one'),
])
def test_a_bad_trajectory_is_refused_naming_the_point(times, positions, velocities, match):
    with pytest.raises(ValueError, match=match):
        joint_trajectory_to_msg(NAMES, times, positions, velocities)
