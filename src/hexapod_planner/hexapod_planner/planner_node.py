"""The planner node: turns each stance of the simulator into the leg state ``(p, r)``.

Subscribes to the terrain topics and to the stance the simulator publishes (footholds and
the latched step outcome that carries the step index and body pose), and publishes, stamped
with the stance's stamp, the leg state on ``/hexapod/leg_state`` and the admissible action
set with each action's predicted body advance on ``/hexapod/admissible_actions``.

Routes (issue 11): when a terrain arrives the node plans the route from its start pose to
its goal line (:func:`hexapod_planner.route.plan_route`) and latches it on
``/hexapod/route``, stamped with the walk epoch it was planned for (an empty Path and an
error log when no route exists, before any walk starts); ``/hexapod/get_route``
(``nav_msgs/srv/GetPlan``) plans from any start pose to the goal line at the goal pose's x.
While the simulator follows a route, each stance's step outcome names its segment's walking
model (extras ``segment*``); the leg state of that stance is computed with that model.
"""

from __future__ import annotations

import math
from typing import Any, Sequence

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray
from nav_msgs.msg import Path
from nav_msgs.srv import GetPlan
from rclpy.node import Node

from hexapod_msgs_py import names
from hexapod_msgs_py.conversions import (admissible_actions_to_msg, footholds_from_msg,
                                         leg_state_to_msg, stamp_from_msg, step_outcome_from_msg)
from hexapod_msgs_py.conversions import quaternion_to_yaw, route_to_msg
from hexapod_msgs_py.domain import LegState
from hexapod_msgs_py.node_tools import declare_params, param_values, run_node
from hexapod_msgs_py.qos import publisher_qos, qos_for_topic
from hexapod_msgs_py.validation import check_stamp_not_ahead
from hexapod_terrain.grid import Pose2D, Terrain
from hexapod_terrain.map_mode import is_sensed
from hexapod_terrain.messages import TerrainAssembler
from . import jit
from .model import WalkingModel
from .model_params import (model_from_values, model_geometry, MODEL_PARAMS,
                           shared_change_refusal)
from .route import NoRouteError, plan_route, Route, segment_from_extras, SegmentModels
from .stance_sync import Stance, StanceGate, StanceSync

PARAMS = MODEL_PARAMS


#: A stance named by a step outcome: next step, body (x, y, yaw), its stamp, its terrain stamp.
NamedStance = tuple[int, tuple[float, float, float], int, 'int | None']


def stance_from_outcome(outcome: Any) -> NamedStance | None:
    """Return ``(next_step, body, next_stamp_ns, terrain_stamp_ns)`` from a step outcome's extras.

    None if the outcome names no stance; ``terrain_stamp_ns`` is None when it is not given.
    """
    extras = outcome.extras
    try:
        step = int(extras['next_step'])
        body = (float(extras['body_x']), float(extras['body_y']), float(extras['body_yaw']))
        stamp = int(extras['next_stamp_ns'])
        terrain = int(extras['terrain_stamp_ns']) if 'terrain_stamp_ns' in extras else None
    except (KeyError, ValueError):
        return None
    return step, body, stamp, terrain


class PlannerNode(Node):
    """Publishes the leg state and admissible actions of every new stance."""

    def __init__(self, **kwargs: Any) -> None:
        """Declare parameters and wire the topics."""
        super().__init__('planner_node', **kwargs)
        declare_params(self, PARAMS, self._on_params)
        self.values = param_values(self, PARAMS)
        self.assembler = TerrainAssembler(sensed=is_sensed(self.values))
        self.sync = StanceSync()
        self.gate = StanceGate()
        self.model: WalkingModel | None = None
        self.pending: Stance | None = None
        self.segment_models: SegmentModels | None = None
        #: Stance stamp -> the route segment its outcome named (None: the straight walk).
        self.segment_of_stamp: dict[int, Any] = {}
        self.assembler.subscribe(self, self._on_terrain, self._on_refused_map)
        self.create_subscription(PoseArray, names.FOOTHOLDS_TOPIC, self._on_footholds,
                                 qos_for_topic(names.FOOTHOLDS_TOPIC))
        self.create_subscription(DiagnosticArray, names.STEP_OUTCOME_TOPIC, self._on_outcome,
                                 qos_for_topic(names.STEP_OUTCOME_TOPIC))
        self.leg_state_pub = self.create_publisher(DiagnosticArray, names.LEG_STATE_TOPIC,
                                                   publisher_qos(names.LEG_STATE_TOPIC))
        self.actions_pub = self.create_publisher(DiagnosticArray, names.ADMISSIBLE_ACTIONS_TOPIC,
                                                 publisher_qos(names.ADMISSIBLE_ACTIONS_TOPIC))
        self.route_pub = self.create_publisher(Path, names.ROUTE_TOPIC,
                                               qos_for_topic(names.ROUTE_TOPIC))
        self.create_service(GetPlan, names.GET_ROUTE_SERVICE, self._get_route)
        # Delivers a stance stamped ahead of this node's clock once its time has come.
        self.create_timer(0.1, self._tick)

    # -- callbacks: translate, delegate, publish ---------------------------------------------
    def _on_params(self, changes: dict[str, Any]) -> str:
        refusal = shared_change_refusal(self.values, changes)
        if refusal:
            return refusal
        values = {**self.values, **changes}
        try:
            model_geometry(values)
        except ValueError as error:
            return str(error)
        self.values = values
        self._rebuild_model()
        return ''

    def _on_terrain(self, terrain: Terrain) -> None:
        if self.assembler.new_walk and self.pending is not None and self.gate.is_before_walk(
                self.pending.stamp_ns, self.assembler.stamp_ns):
            # A new walk: the stances of the old one are history; the simulator announces the
            # start stance of this one (it may have done so already: that one is kept).
            self.pending = None
        self._rebuild_model()
        if not is_sensed(self.values):
            # On a sensed map (mostly unswept, changing every step) no route is planned in the
            # graph yet: the sensed walk goes straight (docs/sensing.md).
            self._publish_route(terrain)

    # -- routes ---------------------------------------------------------------------------------
    def _plan(self, start: Pose2D | None, goal_x: float | None) -> Route | None:
        """Plan a route on the current terrain; log and return None when there is none."""
        terrain = self.assembler.terrain
        if terrain is None:
            self.get_logger().error('no route: no terrain received yet')
            return None
        try:
            route = plan_route(terrain, model_geometry(self.values), start, goal_x)
        except (NoRouteError, ValueError) as error:
            self.get_logger().error(str(error) if str(error).startswith('no route')
                                    else f'no route: {error}')
            return None
        self.get_logger().info(
            f'route: {len(route.segments)} segment(s), {route.length:.2f} m, '
            f'{len(route.turns)} turn(s), planned in {route.info.get("seconds", 0.0):.2f} s')
        return route

    def _route_msg(self, route: Route | None, stamp_ns: int | None = None) -> Path:
        segments = [] if route is None else [(s.start.x, s.start.y, s.heading, s.length)
                                             for s in route.segments]
        stamp = self.get_clock().now().nanoseconds if stamp_ns is None else stamp_ns
        return route_to_msg(segments, stamp_ns=stamp)

    def _publish_route(self, terrain: Terrain) -> None:
        # The latched route is stamped with the walk epoch it was planned for: the sim never
        # follows the route of another walk (a LoadMap's old route latched until the new one).
        self.route_pub.publish(self._route_msg(self._plan(None, None),
                                               stamp_ns=self.assembler.epoch_ns))

    def _get_route(self, request: Any, response: Any) -> Any:
        start = request.start.pose
        goal = request.goal.pose.position
        response.plan = self._route_msg(None)
        try:
            for field, header in (('start', request.start.header), ('goal', request.goal.header)):
                if header.frame_id not in ('', names.MAP_FRAME):
                    raise ValueError(f'{field}: expected frame {names.MAP_FRAME!r} (or empty for '
                                     f"the terrain's own), got {header.frame_id!r}")
            # An empty frame means "the terrain's own start pose / goal line".
            pose = (None if not request.start.header.frame_id else
                    Pose2D(start.position.x, start.position.y,
                           quaternion_to_yaw(start.orientation)))
            values = [goal.x] + ([] if pose is None else [pose.x, pose.y])
            if not all(math.isfinite(v) for v in values):
                raise ValueError('start/goal: positions must be finite numbers')
        except ValueError as error:
            self.get_logger().error(f'get_route: {error}')
            return response
        goal_x = None if not request.goal.header.frame_id else float(goal.x)
        response.plan = self._route_msg(self._plan(pose, goal_x))
        return response

    def _on_refused_map(self) -> None:
        if self.pending is not None:
            self._publish(self.pending)  # it may have waited for this map's stamp

    def _rebuild_model(self) -> None:
        if self.assembler.terrain is None:
            return
        self.model = model_from_values(self.assembler.terrain, self.values)
        self.segment_models = SegmentModels(self.model)
        self.get_logger().info(f'walking model ready: {len(self.model.actions)} stable actions')
        if self.pending is not None:
            self._publish(self.pending)

    def _fresh(self, stamp_ns: int, field: str) -> int:
        """Return ``stamp_ns`` unless it lies far ahead of this node's clock (ValueError)."""
        return check_stamp_not_ahead(stamp_ns, self.get_clock().now().nanoseconds, field)

    def _on_footholds(self, msg: PoseArray) -> None:
        try:
            stamp = self._fresh(stamp_from_msg(msg.header.stamp), 'footholds header.stamp')
            feet = footholds_from_msg(msg)
        except ValueError as error:
            self.get_logger().error(f'dropped footholds: {error}')
            return
        self._add('feet', stamp, feet)

    def _on_outcome(self, msg: DiagnosticArray) -> None:
        try:
            outcome = step_outcome_from_msg(msg)
            stance = stance_from_outcome(outcome)
            if stance is not None:
                self._fresh(stance[2], 'step outcome extras.next_stamp_ns')
        except ValueError as error:
            self.get_logger().error(f'dropped a step outcome: {error}')
            return
        if stance is None:
            return
        step, body, stamp, terrain_stamp = stance
        if terrain_stamp is not None:
            self.gate.note(stamp, terrain_stamp)
        if len(self.segment_of_stamp) > 64:
            self.segment_of_stamp.clear()
        self.segment_of_stamp[stamp] = segment_from_extras(outcome.extras)
        self._add('body', stamp, body)
        self._add('step', stamp, step)

    def _add(self, part: str, stamp: int, value: Any) -> None:
        stance = self.sync.add(part, stamp, value, self.get_clock().now().nanoseconds)
        dropped = self.sync.dropped
        if dropped is not None:
            self.get_logger().info(f'dropped stance {dropped.step}, stamped '
                                   f'{dropped.stamp_ns / 1e9:.3f} s (ahead of the clock): '
                                   f'stance {stance.step} came in before its time')
        if stance is not None:
            self._take(stance)

    def _tick(self) -> None:
        stance = self.sync.tick(self.get_clock().now().nanoseconds)
        if stance is not None:
            self._take(stance)

    def _take(self, stance: Stance) -> None:
        self.pending = stance
        self._publish(stance)

    def _publish(self, stance: Stance) -> None:
        status = self.gate.status(stance.stamp_ns, self.assembler.stamp_ns)
        if self.model is None or status == 'wait':
            return  # published once the terrain it was made on is in
        model = self.segment_models.model(self.segment_of_stamp.get(stance.stamp_ns))
        try:
            state = model.state_from_feet(stance.body[:2], stance.feet)
        except ValueError as error:
            if status == 'older':
                self.get_logger().info(f'stance {stance.step} was made on an older terrain; '
                                       "waiting for the simulator's stance on the new one")
            else:
                self.get_logger().error(f'stance {stance.step} does not fit the model: {error}')
            return
        p, r = model.leg_state(state)
        self.leg_state_pub.publish(leg_state_to_msg(LegState(
            step=stance.step, stamp_ns=stance.stamp_ns, p=p, r=r, feet=stance.feet,
            body=stance.body)))
        actions = [(t.action, t.advance) for t in model.evaluate_all(state)]
        self.actions_pub.publish(admissible_actions_to_msg(stance.step, stance.stamp_ns, actions))


def main(args: Sequence[str] | None = None) -> int:
    """Run the planner node (``ros2 run hexapod_planner planner_node``)."""
    jit.prefer(False)  # a stance or two per step: not worth numba's load (HEXAPOD_JIT=1 wins)
    return run_node(PlannerNode, args, name='planner_node', description=__doc__,
                    params=PARAMS)


if __name__ == '__main__':
    raise SystemExit(main())
