"""What every step-execution backend shares: the :class:`Backend` interface and its helpers.

A backend holds one robot on one terrain; :mod:`hexapod_sim.execution.backends` describes
the contract and picks one by name.  This module holds the parts both backends use: the
abstract interface, the model-stance snapping, goal and deadlock tests, refusals and the
cells a foot touched, and the extras of a turn step's outcome.
"""

from __future__ import annotations

import abc
import math

import numpy as np

from hexapod_msgs_py.domain import GaitDecision, Point3
from hexapod_msgs_py.legs import LEG_NAMES, NUM_LEGS
from hexapod_planner.model import WalkingModel, WalkState
from hexapod_planner.stability import stability_margin
from hexapod_planner.turning import TurnStep
from hexapod_terrain.grid import CellClass, Pose2D
from .interlock import InterlockVerdict, SafetyInterlock
from .landing import LandingReport
from .outcome import Cell, SimOutcome
from ..physics.kinematics import JOINT_NAMES, LegKinematics, LegLimits


class Backend(abc.ABC):
    """The interface of a step-execution backend (see the module docstring)."""

    #: Name of the backend, as given to :func:`make_backend`.
    name: str = ''
    #: The 18 joint names of :attr:`joint_positions`, in order.
    joint_names: tuple[str, ...] = JOINT_NAMES

    def __init__(self, model: WalkingModel, *, interlock: SafetyInterlock | None = None,
                 limits: LegLimits | None = None, detect_deadlock: bool = True) -> None:
        """Bind the walking model; the interlock defaults to one built on the model."""
        self.model = model
        self.geometry = model.geometry
        self.kinematics = LegKinematics(model.geometry, limits=limits)
        self.interlock = interlock or SafetyInterlock(model, kinematics=self.kinematics)
        self.detect_deadlock = detect_deadlock
        yaw = model.start.yaw
        self.direction = np.array([math.cos(yaw), math.sin(yaw)])
        #: Stances executed since the last reset (the stance index of the step loop).
        self.stance_index = 0

    # -- the interface ------------------------------------------------------------------------
    @abc.abstractmethod
    def reset(self, state: WalkState | None = None) -> None:
        """Put the robot in a model stance (default: the model's initial stance)."""

    @abc.abstractmethod
    def execute(self, decision: GaitDecision) -> SimOutcome:
        """Check and execute one decision and return what was measured."""

    @abc.abstractmethod
    def execute_turn_step(self, step: TurnStep) -> SimOutcome:
        """Check and execute one step of a turn in place and return what was measured."""

    @property
    @abc.abstractmethod
    def feet(self) -> tuple[Point3, ...]:
        """Current foot ground-contact points, map frame, leg order."""

    @property
    @abc.abstractmethod
    def body_position(self) -> Point3:
        """Current body centre, map frame."""

    @property
    @abc.abstractmethod
    def body_rpy(self) -> Point3:
        """Current body roll, pitch and yaw, radians."""

    @property
    @abc.abstractmethod
    def joint_positions(self) -> tuple[float, ...]:
        """Current joint angles in :attr:`joint_names` order, radians."""

    def close(self) -> None:
        """Release what the backend holds (idempotent)."""

    # -- shared -------------------------------------------------------------------------------
    def set_model(self, model: WalkingModel) -> None:
        """Switch to the next segment's walking model, keeping the physical stance.

        The model must be of the same terrain and geometry (the robot and its world stay);
        the interlock is rebound to it with the same settings, and the walking direction
        becomes the model's heading.
        """
        terrain = self.model.terrain
        if model.terrain is not terrain and (model.terrain.name != terrain.name
                                             or model.terrain.classes.shape
                                             != terrain.classes.shape):
            raise ValueError(f'set_model: the model is of terrain {model.terrain.name!r}, '
                             f'the backend runs on {self.model.terrain.name!r}')
        if model.geometry != self.geometry:
            raise ValueError('set_model: the model has another geometry than the backend')
        self.model = model
        self.interlock = self.interlock.for_model(model)
        yaw = model.start.yaw
        self.direction = np.array([math.cos(yaw), math.sin(yaw)])

    def check_turn_step(self, step: TurnStep) -> InterlockVerdict:
        """Run the safety interlock on a turn step from the current stance, moving nothing."""
        x, y, _ = self.body_position
        return self.interlock.check_turn(step, feet=np.array(self.feet), body_xy=np.array([x, y]),
                                         yaw=self.body_rpy[2])

    @property
    def body_pose(self) -> Pose2D:
        """Current body pose in the map frame (x, y, yaw)."""
        x, y, _ = self.body_position
        return Pose2D(x, y, self.body_rpy[2])

    @property
    def sim_time(self) -> float:
        """Simulated seconds since the backend was made."""
        return 0.0

    def check(self, decision: GaitDecision) -> InterlockVerdict:
        """Run the safety interlock on a decision from the current stance, moving nothing."""
        x, y, _ = self.body_position
        return self.interlock.check(decision, feet=np.array(self.feet), body_xy=np.array([x, y]),
                                    yaw=self.body_rpy[2])

    def model_state(self) -> WalkState | None:
        """Return the current stance snapped to the model, or None if it cannot represent it.

        :meth:`WalkingModel.state_from_feet` rounds each foot to its nearest track sample.
        A foot that slipped by about half a sample, or a body a little off its place, can so
        land one sample outside its leg workspace, from where the model cannot step; the
        body sample and such feet are then moved by one sample, onto footholds, when that
        puts every foot in its workspace.
        """
        x, y, _ = self.body_position
        try:
            state = self.model.state_from_feet((x, y), self.feet)
        except ValueError:
            return None
        best: tuple[int, WalkState] | None = None
        for body in (state.body, state.body - 1, state.body + 1):
            feet, moves = [], abs(body - state.body)
            cells = self.model.workspace_cells
            for leg, (foot, (back, front)) in enumerate(zip(state.feet, cells)):
                k = min(max(foot, body + back), body + front)
                if abs(k - foot) > 1 or not self.model.tracks[leg].valid[k]:
                    break
                feet.append(k)
                moves += abs(k - foot)
            else:
                if best is None or moves < best[0]:
                    best = (moves, WalkState(body, tuple(feet)))
        return None if best is None else best[1]

    def goal_and_deadlock(self) -> tuple[bool, bool, dict[str, str]]:
        """Return (reached_goal, deadlock, extras) of the current stance."""
        x, y, _ = self.body_position
        goal = self.model.is_goal(WalkState(self.model.index_of(x, y), ()))
        if not self.detect_deadlock:
            return goal, False, {}
        state = self.model_state()
        if state is None:
            return goal, False, {'model_state': 'the measured stance snaps to no model stance'}
        return goal, self.model.is_deadlock(state), {}

    def refused(self, decision: GaitDecision, verdict: InterlockVerdict) -> SimOutcome:
        """Return the outcome of a refused decision: nothing moved."""
        goal, deadlock, extras = self.goal_and_deadlock()
        return self._refusal(verdict, step=decision.step, stamp_ns=decision.stamp_ns,
                             predicted_advance=float(decision.body_advance),
                             predicted_margin=float(decision.margin), goal=goal,
                             deadlock=deadlock, extras=extras)

    def _refused_turn(self, step: TurnStep, verdict: InterlockVerdict) -> SimOutcome:
        """Return the outcome of a refused turn step: nothing moved."""
        return self._refusal(verdict, step=self.stance_index, stamp_ns=0, predicted_advance=0.0,
                             predicted_margin=float(step.margin), goal=False, deadlock=False,
                             extras=_turn_extras(step, self.body_rpy[2]))

    def _refusal(self, verdict: InterlockVerdict, *, step: int, stamp_ns: int,
                 predicted_advance: float, predicted_margin: float, goal: bool, deadlock: bool,
                 extras: dict[str, str]) -> SimOutcome:
        """Return the outcome of a refused step or turn step (nothing moved)."""
        feet = self.feet
        position = self.body_position
        return SimOutcome(
            step=step, stamp_ns=stamp_ns, executed=False,
            reason=f'interlock: {verdict.reason}', body_advance=0.0,
            predicted_advance=predicted_advance, margin=self.static_margin(),
            predicted_margin=predicted_margin, feet=feet, body_position=position,
            body_rpy=self.body_rpy, body_displacement=(0.0, 0.0, 0.0),
            touched_cells=tuple(() for _ in range(NUM_LEGS)), reached_goal=goal,
            deadlock=deadlock, refused_by=verdict.check, sim_time=0.0, wall_time=0.0,
            backend=self.name, extras=extras)

    def check_landing(self, targets: np.ndarray, sensing: object = None
                      ) -> tuple[LandingReport, list[int]]:
        """Check the measured feet right after a step; place a foot inside the margin again.

        ``targets`` (6, 3) are where the step meant every foot to be.  Returns the landing
        report after any re-placement and the legs placed again (:meth:`_place_again`).
        """
        report = self.interlock.landing_report(np.array(self.feet))
        replaced: list[int] = []
        if not report.ok:
            replaced = self._place_again(report.inside, np.asarray(targets, dtype=float),
                                         sensing)
            if replaced:
                report = self.interlock.landing_report(np.array(self.feet))
        return report, replaced

    def _place_again(self, legs: tuple[int, ...], targets: np.ndarray,
                     sensing: object) -> list[int]:
        """Lift the feet of ``legs`` one by one and place them on their targets again.

        Returns the legs placed again; the default places none (a backend whose feet land
        exactly where they are sent has nothing to correct).
        """
        return []

    def static_margin(self) -> float:
        """Return the stability margin of the body centre over all six feet."""
        x, y, _ = self.body_position
        return stability_margin([foot[:2] for foot in self.feet], (x, y))

    def _cells_report(self, points: np.ndarray) -> tuple[list[Cell | None], list[str], bool]:
        """Return each point's cell, events for points on non-SAFE cells, and mine contact."""
        terrain = self.model.terrain
        cells, events, mine = [], [], False
        for leg, (x, y, _) in enumerate(points):
            cell = terrain.cell_of(float(x), float(y))
            cells.append(cell)
            cls = terrain.class_at(float(x), float(y))
            if cls != CellClass.SAFE:
                events.append(f'{LEG_NAMES[leg]} foot on a {cls.name.lower()} cell {cell}')
                mine |= cls == CellClass.MINE
        return cells, events, mine

    def _placement_contacts(self, start_feet: np.ndarray
                            ) -> tuple[tuple[tuple[Cell, ...], ...], tuple[str, ...], bool]:
        """Return the cells each foot touched from ``start_feet`` to now, the events, mine."""
        before, events_before, mine_before = self._cells_report(start_feet)
        after, events_after, mine_after = self._cells_report(self._feet)
        touched = tuple(tuple(dict.fromkeys(c for c in (b, a) if c is not None))
                        for b, a in zip(before, after))
        events = tuple(dict.fromkeys(events_before + events_after))
        return touched, events, mine_before or mine_after

    def __enter__(self) -> 'Backend':
        """Return the backend itself."""
        return self

    def __exit__(self, *exc: object) -> None:
        """Close the backend."""
        self.close()


def _lift_mask(step: TurnStep) -> np.ndarray:
    """Return the swing legs of a turn step as a (6,) bool mask."""
    lift = np.zeros(NUM_LEGS, dtype=bool)
    lift[list(step.lifted)] = True
    return lift


def _turn_extras(step: TurnStep, yaw_before: float,
                 yaw_after: float | None = None) -> dict[str, str]:
    """Return the outcome extras of a turn step: planned and measured rotation."""
    extras = {'turn': 'true', 'turn_lifted': ','.join(LEG_NAMES[leg] for leg in step.lifted),
              'predicted_rotation': f'{step.rotation:.6f}',
              'target_yaw': f'{step.body_after.yaw:.6f}'}
    if yaw_after is not None:
        extras['rotation'] = f'{math.remainder(yaw_after - yaw_before, math.tau):.6f}'
    return extras
