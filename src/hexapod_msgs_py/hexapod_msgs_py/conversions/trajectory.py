"""Joint trajectories as ``trajectory_msgs/msg/JointTrajectory``, as joint_trajectory_controller takes them.

>>> msg = joint_trajectory_to_msg(['a', 'b'], [0.0, 0.5], [[0.0, 0.1], [0.2, 0.3]],
...                               [[0.0, 0.0], [0.0, 0.0]])
>>> msg.joint_names, msg.points[1].time_from_start.nanosec, list(msg.points[1].positions)
(['a', 'b'], 500000000, [0.2, 0.3])
"""  # noqa: E501

from __future__ import annotations

from collections.abc import Sequence

from builtin_interfaces.msg import Duration
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from hexapod_msgs_py.conversions.stamps import header_to_msg
from hexapod_msgs_py.names import BASE_FRAME
from hexapod_msgs_py.validation import check_finite


def joint_trajectory_to_msg(joint_names: Sequence[str], times: Sequence[float],
                            positions: Sequence[Sequence[float]],
                            velocities: Sequence[Sequence[float]], *, stamp_ns: int = 0,
                            frame_id: str = BASE_FRAME) -> JointTrajectory:
    """Return the points (seconds from start, radians, rad/s); stamp 0 means start on receipt."""
    if not len(times) == len(positions) == len(velocities) or not len(times):
        raise ValueError('joint trajectory: times, positions and velocities must be as many, '
                         'and at least one')
    msg = JointTrajectory(header=header_to_msg(stamp_ns, frame_id),
                          joint_names=[str(name) for name in joint_names])
    previous = -1.0
    for k, (t, q, v) in enumerate(zip(times, positions, velocities)):
        t = check_finite(f'points[{k}].time_from_start', float(t))
        if t <= previous or len(q) != len(joint_names) or len(v) != len(joint_names):
            raise ValueError(f'joint trajectory: point {k} is out of order or has the wrong '
                             f'number of joints')
        previous = t
        nanoseconds = round(t * 1e9)
        msg.points.append(JointTrajectoryPoint(
            positions=[check_finite(f'points[{k}].positions', float(x)) for x in q],
            velocities=[check_finite(f'points[{k}].velocities', float(x)) for x in v],
            time_from_start=Duration(sec=nanoseconds // 1_000_000_000,
                                     nanosec=nanoseconds % 1_000_000_000)))
    return msg
