"""Step-execution backends behind one interface: kinematic (the model) and PyBullet (physics).

A backend holds one robot on one terrain.  ``reset(state)`` puts it in a model stance;
``execute(decision)`` runs the safety interlock and then one gait decision, and returns a
:class:`~hexapod_sim.execution.outcome.SimOutcome` with what was measured.  Both backends
fill every field of the outcome, so the caller (the sim node, the benchmark, the learner's
checks) never needs to know which one runs:

* :class:`KinematicBackend` applies the decision exactly as the walking model assumes: the
  stance feet stay, the swing feet land on their targets, the body shifts by the predicted
  advance.  No physics, thousands of steps per second.
* :class:`PyBulletBackend` builds the URDF on the terrain's heightfield and drives the legs
  by IK along the swing trajectory while the stance legs carry the body forward, with
  position-controlled joints, lets the robot settle, and measures feet, body, contacts and
  margin from the physics.

Turning in place: ``execute_turn_step(step)`` runs one
:class:`~hexapod_planner.turning.TurnStep` the same way (interlock first, then the swing
legs land on their targets while the body rotates about its centre on the stance legs), and
``set_model(model)`` switches to the next straight segment's walking model keeping the
physical stance, so that :meth:`Backend.model_state` then snaps the stance to that model.

``make_backend('kinematic' | 'pybullet', model, **options)`` picks one by name.
"""

from __future__ import annotations

import abc
import math
import time
from typing import Callable

import numpy as np

from hexapod_msgs_py.domain import GaitDecision, Point3
from hexapod_msgs_py.legs import LEG_NAMES, NUM_LEGS
from hexapod_planner.model import WalkingModel, WalkState
from hexapod_planner.stability import stability_margin
from hexapod_planner.turning import TurnStep
from hexapod_terrain.grid import CellClass, Pose2D
from .interlock import InterlockVerdict, SafetyInterlock
from .outcome import Cell, SimOutcome
from ..physics.kinematics import JOINT_NAMES, LegKinematics, LegLimits, map_to_body, yaw_matrix
from ..physics.robot import DriveConfig, SimRobot
from ..physics.trajectory import StepPlan
from ..physics.world import SimWorld, WorldConfig

#: Names accepted by :func:`make_backend`.
BACKENDS: tuple[str, ...] = ('kinematic', 'pybullet')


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
        goal, deadlock, extras = self.goal_and_deadlock()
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
            extras=_turn_extras(step, yaw0, self._yaw))


class PyBulletBackend(Backend):
    """Physics: the URDF on the terrain heightfield, legs driven by IK, outcome measured."""

    name = 'pybullet'

    def __init__(self, model: WalkingModel, *, gui: bool = False, step_duration: float = 1.0,
                 lift_height: float | None = None, settle_duration: float = 0.25,
                 lift_fraction: float = 0.2, control_every: int = 2, sense_every: int = 4,
                 world_config: WorldConfig | None = None, drive: DriveConfig | None = None,
                 limits: LegLimits | None = None, interlock: SafetyInterlock | None = None,
                 detect_deadlock: bool = True, texture: bool = True,
                 on_frame: Callable[['PyBulletBackend'], None] | None = None,
                 frame_interval: float = 0.1) -> None:
        """Build the world and the robot, and put it in the model's initial stance.

        ``step_duration`` and ``settle_duration`` are simulated seconds; ``lift_height``
        defaults to the geometry's; the IK runs every ``control_every`` physics steps and
        contacts are sampled every ``sense_every``.  ``on_frame`` (e.g. a
        :class:`hexapod_sim.physics.camera.FrameRecorder`) is called every ``frame_interval``
        simulated seconds during a step, to record a run.
        """
        super().__init__(model, interlock=interlock, limits=limits,
                         detect_deadlock=detect_deadlock)
        if step_duration <= 0 or settle_duration < 0:
            raise ValueError('step_duration must be > 0 and settle_duration >= 0 seconds')
        if control_every < 1 or sense_every < 1:
            raise ValueError('control_every and sense_every: expected integers >= 1')
        self.step_duration = float(step_duration)
        self.settle_duration = float(settle_duration)
        self.lift_height = float(self.geometry.lift_height if lift_height is None else lift_height)
        if self.lift_height < 0:
            raise ValueError(f'lift_height: must be >= 0, got {self.lift_height!r}')
        self.lift_fraction = float(lift_fraction)
        self.control_every = int(control_every)
        self.sense_every = int(sense_every)
        self.on_frame = on_frame
        self.frame_interval = float(frame_interval)
        self.world = SimWorld(model.terrain, gui=gui, config=world_config, texture=texture)
        try:
            self.robot = SimRobot(self.world, self.geometry, limits=limits, drive=drive)
        except Exception:
            self.world.close()
            raise
        self._pad = np.array([0.0, 0.0, self.geometry.foot_radius])
        self._last_frame = -math.inf
        self.reset()

    # -- state --------------------------------------------------------------------------------
    def reset(self, state: WalkState | None = None) -> None:
        """Place the robot at a model stance with its feet on the footholds, and settle."""
        state = state or self.model.initial_state()
        feet = np.array(self.model.feet_points(state), dtype=float)
        pose = self.model.body_pose(state)
        body = np.array([pose.x, pose.y, feet[:, 2].mean() + self.geometry.standing_height])
        angles, ok = self._ik(feet, body, pose.yaw)
        if not ok.all():
            legs = ', '.join(LEG_NAMES[leg] for leg in np.flatnonzero(~ok))
            raise ValueError(f'reset: the stance is out of reach of legs {legs}')
        self.robot.reset(position=body, yaw=pose.yaw, angles=angles)
        self._hold = angles
        self._run(round(self.settle_duration / self.world.time_step), None)
        self.stance_index = 0

    @property
    def feet(self) -> tuple[Point3, ...]:
        """Measured feet: the pad centres from the link states, lowered by the foot radius."""
        return tuple(tuple(float(v) for v in foot) for foot in self._measure_feet())

    @property
    def body_position(self) -> Point3:
        """Measured body centre, map frame."""
        position, _ = self.robot.base_pose()
        return tuple(float(v) for v in position)

    @property
    def body_rpy(self) -> Point3:
        """Measured body roll, pitch and yaw, radians."""
        return self.robot.base_rpy()

    @property
    def joint_positions(self) -> tuple[float, ...]:
        """Measured joint angles, :attr:`joint_names` order, radians."""
        return tuple(float(a) for a in self.robot.joint_angles().ravel())

    @property
    def sim_time(self) -> float:
        """Simulated seconds since the world was built."""
        return self.world.sim_time

    @property
    def client(self):
        """The PyBullet client of the world (for cameras and debugging)."""
        return self.world.client

    def close(self) -> None:
        """Disconnect the physics client."""
        self.world.close()

    # -- execution ----------------------------------------------------------------------------
    def _measure_start(self) -> tuple[tuple[float, float], np.ndarray, np.ndarray, float]:
        """Return the wall and sim clocks, the measured feet, body position and yaw before a step."""  # noqa: E501 (one-line summary; shortening would reword it)
        started = (time.perf_counter(), self.world.sim_time)
        position, _ = self.robot.base_pose()
        return started, self._measure_feet(), position, self.robot.base_rpy()[2]

    def execute(self, decision: GaitDecision) -> SimOutcome:
        """Check the decision; run the step by IK on position-controlled joints; measure."""
        started, feet0, position0, yaw0 = self._measure_start()
        lift = np.array(decision.lift, dtype=bool)
        targets = np.array(decision.targets, dtype=float)
        advance = float(decision.body_advance)
        body_end_xy = self._body_goal(position0, advance)
        verdict = self.interlock.check(decision, feet=feet0, body_xy=position0[:2], yaw=yaw0,
                                       body_end_xy=body_end_xy)
        if not verdict.ok:
            return self.refused(decision, verdict)
        feet_end = np.where(lift[:, None], targets, feet0)
        plan = self._plan(feet0, feet_end, lift, position0, yaw0, body_end_xy,
                          self.model.start.yaw)
        return self._perform(plan, step=decision.step, stamp_ns=decision.stamp_ns,
                             predicted_advance=advance, predicted_margin=float(decision.margin),
                             started=started)

    def execute_turn_step(self, step: TurnStep) -> SimOutcome:
        """Check a turn step; swing the legs by IK while the stance legs turn the body; measure."""  # noqa: E501 (one-line summary; shortening would reword it)
        started, feet0, position0, yaw0 = self._measure_start()
        verdict = self.interlock.check_turn(step, feet=feet0, body_xy=position0[:2], yaw=yaw0)
        if not verdict.ok:
            return self._refused_turn(step, verdict)
        lift = _lift_mask(step)
        feet_end = np.where(lift[:, None], np.array(step.feet_after, dtype=float), feet0)
        after = step.body_after
        yaw_end = yaw0 + math.remainder(after.yaw - yaw0, math.tau)
        plan = self._plan(feet0, feet_end, lift, position0, yaw0,
                          np.array([after.x, after.y]), yaw_end)
        return self._perform(plan, step=self.stance_index, stamp_ns=0, predicted_advance=0.0,
                             predicted_margin=float(step.margin),
                             started=started, turn=step)

    def _plan(self, feet0: np.ndarray, feet_end: np.ndarray, lift: np.ndarray,
              position0: np.ndarray, yaw0: float, body_end_xy: np.ndarray,
              yaw_end: float) -> StepPlan:
        """Return the motion of one step from the measured stance to the planned end."""
        h = self.geometry.standing_height
        body_start = np.array([position0[0], position0[1], feet0[:, 2].mean() + h])
        body_end = np.array([*body_end_xy, feet_end[:, 2].mean() + h])
        return StepPlan(body_start=body_start, body_end=body_end, yaw_start=yaw0,
                        yaw_end=yaw_end, feet_start=feet0, feet_end=feet_end, swing=lift,
                        lift_height=self.lift_height, lift_fraction=self.lift_fraction)

    def _perform(self, plan: StepPlan, *, step: int, stamp_ns: int, predicted_advance: float,
                 predicted_margin: float, started: tuple[float, float],
                 turn: TurnStep | None = None) -> SimOutcome:
        """Run a checked step plan (of a turn step, if given), settle, and measure."""
        started_wall, started_sim = started
        feet_end = plan.feet_end
        position0, _ = self.robot.base_pose()
        sensing = _Sensing(self)
        steps = max(1, round(self.step_duration / self.world.time_step))
        self._run(steps, sensing, plan=plan)
        self._run(round(self.settle_duration / self.world.time_step), sensing)
        self.stance_index += 1

        feet1 = self._measure_feet()
        position1, _ = self.robot.base_pose()
        displacement = position1 - position0
        failures = sensing.failures + self._joint_limit_hits()
        if turn is None:
            goal, deadlock, extras = self.goal_and_deadlock()
        else:
            # Mid-turn the stance belongs to no segment's model: no goal, no deadlock test.
            goal, deadlock = False, False
            extras = _turn_extras(turn, plan.yaw_start, self.body_rpy[2])
        extras['final_margin'] = f'{self._contact_margin(sensing.last_support):.6f}'
        return SimOutcome(
            step=step, stamp_ns=stamp_ns, executed=True, reason='',
            body_advance=float(displacement[:2] @ self.direction),
            predicted_advance=predicted_advance,
            margin=sensing.min_margin, predicted_margin=predicted_margin,
            feet=tuple(tuple(float(v) for v in foot) for foot in feet1),
            body_position=tuple(float(v) for v in position1), body_rpy=self.body_rpy,
            body_displacement=tuple(float(v) for v in displacement),
            touched_cells=tuple(tuple(cells) for cells in sensing.touched),
            forbidden_contact=sensing.forbidden, mine_contact=sensing.mine,
            body_contact=sensing.body_contact, contact_events=tuple(sensing.events),
            ik_failures=tuple(failures),
            foot_errors=tuple(float(e) for e in np.hypot(*(feet1 - feet_end)[:, :2].T)),
            reached_goal=goal, deadlock=deadlock, sim_time=self.world.sim_time - started_sim,
            wall_time=time.perf_counter() - started_wall, backend=self.name, extras=extras)

    def _run(self, steps: int, sensing: '_Sensing | None', *,
             plan: StepPlan | None = None) -> None:
        """Step the physics ``steps`` times, following ``plan`` or holding the last command."""
        world, robot = self.world, self.robot
        tick = self.control_every * world.time_step
        for k in range(steps):
            if plan is not None and k % self.control_every == 0:
                phase = min(1.0, (k + self.control_every) / steps)
                local = self._leg_targets(plan, phase)
                angles, ok = self.kinematics.solve(local)
                if not ok.all() and sensing is not None:
                    sensing.ik_failed(local, phase)
                robot.command(angles, (angles - self._hold) / tick)
                self._hold = angles
            elif k == 0:
                robot.command(self._hold)
            world.step()
            if sensing is not None and k % self.sense_every == 0:
                sensing.sample()
            due = world.sim_time - self._last_frame >= self.frame_interval
            if self.on_frame is not None and due:
                self._last_frame = world.sim_time
                self.on_frame(self)
        if sensing is not None:
            sensing.sample()

    def _body_goal(self, position: np.ndarray, advance: float) -> np.ndarray:
        """Return where the body should end a step of ``advance`` from ``position`` (map xy).

        Where the model puts it: on the walking line, at the body sample nearest the measured
        start plus the advance; so the stance legs correct the lateral and sub-sample drift
        of earlier steps (and the yaw, see the plan) instead of letting it pile up.
        """
        start = np.array([self.model.start.x, self.model.start.y])
        ds = self.model.step_size
        along = round(float((position[:2] - start) @ self.direction) / ds) * ds + advance
        return start + self.direction * along

    def _leg_targets(self, plan: StepPlan, phase: float) -> np.ndarray:
        """Return the foot centres (6, 3) in the body frame that the legs should reach now.

        Stance legs: the planned (fixed) feet seen from the planned body pose, so that they
        push the body along its plan.  Swing legs: the planned foot point seen from the
        measured body pose, so that the foot lands on its foothold even when the body is a
        little off its plan.
        """
        feet = plan.feet_at(phase) + self._pad
        stance = map_to_body(feet, position=plan.body_at(phase),
                             rotation=yaw_matrix(plan.yaw_at(phase)))
        if not plan.swing.any():
            return stance
        position, rotation = self.robot.base_pose()
        swing = map_to_body(feet, position=position, rotation=rotation)
        return np.where(plan.swing[:, None], swing, stance)

    def _ik(self, feet: np.ndarray, body: np.ndarray, yaw: float) -> tuple[np.ndarray, np.ndarray]:
        """Return joint angles (6, 3) and an ok mask that put ground points under a level body."""
        local = map_to_body(feet + self._pad, position=body, rotation=yaw_matrix(yaw))
        return self.kinematics.solve(local)

    def _measure_feet(self) -> np.ndarray:
        """Return the feet (6, 3) as the model means them: under the pad centre, one radius down.

        The contact point itself is not used: on a slope it lies off to the side of the pad
        centre by up to ``foot_radius * sin(slope)``, while a foothold names the pad centre.
        """
        return self.robot.foot_centres() - self._pad

    def _contact_margin(self, support: dict[int, np.ndarray]) -> float:
        """Return the margin of the robot's centre of mass over the feet in ground contact."""
        if len(support) < 3:
            return -math.inf
        com = self.robot.centre_of_mass()
        return stability_margin([tuple(p[:2]) for p in support.values()], (com[0], com[1]))

    def _joint_limit_hits(self) -> list[str]:
        """Return the joints measured beyond their limits (by more than 0.01 rad)."""
        angles = self.robot.joint_angles().ravel()
        return [f'{name}: at {math.degrees(a):.1f} deg, beyond its limits'
                for name, a, low, high
                in zip(JOINT_NAMES, angles, self.robot.lower, self.robot.upper)
                if a < low - 0.01 or a > high + 0.01]


class _Sensing:
    """Accumulates the contact measurements of one step of the PyBullet backend."""

    #: Samples a foot stays counted as support after its last contact.
    DEBOUNCE = 3

    def __init__(self, backend: PyBulletBackend) -> None:
        self.backend = backend
        self.touched: list[dict[Cell, None]] = [{} for _ in range(NUM_LEGS)]
        self.events: list[str] = []
        self.failures: list[str] = []
        self.forbidden = False
        self.mine = False
        self.body_contact = False
        self.min_margin = math.inf
        self.last_support: dict[int, np.ndarray] = {}
        self._recent: list[dict[int, np.ndarray]] = []
        self._failed_legs: set[int] = set()

    def _event(self, text: str) -> None:
        if text not in self.events:
            self.events.append(text)

    def sample(self) -> None:
        """Read the contacts now: cells touched, forbidden and mine contacts, margin."""
        backend = self.backend
        robot, world, terrain = backend.robot, backend.world, backend.model.terrain
        support: dict[int, list] = {}
        for contact in robot.contacts():
            leg = robot.foot_leg(contact.link)
            label = robot.link_label(contact.link)
            if world.is_mine(contact.other):
                self.mine = self.forbidden = True
                mine = world.mine_bodies[contact.other]
                self._event(f'{label} touched the mine at ({mine.x:.3f}, {mine.y:.3f})')
                continue
            if contact.other != world.ground:
                continue
            x, y, _ = contact.position
            cell = terrain.cell_of(x, y)
            cls = terrain.class_at(x, y)
            if cls != CellClass.SAFE:
                self.forbidden = True
                self.mine |= cls == CellClass.MINE
                self._event(f'{label} touched a {cls.name.lower()} cell {cell}')
            if leg is None:
                self.body_contact = True
                self._event(f'{label} touched the ground at ({x:.3f}, {y:.3f})')
                continue
            if cell is not None:
                self.touched[leg][cell] = None
            support.setdefault(leg, []).append(contact.position)
        self.last_support = {leg: np.mean(points, axis=0) for leg, points in support.items()}
        # A foot counts as support for a few samples after its last contact: a pad resting on
        # the ground flickers in and out of the 2 mm contact band without carrying less.
        self._recent.append(self.last_support)
        del self._recent[:-self.DEBOUNCE]
        held: dict[int, np.ndarray] = {}
        for sample in self._recent:
            held.update(sample)
        self.min_margin = min(self.min_margin, backend._contact_margin(held))

    def ik_failed(self, local: np.ndarray, phase: float) -> None:
        """Record, once per leg, why the IK could not reach body-frame foot centres (6, 3)."""
        for solution in self.backend.kinematics.inverse(local):
            if not solution.ok and solution.leg not in self._failed_legs:
                self._failed_legs.add(solution.leg)
                self.failures.append(f'{solution.reason} (at phase {phase:.2f})')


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


def make_backend(name: str, model: WalkingModel, **options) -> Backend:
    """Return a backend by name ('kinematic' or 'pybullet') with its keyword options."""
    if name == 'kinematic':
        options.pop('gui', None)
        for key in ('step_duration', 'lift_height', 'settle_duration'):
            options.pop(key, None)
        return KinematicBackend(model, **options)
    if name == 'pybullet':
        return PyBulletBackend(model, **options)
    raise ValueError(f'unknown backend {name!r}; expected one of {", ".join(BACKENDS)}')
