"""The joint trajectory of one step, for an undercarriage that takes joint commands.

The PyBullet backend drives the legs by IK along a
:class:`~hexapod_sim.physics.trajectory.StepPlan` (the body on its minimum-jerk shift, each
swing foot lifted, carried and lowered).  This module samples the same plan and the same IK
into joint positions and velocities at times from the step's start: what ros2_control's
joint_trajectory_controller consumes as a ``trajectory_msgs/msg/JointTrajectory``.  The plan
is built from the stance the step starts in and the decision, as the PyBullet backend builds
it, so the trajectory ends with every foot on its decided foothold.

:class:`FeedbackWait` is the bookkeeping of the sim node's ``trajectory`` backend: a step is
done when the joint states reported by the controller reach the trajectory's last point,
refused when they do not within a timeout.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Sequence

import numpy as np

from hexapod_msgs_py.domain import GaitDecision
from hexapod_planner.model import WalkingModel
from ..physics.kinematics import JOINT_NAMES, LegKinematics, map_to_body, yaw_matrix
from ..physics.trajectory import StepPlan


@dataclass(frozen=True)
class JointTrajectoryPlan:
    """Joint positions and velocities at times from the start of one step."""

    joint_names: tuple[str, ...]
    #: Seconds from the start of the step, (n,), increasing, the last one the step duration.
    times: np.ndarray
    #: Radians, (n, 18), in ``joint_names`` order.
    positions: np.ndarray
    #: Radians per second, (n, 18); zero at both ends (the profiles start and end at rest).
    velocities: np.ndarray
    #: Legs whose IK could not reach a sample exactly (empty for a sound step).
    unreachable: tuple[str, ...] = ()


def body_goal(model: WalkingModel, position: Sequence[float], advance: float) -> np.ndarray:
    """Return where the body ends a step of ``advance`` from ``position`` (map xy).

    The same rule as the PyBullet backend: on the walking line, at the body sample nearest
    the start plus the advance.
    """
    yaw = model.start.yaw
    direction = np.array([math.cos(yaw), math.sin(yaw)])
    start = np.array([model.start.x, model.start.y])
    along = round(float((np.asarray(position[:2]) - start) @ direction) / model.step_size)
    return start + direction * (along * model.step_size + advance)


def step_plan(model: WalkingModel, decision: GaitDecision, *, feet: Sequence[Sequence[float]],
              body: Sequence[float], yaw: float, lift_height: float | None = None,
              lift_fraction: float = 0.2) -> StepPlan:
    """Return the plan of a decision from a stance (feet (6, 3), body centre, map frame)."""
    feet0 = np.asarray(feet, dtype=float)
    lift = np.array(decision.lift, dtype=bool)
    feet_end = np.where(lift[:, None], np.asarray(decision.targets, dtype=float), feet0)
    h = model.geometry.standing_height
    body_start = np.array([body[0], body[1], feet0[:, 2].mean() + h])
    body_end = np.array([*body_goal(model, body, float(decision.body_advance)),
                         feet_end[:, 2].mean() + h])
    return StepPlan(body_start=body_start, body_end=body_end, yaw_start=float(yaw),
                    yaw_end=model.start.yaw, feet_start=feet0, feet_end=feet_end, swing=lift,
                    lift_height=float(model.geometry.lift_height if lift_height is None
                                      else lift_height), lift_fraction=lift_fraction)


def sample_joint_trajectory(kinematics: LegKinematics, plan: StepPlan, *, duration: float,
                            samples: int = 25) -> JointTrajectoryPlan:
    """Return the plan's joint trajectory at ``samples`` + 1 evenly spaced times over ``duration``."""  # noqa: E501
    if duration <= 0 or samples < 2:
        raise ValueError('joint trajectory: duration must be > 0 s and samples >= 2')
    pad = np.array([0.0, 0.0, kinematics.geometry.foot_radius])
    phases = np.linspace(0.0, 1.0, samples + 1)
    positions, unreachable = [], set()
    for phase in phases:
        local = map_to_body(plan.feet_at(phase) + pad, position=plan.body_at(phase),
                            rotation=yaw_matrix(plan.yaw_at(phase)))
        angles, ok = kinematics.solve(local)
        unreachable |= {solution.reason.split(':')[0]
                        for solution in kinematics.inverse(local) if not solution.ok} \
            if not ok.all() else set()
        positions.append(angles.ravel())
    times = phases * duration
    positions = np.array(positions)
    velocities = np.gradient(positions, times, axis=0)
    velocities[0] = velocities[-1] = 0.0
    return JointTrajectoryPlan(JOINT_NAMES, times, positions, velocities,
                               tuple(sorted(unreachable)))


class FeedbackWait:
    """Waits for joint states that reach a trajectory's last point, with a deadline."""

    def __init__(self, target: Sequence[float], joint_names: Sequence[str], *, deadline: float,
                 tolerance: float = 0.02) -> None:
        """Wait for ``joint_names`` at ``target`` (rad, +-``tolerance``) until ``deadline``."""
        self.target = dict(zip(joint_names, (float(v) for v in target)))
        self.deadline = float(deadline)
        self.tolerance = float(tolerance)
        self.worst = math.inf

    def reached(self, names: Sequence[str], positions: Sequence[float]) -> bool:
        """Return whether a joint state report puts every joint at its target."""
        reported = dict(zip(names, positions))
        if not set(self.target) <= set(reported):
            return False
        self.worst = max(abs(reported[name] - value) for name, value in self.target.items())
        return self.worst <= self.tolerance

    def expired(self, now: float) -> bool:
        """Return whether the deadline has passed."""
        return now > self.deadline
