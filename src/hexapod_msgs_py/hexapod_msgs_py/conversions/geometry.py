"""Footholds as ``geometry_msgs/PoseArray`` and planar odometry as ``nav_msgs/Odometry``.

>>> feet = tuple((0.1 * leg, 0.2, 0.0) for leg in range(6))
>>> msg = footholds_to_msg(feet, stamp_ns=5)
>>> msg.header.frame_id, len(msg.poses), msg.poses[0].orientation.w
('map', 6, 1.0)
>>> footholds_from_msg(msg) == feet
True
>>> odometry_from_msg(odometry_to_msg(1.0, 2.0, 0.0, 0.1, 5))
BodyOdometry(x=1.0, y=2.0, yaw=0.0, vx=0.1, stamp_ns=5)
"""

from __future__ import annotations

from collections.abc import Sequence
import math
from typing import NamedTuple

from geometry_msgs.msg import Point, Pose, PoseArray, Quaternion
from nav_msgs.msg import Odometry

from hexapod_msgs_py.conversions.stamps import check_frame, header_to_msg, stamp_from_msg
from hexapod_msgs_py.domain import Point3
from hexapod_msgs_py.names import BASE_FRAME, MAP_FRAME, ODOM_FRAME
from hexapod_msgs_py.validation import check_finite, check_leg_points, check_length


class BodyOdometry(NamedTuple):
    """Planar body pose and forward speed, the content of ``/hexapod/odom``."""

    x: float
    y: float
    #: Heading about z, radians in (-pi, pi].
    yaw: float
    #: Forward speed along the body x axis, m/s.
    vx: float
    stamp_ns: int


def yaw_to_quaternion(yaw: float) -> Quaternion:
    """Return the rotation by ``yaw`` radians about z."""
    yaw = check_finite('yaw', yaw)
    return Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2.0), w=math.cos(yaw / 2.0))


def quaternion_to_yaw(quaternion: Quaternion) -> float:
    """Return the heading about z of a quaternion, radians in (-pi, pi]."""
    x, y, z, w = (check_finite(f'orientation.{name}', getattr(quaternion, name))
                  for name in ('x', 'y', 'z', 'w'))
    if x == y == z == w == 0.0:
        raise ValueError('orientation: expected a non-zero quaternion, got (0, 0, 0, 0)')
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return math.pi if yaw == -math.pi else yaw


def footholds_to_msg(points: Sequence[Point3], *, stamp_ns: int,
                     frame_id: str = MAP_FRAME) -> PoseArray:
    """Return six foot positions (leg order) as a PoseArray with identity orientations."""
    points = check_leg_points('footholds', points)
    return PoseArray(
        header=header_to_msg(stamp_ns, frame_id),
        poses=[Pose(position=Point(x=x, y=y, z=z), orientation=Quaternion(w=1.0))
               for x, y, z in points])


def footholds_from_msg(msg: PoseArray, *, frame_id: str | None = MAP_FRAME
                       ) -> tuple[Point3, ...]:
    """Return the six foot positions of ``msg``; the stance stamp is ``msg.header.stamp``.

    ``frame_id`` is the frame the poses must be in (``None`` accepts any).
    """
    if frame_id is not None:
        check_frame('footholds', msg.header, frame_id)
    poses = check_length('footholds', msg.poses, 6)
    return check_leg_points(
        'footholds', [(pose.position.x, pose.position.y, pose.position.z) for pose in poses])


def odometry_to_msg(x: float, y: float, yaw: float, vx: float, stamp_ns: int, *,
                    frame_id: str = ODOM_FRAME, child_frame_id: str = BASE_FRAME,
                    z: float = 0.0) -> Odometry:
    """Return a planar pose (at height ``z``) and forward speed as Odometry ``odom`` -> ``base_link``."""  # noqa: E501
    msg = Odometry(header=header_to_msg(stamp_ns, frame_id), child_frame_id=child_frame_id)
    msg.pose.pose.position = Point(x=check_finite('x', x), y=check_finite('y', y),
                                   z=check_finite('z', z))
    msg.pose.pose.orientation = yaw_to_quaternion(yaw)
    # Twist is in the child frame, so forward speed is linear.x whatever the heading.
    msg.twist.twist.linear.x = check_finite('vx', vx)
    return msg


def odometry_from_msg(msg: Odometry, *, frame_id: str | None = ODOM_FRAME) -> BodyOdometry:
    """Return the planar pose and forward speed of ``msg`` (``frame_id=None`` accepts any)."""
    if frame_id is not None:
        check_frame('odometry', msg.header, frame_id)
    position = msg.pose.pose.position
    return BodyOdometry(
        x=check_finite('pose.position.x', position.x),
        y=check_finite('pose.position.y', position.y),
        yaw=quaternion_to_yaw(msg.pose.pose.orientation),
        vx=check_finite('twist.linear.x', msg.twist.twist.linear.x),
        stamp_ns=stamp_from_msg(msg.header.stamp))
