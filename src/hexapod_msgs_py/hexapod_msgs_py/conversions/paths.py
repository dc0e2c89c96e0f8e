"""The route as ``nav_msgs/Path``: the start and end pose of each straight segment.

A route is a list of segments ``(x, y, yaw, length)`` (map frame, metres and radians); on
the wire each segment is two poses with the segment's heading, so RViz and Foxglove draw
the route as a polyline and a turn in place shows as two poses at one position.

>>> msg = route_to_msg([(0.5, 1.0, 0.0, 1.0), (1.5, 1.0, 0.5, 2.0)], stamp_ns=7)
>>> msg.header.frame_id, len(msg.poses)
('map', 4)
>>> [tuple(round(v, 6) for v in s) for s in route_from_msg(msg)]
[(0.5, 1.0, 0.0, 1.0), (1.5, 1.0, 0.5, 2.0)]
>>> route_from_msg(route_to_msg([], stamp_ns=0))
[]
"""

from __future__ import annotations

from collections.abc import Sequence
import math

from geometry_msgs.msg import Point, Pose, PoseStamped
from nav_msgs.msg import Path

from hexapod_msgs_py.conversions.geometry import quaternion_to_yaw, yaw_to_quaternion
from hexapod_msgs_py.conversions.stamps import check_frame, header_to_msg
from hexapod_msgs_py.names import MAP_FRAME
from hexapod_msgs_py.validation import check_finite

#: One straight segment: start x, start y, heading (yaw), length.
RouteSegment = tuple[float, float, float, float]


def route_to_msg(segments: Sequence[Sequence[float]], *, stamp_ns: int,
                 frame_id: str = MAP_FRAME) -> Path:
    """Return a route as a Path of two poses (start, end) per segment; empty: no route."""
    header = header_to_msg(stamp_ns, frame_id)
    poses = []
    for index, segment in enumerate(segments):
        if len(segment) != 4:
            raise ValueError(f'route[{index}]: expected (x, y, yaw, length), got {segment!r}')
        x, y, yaw, length = (check_finite(f'route[{index}]', v) for v in segment)
        if length < 0:
            raise ValueError(f'route[{index}]: length must be >= 0, got {length!r}')
        for px, py in ((x, y), (x + math.cos(yaw) * length, y + math.sin(yaw) * length)):
            poses.append(PoseStamped(header=header, pose=Pose(
                position=Point(x=px, y=py, z=0.0), orientation=yaw_to_quaternion(yaw))))
    return Path(header=header, poses=poses)


def route_from_msg(msg: Path, *, frame_id: str | None = MAP_FRAME) -> list[RouteSegment]:
    """Return the segments ``(x, y, yaw, length)`` of a route Path ([] for no route)."""
    if frame_id is not None:
        check_frame('route', msg.header, frame_id)
    if len(msg.poses) % 2:
        raise ValueError(f'route: expected two poses per segment, got {len(msg.poses)} poses')
    segments = []
    for index in range(0, len(msg.poses), 2):
        start, end = msg.poses[index].pose, msg.poses[index + 1].pose
        x = check_finite(f'route.poses[{index}].position.x', start.position.x)
        y = check_finite(f'route.poses[{index}].position.y', start.position.y)
        ex = check_finite(f'route.poses[{index + 1}].position.x', end.position.x)
        ey = check_finite(f'route.poses[{index + 1}].position.y', end.position.y)
        yaw = quaternion_to_yaw(start.orientation)
        segments.append((x, y, yaw, math.hypot(ex - x, ey - y)))
    return segments
