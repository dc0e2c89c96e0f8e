"""The learner node's logic without ROS: parameters, policy, terrain model, table file, services.

:class:`LearnerCore` is what the learner node delegates to.  It builds the policy from the
parameter values (:mod:`hexapod_learner.node_params`), the walking model from the terrain
the node assembles, and hands both to its
:class:`~hexapod_learner.decision_loop.DecisionLoop`.  A parameter change is checked first
(:meth:`LearnerCore.check_params`: a bad method, geometry or table path is refused with the
reason) and then applied at run time (:meth:`LearnerCore.set_params`): a new configuration
rebuilds the policy with the old one's tables and exploration schedule, a new table path
loads that file, a model parameter rebuilds the model.  The table file is a
:class:`~hexapod_learner.table_store.TableStore`.  The services' state checks and answers
are :class:`Reply` values.

No rclpy: the node passes its parameter values, the terrain it assembles and a
``log(level, text)`` callable, and publishes the decisions the methods return.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

from hexapod_msgs_py.domain import GaitDecision, LegState, StepOutcome
from hexapod_msgs_py.node_tools import LogFn, no_log, startup_parameter
from hexapod_planner.model import WalkingModel
from hexapod_planner.model_params import (model_from_values, model_geometry, MODEL_KEYS,
                                          shared_change_refusal)
from hexapod_terrain.messages import TerrainSource
from .config import LearnerConfig
from .decision_loop import DecisionLoop
from .factory import canonical_name, make_policy
from .node_params import NODE_PARAMS
from .policy import policy_tables, prepare_for, restore_learning, ScheduledPolicy
from .table_store import check_table_path, TableStore


@dataclass(frozen=True)
class Reply:
    """A service's answer: whether it did what was asked, why (not), what to publish."""

    success: bool
    message: str
    decisions: tuple[GaitDecision, ...] = ()


def learner_config(values: Mapping[str, Any]) -> LearnerConfig:
    """Return the LearnerConfig of the node's parameter values (the node's own left out)."""
    own = {p.name for p in NODE_PARAMS}
    config = LearnerConfig().updated({k: v for k, v in values.items() if k not in own})
    with startup_parameter('method'):
        canonical_name(config.method)
    return config


def learning_reply(requested: bool, accepted: bool, reason: str) -> Reply:
    """Return the answer to switching learning on or off (``reason``: why it was refused)."""
    return Reply(accepted, f'learning {"on" if requested else "off"}' if accepted else reason)


class LearnerCore:
    """The learner's policy, model and table file, kept in step with parameters and terrain."""

    def __init__(self, values: Mapping[str, Any], terrain: TerrainSource, *,
                 log: LogFn = no_log) -> None:
        """Build the policy from ``values`` and log where its tables come from."""
        self.values = dict(values)
        self.config = learner_config(self.values)
        self.terrain = terrain
        self.log = log
        self.loop = DecisionLoop(
            make_policy(self.config.method, self.config, learning=self.config.learning),
            learning=self.config.learning, auto_decide=self.values['auto_decide'], log=log)
        self.store = TableStore(self.config.table, log=log)
        #: A stance stamped ahead of the clock, held until its time (see :meth:`on_stance`).
        self.held: LegState | None = None
        log('info', self.startup_line())
        self.store.load(self.policy, self.model)

    @property
    def policy(self) -> Any:
        """The decision method in use."""
        return self.loop.policy

    @property
    def model(self) -> WalkingModel | None:
        """The walking model of the current terrain, or None."""
        return self.loop.model

    def startup_line(self) -> str:
        """Return the start-up log line: the method, learning, and where the tables come from."""
        return (f'decision method {self.policy.name}, learning '
                f'{"on" if self.config.learning else "off"}; {self.store.source(self.policy)}')

    # -- parameters ---------------------------------------------------------------------------
    def check_params(self, changes: Mapping[str, Any]) -> str:
        """Return '' if the changed values can be used, else the reason to refuse them."""
        values = {**self.values, **changes}
        refusal = shared_change_refusal(self.values, changes)
        if refusal:
            return refusal
        try:
            config = learner_config(values)
            if any(k in changes for k in MODEL_KEYS):
                model_geometry(values)
            if config.table and config.table != self.config.table:
                # Checked like at start: an existing file that is not our table is refused.
                check_table_path(config.table, self.model)
        except ValueError as error:
            return str(error)
        return ''

    def set_params(self, changes: Mapping[str, Any]) -> list[GaitDecision]:
        """Apply accepted changes (see :meth:`check_params`); return the decisions to publish."""
        values = {**self.values, **changes}
        config = learner_config(values)
        self.values = values
        self.loop.auto_decide = values['auto_decide']
        if config != self.config:
            new_table = config.table != self.config.table
            self._apply_config(config)
            if new_table:
                self.store = TableStore(config.table, log=self.log)
                self.store.load(self.policy, self.model)
        if any(k in changes for k in MODEL_KEYS):
            return self._rebuild_model()
        if changes.get('auto_decide') and self.loop.last is None \
                and self.loop.state is not None:
            # Switching auto_decide on answers the stance that is waiting (how a launcher
            # starts the walk once everything listens).
            return [d for d in (self.loop.decide()[0],) if d is not None]
        return []

    def _apply_config(self, config: LearnerConfig) -> None:
        """Rebuild the policy from a new configuration, keeping its tables and schedules."""
        old = self.policy
        policy = make_policy(config.method, config, learning=config.learning)
        restore_learning(policy, policy_tables(old),
                         old.schedule_state() if isinstance(old, ScheduledPolicy) else None)
        self.loop.set_policy(policy, learning=config.learning)
        self.config = config
        self.log('info', f'decision method {policy.name}, learning {config.learning}')

    # -- the terrain --------------------------------------------------------------------------
    def on_terrain(self) -> list[GaitDecision]:
        """Adopt the terrain source's new terrain; return the decisions to publish."""
        first = self.model is None
        # The table is loaded before a stance that came before the terrain is decided.
        decisions = self._rebuild_model(take_stance=not first)
        if first and self.model is not None:
            self.log('info', f'terrain model ready: {len(self.model.actions)} stable actions')
            self.store.load(self.policy, self.model)
            if self.loop.stance is not None:
                decisions += self.loop.take_stance(self.loop.stance)
        return decisions

    def on_refused_map(self) -> list[GaitDecision]:
        """Take note of a terrain the source refused; return the decisions to publish."""
        return self.loop.note_terrain(self.terrain.stamp_ns)

    def _rebuild_model(self, *, take_stance: bool = True) -> list[GaitDecision]:
        if self.terrain.terrain is None:
            return []
        model = model_from_values(self.terrain.terrain, self.values)
        # What a policy builds once per terrain (the composed controller's complexity
        # profile) is built now that the terrain is in, not inside the first decision.
        prepare_for(self.policy, model)
        return self.loop.set_model(model, self.terrain.stamp_ns, new_walk=self.terrain.new_walk,
                                   take_stance=take_stance)

    # -- the step loop ------------------------------------------------------------------------
    def on_stance(self, stance: LegState, now_ns: int | None = None) -> list[GaitDecision]:
        """Take a new stance (an old one is ignored); return the decisions to publish.

        A stance stamped after ``now_ns`` (this node's clock) is not taken before its time:
        it is held, and dropped if another stance comes in meanwhile (the real publisher's
        stamps are never ahead of the clock on one host, so such a stance lost the race to
        it); :meth:`tick` takes it when its time has come and nothing else came.
        """
        current = self.loop.stance
        if current is not None and stance.stamp_ns <= current.stamp_ns:
            return []  # an old stance (e.g. the history replayed to a restarted learner)
        if now_ns is not None and stance.stamp_ns > now_ns:
            if self.held is None or stance.stamp_ns > self.held.stamp_ns:
                self.held = stance
            return []
        if self.held is not None:
            self.log('info', f'dropped leg state {self.held.step}, stamped '
                             f'{self.held.stamp_ns / 1e9:.3f} s (ahead of the clock): stance '
                             f'{stance.step} came in before its time')
            self.held = None
        return self.loop.take_stance(stance)

    def tick(self, now_ns: int) -> list[GaitDecision]:
        """Take a held stance whose time has come; report a stance that waits too long."""
        self.loop.check_stall(now_ns)
        held = self.held
        if held is None or held.stamp_ns > now_ns:
            return []
        self.held = None
        return self.on_stance(held, now_ns)

    def on_outcome(self, outcome: StepOutcome) -> list[GaitDecision]:
        """Take note of a step outcome; return the decisions to publish."""
        return self.loop.on_outcome(outcome)

    # -- services -----------------------------------------------------------------------------
    def decide_now(self) -> Reply:
        """Decide for the current stance now, or say why not."""
        decision, reason = self.loop.decide()
        return Reply(not reason, reason or f'decided for stance {self.loop.stance.step}',
                     (decision,) if decision is not None else ())

    def save(self) -> str:
        """Save the tables to the ``table`` path; return '' or the reason nothing was saved."""
        return self.store.save(self.policy, self.model)

    def save_tables(self) -> Reply:
        """Save the tables on request; a refusal is also logged."""
        reason = self.save()
        if reason:
            self.log('error', reason)
        return Reply(not reason, reason or f'tables saved to {self.store.path}')

    def close(self) -> str:
        """Save the tables on shutdown unless a refused file must be kept; return the log line."""
        return self.store.save_on_shutdown(self.policy, self.model)
