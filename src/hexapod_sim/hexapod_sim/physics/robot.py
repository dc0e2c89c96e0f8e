"""The hexapod as a PyBullet multibody in a :class:`~hexapod_sim.physics.world.SimWorld`.

Loads the generated URDF, maps the 18 revolute joints (order of
:data:`~hexapod_sim.physics.kinematics.JOINT_NAMES`) and the six foot links to PyBullet indices,
drives the joints by position control and reads back link states and contacts.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hexapod_msgs_py.legs import LEG_NAMES, NUM_LEGS
from hexapod_planner.geometry import Geometry
from .bullet import pybullet
from .kinematics import JOINT_NAMES, LegKinematics, LegLimits
from .urdf import foot_link_names, LinkStyle, TemporaryUrdf, urdf_string
from .world import SimWorld


@dataclass(frozen=True)
class DriveConfig:
    """Position-control gains of the joint motors and the contact properties of the feet."""

    #: PyBullet position gain (the fraction of the position error corrected per step).  Stiffer
    #: legs make the three stance feet fight each other over millimetre inconsistencies (a
    #: pad rolls as its tibia turns) until they slip; 0.1 keeps slip at about 2 mm a step.
    position_gain: float = 0.1
    #: PyBullet velocity gain.
    velocity_gain: float = 1.0
    #: Friction coefficient of the foot pads.
    foot_friction: float = 1.0
    #: Rolling and spinning friction of the foot pads (PyBullet's, a lever arm in metres).
    foot_rolling_friction: float = 0.0
    foot_spinning_friction: float = 0.0
    #: A contact counts when its separation is at most this, metres (PyBullet also reports
    #: points that are merely close, up to its contact breaking threshold).
    contact_distance: float = 0.002
    #: Whether the foot contacts use PyBullet's friction anchors (no creep under load).
    friction_anchor: bool = True


@dataclass(frozen=True)
class Contact:
    """One contact point of the robot with another body."""

    #: Robot link index (-1 = base_link).
    link: int
    other: int
    #: Contact point on the other body, map frame.
    position: tuple[float, float, float]
    #: Normal force, N (0 for ground contacts, which come from a proximity query).
    normal_force: float


class SimRobot:
    """The hexapod multibody: joint and link indices, motor commands, link states, contacts."""

    def __init__(self, world: SimWorld, geometry: Geometry, *, limits: LegLimits | None = None,
                 style: LinkStyle | None = None, drive: DriveConfig | None = None) -> None:
        """Load the URDF of ``geometry`` into ``world`` (at the origin; see :meth:`reset`)."""
        self.world = world
        self.geometry = geometry
        self.limits = limits or LegLimits()
        self.drive = drive or DriveConfig()
        self.kinematics = LegKinematics(geometry, limits=self.limits)
        self.urdf = urdf_string(geometry, limits=self.limits, style=style)
        c = world.client
        with TemporaryUrdf(self.urdf) as path:
            self.body = c.loadURDF(path, basePosition=[0, 0, 1], useFixedBase=False,
                                   flags=pybullet.URDF_USE_INERTIA_FROM_FILE)
        names = {}
        links = {}
        for index in range(c.getNumJoints(self.body)):
            info = c.getJointInfo(self.body, index)
            names[info[1].decode()] = (index, info[2])
            links[info[12].decode()] = index
        revolute = [name for name, (_, kind) in sorted(names.items(), key=lambda kv: kv[1][0])
                    if kind == pybullet.JOINT_REVOLUTE]
        if tuple(revolute) != JOINT_NAMES:
            raise RuntimeError(f'URDF joint order {revolute} differs from {JOINT_NAMES}')
        #: PyBullet joint indices of the 18 revolute joints, JOINT_NAMES order.
        self.joint_indices: list[int] = [names[name][0] for name in JOINT_NAMES]
        #: PyBullet link indices of the six feet, leg order.
        self.foot_links: list[int] = [links[name] for name in foot_link_names()]
        self.link_names: dict[int, str] = {-1: 'base_link', **{i: n for n, i in links.items()}}
        self._foot_leg = {link: leg for leg, link in enumerate(self.foot_links)}
        self._all_links = list(range(c.getNumJoints(self.body)))
        self._masses = np.array([c.getDynamicsInfo(self.body, link)[0]
                                 for link in [-1] + self._all_links])
        self.mass = float(self._masses.sum())
        lower, upper = self.kinematics.lower, self.kinematics.upper
        self.lower = np.tile(lower, NUM_LEGS)
        self.upper = np.tile(upper, NUM_LEGS)
        self.efforts = [self.limits.of(name.split('_')[1]).effort for name in JOINT_NAMES]
        self.velocities = [self.limits.of(name.split('_')[1]).velocity for name in JOINT_NAMES]
        for link in self.foot_links:
            # A friction anchor holds a loaded pad in place instead of letting it creep.
            c.changeDynamics(self.body, link, lateralFriction=self.drive.foot_friction,
                             rollingFriction=self.drive.foot_rolling_friction,
                             spinningFriction=self.drive.foot_spinning_friction,
                             restitution=0.0, frictionAnchor=self.drive.friction_anchor)
        # Turn off the default velocity motors so that the position motors alone hold the legs.
        c.setJointMotorControlArray(self.body, self.joint_indices, pybullet.VELOCITY_CONTROL,
                                    forces=[0.0] * len(self.joint_indices))

    # -- commands -----------------------------------------------------------------------------
    def reset(self, *, position: np.ndarray, yaw: float, angles: np.ndarray) -> None:
        """Teleport the body to ``position``/``yaw`` with joint ``angles`` (6, 3), at rest."""
        c = self.world.client
        c.resetBasePositionAndOrientation(self.body, [float(v) for v in position],
                                          c.getQuaternionFromEuler([0.0, 0.0, float(yaw)]))
        c.resetBaseVelocity(self.body, [0, 0, 0], [0, 0, 0])
        for index, angle in zip(self.joint_indices, np.asarray(angles, dtype=float).ravel()):
            c.resetJointState(self.body, index, float(angle), 0.0)
        self.command(angles)

    def command(self, angles: np.ndarray, velocities: np.ndarray | None = None) -> None:
        """Set the position (and velocity) targets of the 18 joints from arrays (6, 3).

        Without target velocities PyBullet's position motor damps toward rest, so a joint
        following a moving target lags behind it; the planned velocities remove that lag.
        """
        targets = np.clip(np.asarray(angles, dtype=float).ravel(), self.lower, self.upper)
        count = len(self.joint_indices)
        speeds = (np.zeros(count) if velocities is None
                  else np.asarray(velocities, dtype=float).ravel())
        self.world.client.setJointMotorControlArray(
            self.body, self.joint_indices, pybullet.POSITION_CONTROL,
            targetPositions=targets.tolist(), targetVelocities=speeds.tolist(),
            forces=self.efforts, positionGains=[self.drive.position_gain] * count,
            velocityGains=[self.drive.velocity_gain] * count)

    # -- measurements -------------------------------------------------------------------------
    def base_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Return the body's position (3,) and rotation matrix (3, 3) in the map frame."""
        c = self.world.client
        position, orientation = c.getBasePositionAndOrientation(self.body)
        rotation = np.array(c.getMatrixFromQuaternion(orientation)).reshape(3, 3)
        return np.array(position), rotation

    def base_rpy(self) -> tuple[float, float, float]:
        """Return the body's roll, pitch and yaw, radians."""
        c = self.world.client
        _, orientation = c.getBasePositionAndOrientation(self.body)
        return tuple(float(v) for v in c.getEulerFromQuaternion(orientation))

    def joint_angles(self) -> np.ndarray:
        """Return the measured joint angles (6, 3)."""
        states = self.world.client.getJointStates(self.body, self.joint_indices)
        return np.array([state[0] for state in states]).reshape(NUM_LEGS, 3)

    def foot_centres(self) -> np.ndarray:
        """Return the foot sphere centres (6, 3) in the map frame, from link states."""
        states = self.world.client.getLinkStates(self.body, self.foot_links)
        return np.array([state[4] for state in states])

    def centre_of_mass(self) -> np.ndarray:
        """Return the whole robot's centre of mass (3,) in the map frame."""
        c = self.world.client
        base, _ = c.getBasePositionAndOrientation(self.body)
        points = [base] + [state[0] for state in c.getLinkStates(self.body, self._all_links)]
        return self._masses @ np.array(points) / self.mass

    def contacts(self) -> list[Contact]:
        """Return the robot's contact points (within the contact distance) with other bodies.

        Ground contacts come from a closest-point query rather than the contact manifold:
        PyBullet's heightfield sometimes drops the manifold point of a sphere resting on a
        vertex, and every foothold is a vertex (a cell centre).  One ground contact per link.
        """
        c, limit = self.world.client, self.drive.contact_distance
        ground = self.world.ground
        nearest: dict[int, tuple] = {}
        for point in c.getClosestPoints(self.body, ground, limit):
            # The query also returns points on neighbouring triangles; keep each link's nearest.
            if point[3] not in nearest or point[8] < nearest[point[3]][8]:
                nearest[point[3]] = point
        found = [Contact(link, ground, tuple(point[6]), 0.0) for link, point in nearest.items()]
        found += [Contact(point[3], point[2], tuple(point[6]), point[9])
                  for point in c.getContactPoints(bodyA=self.body)
                  if point[8] <= limit and point[2] not in (self.body, ground)]
        return found

    def foot_leg(self, link: int) -> int | None:
        """Return the leg of a foot link index, None for any other link."""
        return self._foot_leg.get(link)

    def link_label(self, link: int) -> str:
        """Return a readable name of a link index."""
        return self.link_names.get(link, f'link {link}')

    def leg_of_link(self, link: int) -> str:
        """Return the leg name a link belongs to, or 'body'."""
        name = self.link_label(link)
        return name[:2] if name[:2] in LEG_NAMES else 'body'
