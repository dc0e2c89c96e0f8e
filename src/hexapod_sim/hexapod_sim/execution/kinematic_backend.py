"""The kinematic backend: every decision happens exactly as the walking model predicts.

No physics: the stance feet stay, the swing feet land on their targets, the body shifts by
the predicted advance (or turns to its planned pose); thousands of steps per second.
"""

from __future__ import annotations

import time

import numpy as np

from hexapod_msgs_py.domain import GaitDecision, Point3
from hexapod_msgs_py.legs import NUM_LEGS
from hexapod_planner.model import WalkingModel, WalkState
from hexapod_planner.turning import TurnStep
from .backend_base import _lift_mask, _turn_extras, Backend
from .interlock import SafetyInterlock
from .landing import landing_extras
from .outcome import SimOutcome
from ..physics.kinematics import LegLimits, map_to_body, yaw_matrix


class KinematicBackend(Backend):
    """No physics: the decision happens exactly as the walking model predicts."""

    name = 'kinematic'

    def __init__(self, model: WalkingModel, *, interlock: SafetyInterlock | None = None,
                 limits: LegLimits | None = None, detect_deadlock: bool = True) -> None:
        """Start in the model's initial stance."""
        super().__init__(model, interlock=interlock, limits=limits,
                         detect_deadlock=detect_deadlock)
        self._feet = np.zeros((NUM_LEGS, 3))
        self._body = np.zeros(3)
        self._yaw = model.start.yaw
        self.reset()

    def reset(self, state: WalkState | None = None) -> None:
        """Put the feet and the body where the model stance says."""
        state = state or self.model.initial_state()
        self._feet = np.array(self.model.feet_points(state), dtype=float)
        pose = self.model.body_pose(state)
        height = self._feet[:, 2].mean() + self.geometry.standing_height
        self._body = np.array([pose.x, pose.y, height])
        self._yaw = pose.yaw
        self.stance_index = 0

    @property
    def feet(self) -> tuple[Point3, ...]:
        """Current foot ground-contact points, map frame, leg order."""
        return tuple(tuple(float(v) for v in foot) for foot in self._feet)

    @property
    def body_position(self) -> Point3:
        """Current body centre, map frame."""
        return tuple(float(v) for v in self._body)

    @property
    def body_rpy(self) -> Point3:
        """The body stays level: (0, 0, yaw)."""
        return (0.0, 0.0, float(self._yaw))

    @property
    def joint_positions(self) -> tuple[float, ...]:
        """Joint angles that put the feet where they are (IK, clamped to the limits)."""
        local = map_to_body(self._feet + [0.0, 0.0, self.geometry.foot_radius],
                            position=self._body, rotation=yaw_matrix(self._yaw))
        angles, _ = self.kinematics.solve(local)
        return tuple(float(a) for a in angles.ravel())

    def execute(self, decision: GaitDecision) -> SimOutcome:
        """Apply the decision exactly, after the interlock."""
        started = time.perf_counter()
        verdict = self.interlock.check(decision, feet=self._feet, body_xy=self._body[:2],
                                       yaw=self._yaw)
        if not verdict.ok:
            return self.refused(decision, verdict)
        lift = np.array(decision.lift, dtype=bool)
        start_feet = self._feet.copy()
        start_body = self._body.copy()
        self._feet = np.where(lift[:, None], np.array(decision.targets, dtype=float), self._feet)
        advance = float(decision.body_advance)
        self._body = np.array([*(start_body[:2] + self.direction * advance),
                               self._feet[:, 2].mean() + self.geometry.standing_height])
        self.stance_index += 1
        touched, events, mine = self._placement_contacts(start_feet)
        landing, replaced = self.check_landing(self._feet)
        goal, deadlock, extras = self.goal_and_deadlock()
        extras.update(landing_extras(landing, replaced))
        return SimOutcome(
            step=decision.step, stamp_ns=decision.stamp_ns, executed=True, reason='',
            body_advance=float((self._body[:2] - start_body[:2]) @ self.direction),
            predicted_advance=advance, margin=verdict.margin,
            predicted_margin=float(decision.margin), feet=self.feet,
            body_position=self.body_position, body_rpy=self.body_rpy,
            body_displacement=tuple(float(v) for v in self._body - start_body),
            touched_cells=touched, forbidden_contact=bool(events),
            mine_contact=mine, contact_events=events,
            foot_errors=(0.0,) * NUM_LEGS, reached_goal=goal, deadlock=deadlock,
            sim_time=0.0, wall_time=time.perf_counter() - started, backend=self.name,
            extras=extras)

    def execute_turn_step(self, step: TurnStep) -> SimOutcome:
        """Apply a turn step exactly (swing feet on their targets, body at its end pose)."""
        started = time.perf_counter()
        yaw0 = float(self._yaw)
        verdict = self.interlock.check_turn(step, feet=self._feet, body_xy=self._body[:2],
                                            yaw=self._yaw)
        if not verdict.ok:
            return self._refused_turn(step, verdict)
        lift = _lift_mask(step)
        start_feet = self._feet.copy()
        start_body = self._body.copy()
        self._feet = np.where(lift[:, None], np.array(step.feet_after, dtype=float), self._feet)
        after = step.body_after
        self._body = np.array([after.x, after.y,
                               self._feet[:, 2].mean() + self.geometry.standing_height])
        self._yaw = float(after.yaw)
        self.stance_index += 1
        touched, events, mine = self._placement_contacts(start_feet)
        landing, replaced = self.check_landing(self._feet)
        return SimOutcome(
            step=self.stance_index - 1, stamp_ns=0, executed=True, reason='',
            body_advance=float((self._body[:2] - start_body[:2]) @ self.direction),
            predicted_advance=0.0, margin=verdict.margin, predicted_margin=float(step.margin),
            feet=self.feet, body_position=self.body_position, body_rpy=self.body_rpy,
            body_displacement=tuple(float(v) for v in self._body - start_body),
            touched_cells=touched, forbidden_contact=bool(events),
            mine_contact=mine, contact_events=events,
            foot_errors=(0.0,) * NUM_LEGS, sim_time=0.0,
            wall_time=time.perf_counter() - started, backend=self.name,
            extras={**_turn_extras(step, yaw0, self._yaw),
                    **landing_extras(landing, replaced)})
