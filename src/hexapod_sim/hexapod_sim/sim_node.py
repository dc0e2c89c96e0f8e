"""The sim node: owns the undercarriage (PyBullet or kinematic) and executes gait decisions.

A thin adapter over :mod:`hexapod_sim.backends`.  It builds the walking model from the
terrain topics, resets the robot at the start stance, and publishes each stance stamped
with the stance time: the step outcome (latched; its extras name the stance's step index,
stamp and body pose), the footholds, odometry and joint states; the URDF goes out once on
``/robot_description``.  It executes a decision only if the decision answers the current
stance (same step and stamp); the safety interlock refuses anything that would put a foot on
a forbidden cell or lose static stability, and nothing moves.  At the goal, at a deadlock or
when ``max_steps`` is used up it stops executing and says so.

Only a new walk epoch (LoadMap or ``/hexapod/reset_episode`` on the terrain node) puts the
robot back at the start.  A parameter change that needs a new backend, or a terrain update
that adds forbidden cells, rebuilds it in the current stance where the terrain allows
(:mod:`hexapod_sim.stance_keeper`); a change to an equal value does nothing; a restarted sim
resumes from the planner's latched leg state of the current walk.  The interlock keeps the
union of every forbidden cell it has seen during a walk.

Every executed step also goes out as the planned joint motion on
``/hexapod/joint_trajectory`` (:mod:`hexapod_sim.joint_trajectory`), and, where tf2_msgs is
installed, every stance as TF (``/tf``, ``/tf_static``; :mod:`hexapod_sim.frames`).  The
``trajectory`` backend is the bridge to a real undercarriage: it sends the trajectory first,
waits (up to ``feedback_timeout`` seconds) for ``/hexapod/joint_states`` from the
controller to reach its last point, and only then takes the step as executed; it publishes
no joint states of its own.

Routes (``follow_route``, issue 11): the node follows the route the planner latches on
``/hexapod/route``.  It executes no decision until the route is in; then it walks segment by
segment (:class:`~hexapod_sim.route_follow.RouteFollower`): when the body reaches a segment's
end it turns in place itself (turn steps through the interlock) and switches to the next
segment's walking model; every stance's outcome extras name the segment and its model
(``segment``, ``segment_x``, ``segment_y``, ``segment_yaw``, ``segment_stop``) so that the
planner and the learner switch their models with it.  An empty route means no route: the
walk does not start.
"""

from __future__ import annotations

from dataclasses import fields, replace
import math
from pathlib import Path
from typing import Any, Sequence

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray
from nav_msgs.msg import Odometry, Path as PathMsg
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory

from hexapod_msgs_py import names
from hexapod_msgs_py.conversions import (footholds_to_msg, gait_decision_from_msg, header_to_msg,
                                         leg_state_from_msg, odometry_to_msg, route_from_msg,
                                         step_outcome_to_msg, yaw_to_quaternion)
from hexapod_msgs_py.conversions.trajectory import joint_trajectory_to_msg
from hexapod_msgs_py.conversions.transforms import tf_messages_available, transforms_to_msg
from hexapod_msgs_py.domain import GaitDecision, LegState, StepOutcome
from hexapod_msgs_py.node_tools import declare_params, Param, param_values, run_node
from hexapod_msgs_py.qos import publisher_qos, qos_for_topic
from hexapod_msgs_py.validation import check_stamp_not_ahead
from hexapod_planner.geometry import load_geometry
from hexapod_planner.model import WalkingModel
from hexapod_planner.route import Route, Segment
from hexapod_terrain.grid import Pose2D, Terrain
from hexapod_terrain.messages import TerrainAssembler
from .backends import Backend, make_backend
from .config import SimConfig
from .frames import body_transform, stance_transforms, UrdfTree
from .joint_trajectory import FeedbackWait, JointTrajectoryPlan, sample_joint_trajectory, step_plan
from .outcome import SimOutcome
from .route_follow import RouteFollower
from .stance_keeper import changed_values, choose_stance, needs_rebuild
from .urdf import urdf_string

#: Limits of the sim parameters that have them (the rest take any value of their type).
_SIM_LIMITS: dict[str, dict[str, Any]] = {
    'backend': {'choices': ('pybullet', 'kinematic', 'trajectory')},
    'step_duration': {'minimum': 0.05, 'maximum': 30.0},
    'settle_duration': {'minimum': 0.0, 'maximum': 10.0},
    'lift_height': {'minimum': -1.0, 'maximum': 0.5},
    'lift_fraction': {'minimum': 0.01, 'maximum': 0.49},
    'time_step': {'minimum': 1e-4, 'maximum': 0.05},
    'control_every': {'minimum': 1, 'maximum': 1000},
    'sense_every': {'minimum': 1, 'maximum': 1000},
    'position_gain': {'minimum': 0.0, 'maximum': 10.0},
    'friction': {'minimum': 0.0, 'maximum': 10.0},
    'hole_depth': {'minimum': 0.0, 'maximum': 2.0},
    'obstacle_height': {'minimum': 0.0, 'maximum': 2.0},
    # A stance foot that may move more than this is no stance foot (10 cm at most).
    'stance_tolerance': {'minimum': 0.0, 'maximum': 0.1},
}
#: How long a starting sim waits for the planner's latched leg state (a restart resumes it).
RESUME_GRACE_S = 1.0
#: Every SimConfig field is a parameter (see config/hexapod_sim.yaml for each one's meaning).
SIM_KEYS = tuple(f.name for f in fields(SimConfig))
PARAMS = (
    *(Param(name, getattr(SimConfig(), name), f'undercarriage setting {name} '
            '(see config/hexapod_sim.yaml)', **_SIM_LIMITS.get(name, {})) for name in SIM_KEYS),
    Param('max_steps', 200, 'steps executed before the node stops executing', minimum=1,
          maximum=1_000_000),
    Param('geometry_file', '', "robot geometry YAML; '' uses the defaults"),
    Param('frames_dir', '', "write camera frames (PNG) here during a PyBullet walk; '' = none"),
    Param('frame_interval', 0.5, 'simulated seconds between camera frames', minimum=0.02,
          maximum=60.0),
    Param('feedback_timeout', 5.0, 'trajectory backend: seconds to wait for the joint states '
          'to reach the end of a step', minimum=0.1, maximum=600.0),
    Param('follow_route', False, 'walk the route latched on /hexapod/route, turning between '
          'its segments (false: one straight line from the start pose)'),
)


class SimNode(Node):
    """Executes decisions that answer its current stance and publishes what happened."""

    def __init__(self, **kwargs: Any) -> None:
        """Declare parameters and wire the topics; the robot appears once the terrain is in."""
        super().__init__('sim_node', **kwargs)
        declare_params(self, PARAMS, self._on_params)
        self.values = param_values(self, PARAMS)
        self.assembler = TerrainAssembler(union=True)
        self.model: WalkingModel | None = None
        self.backend: Backend | None = None
        self.step = 0
        self.stamp_ns = 0
        self.finished = ''
        self.frames = 0
        #: The planner's latest leg state (a restarted sim resumes from it).
        self.heard: LegState | None = None
        #: The latest decision that came before the undercarriage was up.
        self.early: GaitDecision | None = None
        self._grace: Any = None
        self.route_segments: list[tuple[float, float, float, float]] | None = None
        self.follower: RouteFollower | None = None
        self.assembler.subscribe(self, self._on_terrain)
        self.create_subscription(PathMsg, names.ROUTE_TOPIC, self._on_route,
                                 qos_for_topic(names.ROUTE_TOPIC))
        self.create_subscription(DiagnosticArray, names.GAIT_DECISION_TOPIC, self._on_decision,
                                 qos_for_topic(names.GAIT_DECISION_TOPIC))
        self.create_subscription(DiagnosticArray, names.LEG_STATE_TOPIC, self._on_leg_state,
                                 qos_for_topic(names.LEG_STATE_TOPIC))
        self.outcome_pub = self.create_publisher(DiagnosticArray, names.STEP_OUTCOME_TOPIC,
                                                 qos_for_topic(names.STEP_OUTCOME_TOPIC))
        self.footholds_pub = self.create_publisher(PoseArray, names.FOOTHOLDS_TOPIC,
                                                   publisher_qos(names.FOOTHOLDS_TOPIC))
        self.odom_pub = self.create_publisher(Odometry, names.ODOM_TOPIC,
                                              qos_for_topic(names.ODOM_TOPIC))
        self.joints_pub = self.create_publisher(JointState, names.JOINT_STATES_TOPIC,
                                                qos_for_topic(names.JOINT_STATES_TOPIC))
        self.description_pub = self.create_publisher(String, names.ROBOT_DESCRIPTION_TOPIC,
                                                     qos_for_topic(names.ROBOT_DESCRIPTION_TOPIC))
        self.trajectory_pub = self.create_publisher(JointTrajectory, names.JOINT_TRAJECTORY_TOPIC,
                                                    qos_for_topic(names.JOINT_TRAJECTORY_TOPIC))
        self.tf_pub = self.tf_static_pub = None
        if tf_messages_available():
            from tf2_msgs.msg import TFMessage
            self.tf_pub = self.create_publisher(TFMessage, names.TF_TOPIC,
                                                qos_for_topic(names.TF_TOPIC))
            self.tf_static_pub = self.create_publisher(TFMessage, names.TF_STATIC_TOPIC,
                                                       qos_for_topic(names.TF_STATIC_TOPIC))
        # The trajectory backend's feedback from the controller.
        self.pending: tuple[GaitDecision, FeedbackWait] | None = None
        self.create_subscription(JointState, names.JOINT_STATES_TOPIC, self._on_joint_states,
                                 qos_for_topic(names.JOINT_STATES_TOPIC))
        self.create_timer(0.05, self._check_feedback)
        self._publish_description()

    def _publish_description(self) -> None:
        """Publish the URDF (latched) and, with tf2_msgs, the static transforms."""
        text = urdf_string(load_geometry(self.values['geometry_file']))
        self.tree = UrdfTree.parse(text)
        self.description_pub.publish(String(data=text))
        if self.tf_static_pub is not None:
            self.tf_static_pub.publish(transforms_to_msg(
                self.tree.static_transforms(), stamp_ns=self.get_clock().now().nanoseconds))

    # -- set-up -------------------------------------------------------------------------------
    def _on_params(self, changes: dict[str, Any]) -> str:
        values = {**self.values, **changes}
        try:
            load_geometry(values['geometry_file'])
        except ValueError as error:
            return str(error)
        try:
            SimConfig(**self._config_values(values))
        except ValueError as error:
            return str(error)
        changed = changed_values(self.values, changes)
        self.values = values
        if changed and needs_rebuild(changed) and self.backend is not None:
            self._build(keep=True, why=f'parameters {", ".join(sorted(changed))} changed')
        return ''

    def _on_terrain(self, terrain: Terrain) -> None:
        if self.backend is not None and not self.assembler.new_walk:
            self._build(keep=True, why='the terrain gained forbidden cells', new_terrain=True)
        elif self.backend is None and self._grace is None \
                and self.count_publishers(names.LEG_STATE_TOPIC) > 0:
            # A planner is up: if this sim was restarted mid-walk, its latched leg state
            # is on the way; wait a moment for it, then resume or start.
            self._grace = self.create_timer(RESUME_GRACE_S, self._end_grace)
        elif self._grace is None:
            self._build(keep=False, why='')

    def _end_grace(self) -> None:
        if self._grace is not None:
            self.destroy_timer(self._grace)
            self._grace = None
            self._build(keep=False, why='')

    def _on_leg_state(self, msg: DiagnosticArray) -> None:
        try:
            state = leg_state_from_msg(msg)
            check_stamp_not_ahead(state.stamp_ns, self.get_clock().now().nanoseconds,
                                  'leg state header.stamp')
        except ValueError as error:
            self.get_logger().error(f'dropped a malformed leg state: {error}')
            return
        # The replayed history arrives oldest first: the grace period takes the newest.
        if self.heard is None or state.stamp_ns > self.heard.stamp_ns:
            self.heard = state

    @staticmethod
    def _config_values(values: dict[str, Any]) -> dict[str, Any]:
        config = {name: values[name] for name in SIM_KEYS}
        if config['backend'] == 'trajectory':
            config['backend'] = 'kinematic'  # its bookkeeping: the stance the controller reached
        return config

    def _config(self) -> SimConfig:
        return SimConfig(**self._config_values(self.values))

    @property
    def _backend_name(self) -> str:
        return self._config().backend

    def _build(self, *, keep: bool, why: str, new_terrain: bool = False) -> None:
        """(Re)create the model and backend; keep the stance (``keep``) or resume or start."""
        old = self.backend
        was = (old.body_position, old.feet) if keep and old is not None else None
        if old is not None:
            old.close()
            self.backend = None
        geometry = load_geometry(self.values['geometry_file'])
        self.model = WalkingModel(self.assembler.terrain, geometry)
        options = self._config().backend_options()
        self.pending = None
        if self.values['backend'] == 'pybullet' and self.values['frames_dir']:
            options.update(on_frame=self._frame_writer(),
                           frame_interval=self.values['frame_interval'])
        kept = choose_stance(self.model, was=was, first_build=old is None, heard=self.heard,
                             epoch_ns=self.assembler.epoch_ns,
                             follow_route=self.values['follow_route'])
        try:
            self.backend = make_backend(self._backend_name, self.model, **options)
            self.backend.interlock.stance_tolerance = self.values['stance_tolerance']
            self.backend.reset(kept.state)
        except Exception as error:  # noqa: BLE001 - report, keep the node alive for a new terrain
            self.get_logger().error(f'cannot set the robot up on this terrain: {error}')
            self.backend = None
            return
        self.get_logger().info(f'{self.values["backend"]} undercarriage ready on terrain '
                               f'{self.model.terrain.name!r}')
        margin = self.model.margin(kept.state or self.model.initial_state())
        if kept.state is not None and was is not None:
            self.get_logger().info(f'{why}: rebuilt in the current stance {self.step}')
            if new_terrain:  # the planner and learner must see the stance on the new terrain
                self._announce(f'reset: stance {self.step} kept on the updated terrain', margin)
        elif kept.state is not None:
            self.step, self.stamp_ns = self.heard.step, self.heard.stamp_ns
            self.get_logger().info(f'resumed the walk at stance {self.step}')
            self._announce(f'reset: resumed stance {self.step}', margin, keep_stamp=True)
        else:
            if was is not None:
                self.get_logger().warning(f'{why}; the current stance cannot be kept '
                                          f'({kept.reason}): the walk starts again')
            self.step, self.finished = 0, ''
            self.follower = None
            if self.values['follow_route']:
                # The stance goes out once the route of this terrain is in (see _on_route).
                self.early = None
                if self._route_fits():
                    self._start_route()
                else:
                    self.get_logger().info('waiting for the route on /hexapod/route')
                return
            self._announce('reset: initial stance', margin)
        early, self.early = self.early, None
        if early is not None and (early.step, early.stamp_ns) == (self.step, self.stamp_ns):
            self._dispatch(early)

    def _announce(self, reason: str, margin: float, *, keep_stamp: bool = False) -> None:
        """Publish the stance the robot stands in, answering no decision."""
        self._publish_stance(StepOutcome(
            step=self.step, stamp_ns=0, executed=False, reason=reason, body_advance=0.0,
            predicted_advance=0.0, margin=margin, feet=tuple(self.backend.feet)),
            keep_stamp=keep_stamp)

    # -- the route ----------------------------------------------------------------------------
    def _on_route(self, msg: PathMsg) -> None:
        try:
            self.route_segments = route_from_msg(msg)
        except ValueError as error:
            self.get_logger().error(f'dropped a malformed route: {error}')
            return
        if (self.values['follow_route'] and self.backend is not None and self.step == 0
                and self.follower is None and self._route_fits()):
            self._start_route()

    def _route_fits(self) -> bool:
        """Return whether the route received starts at this terrain's start pose (or is empty)."""
        if self.route_segments is None or self.model is None:
            return False
        if not self.route_segments:
            return True
        x, y, _, _ = self.route_segments[0]
        return abs(x - self.model.start.x) < 1e-6 and abs(y - self.model.start.y) < 1e-6

    def _start_route(self) -> None:
        """Put the robot on segment 0 of the route (turning if needed) and publish the stance."""
        if not self.route_segments:
            self.finished = 'no route'
            self.get_logger().error('no route to the goal line: the walk does not start')
            self._publish_stance(StepOutcome(
                step=0, stamp_ns=0, executed=False, reason='reset: no route', body_advance=0.0,
                predicted_advance=0.0, margin=self.backend._static_margin(),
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
            self.get_logger().error(f'cannot start the route: {self.finished}')
        self.get_logger().info(f'following a route of {len(route.segments)} segment(s), '
                               f'{len(route.turns)} turn(s)')
        self._publish_stance(StepOutcome(
            step=0, stamp_ns=0, executed=False, reason='reset: route segment 0',
            body_advance=0.0, predicted_advance=0.0, margin=self.backend._static_margin(),
            feet=tuple(self.backend.feet)))

    def _next_segment(self, outcome: StepOutcome) -> StepOutcome:
        """At a segment's end: turn, switch to the next segment; return the updated outcome."""
        follower = self.follower
        turns = len(follower.turns)
        ok = follower.advance()
        steps = sum(len(t[2]) for t in follower.turns[turns:])
        margins = [o.margin for t in follower.turns[turns:] for o in t[2] if o.executed]
        extras = {**outcome.extras, 'turn_steps': str(steps),
                  'turn_min_margin': repr(float(min(margins))) if margins else ''}
        if not ok:
            self.finished = follower.failure
            self.get_logger().error(f'route stopped: {follower.failure}')
            return replace(outcome, reached_goal=False, feet=tuple(self.backend.feet),
                           extras=extras)
        self.get_logger().info(f'segment {follower.segment} of the route: turned in {steps} '
                               'steps')
        goal, deadlock, more = self.backend._goal_and_deadlock()
        # The outcome now describes the stance after the turn: its margin is the smaller of
        # the step's (when physics measured one) and the turned stance's static margin.
        margin = self.backend._static_margin()
        if math.isfinite(outcome.margin):
            margin = min(margin, outcome.margin)
        return replace(outcome, reached_goal=goal, deadlock=deadlock, margin=margin,
                       feet=tuple(self.backend.feet), extras={**extras, **more})

    def _frame_writer(self) -> Any:
        from .camera import Camera, save_png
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

    # -- the step loop ------------------------------------------------------------------------
    def _on_decision(self, msg: DiagnosticArray) -> None:
        try:
            decision = gait_decision_from_msg(msg)
        except ValueError as error:
            self.get_logger().error(f'dropped a malformed gait decision: {error}')
            return
        if self.backend is None:
            # The normal order at start-up (the learner's latched decisions come first); the
            # latest is executed once the undercarriage is up, if it answers its stance.
            self.get_logger().debug('kept a gait decision until the terrain is in')
            self.early = decision
            return
        if self.values['follow_route'] and self.follower is None and not self.finished:
            self.get_logger().info('dropped a gait decision: waiting for the route')
            return
        if (decision.step, decision.stamp_ns) != (self.step, self.stamp_ns):
            # A decision still in flight when a new walk began is no surprise.
            earlier_walk = decision.stamp_ns < (self.assembler.epoch_ns or 0)
            (self.get_logger().info if earlier_walk else self.get_logger().warning)(
                f'dropped a stale gait decision: it answers step {decision.step} '
                f'(stamp {decision.stamp_ns}), the current stance is step {self.step} '
                f'(stamp {self.stamp_ns})')
            return
        self._dispatch(decision)

    def _dispatch(self, decision: GaitDecision) -> None:
        """Execute a decision that answers the current stance (unless the walk has ended)."""
        if self.finished:
            self.get_logger().info(f'ignored a gait decision: '
                                   f'the walk has ended ({self.finished})')
            return
        if self.values['backend'] == 'trajectory':
            self._send_trajectory(decision)
            return
        self._execute(decision)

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

    def _publish_trajectory(self, trajectory: JointTrajectoryPlan) -> None:
        self.trajectory_pub.publish(joint_trajectory_to_msg(
            trajectory.joint_names, trajectory.times, trajectory.positions,
            trajectory.velocities))

    def _send_trajectory(self, decision: GaitDecision) -> None:
        """Check the decision, send its trajectory and wait for the controller's feedback."""
        if self.pending is not None:
            self.get_logger().warning(f'dropped a gait decision for step {decision.step}: '
                                      'the previous step is still being executed')
            return
        verdict = self.backend.check(decision)
        if not verdict.ok:
            self._publish_stance(self.backend._refused(decision, verdict).to_step_outcome())
            return
        trajectory = self._plan_trajectory(decision)
        self._publish_trajectory(trajectory)
        deadline = self._now() + self.values['feedback_timeout']
        self.pending = (decision, FeedbackWait(trajectory.positions[-1], trajectory.joint_names,
                                               deadline=deadline))

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_joint_states(self, msg: JointState) -> None:
        if self.pending is None or self.values['backend'] != 'trajectory':
            return
        decision, wait = self.pending
        if wait.reached(list(msg.name), list(msg.position)):
            self.pending = None
            self._execute(decision, published=True)

    def _check_feedback(self) -> None:
        if self.pending is None or not self.pending[1].expired(self._now()):
            return
        decision, wait = self.pending
        self.pending = None
        reason = (f'trajectory: the joint states did not reach the end of the step within '
                  f'{self.values["feedback_timeout"]:g} s (worst joint off by {wait.worst:.3f} '
                  f'rad)' if wait.worst < float('inf') else
                  f'trajectory: no joint states on {names.JOINT_STATES_TOPIC} within '
                  f'{self.values["feedback_timeout"]:g} s')
        self.get_logger().error(f'step {decision.step} not executed: {reason}')
        self._publish_stance(_not_executed(decision, reason, self.backend))

    # -- execution ----------------------------------------------------------------------------
    def _execute(self, decision: GaitDecision, *, published: bool = False) -> None:
        trajectory = None if published else self._plan_trajectory(decision)
        outcome = self.backend.execute(decision).to_step_outcome()
        if outcome.executed and trajectory is not None:
            self._publish_trajectory(trajectory)
        if outcome.executed and self.follower is not None and self.follower.at_segment_end():
            outcome = self._next_segment(outcome)
        if outcome.executed:
            self.step += 1
            if outcome.reached_goal:
                self.finished = 'goal reached'
            elif outcome.deadlock:
                self.finished = 'deadlock'
            elif self.step >= self.values['max_steps']:
                self.finished = f'step budget of {self.values["max_steps"]} used up'
            if self.finished:
                self.get_logger().info(f'walk ended after {self.step} steps: {self.finished}')
        else:
            self.get_logger().warning(f'decision for step {decision.step} refused: '
                                      f'{outcome.reason}')
        self._publish_stance(outcome)

    def _publish_stance(self, outcome: StepOutcome, *, keep_stamp: bool = False) -> None:
        """Publish the outcome (naming the new stance), then the stance's footholds, odom, joints."""  # noqa: E501 (one-line summary; shortening would reword it)
        executed_or_reset = outcome.executed or outcome.reason.startswith('reset')
        if executed_or_reset and not keep_stamp:
            self.stamp_ns = max(self.get_clock().now().nanoseconds, self.stamp_ns + 1)
        pose = self.backend.body_pose
        reward = max(outcome.body_advance, 0.0) ** self.model.reward_exponent
        extras = {**outcome.extras, 'next_step': str(self.step),
                  'next_stamp_ns': str(self.stamp_ns),
                  'body_x': repr(pose.x), 'body_y': repr(pose.y), 'body_yaw': repr(pose.yaw),
                  'reward': repr(reward), 'walk_ended': self.finished,
                  'terrain_stamp_ns': str(self.assembler.stamp_ns),
                  'walk_epoch_ns': str(self.assembler.epoch_ns),
                  **(self.follower.extras() if self.follower is not None else {})}
        margin = outcome.margin
        if not math.isfinite(margin):
            # No support polygon (fewer than three feet in contact): the wire carries finite
            # numbers only, so say it with the most negative margin the robot can have.
            margin = -self.model.geometry.workspace_length
            extras['margin_note'] = 'fewer than three feet in contact'
        answered = outcome.stamp_ns if not outcome.reason.startswith('reset') else self.stamp_ns
        # Physics reports -inf when fewer than three feet touch: say so with the static margin
        # of the feet (a finite number the wire accepts), never crash on it.
        margin = outcome.margin if math.isfinite(outcome.margin) else min(
            self.backend._static_margin(), 0.0)
        self.outcome_pub.publish(step_outcome_to_msg(StepOutcome(
            step=outcome.step, stamp_ns=answered, executed=outcome.executed, reason=outcome.reason,
            body_advance=outcome.body_advance, predicted_advance=outcome.predicted_advance,
            margin=margin, feet=outcome.feet, forbidden_contact=outcome.forbidden_contact,
            reached_goal=outcome.reached_goal, deadlock=outcome.deadlock, extras=extras)))
        if not executed_or_reset:
            return
        self.footholds_pub.publish(footholds_to_msg(tuple(self.backend.feet),
                                                    stamp_ns=self.stamp_ns))
        self.odom_pub.publish(odometry_to_msg(pose.x, pose.y, pose.yaw,
                                              outcome.body_advance / self.values['step_duration'],
                                              self.stamp_ns, z=self.backend.body_position[2]))
        names_, positions = list(self.backend.joint_names), list(self.backend.joint_positions)
        if self.values['backend'] != 'trajectory':  # there the controller reports the joints
            joints = JointState(header=header_to_msg(self.stamp_ns, names.BASE_FRAME))
            joints.name, joints.position = names_, [float(a) for a in positions]
            self.joints_pub.publish(joints)
        if self.tf_pub is not None:
            x, y, z = self.backend.body_position
            q = yaw_to_quaternion(pose.yaw)  # the odometry's orientation
            body = body_transform(x, y, z, (q.x, q.y, q.z, q.w))
            self.tf_pub.publish(transforms_to_msg(
                stance_transforms(self.tree, body, names_, positions), stamp_ns=self.stamp_ns))

    def close(self) -> None:
        """Release the physics client."""
        if self.backend is not None:
            self.backend.close()
            self.backend = None


def _not_executed(decision: GaitDecision, reason: str, backend: Backend) -> StepOutcome:
    """Return the outcome of a step the undercarriage did not confirm: nothing moved."""
    x, y, _ = backend.body_position
    return SimOutcome(
        step=decision.step, stamp_ns=decision.stamp_ns, executed=False, reason=reason,
        body_advance=0.0, predicted_advance=float(decision.body_advance),
        margin=backend._static_margin(), predicted_margin=float(decision.margin),
        feet=backend.feet, body_position=backend.body_position, body_rpy=backend.body_rpy,
        body_displacement=(0.0, 0.0, 0.0), touched_cells=tuple(() for _ in range(6)),
        sim_time=0.0, wall_time=0.0, backend='trajectory').to_step_outcome()


def main(args: Sequence[str] | None = None) -> int:
    """Run the sim node (``ros2 run hexapod_sim sim_node``)."""
    return run_node(SimNode, args, name='sim_node', description=__doc__, params=PARAMS)


if __name__ == '__main__':
    raise SystemExit(main())
