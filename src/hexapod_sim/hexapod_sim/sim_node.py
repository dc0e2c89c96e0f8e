"""The sim node: owns the undercarriage (PyBullet or kinematic) and executes gait decisions.

A thin adapter over :mod:`hexapod_sim.execution.step_loop` (the undercarriage itself is
:mod:`hexapod_sim.execution.backends`).  It builds the walking model from the terrain
topics, resets the robot at the start stance, and publishes each stance stamped with the
stance time: the step outcome (latched; its extras name the stance's step index, stamp and
body pose), the footholds, odometry and joint states; the URDF goes out once on
``/robot_description``.  It executes a decision only if the decision answers the current
stance (same step and stamp); the safety interlock refuses anything that would put a foot on
a forbidden cell or lose static stability, and nothing moves.  At the goal, at a deadlock or
when ``max_steps`` is used up it stops executing and says so.

Only a new walk epoch (LoadMap or ``/hexapod/reset_episode`` on the terrain node) puts the
robot back at the start.  A parameter change that needs a new backend, or a terrain update
that adds forbidden cells, rebuilds it in the current stance where the terrain allows
(:mod:`hexapod_sim.execution.stance_keeper`); a change to an equal value does nothing; a
restarted sim resumes from the planner's latched leg state of the current walk.  The
interlock keeps the union of every forbidden cell it has seen during a walk, and remembers
every hazard of the walk whatever later maps say (:mod:`hexapod_sim.execution.hazard_memory`).
A walk that waits more than a few seconds (for a decision, for its route) says so as a WARN
naming what it waits for, and ends after ``stall_timeout`` seconds with end_reason
``stall: ...`` (the launcher then exits 1).

Every executed step also goes out as the planned joint motion on
``/hexapod/joint_trajectory`` (:mod:`hexapod_sim.execution.joint_trajectory`), and, where
tf2_msgs is installed, every stance as TF (``/tf``, ``/tf_static``;
:mod:`hexapod_sim.physics.frames`).  The ``trajectory`` backend is the bridge to a real
undercarriage: it sends the trajectory first, waits (up to ``feedback_timeout`` seconds) for
``/hexapod/joint_states`` from the controller to reach its last point, and only then takes
the step as executed; it publishes no joint states of its own.

Routes (``follow_route``, issue 11): the node follows the route the planner latches on
``/hexapod/route``, and only a route stamped with the current walk epoch (the planner stamps
it with the epoch it was planned for).  It executes no decision until that route is in;
then it walks segment by segment
(:class:`~hexapod_sim.execution.route_follow.RouteFollower`): when the body reaches a
segment's end it turns in place itself (turn steps through the interlock) and switches to
the next segment's walking model; every stance's outcome extras name the segment and its
model (``segment``, ``segment_x``, ``segment_y``, ``segment_yaw``, ``segment_stop``) so that
the planner and the learner switch their models with it.  An empty route means no route: the
walk does not start.
"""

from __future__ import annotations

from typing import Any, Sequence

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PolygonStamped, PoseArray
from nav_msgs.msg import Odometry, Path as PathMsg
from rclpy.node import Node
from sensor_msgs.msg import JointState, PointCloud2
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory

from hexapod_msgs_py import names
from hexapod_msgs_py.conversions import (footholds_to_msg, gait_decision_from_msg, header_to_msg,
                                         leg_state_from_msg, odometry_to_msg, route_from_msg,
                                         stamp_from_msg, step_outcome_to_msg,
                                         yaw_to_quaternion)
from hexapod_msgs_py.conversions.sensing import (depth_to_msg, detections_to_msg,
                                                 footprint_to_msg as scan_footprint_to_msg)
from hexapod_msgs_py.conversions.trajectory import joint_trajectory_to_msg
from hexapod_msgs_py.conversions.transforms import tf_messages_available, transforms_to_msg
from hexapod_msgs_py.node_tools import declare_params, log_at, param_values, run_node
from hexapod_msgs_py.qos import publisher_qos, qos_for_topic
from hexapod_msgs_py.validation import check_stamp_not_ahead
from hexapod_planner import jit
from hexapod_planner.geometry import load_geometry
from hexapod_terrain.grid import Terrain
from hexapod_terrain.map_mode import is_sensed
from hexapod_terrain.messages import TerrainAssembler
from .execution.sensors import SensorReport
from .execution.step_loop import Publication, StanceReport, StepLoop
from .node_params import PARAMS
from .physics.frames import body_transform, stance_transforms, UrdfTree
from .physics.urdf import urdf_string

#: How long a starting sim waits for the planner's latched leg state (a restart resumes it).
RESUME_GRACE_S = 1.0


class SimNode(Node):
    """Wires the sim's topics and parameters to its step loop (:class:`StepLoop`)."""

    def __init__(self, **kwargs: Any) -> None:
        """Declare parameters and wire the topics; the robot appears once the terrain is in."""
        super().__init__('sim_node', **kwargs)
        declare_params(self, PARAMS, self._on_params)
        values = param_values(self, PARAMS)
        sensed = is_sensed(values)
        self.assembler = TerrainAssembler(union=True, sensed=sensed)
        #: map:=sensed: the truth, which only this node reads (its sensors' field).
        self.truth = TerrainAssembler(truth=True) if sensed else None
        self.loop = StepLoop(values, self.assembler, clock_ns=self._now_ns, log=self._log,
                             truth=self.truth)
        self._grace: Any = None
        self.assembler.subscribe(self, self._on_terrain)
        if self.truth is not None:
            self.truth.subscribe(self, lambda _: self._publish(self.loop.on_truth()))
        self.create_subscription(PathMsg, names.ROUTE_TOPIC, self._on_route,
                                 qos_for_topic(names.ROUTE_TOPIC))
        self.create_subscription(DiagnosticArray, names.GAIT_DECISION_TOPIC, self._on_decision,
                                 qos_for_topic(names.GAIT_DECISION_TOPIC))
        self.create_subscription(DiagnosticArray, names.LEG_STATE_TOPIC, self._on_leg_state,
                                 qos_for_topic(names.LEG_STATE_TOPIC))
        self.outcome_pub = self.create_publisher(DiagnosticArray, names.STEP_OUTCOME_TOPIC,
                                                 publisher_qos(names.STEP_OUTCOME_TOPIC))
        self.footholds_pub = self.create_publisher(PoseArray, names.FOOTHOLDS_TOPIC,
                                                   publisher_qos(names.FOOTHOLDS_TOPIC))
        self.odom_pub = self.create_publisher(Odometry, names.ODOM_TOPIC,
                                              qos_for_topic(names.ODOM_TOPIC))
        self.joints_pub = self.create_publisher(JointState, names.JOINT_STATES_TOPIC,
                                                qos_for_topic(names.JOINT_STATES_TOPIC))
        self.detections_pub = self.create_publisher(PointCloud2, names.DETECTIONS_TOPIC,
                                                    qos_for_topic(names.DETECTIONS_TOPIC))
        self.scan_footprint_pub = self.create_publisher(
            PolygonStamped, names.SCAN_FOOTPRINT_TOPIC, qos_for_topic(names.SCAN_FOOTPRINT_TOPIC))
        self.depth_pub = self.create_publisher(PointCloud2, names.DEPTH_POINTS_TOPIC,
                                               qos_for_topic(names.DEPTH_POINTS_TOPIC))
        self.description_pub = self.create_publisher(String, names.ROBOT_DESCRIPTION_TOPIC,
                                                     qos_for_topic(names.ROBOT_DESCRIPTION_TOPIC))
        self.trajectory_pub = self.create_publisher(JointTrajectory, names.JOINT_TRAJECTORY_TOPIC,
                                                    qos_for_topic(names.JOINT_TRAJECTORY_TOPIC))
        # A joint trajectory is sampled only for a listener (about a third of a step's time).
        self.loop.wants_trajectory = lambda: self.trajectory_pub.get_subscription_count() > 0
        self.tf_pub = self.tf_static_pub = None
        if tf_messages_available():
            from tf2_msgs.msg import TFMessage
            self.tf_pub = self.create_publisher(TFMessage, names.TF_TOPIC,
                                                qos_for_topic(names.TF_TOPIC))
            self.tf_static_pub = self.create_publisher(TFMessage, names.TF_STATIC_TOPIC,
                                                       qos_for_topic(names.TF_STATIC_TOPIC))
        # The trajectory backend's feedback from the controller.
        self.create_subscription(JointState, names.JOINT_STATES_TOPIC, self._on_joint_states,
                                 qos_for_topic(names.JOINT_STATES_TOPIC))
        self.create_timer(0.05, self._check_feedback)
        self._publish_description()

    def _publish_description(self) -> None:
        """Publish the URDF (latched) and, with tf2_msgs, the static transforms."""
        text = urdf_string(load_geometry(self.loop.values['geometry_file']))
        self.tree = UrdfTree.parse(text)
        self.description_pub.publish(String(data=text))
        if self.tf_static_pub is not None:
            self.tf_static_pub.publish(transforms_to_msg(
                self.tree.static_transforms(), stamp_ns=self._now_ns()))

    def _now_ns(self) -> int:
        return self.get_clock().now().nanoseconds

    def _log(self, level: str, text: str) -> None:
        log_at(self.get_logger(), level, text)

    # -- callbacks: translate, call the loop, publish -----------------------------------------
    def _on_params(self, changes: dict[str, Any]) -> str:
        reason = self.loop.check_params(changes)
        if not reason:
            self._publish(self.loop.set_params(changes))
        return reason

    def _on_terrain(self, terrain: Terrain) -> None:
        # A planner that is up latches the leg state a restarted sim resumes from.
        planner_up = self.count_publishers(names.LEG_STATE_TOPIC) > 0
        self._publish(self.loop.on_terrain(planner_up=planner_up))
        if self.loop.awaiting_resume and self._grace is None:
            self._grace = self.create_timer(RESUME_GRACE_S, self._end_grace)

    def _end_grace(self) -> None:
        if self._grace is not None:
            self.destroy_timer(self._grace)
            self._grace = None
            self._publish(self.loop.end_resume_wait())

    def _on_leg_state(self, msg: DiagnosticArray) -> None:
        try:
            state = leg_state_from_msg(msg)
            check_stamp_not_ahead(state.stamp_ns, self._now_ns(), 'leg state header.stamp')
        except ValueError as error:
            self.get_logger().error(f'dropped a malformed leg state: {error}')
            return
        now_ns = self._now_ns()
        if not self.loop.hear(state, now_ns):
            self.get_logger().info(f'dropped leg state {state.step}: stamped '
                                   f'{(state.stamp_ns - now_ns) / 1e9:.3f} s ahead of the clock, '
                                   'so not made from a stance of this simulator')

    def _on_route(self, msg: PathMsg) -> None:
        try:
            segments = route_from_msg(msg)
        except ValueError as error:
            self.get_logger().error(f'dropped a malformed route: {error}')
            return
        self._publish(self.loop.set_route(segments, epoch_ns=stamp_from_msg(msg.header.stamp)))

    def _on_decision(self, msg: DiagnosticArray) -> None:
        try:
            decision = gait_decision_from_msg(msg)
        except ValueError as error:
            self.get_logger().error(f'dropped a malformed gait decision: {error}')
            return
        self._publish(self.loop.decide(decision))

    def _on_joint_states(self, msg: JointState) -> None:
        self._publish(self.loop.joint_states(msg.name, msg.position))

    def _check_feedback(self) -> None:
        self._publish(self.loop.check_feedback())
        self._publish(self.loop.release_held())
        self._publish(self.loop.check_stall())

    # -- publishing ---------------------------------------------------------------------------
    def _publish(self, publications: list[Publication]) -> None:
        """Publish what the loop returned, in its order."""
        for item in publications:
            if isinstance(item, StanceReport):
                self._publish_stance(item)
            elif isinstance(item, SensorReport):
                self._publish_sensors(item)
            else:
                self.trajectory_pub.publish(joint_trajectory_to_msg(
                    item.joint_names, item.times, item.positions, item.velocities))

    def _publish_sensors(self, report: SensorReport) -> None:
        """Publish what the detector and the depth sensor reported at a stance."""
        stamp_ns = report.stamp_ns
        self.scan_footprint_pub.publish(scan_footprint_to_msg(report.footprint,
                                                              stamp_ns=stamp_ns))
        self.detections_pub.publish(detections_to_msg(report.detections, stamp_ns=stamp_ns))
        depth = report.depth
        self.depth_pub.publish(depth_to_msg(depth[:, 0], depth[:, 1], depth[:, 2],
                                            stamp_ns=stamp_ns))

    def _publish_stance(self, report: StanceReport) -> None:
        """Publish the outcome, then for a new stance its footholds, odometry, joints and TF."""
        self.outcome_pub.publish(step_outcome_to_msg(report.outcome))
        if not report.new_stance:
            return
        pose, stamp_ns = report.pose, report.stamp_ns
        self.footholds_pub.publish(footholds_to_msg(report.feet, stamp_ns=stamp_ns))
        self.odom_pub.publish(odometry_to_msg(pose.x, pose.y, pose.yaw, report.speed, stamp_ns,
                                              z=report.body_position[2]))
        joint_names, positions = list(report.joint_names), list(report.joint_positions)
        if report.own_joints:
            joints = JointState(header=header_to_msg(stamp_ns, ''))  # no frame: joint angles
            joints.name, joints.position = joint_names, [float(a) for a in positions]
            self.joints_pub.publish(joints)
        if self.tf_pub is not None:
            x, y, z = report.body_position
            q = yaw_to_quaternion(pose.yaw)  # the odometry's orientation
            body = body_transform(x, y, z, (q.x, q.y, q.z, q.w))
            self.tf_pub.publish(transforms_to_msg(
                stance_transforms(self.tree, body, joint_names, positions), stamp_ns=stamp_ns))

    def close(self) -> None:
        """Release the physics client."""
        self.loop.close()


def main(args: Sequence[str] | None = None) -> int:
    """Run the sim node (``ros2 run hexapod_sim sim_node``)."""
    jit.prefer(False)  # a stance or two per step: not worth numba's load (HEXAPOD_JIT=1 wins)
    return run_node(SimNode, args, name='sim_node', description=__doc__, params=PARAMS)


if __name__ == '__main__':
    raise SystemExit(main())
