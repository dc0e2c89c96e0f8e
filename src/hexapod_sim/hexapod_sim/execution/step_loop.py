"""The sim's step loop without ROS: gait decisions in, stances out.

:class:`StepLoop` is what the sim node delegates to.  It builds the walking model and the
backend once the terrain is in, and rebuilds them in the current stance when a parameter or
the terrain asks for it (:mod:`hexapod_sim.execution.stance_keeper`); it executes a decision
only if the decision answers the current stance (same step and stamp), keeps the one
decision that came before the undercarriage was up, and stops executing at the goal, at a
deadlock or when ``max_steps`` is used up.  It follows a route segment by segment
(:class:`~hexapod_sim.execution.route_follow.RouteFollower`), and for the ``trajectory``
backend it waits for the controller's joint states before it takes a step as executed.
Every stance it reports is a :class:`StanceReport`: the step outcome as it goes on the wire
(extras naming the next stance, a finite margin) and the stance that goes out with it.

No rclpy: the node passes its parameter values, the terrain it assembles, a nanosecond
clock and a ``log(level, text)`` callable, and publishes what the methods return, in order:
:class:`StanceReport` and :class:`~hexapod_sim.execution.joint_trajectory.JointTrajectoryPlan`
values.

In a sensed walk (``map:=sensed``, a ``truth`` source given) the walking model and the
interlock read the map the mapping node fuses (``terrain``), while the sensors sweep the
truth the terrain node sends the simulator alone (``truth``): once at the start pose when a
walk epoch of the truth begins (and again each second until the map of that epoch is in),
then after every executed step.  A decision is executed only once the map includes the
sweep of the stance it answers (the map's stamp is its newest sweep's); until then it is
held.  Every sweep also goes into the hazard memory as the sim's own evidence (the swept
cells, the reports): :mod:`hexapod_sim.execution.hazard_memory`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
import math
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence, Union

from hexapod_msgs_py import names
from hexapod_msgs_py.domain import GaitDecision, LegState, Point3, StepOutcome
from hexapod_msgs_py.node_tools import LogFn, no_log
from hexapod_planner.model import WalkingModel
from hexapod_planner.model_params import model_geometry, MODEL_KEYS, shared_change_refusal
from hexapod_planner.route import Route, Segment
from hexapod_terrain.grid import Mine, Pose2D
from hexapod_terrain.mapping.online import polygon_cells, START_AREA
from hexapod_terrain.messages import TerrainSource
from .backends import Backend, make_backend
from .hazard_memory import HazardMemory
from .joint_trajectory import FeedbackWait, JointTrajectoryPlan, sample_joint_trajectory, step_plan
from .landing import backend_placement_tolerance, landing_stop, turn_landing_extras
from .outcome import SimOutcome
from .route_follow import RouteFollower
from .sensors import SensorReport, Sensors
from .stance_keeper import changed_values, choose_stance, needs_rebuild
from ..config import SIM_KEYS, SimConfig

#: Seconds without progress after which a waiting walk is reported as a WARN.
STALL_WARN_S: float = 5.0
#: Seconds a sensed walk waits for the map of its start sweep before it sweeps again.
START_SWEEP_REPEAT_S: float = 1.0
#: Sweeps in place without a step after which a sensed walk ends with 'no safe route'.
MAX_SENSED_WAITS: int = 12
#: Sweeps at the start pose before a sensed walk's first step: the sweeps swept ground needs
#: to carry a foot at the default detector and risk bound (docs/sensing.md).  Without them
#: the band just beyond the start area leaves the strip after one or two sweeps and stops
#: the walk there.
START_SWEEPS: int = 3

#: A route as it comes off the wire: (x, y, heading, length) per straight segment.
RouteSegments = Sequence[tuple[float, float, float, float]]


@dataclass(frozen=True)
class StanceReport:
    """One step outcome to publish and the stance the robot stands in after it."""

    #: The wire value: its margin finite, its extras naming the next stance.
    outcome: StepOutcome
    #: Whether the robot stands in a new stance (a step executed, or a reset): then the
    #: footholds, odometry, joint states and TF of the stance go out too.
    new_stance: bool
    #: The stance stamp, nanoseconds.
    stamp_ns: int
    #: Foot positions (map frame, leg order), body pose and body centre after the outcome.
    feet: tuple[Point3, ...]
    pose: Pose2D
    body_position: Point3
    #: Forward body speed of the step (its body advance over ``step_duration``), m/s.
    speed: float
    joint_names: tuple[str, ...]
    joint_positions: tuple[float, ...]
    #: Whether the sim reports the joint states (the trajectory backend's controller does).
    own_joints: bool


#: What the loop hands the node to publish.
Publication = Union[StanceReport, JointTrajectoryPlan, SensorReport]


def config_values(values: Mapping[str, Any]) -> dict[str, Any]:
    """Return the SimConfig fields of the parameter values (the trajectory backend's: kinematic)."""  # noqa: E501 (one-line summary; shortening would reword it)
    config = {name: values[name] for name in SIM_KEYS}
    if config['backend'] == 'trajectory':
        config['backend'] = 'kinematic'  # its bookkeeping: the stance the controller reached
    return config


def not_executed(decision: GaitDecision, reason: str, backend: Backend) -> StepOutcome:
    """Return the outcome of a step the undercarriage did not confirm: nothing moved."""
    return SimOutcome(
        step=decision.step, stamp_ns=decision.stamp_ns, executed=False, reason=reason,
        body_advance=0.0, predicted_advance=float(decision.body_advance),
        margin=backend.static_margin(), predicted_margin=float(decision.margin),
        feet=backend.feet, body_position=backend.body_position, body_rpy=backend.body_rpy,
        body_displacement=(0.0, 0.0, 0.0), touched_cells=tuple(() for _ in range(6)),
        sim_time=0.0, wall_time=0.0, backend='trajectory').to_step_outcome()


class StepLoop:
    """Executes decisions that answer its current stance and reports what happened."""

    def __init__(self, values: Mapping[str, Any], terrain: TerrainSource, *,
                 clock_ns: Callable[[], int], log: LogFn = no_log,
                 truth: TerrainSource | None = None) -> None:
        """Take the parameter values; nothing is built until :meth:`on_terrain`.

        ``truth``: a sensed walk's ground truth (the sensors sweep it; module docstring).
        """
        self.values = dict(values)
        self.source = terrain
        self.truth = truth
        #: Stamp and clock time of the newest sweep of a sensed walk (None: none yet).
        self.last_sweep_ns: int | None = None
        self.last_sweep_clock_ns = 0
        #: A decision held until the map includes the sweep of its stance (sensed walk).
        self.held: GaitDecision | None = None
        #: Sweeps in place since the last executed step (sensed walk).
        self.waits = 0
        self.clock_ns = clock_ns
        self.log = log
        #: Whether anyone takes the executed steps' joint trajectories (the node: a subscriber
        #: of /hexapod/joint_trajectory); without one they are not sampled.
        self.wants_trajectory: Callable[[], bool] = lambda: True
        #: The straight walk's model (a route's segment models are the backend's).
        self.model: WalkingModel | None = None
        self.backend: Backend | None = None
        #: The robot's own sensors on the current terrain (None: parameter sensing false).
        self.sensors: Sensors | None = None
        #: The current stance: its index and stamp (a decision must answer both).
        self.step = 0
        self.stamp_ns = 0
        #: Why the walk ended ('' while it goes on).
        self.finished = ''
        #: Camera frames written so far.
        self.frames = 0
        #: The planner's latest leg state (a restarted sim resumes from it).
        self.heard: LegState | None = None
        #: The latest decision that came before the undercarriage was up.
        self.early: GaitDecision | None = None
        #: A first terrain is in and the planner is up: wait for its latched leg state.
        self.awaiting_resume = False
        self.route_segments: list[tuple[float, float, float, float]] | None = None
        #: The walk epoch the route was planned for (None: not said).
        self.route_epoch_ns: int | None = None
        self.follower: RouteFollower | None = None
        #: The trajectory backend's step awaiting the controller's feedback.
        self.pending: tuple[GaitDecision, FeedbackWait] | None = None
        #: Clock (ns) of the last progress (a stance reported) and whether its wait was logged.
        self.progress_ns: int | None = None
        self.stall_warned = False
        #: Every hazard seen since the walk last restarted from the start pose.
        self.hazards: HazardMemory | None = None
        self._out: list[Publication] = []

    # -- set-up -------------------------------------------------------------------------------
    def check_params(self, changes: Mapping[str, Any]) -> str:
        """Return why ``changes`` cannot be taken ('' when they can), changing nothing."""
        values = {**self.values, **changes}
        refusal = shared_change_refusal(self.values, {k: v for k, v in changes.items()
                                                      if k in MODEL_KEYS})
        if refusal:
            return refusal
        try:
            model_geometry(values)
        except ValueError as error:
            return str(error)
        try:
            SimConfig(**config_values(values))
        except ValueError as error:
            return str(error)
        return ''

    def set_params(self, changes: Mapping[str, Any]) -> list[Publication]:
        """Take checked parameter changes; rebuild the backend in its stance if they need it."""
        changed = changed_values(self.values, changes)
        self.values = {**self.values, **changes}
        if changed and needs_rebuild(changed) and self.backend is not None:
            self._build(keep=True, why=f'parameters {", ".join(sorted(changed))} changed')
        return self._drain()

    def on_terrain(self, *, planner_up: bool) -> list[Publication]:
        """Take a new terrain: rebuild in the stance, start, or wait (see ``awaiting_resume``).

        ``planner_up``: a planner publishes leg states, so a sim restarted mid-walk waits for
        the latched one (:meth:`end_resume_wait`, after a grace period) instead of starting.
        """
        if self.backend is not None and not self.source.new_walk:
            why = ('the sensed map changed' if self.truth is not None
                   else 'the terrain gained forbidden cells')
            self._build(keep=True, why=why, new_terrain=True)
        elif self.backend is None and not self.awaiting_resume and planner_up:
            self.awaiting_resume = True
        elif not self.awaiting_resume:
            if self.truth is not None:
                self.waits = 0
            self._build(keep=False, why='')
        self._check_sensed_deadlock()
        return self._drain()

    def _check_sensed_deadlock(self) -> None:
        """In a sensed walk with no safe step on the map as sensed: sweep again in place.

        The map of the stance's own sweep decides; after :data:`MAX_SENSED_WAITS` sweeps
        without a step the walk ends with 'no safe route'.
        """
        if self.truth is None or self.backend is None or self.finished or self.map_behind():
            return
        goal, deadlock, _ = self.backend.goal_and_deadlock()
        if goal or not deadlock:
            return
        self.waits += 1
        if self.waits > MAX_SENSED_WAITS:
            self.finished = (f'no safe route: no safe step on the sensed map after '
                             f'{MAX_SENSED_WAITS} sweeps in place')
            self.log('error', f'walk ended after {self.step} steps: {self.finished}')
            self._report(StepOutcome(
                step=self.step, stamp_ns=self.stamp_ns, executed=False, reason=self.finished,
                body_advance=0.0, predicted_advance=0.0, margin=self.backend.static_margin(),
                feet=tuple(self.backend.feet), deadlock=True))
            return
        self.log('info', f'no safe step on the sensed map at stance {self.step}: sweeping again '
                         f'in place ({self.waits} of {MAX_SENSED_WAITS})')
        self._announce(f'reset: stance {self.step} swept again in place', self.backend
                       .static_margin())
        self._sweep(self.backend.body_pose, self.stamp_ns)

    def on_truth(self) -> list[Publication]:
        """Take the truth of a sensed walk: a new epoch sets the sensors up and sweeps at the start."""  # noqa: E501 (one-line summary; shortening would reword it)
        truth = self.truth
        if truth is None or truth.terrain is None or not truth.new_walk:
            return self._drain()
        self.sensors = Sensors(truth.terrain, self.values['sensor_seed'])
        geometry = model_geometry(self.values)
        if self.hazards is None:
            self.hazards = HazardMemory(foot_radius=geometry.foot_radius,
                                        safety_margin=geometry.safety_margin)
        self.hazards.restart_sensing(truth.terrain)
        # The ground the robot was set down on counts as swept, as in the mapping node's map.
        self.hazards.remember_sweep(START_AREA.cells(truth.terrain, truth.terrain.start_pose()),
                                    [])
        self.last_sweep_ns = None
        for _ in range(START_SWEEPS):
            self._sweep(truth.terrain.start_pose())
        self.log('info', f'sensed walk epoch {(truth.epoch_ns or 0) / 1e9:.3f} s: swept '
                         f'{START_SWEEPS} times at the start pose; waiting for their map')
        return self._drain()

    def _sweep(self, pose: Pose2D, stamp_ns: int | None = None) -> None:
        """Sweep the sensors at ``pose`` (stamped ``stamp_ns``, default now), queue the report."""  # noqa: E501 (one-line summary; shortening would reword it)
        if stamp_ns is None:
            floor = max(self.last_sweep_ns or 0, (self.truth.epoch_ns if self.truth else 0) or 0)
            stamp_ns = max(self.clock_ns(), floor + 1)
        report = self.sensors.sweep(pose, stamp_ns)
        self._out.append(report)
        if self.truth is None:
            return
        self.last_sweep_ns = stamp_ns
        self.last_sweep_clock_ns = self.clock_ns()
        if self.hazards is not None and self.hazards.sensing and self.truth.terrain is not None:
            scanned = polygon_cells(self.truth.terrain, report.footprint)
            self.hazards.remember_sweep(scanned, [Mine(x, y, r)
                                                  for x, y, _, r, _ in report.detections])

    def map_behind(self) -> bool:
        """Return whether a sensed walk's map does not include its newest sweep yet."""
        if self.truth is None or self.last_sweep_ns is None:
            return False
        return (self.source.stamp_ns or 0) < self.last_sweep_ns

    def release_held(self) -> list[Publication]:
        """Execute the held decision once the map includes its stance's sweep; resweep a lost start."""  # noqa: E501 (one-line summary; shortening would reword it)
        truth = self.truth
        if truth is None:
            return []
        if (self.sensors is not None and truth.epoch_ns is not None
                and self.source.epoch_ns != truth.epoch_ns and truth.terrain is not None
                and self.clock_ns() - self.last_sweep_clock_ns > START_SWEEP_REPEAT_S * 1e9):
            self._sweep(truth.terrain.start_pose())  # the mapping node may have missed it
        held = self.held
        if held is not None and not self.map_behind():
            self.held = None
            if (held.step, held.stamp_ns) == (self.step, self.stamp_ns):
                self._dispatch(held)
        return self._drain()

    def end_resume_wait(self) -> list[Publication]:
        """End the wait for the planner's leg state: resume the walk it names, or start."""
        if self.awaiting_resume:
            self.awaiting_resume = False
            self._build(keep=False, why='')
        return self._drain()

    def hear(self, state: LegState, now_ns: int | None = None) -> bool:
        """Keep the planner's newest leg state (its replayed history arrives oldest first).

        The planner's leg states carry this simulator's own stance stamps, so one stamped
        after ``now_ns`` (this node's clock) was not made from a stance of this simulator: it
        is dropped, never resumed from.  Return whether the state was kept.
        """
        if now_ns is not None and state.stamp_ns > now_ns:
            return False
        if self.heard is None or state.stamp_ns > self.heard.stamp_ns:
            self.heard = state
        return True

    def config(self) -> SimConfig:
        """Return the undercarriage settings of the current parameters."""
        return SimConfig(**config_values(self.values))

    def _build(self, *, keep: bool, why: str, new_terrain: bool = False) -> None:
        """(Re)create the model and backend; keep the stance (``keep``) or resume or start."""
        old = self.backend
        was = (old.body_position, old.feet) if keep and old is not None else None
        if old is not None:
            old.close()
            self.backend = None
        geometry = model_geometry(self.values)
        self.model = WalkingModel(self.source.terrain, geometry)
        if self.truth is None:
            self.sensors = Sensors(self.source.terrain, self.values['sensor_seed']) \
                if self.values['sensing'] else None
        self.held = None
        config = self.config()
        options = config.backend_options()
        if self.truth is not None and config.backend == 'pybullet':
            options['world_terrain'] = self.truth.terrain  # physics on the ground as it is
        self.pending = None
        if self.values['backend'] == 'pybullet' and self.values['frames_dir']:
            options.update(on_frame=self._frame_writer(),
                           frame_interval=self.values['frame_interval'])
        kept = choose_stance(self.model, was=was, first_build=old is None, heard=self.heard,
                             epoch_ns=self.source.epoch_ns,
                             follow_route=self.values['follow_route'])
        self._remember_hazards(geometry, restart=kept.state is None)
        try:
            self.backend = make_backend(config.backend, self.model, **options)
            self.backend.interlock.stance_tolerance = self.values['stance_tolerance']
            self.backend.interlock.hazards = self.hazards
            self.backend.reset(kept.state)
        except Exception as error:  # noqa: BLE001 - report, keep the node alive for a new terrain
            self.log('error', f'cannot set the robot up on this terrain: {error}')
            self.backend = None
            return
        self.log('info', f'{self.values["backend"]} undercarriage ready on terrain '
                         f'{self.model.terrain.name!r}, placement tolerance '
                         f'{geometry.placement_tolerance * 1000:g} mm')
        measured = backend_placement_tolerance(config.backend)
        if geometry.placement_tolerance < measured and old is None:
            # Still safe (the landing check never accepts a foot inside the margin), but a
            # foot landing off its target may end the walk where a planned one would not.
            self.log('warning', f'placement_tolerance {geometry.placement_tolerance:g} m is '
                                f'below the {config.backend} backend measured {measured:g} m: '
                                'give planner, learner and sim all the backend figure '
                                '(hexapod_launch does)')
        margin = self.model.margin(kept.state or self.model.initial_state())
        if kept.state is not None and was is not None:
            self.log('info', f'{why}: rebuilt in the current stance {self.step}')
            if new_terrain:  # the planner and learner must see the stance on the new terrain
                self._announce(f'reset: stance {self.step} kept on the updated terrain', margin)
        elif kept.state is not None:
            self.step, self.stamp_ns = self.heard.step, self.heard.stamp_ns
            self.log('info', f'resumed the walk at stance {self.step}')
            self._announce(f'reset: resumed stance {self.step}', margin, keep_stamp=True)
        else:
            if was is not None:
                self.log('warning', f'{why}; the current stance cannot be kept '
                                    f'({kept.reason}): the walk starts again')
            self.step, self.finished = 0, ''
            self.follower = None
            if self.values['follow_route']:
                # The stance goes out once the route of this terrain is in (see set_route).
                self.early = None
                if self._route_fits():
                    self._start_route()
                else:
                    self.log('info', 'waiting for the route on /hexapod/route')
                return
            self._announce('reset: initial stance', margin)
        early, self.early = self.early, None
        if early is not None and (early.step, early.stamp_ns) == (self.step, self.stamp_ns):
            self._dispatch(early)

    def _remember_hazards(self, geometry: Any, *, restart: bool) -> None:
        """Add the terrain's hazards to the walk's memory; forget the old ones on a restart."""
        if self.hazards is None or (self.hazards.foot_radius, self.hazards.safety_margin) != (
                geometry.foot_radius, geometry.safety_margin):
            self.hazards = HazardMemory(foot_radius=geometry.foot_radius,
                                        safety_margin=geometry.safety_margin)
        elif restart:
            self.hazards.restart()  # the robot stands at the start pose again
        self.hazards.remember(self.source.terrain)

    def _announce(self, reason: str, margin: float, *, keep_stamp: bool = False) -> None:
        """Report the stance the robot stands in, answering no decision."""
        self._report(StepOutcome(
            step=self.step, stamp_ns=0, executed=False, reason=reason, body_advance=0.0,
            predicted_advance=0.0, margin=margin, feet=tuple(self.backend.feet)),
            keep_stamp=keep_stamp)

    def _frame_writer(self) -> Callable[[Any], None]:
        """Return the backend's frame hook: a PNG of the body camera per call."""
        from ..physics.camera import Camera, save_png
        folder = Path(self.values['frames_dir'])
        folder.mkdir(parents=True, exist_ok=True)
        holder: dict[str, Camera] = {}

        def write(backend: Any) -> None:
            camera = holder.get('camera')
            if camera is None or camera.client is not backend.client:
                camera = holder['camera'] = Camera(backend.client)
            save_png(camera.render_body(backend), folder / f'frame_{self.frames:05d}.png')
            self.frames += 1
        return write

    # -- the route ----------------------------------------------------------------------------
    def set_route(self, segments: RouteSegments, *,
                  epoch_ns: int | None = None) -> list[Publication]:
        """Take the planner's route of walk epoch ``epoch_ns``; start on it if the walk waits for it.

        A route of another epoch than the terrain's is kept but never followed (the planner's
        route of the current walk comes after it).
        """  # noqa: E501 (one-line summary; shortening would reword it)
        self.route_segments = list(segments)
        self.route_epoch_ns = epoch_ns
        if (self.values['follow_route'] and self.backend is not None and self.step == 0
                and self.follower is None and self._route_fits()):
            self._start_route()
        return self._drain()

    def _route_fits(self) -> bool:
        """Return whether the route received starts at this terrain's start pose (or is empty)."""
        if self.route_segments is None or self.model is None:
            return False
        if self.route_epoch_ns is not None and self.route_epoch_ns != self.source.epoch_ns:
            return False  # planned for another walk
        if not self.route_segments:
            return True
        x, y, _, _ = self.route_segments[0]
        return abs(x - self.model.start.x) < 1e-6 and abs(y - self.model.start.y) < 1e-6

    def _start_route(self) -> None:
        """Put the robot on segment 0 of the route (turning if needed) and report the stance."""
        if not self.route_segments:
            self.finished = 'no route'
            self.log('error', 'no route to the goal line: the walk does not start')
            self._report(StepOutcome(
                step=0, stamp_ns=0, executed=False, reason='reset: no route', body_advance=0.0,
                predicted_advance=0.0, margin=self.backend.static_margin(),
                feet=tuple(self.backend.feet)))
            return
        route = Route(tuple(Segment(Pose2D(x, y, yaw), length)
                            for x, y, yaw, length in self.route_segments),
                      goal_x=self.model.goal_x)
        # The robot stands in the start stance since _build (no step executed yet): a second
        # reset would only unsettle a physics backend.
        self.follower = RouteFollower(self.backend, route)
        if not self.follower.begin():
            self.finished = self.follower.failure
            self.log('error', f'cannot start the route: {self.finished}')
        self.log('info', f'following a route of {len(route.segments)} segment(s), '
                         f'{len(route.turns)} turn(s)')
        self._report(StepOutcome(
            step=0, stamp_ns=0, executed=False, reason='reset: route segment 0',
            body_advance=0.0, predicted_advance=0.0, margin=self.backend.static_margin(),
            feet=tuple(self.backend.feet)))

    def _next_segment(self, outcome: StepOutcome) -> StepOutcome:
        """At a segment's end: turn, switch to the next segment; return the updated outcome."""
        follower = self.follower
        turns = len(follower.turns)
        ok = follower.advance()
        steps = sum(len(t[2]) for t in follower.turns[turns:])
        margins = [o.margin for t in follower.turns[turns:] for o in t[2] if o.executed]
        extras = {**outcome.extras, 'turn_steps': str(steps),
                  'turn_min_margin': repr(float(min(margins))) if margins else '',
                  **turn_landing_extras(follower.turns[turns:])}
        if not ok:
            self.finished = follower.failure
            self.log('error', f'route stopped: {follower.failure}')
            return replace(outcome, reached_goal=False, feet=tuple(self.backend.feet),
                           extras=extras)
        self.log('info', f'segment {follower.segment} of the route: turned in {steps} steps')
        goal, deadlock, more = self.backend.goal_and_deadlock()
        # The outcome now describes the stance after the turn: its margin is the smaller of
        # the step's (when physics measured one) and the turned stance's static margin.
        margin = self.backend.static_margin()
        if math.isfinite(outcome.margin):
            margin = min(margin, outcome.margin)
        return replace(outcome, reached_goal=goal, deadlock=deadlock, margin=margin,
                       feet=tuple(self.backend.feet), extras={**extras, **more})

    # -- the step loop ------------------------------------------------------------------------
    def decide(self, decision: GaitDecision) -> list[Publication]:
        """Execute ``decision`` if it answers the current stance; keep it if nothing is up."""
        if self.backend is None:
            # The normal order at start-up (the learner's latched decisions come first); the
            # latest is executed once the undercarriage is up, if it answers its stance.
            self.log('debug', 'kept a gait decision until the terrain is in')
            self.early = decision
        elif self.values['follow_route'] and self.follower is None and not self.finished:
            self.log('info', 'dropped a gait decision: waiting for the route')
        elif (decision.step, decision.stamp_ns) != (self.step, self.stamp_ns):
            # A decision still in flight when a new walk began is no surprise.
            earlier_walk = decision.stamp_ns < (self.source.epoch_ns or 0)
            # In a sensed walk the stance is announced again on the map of its sweep: a
            # decision made on the map before it is expected, not a fault.
            reannounced = self.truth is not None and decision.step == self.step
            self.log('info' if earlier_walk or reannounced else 'warning',
                     f'dropped a stale gait decision: it answers step {decision.step} '
                     f'(stamp {decision.stamp_ns}), the current stance is step {self.step} '
                     f'(stamp {self.stamp_ns})')
        elif self.map_behind():
            self.log('debug', f'held the gait decision for step {decision.step} until the map '
                              'includes the sweep of its stance')
            self.held = decision
        else:
            self._dispatch(decision)
        return self._drain()

    def _dispatch(self, decision: GaitDecision) -> None:
        """Execute a decision that answers the current stance (unless the walk has ended)."""
        if self.finished:
            self.log('info', f'ignored a gait decision: the walk has ended ({self.finished})')
            return
        if self.values['backend'] == 'trajectory':
            self._send_trajectory(decision)
            return
        self._execute(decision)

    def _execute(self, decision: GaitDecision, *, sent: bool = False) -> None:
        """Execute ``decision`` (its trajectory already ``sent`` or not) and report the stance."""
        trajectory = None if sent or not self.wants_trajectory() else \
            self._plan_trajectory(decision)
        outcome = self.backend.execute(decision).to_step_outcome()
        if outcome.executed and self.truth is not None:
            # A sensed walk judges a deadlock on the map of the new stance's sweep.
            self.waits = 0
            outcome = replace(outcome, deadlock=False)
        if outcome.executed and trajectory is not None:
            self._out.append(trajectory)
        if outcome.executed and self.follower is not None and self.follower.at_segment_end():
            outcome = self._next_segment(outcome)
        if outcome.executed:
            self.step += 1
            if outcome.reached_goal:
                self.finished = 'goal reached'
            elif outcome.deadlock:
                self.finished = 'deadlock'
            elif landing_stop(outcome.extras):
                # A measured foot inside the margin that could not be placed again: the
                # interlock refuses every step that would lift it; the walk ends here.
                self.finished = f'landing: {landing_stop(outcome.extras)}'
            elif self.step >= self.values['max_steps']:
                self.finished = f'step budget of {self.values["max_steps"]} used up'
            if self.finished:
                self.log('info', f'walk ended after {self.step} steps: {self.finished}')
        else:
            self.log('warning', f'decision for step {decision.step} refused: {outcome.reason}')
        self._report(outcome)

    # -- the trajectory backend ---------------------------------------------------------------
    def _plan_trajectory(self, decision: GaitDecision) -> JointTrajectoryPlan:
        """Return the joint trajectory of a decision from the current stance."""
        lift_height = self.values['lift_height']
        # The backend's model: on a route, the current segment's.
        plan = step_plan(self.backend.model, decision, feet=self.backend.feet,
                         body=self.backend.body_position, yaw=self.backend.body_rpy[2],
                         lift_height=None if lift_height < 0 else lift_height,
                         lift_fraction=self.values['lift_fraction'])
        return sample_joint_trajectory(self.backend.kinematics, plan,
                                       duration=self.values['step_duration'])

    def _now(self) -> float:
        """Return the clock in seconds."""
        return self.clock_ns() * 1e-9

    def _send_trajectory(self, decision: GaitDecision) -> None:
        """Check the decision, send its trajectory and wait for the controller's feedback."""
        if self.pending is not None:
            self.log('warning', f'dropped a gait decision for step {decision.step}: '
                                'the previous step is still being executed')
            return
        verdict = self.backend.check(decision)
        if not verdict.ok:
            self._report(self.backend.refused(decision, verdict).to_step_outcome())
            return
        trajectory = self._plan_trajectory(decision)
        self._out.append(trajectory)
        deadline = self._now() + self.values['feedback_timeout']
        self.pending = (decision, FeedbackWait(trajectory.positions[-1], trajectory.joint_names,
                                               deadline=deadline))

    def joint_states(self, joint_names: Sequence[str],
                     positions: Sequence[float]) -> list[Publication]:
        """Take the controller's joint states: the pending step is executed once they reach its end."""  # noqa: E501 (one-line summary; shortening would reword it)
        if self.pending is not None and self.values['backend'] == 'trajectory':
            decision, wait = self.pending
            if wait.reached(list(joint_names), list(positions)):
                self.pending = None
                self._execute(decision, sent=True)
        return self._drain()

    def check_feedback(self) -> list[Publication]:
        """Refuse the pending step if the controller's feedback did not come in time."""
        if self.pending is None or not self.pending[1].expired(self._now()):
            return []
        decision, wait = self.pending
        self.pending = None
        timeout = self.values['feedback_timeout']
        reason = (f'trajectory: the joint states did not reach the end of the step within '
                  f'{timeout:g} s (worst joint off by {wait.worst:.3f} rad)'
                  if wait.worst < float('inf') else
                  f'trajectory: no joint states on {names.JOINT_STATES_TOPIC} within '
                  f'{timeout:g} s')
        self.log('error', f'step {decision.step} not executed: {reason}')
        self._report(not_executed(decision, reason, self.backend))
        return self._drain()

    # -- stalls -------------------------------------------------------------------------------
    def waits_for(self) -> str:
        """Return what the walk waits for (a decision, the route), or '' when it does not."""
        if self.backend is None or self.finished or self.pending is not None:
            return ''
        if self.values['follow_route'] and self.follower is None:
            return (f'the route of walk epoch {(self.source.epoch_ns or 0) / 1e9:.3f} s on '
                    f'{names.ROUTE_TOPIC}')
        return (f'a gait decision that answers stance {self.step} (stamp {self.stamp_ns}) on '
                f'{names.GAIT_DECISION_TOPIC}')

    def check_stall(self) -> list[Publication]:
        """Warn when the walk has waited :data:`STALL_WARN_S`; end it after ``stall_timeout``."""
        what = self.waits_for()
        now = self.clock_ns()
        if not what or self.progress_ns is None:
            self.progress_ns, self.stall_warned = now, False
            return []
        waited = (now - self.progress_ns) / 1e9
        if waited > self.values['stall_timeout']:
            self.finished = f'stall: no progress for {waited:.0f} s, waiting for {what}'
            self.log('error', f'walk ended after {self.step} steps: {self.finished} '
                              '(/hexapod/reset_episode starts it again)')
            self._report(StepOutcome(
                step=self.step, stamp_ns=self.stamp_ns, executed=False, reason=self.finished,
                body_advance=0.0, predicted_advance=0.0, margin=self.backend.static_margin(),
                feet=tuple(self.backend.feet)))
        elif waited > STALL_WARN_S and not self.stall_warned:
            self.stall_warned = True
            self.log('warning', f'stance {self.step} has waited {waited:.1f} s for {what}; the '
                                f'walk ends after {self.values["stall_timeout"]:g} s')
        return self._drain()

    # -- reports ------------------------------------------------------------------------------
    def _report(self, outcome: StepOutcome, *, keep_stamp: bool = False) -> None:
        """Queue the outcome as it goes on the wire (naming the next stance), with its stance."""
        new_stance = outcome.executed or outcome.reason.startswith('reset')
        if new_stance and not keep_stamp:
            self.stamp_ns = max(self.clock_ns(), self.stamp_ns + 1)
        if new_stance:
            self.progress_ns, self.stall_warned = self.clock_ns(), False
        backend = self.backend
        pose = backend.body_pose
        reward = max(outcome.body_advance, 0.0) ** self.model.reward_exponent
        extras = {**outcome.extras, 'next_step': str(self.step),
                  'next_stamp_ns': str(self.stamp_ns),
                  'body_x': repr(pose.x), 'body_y': repr(pose.y), 'body_yaw': repr(pose.yaw),
                  'reward': repr(reward), 'walk_ended': self.finished,
                  'terrain_stamp_ns': str(self.source.stamp_ns),
                  'walk_epoch_ns': str(self.source.epoch_ns),
                  **(self.follower.extras() if self.follower is not None else {})}
        margin = outcome.margin
        if not math.isfinite(margin):
            # Physics reports -inf when fewer than three feet touch; the wire carries finite
            # numbers only: say it with the static margin of the feet (at most 0) and a note.
            margin = min(backend.static_margin(), 0.0)
            extras['margin_note'] = 'fewer than three feet in contact'
        answered = outcome.stamp_ns if not outcome.reason.startswith('reset') else self.stamp_ns
        self._out.append(StanceReport(
            outcome=replace(outcome, stamp_ns=answered, margin=margin, extras=extras),
            new_stance=new_stance, stamp_ns=self.stamp_ns, feet=tuple(backend.feet), pose=pose,
            body_position=backend.body_position,
            speed=outcome.body_advance / self.values['step_duration'],
            joint_names=tuple(backend.joint_names), joint_positions=tuple(backend.joint_positions),
            own_joints=self.values['backend'] != 'trajectory'))
        if new_stance and self.sensors is not None and (self.truth is None or outcome.executed):
            # A sensed walk sweeps after every executed step (a reset announces the same
            # ground again: its map comes from the sweeps already made).
            self._sweep(pose, self.stamp_ns)

    def _drain(self) -> list[Publication]:
        """Return what is queued for publication and empty the queue."""
        out, self._out = self._out, []
        return out

    def close(self) -> None:
        """Release the physics client."""
        if self.backend is not None:
            self.backend.close()
            self.backend = None
