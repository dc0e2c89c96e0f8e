"""The planner node: turns each stance of the simulator into the leg state ``(p, r)``.

Subscribes to the terrain topics and to the stance the simulator publishes (footholds and
the latched step outcome that carries the step index and body pose), and publishes, stamped
with the stance's stamp, the leg state on ``/hexapod/leg_state`` and the admissible action
set with each action's predicted body advance on ``/hexapod/admissible_actions``.
"""

from __future__ import annotations

from typing import Any, Sequence

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray
from rclpy.node import Node

from hexapod_msgs_py import names
from hexapod_msgs_py.conversions import (admissible_actions_to_msg, footholds_from_msg,
                                         leg_state_to_msg, stamp_from_msg, step_outcome_from_msg)
from hexapod_msgs_py.domain import LegState
from hexapod_msgs_py.node_tools import declare_params, param_values, run_node
from hexapod_msgs_py.qos import qos_for_topic
from hexapod_terrain.grid import Terrain
from hexapod_terrain.messages import TerrainAssembler
from .geometry import load_geometry
from .model import WalkingModel
from .model_params import model_from_values, MODEL_PARAMS
from .stance_sync import Stance, StanceSync

PARAMS = MODEL_PARAMS


def stance_from_outcome(outcome: Any) -> tuple[int, tuple[float, float, float]] | None:
    """Return ``(next_step, body)`` from a step outcome's extras, or None if it names no stance."""
    extras = outcome.extras
    try:
        step = int(extras['next_step'])
        body = (float(extras['body_x']), float(extras['body_y']), float(extras['body_yaw']))
        stamp = int(extras['next_stamp_ns'])
    except (KeyError, ValueError):
        return None
    return step, body, stamp


class PlannerNode(Node):
    """Publishes the leg state and admissible actions of every new stance."""

    def __init__(self, **kwargs: Any) -> None:
        """Declare parameters and wire the topics."""
        super().__init__('planner_node', **kwargs)
        declare_params(self, PARAMS, self._on_params)
        self.values = param_values(self, PARAMS)
        self.assembler = TerrainAssembler()
        self.sync = StanceSync()
        self.model: WalkingModel | None = None
        self.pending: Stance | None = None
        self.assembler.subscribe(self, self._on_terrain)
        self.create_subscription(PoseArray, names.FOOTHOLDS_TOPIC, self._on_footholds,
                                 qos_for_topic(names.FOOTHOLDS_TOPIC))
        self.create_subscription(DiagnosticArray, names.STEP_OUTCOME_TOPIC, self._on_outcome,
                                 qos_for_topic(names.STEP_OUTCOME_TOPIC))
        self.leg_state_pub = self.create_publisher(DiagnosticArray, names.LEG_STATE_TOPIC,
                                                   qos_for_topic(names.LEG_STATE_TOPIC))
        self.actions_pub = self.create_publisher(DiagnosticArray, names.ADMISSIBLE_ACTIONS_TOPIC,
                                                 qos_for_topic(names.ADMISSIBLE_ACTIONS_TOPIC))

    # -- callbacks: translate, delegate, publish ---------------------------------------------
    def _on_params(self, changes: dict[str, Any]) -> str:
        values = {**self.values, **changes}
        try:
            load_geometry(values['geometry_file'])
        except ValueError as error:
            return str(error)
        self.values = values
        self._rebuild_model()
        return ''

    def _on_terrain(self, terrain: Terrain) -> None:
        self._rebuild_model()

    def _rebuild_model(self) -> None:
        if self.assembler.terrain is None:
            return
        self.model = model_from_values(self.assembler.terrain, self.values)
        self.get_logger().info(f'walking model ready: {len(self.model.actions)} stable actions')
        if self.pending is not None:
            self._publish(self.pending)

    def _on_footholds(self, msg: PoseArray) -> None:
        try:
            feet = footholds_from_msg(msg)
        except ValueError as error:
            self.get_logger().error(f'dropped footholds: {error}')
            return
        self._add('feet', stamp_from_msg(msg.header.stamp), feet)

    def _on_outcome(self, msg: DiagnosticArray) -> None:
        try:
            outcome = step_outcome_from_msg(msg)
        except ValueError as error:
            self.get_logger().error(f'dropped a step outcome: {error}')
            return
        stance = stance_from_outcome(outcome)
        if stance is None:
            return
        step, body, stamp = stance
        self._add('body', stamp, body)
        self._add('step', stamp, step)

    def _add(self, part: str, stamp: int, value: Any) -> None:
        stance = self.sync.add(part, stamp, value)
        if stance is not None:
            self.pending = stance
            self._publish(stance)

    def _publish(self, stance: Stance) -> None:
        if self.model is None:
            return  # published once the terrain is in
        try:
            state = self.model.state_from_feet(stance.body[:2], stance.feet)
        except ValueError as error:
            self.get_logger().error(f'stance {stance.step} does not fit the model: {error}')
            return
        p, r = self.model.leg_state(state)
        self.leg_state_pub.publish(leg_state_to_msg(LegState(
            step=stance.step, stamp_ns=stance.stamp_ns, p=p, r=r, feet=stance.feet,
            body=stance.body)))
        actions = [(t.action, t.advance) for t in self.model.evaluate_all(state)]
        self.actions_pub.publish(admissible_actions_to_msg(stance.step, stance.stamp_ns, actions))


def main(args: Sequence[str] | None = None) -> int:
    """Run the planner node (``ros2 run hexapod_planner planner_node``)."""
    return run_node(PlannerNode, args, name='planner_node', description=__doc__,
                    params=PARAMS)


if __name__ == '__main__':
    raise SystemExit(main())
