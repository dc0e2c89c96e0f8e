"""The learner node: the gait decision service (heuristic, T-map, Q-learning, composed).

A thin adapter over :mod:`hexapod_learner.factory` and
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

from pathlib import Path
from typing import Any, Sequence

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from std_srvs.srv import SetBool, Trigger

from hexapod_msgs_py import names
from hexapod_msgs_py.conversions import (gait_decision_to_msg, leg_state_from_msg,
                                         step_outcome_from_msg)
from hexapod_msgs_py.domain import GaitDecision
from hexapod_msgs_py.node_tools import (declare_params, log_at, param_values, run_node,
                                        startup_parameter)
from hexapod_msgs_py.qos import qos_for_topic
from hexapod_msgs_py.validation import check_stamp_not_ahead
from hexapod_planner.geometry import load_geometry
from hexapod_planner.model_params import model_from_values, MODEL_KEYS
from hexapod_terrain.grid import Terrain
from hexapod_terrain.messages import TerrainAssembler
from .config import LearnerConfig
from .decision_loop import DecisionLoop
from .factory import canonical_name, load_policy_tables, make_policy, save_policy_tables
from .node_params import NODE_PARAMS, PARAMS
from .policy import policy_tables, restore_learning, ScheduledPolicy, TablePolicy
from .tables import check_table_file, TableError


class LearnerNode(Node):
    """Decides gait steps for the stances the planner describes, and learns from them."""

    def __init__(self, **kwargs: Any) -> None:
        """Declare parameters, build the policy, load the table, wire topics and services."""
        super().__init__('learner_node', **kwargs)
        declare_params(self, PARAMS, self._on_params)
        self.values = param_values(self, PARAMS)
        self.config = self._learner_config(self.values)
        self.loop = DecisionLoop(
            make_policy(self.config.method, self.config, learning=self.config.learning),
            learning=self.config.learning, auto_decide=self.values['auto_decide'],
            log=self._log)
        self.assembler = TerrainAssembler()
        self.save_allowed = True
        self.get_logger().info(self._startup_line())
        self._load_table()
        self.assembler.subscribe(self, self._on_terrain, self._on_refused_map)
        self.create_subscription(DiagnosticArray, names.LEG_STATE_TOPIC, self._on_leg_state,
                                 qos_for_topic(names.LEG_STATE_TOPIC))
        self.create_subscription(DiagnosticArray, names.STEP_OUTCOME_TOPIC, self._on_outcome,
                                 qos_for_topic(names.STEP_OUTCOME_TOPIC))
        self.decision_pub = self.create_publisher(DiagnosticArray, names.GAIT_DECISION_TOPIC,
                                                  qos_for_topic(names.GAIT_DECISION_TOPIC))
        self.create_service(Trigger, names.DECIDE_NOW_SERVICE, self._decide_now)
        self.create_service(Trigger, names.SAVE_TABLES_SERVICE, self._save_tables)
        self.create_service(SetBool, names.SET_LEARNING_SERVICE, self._set_learning)

    @property
    def policy(self) -> Any:
        """The decision method in use."""
        return self.loop.policy

    @property
    def model(self) -> Any:
        """The walking model of the current terrain, or None."""
        return self.loop.model

    def _log(self, level: str, text: str) -> None:
        log_at(self.get_logger(), level, text)

    def _publish(self, decisions: list[GaitDecision]) -> None:
        for decision in decisions:
            self.decision_pub.publish(gait_decision_to_msg(decision))

    # -- configuration ------------------------------------------------------------------------
    @staticmethod
    def _learner_config(values: dict[str, Any]) -> LearnerConfig:
        own = {p.name for p in NODE_PARAMS}
        config = LearnerConfig().updated({k: v for k, v in values.items() if k not in own})
        with startup_parameter('method'):
            canonical_name(config.method)
        return config

    def _on_params(self, changes: dict[str, Any]) -> str:
        values = {**self.values, **changes}
        try:
            config = self._learner_config(values)
            if any(k in changes for k in MODEL_KEYS):
                load_geometry(values['geometry_file'])
            if config.table and config.table != self.config.table:
                # Checked like at start: an existing file that is not our table is refused.
                known = self.model is not None
                check_table_file(config.table,
                                 discretisation=self.model.discretisation if known else None,
                                 actions=self.model.actions if known else None)
        except ValueError as error:
            return str(error)
        self.values = values
        self.loop.auto_decide = values['auto_decide']
        if config != self.config:
            new_table = config.table != self.config.table
            self._apply_config(config)
            if new_table:
                self.save_allowed = True
                self._load_table()
        if any(k in changes for k in MODEL_KEYS):
            self._rebuild_model()
        elif changes.get('auto_decide') and self.loop.last is None \
                and self.loop.state is not None:
            # Switching auto_decide on answers the stance that is waiting (how a launcher
            # starts the walk once everything listens).
            self._publish([d for d in (self.loop.decide()[0],) if d is not None])
        return ''

    def _apply_config(self, config: LearnerConfig) -> None:
        """Rebuild the policy from a new configuration, keeping its tables and schedules."""
        old = self.policy
        policy = make_policy(config.method, config, learning=config.learning)
        restore_learning(policy, policy_tables(old),
                         old.schedule_state() if isinstance(old, ScheduledPolicy) else None)
        self.loop.set_policy(policy, learning=config.learning)
        self.config = config
        self.get_logger().info(f'decision method {policy.name}, learning {config.learning}')

    def _startup_line(self) -> str:
        """Return the start-up log line: the method, learning, and where the tables come from."""
        path = self.config.table
        tables = isinstance(self.policy, TablePolicy)
        if not tables:
            source = 'no tables (the method needs none)'
        elif not path:
            source = 'tables start empty (no table file set, nothing will be saved)'
        elif Path(path).exists():
            source = f'tables from {path} (loaded once the terrain is in)'
        else:
            source = f'tables start empty ({path} does not exist yet; saved there on shutdown)'
        return (f'decision method {self.policy.name}, learning '
                f'{"on" if self.config.learning else "off"}; {source}')

    def _table_entries(self) -> int:
        return sum(len(t) for t in policy_tables(self.policy).values())

    def _load_table(self) -> None:
        path = self.config.table
        if not path or not Path(path).exists() or self.model is None:
            return
        try:
            loaded = load_policy_tables(path, self.policy, self.model)
        except (TableError, ValueError) as error:
            self.save_allowed = False
            self.get_logger().error(f'table file refused, starting with empty tables; the file is '
                                    f'left as it is and will not be overwritten: {error}')
            return
        entries = sum(len(t) for t in loaded.tables.values())
        self.get_logger().info(f'loaded {entries} table entries from {path}')

    # -- the terrain --------------------------------------------------------------------------
    def _on_terrain(self, terrain: Terrain) -> None:
        first = self.model is None
        # The table is loaded before a stance that came before the terrain is decided.
        self._rebuild_model(take_stance=not first)
        if first:
            self._load_table()
            if self.loop.stance is not None:
                self._publish(self.loop.take_stance(self.loop.stance))

    def _on_refused_map(self) -> None:
        self._publish(self.loop.note_terrain(self.assembler.stamp_ns))

    def _rebuild_model(self, *, take_stance: bool = True) -> None:
        if self.assembler.terrain is None:
            return
        model = model_from_values(self.assembler.terrain, self.values)
        # What a policy builds once per terrain (the composed controller's complexity
        # profile) is built now that the terrain is in, not inside the first decision.
        prepare = getattr(self.policy, 'prepare', None)
        if prepare is not None:
            prepare(model)
        self._publish(self.loop.set_model(
            model, self.assembler.stamp_ns, new_walk=self.assembler.new_walk,
            take_stance=take_stance))

    # -- the step loop ------------------------------------------------------------------------
    def _fresh(self, stamp_ns: int, field: str) -> None:
        check_stamp_not_ahead(stamp_ns, self.get_clock().now().nanoseconds, field)

    def _on_leg_state(self, msg: DiagnosticArray) -> None:
        try:
            stance = leg_state_from_msg(msg)
            self._fresh(stance.stamp_ns, 'leg state header.stamp')
        except ValueError as error:
            self.get_logger().error(f'dropped a malformed leg state: {error}')
            return
        current = self.loop.stance
        if current is not None and stance.stamp_ns <= current.stamp_ns:
            return  # an old stance (e.g. the history replayed to a restarted learner)
        self._publish(self.loop.take_stance(stance))

    def _on_outcome(self, msg: DiagnosticArray) -> None:
        try:
            outcome = step_outcome_from_msg(msg)
            self._fresh(outcome.stamp_ns, 'step outcome header.stamp')
        except ValueError as error:
            self.get_logger().error(f'dropped a malformed step outcome: {error}')
            return
        self._publish(self.loop.on_outcome(outcome))

    # -- services -----------------------------------------------------------------------------
    def _decide_now(self, request: Any, response: Any) -> Any:
        decision, reason = self.loop.decide()
        if decision is not None:
            self._publish([decision])
        response.success = not reason
        response.message = reason or f'decided for stance {self.loop.stance.step}'
        return response

    def save(self) -> str:
        """Save the tables to the ``table`` path; return '' or the reason nothing was saved."""
        path = self.config.table
        if not path:
            return 'no table path set (parameter table)'
        if not isinstance(self.policy, TablePolicy):
            return f'method {self.policy.name} has no tables'
        if self.model is None:
            return 'no terrain yet: the tables are saved with the model they were learnt on'
        try:
            save_policy_tables(path, self.policy, self.model, meta={'node': 'learner_node'})
        except (OSError, ValueError) as error:
            return f'could not save {path}: {error}'
        self.save_allowed = True
        return ''

    def _save_tables(self, request: Any, response: Any) -> Any:
        reason = self.save()
        response.success = not reason
        response.message = reason or f'tables saved to {self.config.table}'
        if reason:
            self.get_logger().error(reason)
        return response

    def _set_learning(self, request: Any, response: Any) -> Any:
        from rclpy.parameter import Parameter
        result = self.set_parameters([Parameter('learning', value=bool(request.data))])[0]
        response.success = result.successful
        response.message = (f'learning {"on" if request.data else "off"}' if result.successful
                            else result.reason)
        return response

    def close(self) -> None:
        """Save the tables on shutdown (unless a refused file must be kept)."""
        if not self.config.table or not isinstance(self.policy, TablePolicy):
            return
        if not self.save_allowed:
            self.get_logger().warning('not saving on shutdown: '
                                      'the table file was refused at start')
            return
        reason = self.save()
        if reason:
            self.get_logger().error(reason)
        else:
            # Not the node's logger (nor one of its name): after Ctrl-C its /rosout publisher is
            # gone, and rcl would complain in the output.
            from rclpy.logging import get_logger
            get_logger('hexapod_learner').info(f'saved {self._table_entries()} table entries to '
                                               f'{self.config.table} on shutdown')


def main(args: Sequence[str] | None = None) -> int:
    """Run the learner node (``ros2 run hexapod_learner learner_node``)."""
    return run_node(LearnerNode, args, name='learner_node', description=__doc__, params=PARAMS)


if __name__ == '__main__':
    raise SystemExit(main())
