"""The learner node: the gait decision service (heuristic, T-map, Q-learning, composed).

A thin adapter over :mod:`hexapod_learner.factory`.  It builds the walking model from the
terrain topics, and for every new leg state (which carries the stance: feet and body) it
learns from the step that led there (when learning is on) and, with ``auto_decide``,
publishes the decision for it on ``/hexapod/gait_decision``, stamped with the stance's stamp
and step and naming the method that decided.  Services: ``/hexapod/decide_now``,
``/hexapod/save_tables``, ``/hexapod/reset_episode`` (std_srvs/Trigger) and
``/hexapod/set_learning`` (std_srvs/SetBool).  The table file (parameter ``table``) is loaded
at start and saved on request and on shutdown, atomically; a corrupt one is refused with the
reason, left untouched, and not overwritten on shutdown.  Parameters (method, exploration,
learning rates, ...) take effect at run time; the tables are kept across a change of method.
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
from hexapod_msgs_py.domain import GaitDecision, LegState
from hexapod_msgs_py.legs import index_to_action
from hexapod_msgs_py.node_tools import declare_params, param_values, run_node, startup_parameter
from hexapod_msgs_py.qos import qos_for_topic
from hexapod_planner.geometry import load_geometry
from hexapod_planner.model import InadmissibleAction, WalkingModel, WalkState
from hexapod_planner.model_params import model_from_values, MODEL_KEYS
from hexapod_planner.route import segment_from_extras, SegmentModels
from hexapod_terrain.grid import Terrain
from hexapod_terrain.messages import TerrainAssembler
from .config import LearnerConfig
from .factory import canonical_name, load_policy_tables, make_policy, save_policy_tables
from .node_params import NODE_PARAMS, PARAMS
from .policy import best_by_heuristic, Decision
from .tables import check_table_file, TableError


class LearnerNode(Node):
    """Decides gait steps for the stances the planner describes, and learns from them."""

    def __init__(self, **kwargs: Any) -> None:
        """Declare parameters, build the policy, load the table, wire topics and services."""
        super().__init__('learner_node', **kwargs)
        declare_params(self, PARAMS, self._on_params)
        self.values = param_values(self, PARAMS)
        self.config = self._learner_config(self.values)
        self.policy = make_policy(self.config.method, self.config, learning=self.config.learning)
        self.assembler = TerrainAssembler()
        self.model: WalkingModel | None = None
        self.stance: LegState | None = None
        self.state: WalkState | None = None
        self.last: tuple[LegState, WalkState, Decision] | None = None
        self.refused: set[int] = set()
        #: Stance stamp -> action, for the decisions the undercarriage reported as executed.
        self.executed: dict[int, int] = {}
        self.save_allowed = True
        self.decisions = 0
        self.get_logger().info(self._startup_line())
        # Routes: the step outcome names each stance's segment model (see the sim node).
        self.segment_models: SegmentModels | None = None
        self.segment: Any = None
        self.decided_model: WalkingModel | None = None
        self._load_table()
        self.assembler.subscribe(self, self._on_terrain)
        self.create_subscription(DiagnosticArray, names.LEG_STATE_TOPIC, self._on_leg_state,
                                 qos_for_topic(names.LEG_STATE_TOPIC))
        self.create_subscription(DiagnosticArray, names.STEP_OUTCOME_TOPIC, self._on_outcome,
                                 qos_for_topic(names.STEP_OUTCOME_TOPIC))
        self.decision_pub = self.create_publisher(DiagnosticArray, names.GAIT_DECISION_TOPIC,
                                                  qos_for_topic(names.GAIT_DECISION_TOPIC))
        self.create_service(Trigger, names.DECIDE_NOW_SERVICE, self._decide_now)
        self.create_service(Trigger, names.SAVE_TABLES_SERVICE, self._save_tables)
        self.create_service(Trigger, names.RESET_EPISODE_SERVICE, self._reset_episode)
        self.create_service(SetBool, names.SET_LEARNING_SERVICE, self._set_learning)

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
        if config != self.config:
            new_table = config.table != self.config.table
            self._apply_config(config)
            if new_table:
                self.save_allowed = True
                self._load_table()
        if any(k in changes for k in MODEL_KEYS):
            self._rebuild_model()
        elif changes.get('auto_decide') and self.last is None and self.state is not None:
            # Switching auto_decide on answers the stance that is waiting (how a launcher
            # starts the walk once everything listens).
            self._decide()
        return ''

    def _apply_config(self, config: LearnerConfig) -> None:
        """Rebuild the policy from a new configuration, keeping its tables and schedules."""
        old = self.policy
        policy = make_policy(config.method, config, learning=config.learning)
        tables = getattr(old, 'tables', None)
        if tables and hasattr(policy, 'set_tables'):
            policy.set_tables(dict(tables))
        if hasattr(old, 'schedule_state') and hasattr(policy, 'set_schedule_state'):
            policy.set_schedule_state(old.schedule_state())
        self.policy, self.config = policy, config
        self.last = None
        self.get_logger().info(f'decision method {policy.name}, learning {config.learning}')

    def _startup_line(self) -> str:
        """Return the start-up log line: the method, learning, and where the tables come from."""
        path = self.config.table
        tables = hasattr(self.policy, 'tables')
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
        return sum(len(t) for t in (getattr(self.policy, 'tables', None) or {}).values())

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
            if self.stance is not None:
                self._take_stance(self.stance)

    def _rebuild_model(self, *, take_stance: bool = True) -> None:
        if self.assembler.terrain is None:
            return
        self.model = model_from_values(self.assembler.terrain, self.values)
        self.segment_models = SegmentModels(self.model)
        self.last = None
        # What a policy builds once per terrain (the composed controller's complexity
        # profile) is built now that the terrain is in, not inside the first decision.
        prepare = getattr(self.policy, 'prepare', None)
        if prepare is not None:
            prepare(self.model)
        if take_stance and self.stance is not None:
            self._take_stance(self.stance)

    # -- the step loop ------------------------------------------------------------------------
    def _on_leg_state(self, msg: DiagnosticArray) -> None:
        try:
            stance = leg_state_from_msg(msg)
        except ValueError as error:
            self.get_logger().error(f'dropped a malformed leg state: {error}')
            return
        if self.stance is not None and stance.stamp_ns <= self.stance.stamp_ns:
            return  # an old stance (e.g. the history replayed to a restarted learner)
        self._take_stance(stance)

    def _take_stance(self, stance: LegState) -> None:
        self.stance = stance
        self.refused = set()
        if self.model is None:
            return  # decided once the terrain is in
        if len(stance.feet) != 6 or stance.body is None:
            self.get_logger().error(f'leg state {stance.step} carries no stance (feet and body)')
            return
        self.model = self.segment_models.model(self.segment)
        try:
            self.state = self.model.state_from_feet(stance.body[:2], stance.feet)
        except ValueError as error:
            self.state = None
            self.get_logger().error(f'stance {stance.step} does not fit the model: {error}')
            return
        self._learn_from_last(stance)
        if self.values['auto_decide']:
            self._decide()

    def _learn_from_last(self, stance: LegState) -> None:
        if self.last is None or not self.config.learning:
            return
        previous, state, decision = self.last
        self.last = None
        # Learn only from a step the undercarriage confirmed it executed: a restarted learner
        # also answers the replayed history of stances, and those decisions were never made.
        executed = self.executed.pop(previous.stamp_ns, None)
        if stance.step != previous.step + 1 or decision.transition is None or executed is None \
                or executed != decision.action:
            return
        try:
            if self.decided_model is not None and self.decided_model is not self.model:
                # The step ended a route segment: learn it in the model it was made in.
                self.policy.learn(self.decided_model, decision.transition,
                                  decision.transition.next_state)
            else:
                self.policy.learn(self.model, decision.transition, self.state)
        except InadmissibleAction as error:
            self.get_logger().warning(f'could not learn from step {previous.step}: {error}')

    def _decide(self, exclude: set[int] | None = None) -> str:
        """Decide for the current stance and publish; return '' or why nothing was published."""
        if self.model is None or self.state is None or self.stance is None:
            return 'no stance to decide for yet'
        if exclude:
            moves = [t for t in self.model.evaluate_all(self.state)
                     if t.moved and t.action not in exclude]
            decision = (Decision(best_by_heuristic(tuple(moves)).action, 'heuristic',
                                 best_by_heuristic(tuple(moves))) if moves else None)
        else:
            decision = self.policy.decide(self.model, self.state)
        if decision is None or decision.transition is None:
            reason = f'stance {self.stance.step}: no admissible step moves the robot (deadlock)'
            self.get_logger().warning(reason)
            return reason
        t = decision.transition
        self.decision_pub.publish(gait_decision_to_msg(GaitDecision(
            step=self.stance.step, stamp_ns=self.stance.stamp_ns, lift=index_to_action(t.action),
            targets=self.model.feet_points(t.next_state), body_advance=t.advance,
            method=decision.method, margin=t.margin)))
        self.last = (self.stance, self.state, decision)
        self.decided_model = self.model
        self.decisions += 1
        return ''

    def _on_outcome(self, msg: DiagnosticArray) -> None:
        try:
            outcome = step_outcome_from_msg(msg)
        except ValueError as error:
            self.get_logger().error(f'dropped a malformed step outcome: {error}')
            return
        if 'next_step' in outcome.extras:
            self.segment = segment_from_extras(outcome.extras)
        if outcome.executed and self.last is not None \
                and outcome.stamp_ns == self.last[0].stamp_ns:
            if len(self.executed) > 64:  # confirmations nobody learnt from (learning off)
                self.executed.clear()
            self.executed[outcome.stamp_ns] = self.last[2].action
        if (outcome.executed or self.stance is None or self.last is None
                or (outcome.step, outcome.stamp_ns) != (self.stance.step, self.stance.stamp_ns)
                or outcome.reason.startswith('reset')):
            return
        # The undercarriage refused our decision: try the best other move, once per action.
        action = self.last[2].action
        self.refused.add(action)
        self.get_logger().warning(f'decision for step {outcome.step} refused ({outcome.reason}); '
                                  'deciding again without that action')
        self.last = None
        self._decide(exclude=set(self.refused))

    # -- services -----------------------------------------------------------------------------
    def _decide_now(self, request: Any, response: Any) -> Any:
        reason = self._decide()
        response.success = not reason
        response.message = reason or f'decided for stance {self.stance.step}'
        return response

    def save(self) -> str:
        """Save the tables to the ``table`` path; return '' or the reason nothing was saved."""
        path = self.config.table
        if not path:
            return 'no table path set (parameter table)'
        if not hasattr(self.policy, 'tables'):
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

    def _reset_episode(self, request: Any, response: Any) -> Any:
        self.policy.reset()
        self.last = None
        response.success = True
        response.message = 'episode reset; tables kept'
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
        if not self.config.table or not hasattr(self.policy, 'tables'):
            return
        if not self.save_allowed:
            self.get_logger().warning('not saving on shutdown: '
                                      'the table file was refused at start')
            return
        reason = self.save()
        if reason:
            self.get_logger().error(reason)
        else:
            self.get_logger().info(f'saved {self._table_entries()} table entries to '
                                   f'{self.config.table} on shutdown')


def main(args: Sequence[str] | None = None) -> int:
    """Run the learner node (``ros2 run hexapod_learner learner_node``)."""
    return run_node(LearnerNode, args, name='learner_node', description=__doc__, params=PARAMS)


if __name__ == '__main__':
    raise SystemExit(main())
