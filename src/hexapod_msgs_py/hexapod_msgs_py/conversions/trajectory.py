"""Joint trajectories as ``trajectory_msgs/msg/JointTrajectory``, as joint_trajectory_controller takes them.

>>> msg = joint_trajectory_to_msg(['a', 'b'], [0.0, 0.5], [[0.0, 0.1], [0.2, 0.3]],
...                               [[0.0, 0.0], [0.0, 0.0]])
>>> msg.joint_names, msg.points[1].time_from_start.nanosec, list(msg.points[1].positions)
(['a', 'b'], 500000000, [0.2, 0.3])
"""  # noqa: E501

from __future__ import annotations

from collections.abc import Sequence

from builtin_interfaces.msg import Duration
import numpy as np
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from hexapod_msgs_py.conversions.stamps import header_to_msg
from hexapod_msgs_py.names import BASE_FRAME


def joint_trajectory_to_msg(joint_names: Sequence[str], times: Sequence[float],
                            positions: Sequence[Sequence[float]],
                            velocities: Sequence[Sequence[float]], *, stamp_ns: int = 0,
                            frame_id: str = BASE_FRAME) -> JointTrajectory:
    """Return the points (seconds from start, radians, rad/s); stamp 0 means start on receipt."""
    if not len(times) == len(positions) == len(velocities) or not len(times):
        raise ValueError('joint trajectory: times, positions and velocities must be as many, '
                         'and at least one')
    names = [str(name) for name in joint_names]
    t, q, v = (_finite_array(field, values, shape) for field, values, shape in (
        ('time_from_start', times, (len(times),)),
        ('positions', positions, (len(times), len(names))),
        ('velocities', velocities, (len(times), len(names)))))
    out_of_order = np.flatnonzero(np.diff(t, prepend=-1.0) <= 0)
    if out_of_order.size:
        raise ValueError(f'joint trajectory: point {out_of_order[0]} is out of order')
    msg = JointTrajectory(header=header_to_msg(stamp_ns, frame_id), joint_names=names)
    nanoseconds = np.rint(t * 1e9).astype(np.int64).tolist()
    msg.points = [JointTrajectoryPoint(positions=qk, velocities=vk,
                                       time_from_start=Duration(sec=ns // 1_000_000_000,
                                                                nanosec=ns % 1_000_000_000))
                  for ns, qk, vk in zip(nanoseconds, q.tolist(), v.tolist())]
    return msg


def _finite_array(field: str, values: object, shape: tuple[int, ...]) -> np.ndarray:
    """Return ``values`` as a float array of ``shape``; ValueError naming the first bad point."""
    try:
        array = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f'joint trajectory: {field}: expected numbers, one row per point of '
                         'every joint') from None
    if array.shape != shape:
        raise ValueError(f'joint trajectory: {field}: expected shape {shape} (points x joints), '
                         f'got {array.shape}')
    bad = np.argwhere(~np.isfinite(array))
    if bad.size:
        raise ValueError(f'points[{bad[0][0]}].{field}: expected a finite number, got '
                         f'{array[tuple(bad[0])]!r}')
    return array
