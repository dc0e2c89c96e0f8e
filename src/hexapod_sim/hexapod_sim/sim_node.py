"""The sim node: owns the undercarriage (PyBullet or kinematic) and executes gait decisions.

A thin adapter over :mod:`hexapod_sim.backends`.  It builds the walking model from the
terrain topics, resets the robot at the start stance, and publishes each stance stamped
with the stance time: the step outcome (latched; its extras name the stance's step index,
stamp and body pose), the footholds, odometry and joint states; the URDF goes out once on
``/robot_description``.  It executes a decision only if the decision answers the current
stance (same step and stamp); the safety interlock refuses anything that would put a foot on
a forbidden cell or lose static stability, and nothing moves.  At the goal, at a deadlock or
when ``max_steps`` is used up it stops executing and says so.
"""

from __future__ import annotations

from dataclasses import fields
from pathlib import Path
from typing import Any, Sequence

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray
from nav_msgs.msg import Odometry
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from hexapod_msgs_py import names
from hexapod_msgs_py.conversions import (footholds_to_msg, gait_decision_from_msg, header_to_msg,
                                         odometry_to_msg, step_outcome_to_msg)
from hexapod_msgs_py.domain import GaitDecision, StepOutcome
from hexapod_msgs_py.node_tools import declare_params, Param, param_values, run_node
from hexapod_msgs_py.qos import qos_for_topic
from hexapod_planner.geometry import load_geometry
from hexapod_planner.model import WalkingModel
from hexapod_terrain.grid import Terrain
from hexapod_terrain.messages import TerrainAssembler
from .backends import Backend, make_backend
from .config import SimConfig
from .urdf import urdf_string

#: Limits of the sim parameters that have them (the rest take any value of their type).
_SIM_LIMITS: dict[str, dict[str, Any]] = {
    'backend': {'choices': ('pybullet', 'kinematic')},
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
)


class SimNode(Node):
    """Executes decisions that answer its current stance and publishes what happened."""

    def __init__(self, **kwargs: Any) -> None:
        """Declare parameters and wire the topics; the robot appears once the terrain is in."""
        super().__init__('sim_node', **kwargs)
        declare_params(self, PARAMS, self._on_params)
        self.values = param_values(self, PARAMS)
        self.assembler = TerrainAssembler()
        self.model: WalkingModel | None = None
        self.backend: Backend | None = None
        self.step = 0
        self.stamp_ns = 0
        self.finished = ''
        self.frames = 0
        self.assembler.subscribe(self, self._on_terrain)
        self.create_subscription(DiagnosticArray, names.GAIT_DECISION_TOPIC, self._on_decision,
                                 qos_for_topic(names.GAIT_DECISION_TOPIC))
        self.outcome_pub = self.create_publisher(DiagnosticArray, names.STEP_OUTCOME_TOPIC,
                                                 qos_for_topic(names.STEP_OUTCOME_TOPIC))
        self.footholds_pub = self.create_publisher(PoseArray, names.FOOTHOLDS_TOPIC,
                                                   qos_for_topic(names.FOOTHOLDS_TOPIC))
        self.odom_pub = self.create_publisher(Odometry, names.ODOM_TOPIC,
                                              qos_for_topic(names.ODOM_TOPIC))
        self.joints_pub = self.create_publisher(JointState, names.JOINT_STATES_TOPIC,
                                                qos_for_topic(names.JOINT_STATES_TOPIC))
        self.description_pub = self.create_publisher(String, names.ROBOT_DESCRIPTION_TOPIC,
                                                     qos_for_topic(names.ROBOT_DESCRIPTION_TOPIC))
        self.description_pub.publish(
            String(data=urdf_string(load_geometry(self.values['geometry_file']))))

    # -- set-up -------------------------------------------------------------------------------
    def _on_params(self, changes: dict[str, Any]) -> str:
        values = {**self.values, **changes}
        try:
            load_geometry(values['geometry_file'])
        except ValueError as error:
            return str(error)
        try:
            SimConfig(**{name: values[name] for name in SIM_KEYS})
        except ValueError as error:
            return str(error)
        rebuild = any(k in changes for k in (*SIM_KEYS, 'geometry_file'))
        self.values = values
        if rebuild and self.assembler.terrain is not None:
            self._build()
        return ''

    def _on_terrain(self, terrain: Terrain) -> None:
        self._build()

    def _config(self) -> SimConfig:
        return SimConfig(**{name: self.values[name] for name in SIM_KEYS})

    def _build(self) -> None:
        """(Re)create the model and backend for the current terrain and reset the walk."""
        if self.backend is not None:
            self.backend.close()
            self.backend = None
        geometry = load_geometry(self.values['geometry_file'])
        self.model = WalkingModel(self.assembler.terrain, geometry)
        options = self._config().backend_options()
        if self.values['backend'] == 'pybullet' and self.values['frames_dir']:
            options.update(on_frame=self._frame_writer(),
                           frame_interval=self.values['frame_interval'])
        try:
            self.backend = make_backend(self.values['backend'], self.model, **options)
            self.backend.reset()
        except Exception as error:  # noqa: BLE001 - report, keep the node alive for a new terrain
            self.get_logger().error(f'cannot set the robot up on this terrain: {error}')
            self.backend = None
            return
        self.step, self.finished = 0, ''
        self.get_logger().info(f'{self.values["backend"]} undercarriage ready on terrain '
                               f'{self.model.terrain.name!r}')
        self._publish_stance(StepOutcome(
            step=0, stamp_ns=0, executed=False, reason='reset: initial stance', body_advance=0.0,
            predicted_advance=0.0, margin=self.model.margin(self.model.initial_state()),
            feet=tuple(self.backend.feet)))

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
            self.get_logger().warning('dropped a gait decision: no terrain yet')
            return
        if (decision.step, decision.stamp_ns) != (self.step, self.stamp_ns):
            self.get_logger().warning(
                f'dropped a stale gait decision: it answers step {decision.step} '
                f'(stamp {decision.stamp_ns}), the current stance is step {self.step} '
                f'(stamp {self.stamp_ns})')
            return
        if self.finished:
            self.get_logger().info(f'ignored a gait decision: '
                                   f'the walk has ended ({self.finished})')
            return
        self._execute(decision)

    def _execute(self, decision: GaitDecision) -> None:
        outcome = self.backend.execute(decision).to_step_outcome()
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

    def _publish_stance(self, outcome: StepOutcome) -> None:
        """Publish the outcome (naming the new stance), then the stance's footholds, odom, joints."""  # noqa: E501 (one-line summary; shortening would reword it)
        executed_or_reset = outcome.executed or outcome.reason.startswith('reset')
        if executed_or_reset:
            self.stamp_ns = max(self.get_clock().now().nanoseconds, self.stamp_ns + 1)
        pose = self.backend.body_pose
        reward = max(outcome.body_advance, 0.0) ** self.model.reward_exponent
        extras = {**outcome.extras, 'next_step': str(self.step),
                  'next_stamp_ns': str(self.stamp_ns),
                  'body_x': repr(pose.x), 'body_y': repr(pose.y), 'body_yaw': repr(pose.yaw),
                  'reward': repr(reward), 'walk_ended': self.finished}
        answered = outcome.stamp_ns if not outcome.reason.startswith('reset') else self.stamp_ns
        self.outcome_pub.publish(step_outcome_to_msg(StepOutcome(
            step=outcome.step, stamp_ns=answered, executed=outcome.executed, reason=outcome.reason,
            body_advance=outcome.body_advance, predicted_advance=outcome.predicted_advance,
            margin=outcome.margin, feet=outcome.feet, forbidden_contact=outcome.forbidden_contact,
            reached_goal=outcome.reached_goal, deadlock=outcome.deadlock, extras=extras)))
        if not executed_or_reset:
            return
        self.footholds_pub.publish(footholds_to_msg(tuple(self.backend.feet),
                                                    stamp_ns=self.stamp_ns))
        self.odom_pub.publish(odometry_to_msg(pose.x, pose.y, pose.yaw,
                                              outcome.body_advance / self.values['step_duration'],
                                              self.stamp_ns))
        joints = JointState(header=header_to_msg(self.stamp_ns, names.BASE_FRAME))
        joints.name = list(self.backend.joint_names)
        joints.position = [float(a) for a in self.backend.joint_positions]
        self.joints_pub.publish(joints)

    def close(self) -> None:
        """Release the physics client."""
        if self.backend is not None:
            self.backend.close()
            self.backend = None


def main(args: Sequence[str] | None = None) -> int:
    """Run the sim node (``ros2 run hexapod_sim sim_node``)."""
    return run_node(SimNode, args, name='sim_node', description=__doc__, params=PARAMS)


if __name__ == '__main__':
    raise SystemExit(main())
