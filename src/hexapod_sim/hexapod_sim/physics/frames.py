"""The TF tree of the walker, computed from the URDF and the joint angles, in plain numpy.

What ``robot_state_publisher`` would do, without it: every joint of the URDF gives the
transform parent link -> child link, its ``<origin>`` followed, for a revolute joint, by
the rotation about its ``<axis>`` by the joint angle.  Fixed joints are static (they go on
``/tf_static``); revolute joints change with every stance (``/tf``).  On top of the robot,
``map -> odom`` is the identity (the walk's odometry is exact and starts in the map frame)
and ``odom -> base_link`` is the body pose of the odometry.

>>> from hexapod_sim.physics.urdf import urdf_string
>>> tree = UrdfTree.parse(urdf_string())
>>> len(tree.moving), len(tree.fixed)
(18, 6)
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Mapping, Sequence
from xml.etree import ElementTree

import numpy as np

from hexapod_msgs_py import names
from hexapod_msgs_py.domain import FrameTransform


def quaternion_from_rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Return the quaternion (x, y, z, w) of URDF fixed-axis roll, pitch, yaw."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return np.array([sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
                     cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy])


def quaternion_about(axis: Sequence[float], angle: float) -> np.ndarray:
    """Return the quaternion (x, y, z, w) of a rotation by ``angle`` about a unit ``axis``."""
    axis = np.asarray(axis, dtype=float)
    axis = axis / np.linalg.norm(axis)
    return np.array([*(axis * math.sin(angle / 2)), math.cos(angle / 2)])


def quaternion_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Return the Hamilton product ``a * b`` of two quaternions (x, y, z, w)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return np.array([aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw,
                     aw * bw - ax * bx - ay * by - az * bz])


def rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Return the vector ``v`` (3,) rotated by the unit quaternion ``q`` (x, y, z, w)."""
    u, w = np.asarray(q[:3]), q[3]
    v = np.asarray(v, dtype=float)
    return v + 2.0 * np.cross(u, np.cross(u, v) + w * v)


def _floats(text: str | None, count: int) -> tuple[float, ...]:
    values = tuple(float(v) for v in (text or '').split()) or (0.0,) * count
    if len(values) != count:
        raise ValueError(f'urdf: expected {count} numbers, got {text!r}')
    return values


@dataclass(frozen=True)
class UrdfJoint:
    """The kinematic part of one URDF joint."""

    name: str
    kind: str
    parent: str
    child: str
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    axis: tuple[float, float, float]

    def transform(self, angle: float = 0.0) -> FrameTransform:
        """Return parent -> child at joint angle ``angle`` (ignored for a fixed joint)."""
        rotation = quaternion_from_rpy(*self.rpy)
        if self.kind in ('revolute', 'continuous'):
            rotation = quaternion_multiply(rotation, quaternion_about(self.axis, angle))
        return FrameTransform(self.parent, self.child, tuple(float(v) for v in self.xyz),
                              tuple(float(v) for v in rotation))


@dataclass(frozen=True)
class UrdfTree:
    """The joints of a URDF, split into moving (revolute) and fixed ones."""

    moving: tuple[UrdfJoint, ...]
    fixed: tuple[UrdfJoint, ...]

    @classmethod
    def parse(cls, text: str) -> 'UrdfTree':
        """Read the joints of a URDF text (ValueError naming the joint on a bad one)."""
        try:
            robot = ElementTree.fromstring(text)
        except ElementTree.ParseError as error:
            raise ValueError(f'urdf: not XML: {error}') from None
        moving, fixed = [], []
        for element in robot.findall('joint'):
            name, kind = element.get('name', ''), element.get('type', '')
            parent, child = element.find('parent'), element.find('child')
            if parent is None or child is None:
                raise ValueError(f'urdf: joint {name!r} has no parent or child')
            origin = element.find('origin')
            axis = element.find('axis')
            joint = UrdfJoint(
                name, kind, parent.get('link', ''), child.get('link', ''),
                _floats(None if origin is None else origin.get('xyz'), 3),
                _floats(None if origin is None else origin.get('rpy'), 3),
                _floats('1 0 0' if axis is None else axis.get('xyz'), 3))
            if kind in ('revolute', 'continuous'):
                moving.append(joint)
            elif kind == 'fixed':
                fixed.append(joint)
            else:
                raise ValueError(f'urdf: joint {name!r} of type {kind!r} is not supported')
        return cls(tuple(moving), tuple(fixed))

    def joint_transforms(self, positions: Mapping[str, float]) -> list[FrameTransform]:
        """Return the transform of every moving joint at ``positions`` (KeyError if one is missing)."""  # noqa: E501
        return [joint.transform(float(positions[joint.name])) for joint in self.moving]

    def static_transforms(self) -> list[FrameTransform]:
        """Return the transforms of the fixed joints, and ``map -> odom``."""
        return [FrameTransform(names.MAP_FRAME, names.ODOM_FRAME, (0.0, 0.0, 0.0),
                               (0.0, 0.0, 0.0, 1.0)),
                *(joint.transform() for joint in self.fixed)]


def body_transform(x: float, y: float, z: float,
                   rotation: Sequence[float]) -> FrameTransform:
    """Return ``odom -> base_link`` for a body at (x, y, z) with quaternion ``rotation``."""
    return FrameTransform(names.ODOM_FRAME, names.BASE_FRAME, (float(x), float(y), float(z)),
                          tuple(float(v) for v in rotation))


def stance_transforms(tree: UrdfTree, body: FrameTransform, joint_names: Sequence[str],
                      joint_positions: Sequence[float]) -> list[FrameTransform]:
    """Return the dynamic transforms of one stance: the body, then every moving joint."""
    return [body, *tree.joint_transforms(dict(zip(joint_names, joint_positions)))]


def chain_to_root(transforms: Sequence[FrameTransform], frame: str,
                  root: str = names.MAP_FRAME) -> tuple[np.ndarray, np.ndarray]:
    """Return the pose (position (3,), quaternion) of ``frame`` in ``root`` by chaining parents."""
    by_child = {t.child: t for t in transforms}
    position, rotation = np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0])
    while frame != root:
        if frame not in by_child:
            raise ValueError(f'tf: no transform reaches {frame!r} from {root!r}')
        t = by_child[frame]
        # Compose parent->frame on the left of what we have: p' = t.p + R_t p.
        position = np.asarray(t.translation) + rotate(np.asarray(t.rotation), position)
        rotation = quaternion_multiply(np.asarray(t.rotation), rotation)
        frame = t.parent
    return position, rotation
