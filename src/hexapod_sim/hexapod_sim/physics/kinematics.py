"""Analytic inverse and forward kinematics of the coxa-femur-tibia leg, in plain numpy.

Frames (REP 103, metres and radians):

* body frame: origin at the body centre, x forward, y left, z up;
* each leg's coxa joint sits at its mount point ``(mount_x, side * mount_y, 0)`` and is
  turned by the leg's mount yaw (+90 degrees for a left leg, -90 degrees for a right leg),
  so that in the leg frame ``x'`` points outward along the leg.

Joint angles, per leg ``(coxa, femur, tibia)``:

* ``coxa``: yaw about the body z axis, 0 with the leg straight out sideways, positive
  counter-clockwise seen from above (a right leg turns forward, a left leg backward);
* ``femur``: pitch of the femur, 0 horizontal, positive raises the knee;
* ``tibia``: pitch of the tibia relative to the femur, 0 straight on, negative folds the
  tibia down (the knee-up posture of a hexapod always has ``tibia <= 0``).

The kinematic end point is the centre of the foot sphere (the tibia tip); the ground
contact point lies ``foot_radius`` below it.  The same conventions build the URDF
(:mod:`hexapod_sim.physics.urdf`), so ``forward`` matches PyBullet's link states.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math

import numpy as np

from hexapod_msgs_py.legs import LEG_NAMES, NUM_LEGS
from hexapod_planner.geometry import Geometry

#: Joint kinds of one leg, proximal to distal.
JOINT_KINDS: tuple[str, ...] = ('coxa', 'femur', 'tibia')
#: The 18 revolute joints in the documented order: leg order R1, L1, R2, L2, R3, L3, and
#: within a leg coxa, femur, tibia (``'R1_coxa', 'R1_femur', 'R1_tibia', 'L1_coxa', ...``).
JOINT_NAMES: tuple[str, ...] = tuple(f'{leg}_{kind}' for leg in LEG_NAMES for kind in JOINT_KINDS)
#: Tolerance on joint limits and reach, so that a target exactly on a limit is accepted.
LIMIT_TOLERANCE = 1e-6


@dataclass(frozen=True)
class JointLimit:
    """Position range (rad), effort (N m) and velocity (rad/s) limits of one joint kind."""

    lower: float
    upper: float
    effort: float
    velocity: float

    def __post_init__(self) -> None:
        """Reject an empty range and non-positive effort or velocity."""
        if not self.lower < self.upper:
            raise ValueError(f'joint limit: lower {self.lower} must be below upper {self.upper}')
        if self.effort <= 0 or self.velocity <= 0:
            raise ValueError('joint limit: effort and velocity must be > 0')


@dataclass(frozen=True)
class LegLimits:
    """Limits of the three joints of every leg (the same for all six legs)."""

    #: Coxa yaw: +-60 degrees covers the workspace and the lateral reach with room to spare.
    coxa: JointLimit = field(
        default_factory=lambda: JointLimit(-math.pi / 3, math.pi / 3, 10.0, 8.0))
    #: Femur pitch: 70 degrees down to 115 degrees up (a swing foot lifted by the step
    #: height plus the lift height, close in to the body, needs up to about 110 degrees).
    femur: JointLimit = field(default_factory=lambda: JointLimit(-1.2, 2.0, 25.0, 8.0))
    #: Tibia pitch relative to the femur: straight (0) to folded by 155 degrees.
    tibia: JointLimit = field(default_factory=lambda: JointLimit(-2.7, 0.0, 25.0, 8.0))

    def of(self, kind: str) -> JointLimit:
        """Return the limit of a joint kind ('coxa', 'femur' or 'tibia')."""
        if kind not in JOINT_KINDS:
            raise ValueError(f'unknown joint kind {kind!r}; '
                             f'expected one of {", ".join(JOINT_KINDS)}')
        return getattr(self, kind)

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """Return the lower and upper limits as arrays of shape (3,), coxa to tibia."""
        lower = np.array([self.of(kind).lower for kind in JOINT_KINDS])
        upper = np.array([self.of(kind).upper for kind in JOINT_KINDS])
        return lower, upper


@dataclass(frozen=True)
class LegSolution:
    """The joint angles of one leg for a foot target, and whether they are exact."""

    leg: int
    #: (coxa, femur, tibia) in radians; clamped to the limits and the reach when not ``ok``.
    angles: tuple[float, float, float]
    ok: bool
    #: Empty when ``ok``; otherwise why the target cannot be reached exactly.
    reason: str = ''


class LegKinematics:
    """IK and FK of the six legs of one geometry (vectorised over legs)."""

    def __init__(self, geometry: Geometry, *, limits: LegLimits | None = None) -> None:
        """Precompute mount points, mount yaws and limits."""
        self.geometry = geometry
        self.limits = limits or LegLimits()
        self.mounts = np.array([[*geometry.mount_point(leg), 0.0] for leg in range(NUM_LEGS)])
        self.mount_yaws = np.array([geometry.side(leg) * math.pi / 2 for leg in range(NUM_LEGS)])
        self.lower, self.upper = self.limits.arrays()
        self._cos = np.cos(self.mount_yaws)
        self._sin = np.sin(self.mount_yaws)

    # -- forward ------------------------------------------------------------------------------
    def forward(self, angles: np.ndarray) -> np.ndarray:
        """Return the foot centres (6, 3), body frame, of joint angles of shape (6, 3)."""
        angles = np.asarray(angles, dtype=float).reshape(NUM_LEGS, 3)
        g = self.geometry
        coxa, femur, tibia = angles[:, 0], angles[:, 1], angles[:, 2]
        radial = (g.coxa_length + g.femur_length * np.cos(femur)
                  + g.tibia_length * np.cos(femur + tibia))
        height = g.femur_length * np.sin(femur) + g.tibia_length * np.sin(femur + tibia)
        yaw = self.mount_yaws + coxa
        return np.stack([self.mounts[:, 0] + radial * np.cos(yaw),
                         self.mounts[:, 1] + radial * np.sin(yaw),
                         self.mounts[:, 2] + height], axis=1)

    def forward_leg(self, leg: int,
                    angles: tuple[float, float, float]) -> tuple[float, float, float]:
        """Return one leg's foot centre, body frame."""
        full = np.zeros((NUM_LEGS, 3))
        full[leg] = angles
        return tuple(float(v) for v in self.forward(full)[leg])

    # -- inverse ------------------------------------------------------------------------------
    def solve(self, feet: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Return joint angles (6, 3) and an ok mask (6,) for foot centres (6, 3), body frame.

        Angles are clamped to the reach and the joint limits where a target is not
        reachable exactly; :meth:`inverse` says why.
        """
        angles, reach_ok = self._unclamped(feet)
        inside = np.all((angles >= self.lower - LIMIT_TOLERANCE)
                        & (angles <= self.upper + LIMIT_TOLERANCE), axis=1)
        return np.clip(angles, self.lower, self.upper), reach_ok & inside

    def _unclamped(self, feet: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Return the knee-up solution (6, 3) ignoring joint limits, and a reach-ok mask (6,)."""
        feet = np.asarray(feet, dtype=float).reshape(NUM_LEGS, 3)
        g = self.geometry
        rel = feet - self.mounts
        # Into each leg frame: rotate by minus the mount yaw.
        out = self._cos * rel[:, 0] + self._sin * rel[:, 1]
        lateral = -self._sin * rel[:, 0] + self._cos * rel[:, 1]
        coxa = np.arctan2(lateral, out)
        radial = np.hypot(out, lateral) - g.coxa_length
        height = rel[:, 2]
        l1, l2 = g.femur_length, g.tibia_length
        distance = np.hypot(radial, height)
        reach_ok = ((distance <= l1 + l2 + LIMIT_TOLERANCE)
                    & (distance >= abs(l1 - l2) - LIMIT_TOLERANCE)
                    & (np.hypot(out, lateral) > 1e-9))
        # Law of cosines for the knee; the arccos branch with tibia <= 0 keeps the knee up.
        cos_knee = np.clip((distance ** 2 - l1 ** 2 - l2 ** 2) / (2 * l1 * l2), -1.0, 1.0)
        tibia = -np.arccos(cos_knee)
        femur = (np.arctan2(height, radial)
                 - np.arctan2(l2 * np.sin(tibia), l1 + l2 * np.cos(tibia)))
        return np.stack([coxa, femur, tibia], axis=1), reach_ok

    def inverse(self, feet: np.ndarray) -> list[LegSolution]:
        """Return each leg's solution for foot centres (6, 3), body frame, with failure reasons."""
        feet = np.asarray(feet, dtype=float).reshape(NUM_LEGS, 3)
        angles, ok = self.solve(feet)
        raw, reach_ok = self._unclamped(feet)
        return [LegSolution(leg, tuple(float(a) for a in angles[leg]), bool(ok[leg]),
                            '' if ok[leg] else self._reason(leg, feet[leg], raw[leg]))
                for leg in range(NUM_LEGS)]

    def _reason(self, leg: int, foot: np.ndarray, raw: np.ndarray) -> str:
        """Return why a foot centre (body frame) is out of a leg's reach or limits."""
        g = self.geometry
        rel = foot - self.mounts[leg]
        out = self._cos[leg] * rel[0] + self._sin[leg] * rel[1]
        lateral = -self._sin[leg] * rel[0] + self._cos[leg] * rel[1]
        distance = math.hypot(math.hypot(out, lateral) - g.coxa_length, rel[2])
        name = LEG_NAMES[leg]
        if distance > g.femur_length + g.tibia_length + LIMIT_TOLERANCE:
            return (f'{name}: foot target {distance:.3f} m from the femur joint is beyond '
                    f'femur + tibia = {g.femur_length + g.tibia_length:.3f} m')
        if distance < abs(g.femur_length - g.tibia_length) - LIMIT_TOLERANCE:
            return f'{name}: foot target {distance:.3f} m from the femur joint is too close'
        if math.hypot(out, lateral) <= 1e-9:
            return f'{name}: foot target lies on the coxa axis'
        for kind, value, low, high in zip(JOINT_KINDS, raw, self.lower, self.upper):
            if not low - LIMIT_TOLERANCE <= value <= high + LIMIT_TOLERANCE:
                return (f'{name}_{kind}: needs {math.degrees(value):.1f} deg, outside the limits '
                        f'[{math.degrees(low):.1f}, {math.degrees(high):.1f}] deg')
        return f'{name}: no solution'

    # -- postures -----------------------------------------------------------------------------
    def standing_feet(self) -> np.ndarray:
        """Return the nominal foot centres (6, 3), body frame, of the standing posture."""
        g = self.geometry
        feet = np.array([[*g.nominal_foot(leg), 0.0] for leg in range(NUM_LEGS)])
        feet[:, 2] = -g.standing_height + g.foot_radius
        return feet


# -- frames ---------------------------------------------------------------------------------------
def yaw_matrix(yaw: float) -> np.ndarray:
    """Return the 3x3 rotation about z by ``yaw``."""
    cos, sin = math.cos(yaw), math.sin(yaw)
    return np.array([[cos, -sin, 0.0], [sin, cos, 0.0], [0.0, 0.0, 1.0]])


def map_to_body(points: np.ndarray, *, position: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """Return map points (n, 3) in a body frame at ``position`` with ``rotation`` (3x3)."""
    return (np.asarray(points, dtype=float) - np.asarray(position, dtype=float)) @ rotation


def body_to_map(points: np.ndarray, *, position: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """Return body-frame points (n, 3) in the map frame."""
    rotated = np.asarray(points, dtype=float) @ np.asarray(rotation).T
    return rotated + np.asarray(position, dtype=float)
