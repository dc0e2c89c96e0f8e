"""The learner node: the gait decision service (heuristic, T-map, Q-learning, composed).

A thin adapter over :class:`~hexapod_learner.learner_core.LearnerCore` (the policy, the
model, the table file and the services' answers) and its
:class:`~hexapod_learner.decision_loop.DecisionLoop`.  It builds the walking model from the
terrain topics, and for every new leg state (which carries the stance: feet and body) it
learns from the step that led there (when learning is on) and, with ``auto_decide``,
publishes the decision for it on ``/hexapod/gait_decision``, stamped with the stance's stamp
and step and naming the method that decided.  A terrain of a new walk epoch (LoadMap or
``/hexapod/reset_episode`` on the terrain node) resets the policy's per-walk state; the
tables stay.  Services: ``/hexapod/decide_now``, ``/hexapod/save_tables`` (std_srvs/Trigger)
and ``/hexapod/set_learning`` (std_srvs/SetBool).  The table file (parameter ``table``) is
loaded at start and saved on request and on shutdown, atomically; a corrupt one is refused
with the reason, left untouched, and not overwritten on shutdown.  Parameters (method,
exploration, learning rates, ...) take effect at run time; the tables are kept across a
change of method.
"""

from __future__ import annotations

from typing import Any, Iterable, Sequence

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from std_srvs.srv import SetBool, Trigger

from hexapod_msgs_py import names
from hexapod_msgs_py.conversions import (gait_decision_to_msg, leg_state_from_msg,
                                         step_outcome_from_msg)
from hexapod_msgs_py.domain import GaitDecision
from hexapod_msgs_py.node_tools import declare_params, log_at, param_values, run_node
from hexapod_msgs_py.qos import publisher_qos, qos_for_topic
from hexapod_msgs_py.validation import check_stamp_not_ahead
from hexapod_terrain.grid import Terrain
from hexapod_terrain.map_mode import is_sensed
from hexapod_terrain.messages import TerrainAssembler
from .config import LearnerConfig
from .decision_loop import DecisionLoop
from .learner_core import LearnerCore, learning_reply, Reply
from .node_params import PARAMS


#: Period of the core's clock tick (held stances, stall warnings), seconds.
TICK_S = 0.25


class LearnerNode(Node):
    """Wires the learner's topics, parameters and services to its core (:class:`LearnerCore`)."""

    def __init__(self, **kwargs: Any) -> None:
        """Declare parameters, build the core (policy, table), wire topics and services."""
        super().__init__('learner_node', **kwargs)
        declare_params(self, PARAMS, self._on_params)
        values = param_values(self, PARAMS)
        self.assembler = TerrainAssembler(sensed=is_sensed(values))
        self.core = LearnerCore(values, self.assembler, log=self._log)
        self.assembler.subscribe(self, self._on_terrain, self._on_refused_map)
        self.create_subscription(DiagnosticArray, names.LEG_STATE_TOPIC, self._on_leg_state,
                                 qos_for_topic(names.LEG_STATE_TOPIC))
        self.create_subscription(DiagnosticArray, names.STEP_OUTCOME_TOPIC, self._on_outcome,
                                 qos_for_topic(names.STEP_OUTCOME_TOPIC))
        self.decision_pub = self.create_publisher(DiagnosticArray, names.GAIT_DECISION_TOPIC,
                                                  publisher_qos(names.GAIT_DECISION_TOPIC))
        self.create_service(Trigger, names.DECIDE_NOW_SERVICE, self._decide_now)
        self.create_service(Trigger, names.SAVE_TABLES_SERVICE, self._save_tables)
        self.create_service(SetBool, names.SET_LEARNING_SERVICE, self._set_learning)
        self.create_timer(TICK_S, self._tick)

    @property
    def loop(self) -> DecisionLoop:
        """The core's step loop."""
        return self.core.loop

    @property
    def config(self) -> LearnerConfig:
        """The learner configuration in use."""
        return self.core.config

    @property
    def policy(self) -> Any:
        """The decision method in use."""
        return self.core.policy

    @property
    def model(self) -> Any:
        """The walking model of the current terrain, or None."""
        return self.core.model

    def _log(self, level: str, text: str) -> None:
        log_at(self.get_logger(), level, text)

    def _publish(self, decisions: Iterable[GaitDecision]) -> None:
        for decision in decisions:
            self.decision_pub.publish(gait_decision_to_msg(decision))

    # -- callbacks: translate, call the core, publish -----------------------------------------
    def _on_params(self, changes: dict[str, Any]) -> str:
        reason = self.core.check_params(changes)
        if not reason:
            self._publish(self.core.set_params(changes))
        return reason

    def _on_terrain(self, terrain: Terrain) -> None:
        self._publish(self.core.on_terrain())

    def _on_refused_map(self) -> None:
        self._publish(self.core.on_refused_map())

    def _fresh(self, stamp_ns: int, field: str) -> None:
        check_stamp_not_ahead(stamp_ns, self.get_clock().now().nanoseconds, field)

    def _on_leg_state(self, msg: DiagnosticArray) -> None:
        try:
            stance = leg_state_from_msg(msg)
            self._fresh(stance.stamp_ns, 'leg state header.stamp')
        except ValueError as error:
            self.get_logger().error(f'dropped a malformed leg state: {error}')
            return
        self._publish(self.core.on_stance(stance, self.get_clock().now().nanoseconds))

    def _tick(self) -> None:
        self._publish(self.core.tick(self.get_clock().now().nanoseconds))

    def _on_outcome(self, msg: DiagnosticArray) -> None:
        try:
            outcome = step_outcome_from_msg(msg)
            self._fresh(outcome.stamp_ns, 'step outcome header.stamp')
        except ValueError as error:
            self.get_logger().error(f'dropped a malformed step outcome: {error}')
            return
        self._publish(self.core.on_outcome(outcome))

    # -- services -----------------------------------------------------------------------------
    def _reply(self, reply: Reply, response: Any) -> Any:
        self._publish(reply.decisions)
        response.success, response.message = reply.success, reply.message
        return response

    def _decide_now(self, request: Any, response: Any) -> Any:
        return self._reply(self.core.decide_now(), response)

    def save(self) -> str:
        """Save the tables to the ``table`` path; return '' or the reason nothing was saved."""
        return self.core.save()

    def _save_tables(self, request: Any, response: Any) -> Any:
        return self._reply(self.core.save_tables(), response)

    def _set_learning(self, request: Any, response: Any) -> Any:
        # Through the parameter, so that its checks, its callback and its value agree.
        from rclpy.parameter import Parameter
        result = self.set_parameters([Parameter('learning', value=bool(request.data))])[0]
        return self._reply(learning_reply(bool(request.data), result.successful, result.reason),
                           response)

    def close(self) -> None:
        """Save the tables on shutdown (unless a refused file must be kept)."""
        saved = self.core.close()
        if saved:
            # Not the node's logger (nor one of its name): after Ctrl-C its /rosout publisher is
            # gone, and rcl would complain in the output.
            from rclpy.logging import get_logger
            get_logger('hexapod_learner').info(saved)


def main(args: Sequence[str] | None = None) -> int:
    """Run the learner node (``ros2 run hexapod_learner learner_node``)."""
    return run_node(LearnerNode, args, name='learner_node', description=__doc__, params=PARAMS)


if __name__ == '__main__':
    raise SystemExit(main())
