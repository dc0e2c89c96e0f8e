"""The learner's step loop without ROS: stances in, gait decisions out, learning in between.

:class:`DecisionLoop` is what the learner node delegates to.  It takes each stance the
planner describes (a :class:`~hexapod_msgs_py.domain.LegState` carrying feet and body),
snaps it to the walking model, learns from the step that led there once the undercarriage
confirmed it executed that step, and decides for the new stance.  It knows which terrain
each stance was made on (:class:`~hexapod_planner.stance_sync.StanceGate`), so after a
LoadMap it waits for the new terrain instead of reporting that the stance does not fit, and
on a new walk epoch it forgets the old walk (the policy's per-walk state, the pending
decision) but keeps the tables.

No rclpy: the node passes a ``log(level, text)`` callable and publishes what the methods
return.
"""

from __future__ import annotations

from typing import Any

from hexapod_msgs_py.domain import GaitDecision, LegState, StepOutcome
from hexapod_msgs_py.legs import index_to_action
from hexapod_msgs_py.node_tools import LogFn, no_log
from hexapod_planner.model import InadmissibleAction, WalkingModel, WalkState
from hexapod_planner.route import segment_from_extras, SegmentModels
from hexapod_planner.stance_sync import StanceGate
from .policy import best_by_heuristic, Decision


class DecisionLoop:
    """Decides gait steps for the stances of a walk and learns from the executed ones."""

    def __init__(self, policy: Any, *, learning: bool = True, auto_decide: bool = True,
                 log: LogFn = no_log) -> None:
        """Bind a policy; nothing is decided until a model and a stance are in."""
        self.policy = policy
        self.learning = learning
        self.auto_decide = auto_decide
        self.log = log
        #: The model of the current route segment (the straight walk's without a route).
        self.model: WalkingModel | None = None
        # Routes: the step outcome names each stance's segment model (see the sim node).
        self.segment_models: SegmentModels | None = None
        self.segment: Any = None
        #: The model the last decision was made in (a step may end a route segment).
        self.decided_model: WalkingModel | None = None
        #: Stamp of the newest terrain received (the model's, or a refused one's).
        self.terrain_stamp_ns: int | None = None
        self.stance: LegState | None = None
        self.state: WalkState | None = None
        self.last: tuple[LegState, WalkState, Decision] | None = None
        self.refused: set[int] = set()
        #: Stance stamp -> action, for the decisions the undercarriage reported as executed.
        self.executed: dict[int, int] = {}
        self.gate = StanceGate()
        #: The current stance waits for the terrain it was made on.
        self.waiting = False
        self.decisions = 0

    # -- configuration ------------------------------------------------------------------------
    def set_policy(self, policy: Any, *, learning: bool) -> None:
        """Use another policy (a change of method or configuration)."""
        self.policy, self.learning = policy, learning
        self.last = None

    def set_model(self, model: WalkingModel, terrain_stamp_ns: int | None, *,
                  new_walk: bool = False, take_stance: bool = True) -> list[GaitDecision]:
        """Use a new model (new terrain or parameters); return the decisions to publish.

        ``new_walk``: the terrain began a new walk epoch: the policy's per-walk state and the
        old walk's stance are dropped (the tables stay).
        """
        self.segment_models = SegmentModels(model)
        self.model = self.segment_models.model(self.segment)
        self.terrain_stamp_ns = terrain_stamp_ns
        self.last = None
        if new_walk:
            self.policy.reset()
            self.executed.clear()
            if self.stance is not None and self.gate.is_before_walk(self.stance.stamp_ns,
                                                                    terrain_stamp_ns):
                self.stance, self.state = None, None
        if take_stance and self.stance is not None:
            return self.take_stance(self.stance)
        return []

    def note_terrain(self, terrain_stamp_ns: int | None) -> list[GaitDecision]:
        """Record the stamp of a terrain received but not adopted (refused); decide if waiting."""
        self.terrain_stamp_ns = terrain_stamp_ns
        if self.waiting and self.model is not None and self.stance is not None:
            return self.take_stance(self.stance)
        return []

    # -- the step loop ------------------------------------------------------------------------
    def take_stance(self, stance: LegState) -> list[GaitDecision]:
        """Make ``stance`` current; learn from the last step and decide (auto_decide)."""
        self.stance = stance
        self.state = None
        self.refused = set()
        status = self.gate.status(stance.stamp_ns, self.terrain_stamp_ns)
        self.waiting = self.model is None or status == 'wait'
        if self.waiting:
            return []  # decided once the terrain it was made on is in
        if len(stance.feet) != 6 or stance.body is None:
            self.log('error', f'leg state {stance.step} carries no stance (feet and body)')
            return []
        self.model = self.segment_models.model(self.segment)
        try:
            self.state = self.model.state_from_feet(stance.body[:2], stance.feet)
        except ValueError as error:
            if status == 'older':
                self.log('info', f'stance {stance.step} was made on an older terrain; waiting '
                                 "for the simulator's stance on the new one")
            else:
                self.log('error', f'stance {stance.step} does not fit the model: {error}')
            return []
        self._learn_from_last(stance)
        if not self.auto_decide:
            return []
        decision, _ = self.decide()
        return [decision] if decision is not None else []

    def _learn_from_last(self, stance: LegState) -> None:
        if self.last is None or not self.learning:
            return
        previous, _, decision = self.last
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
            self.log('warning', f'could not learn from step {previous.step}: {error}')

    def decide(self, exclude: set[int] | None = None) -> tuple[GaitDecision | None, str]:
        """Decide for the current stance; return the decision or None and why not."""
        if self.model is None or self.state is None or self.stance is None:
            return None, 'no stance to decide for yet'
        if exclude:
            moves = tuple(t for t in self.model.evaluate_all(self.state)
                          if t.moved and t.action not in exclude)
            decision = (Decision(best_by_heuristic(moves).action, 'heuristic',
                                 best_by_heuristic(moves)) if moves else None)
        else:
            decision = self.policy.decide(self.model, self.state)
        if decision is None or decision.transition is None:
            reason = f'stance {self.stance.step}: no admissible step moves the robot (deadlock)'
            self.log('warning', reason)
            return None, reason
        t = decision.transition
        message = GaitDecision(
            step=self.stance.step, stamp_ns=self.stance.stamp_ns, lift=index_to_action(t.action),
            targets=self.model.feet_points(t.next_state), body_advance=t.advance,
            method=decision.method, margin=t.margin)
        self.last = (self.stance, self.state, decision)
        self.decided_model = self.model
        self.decisions += 1
        return message, ''

    def on_outcome(self, outcome: StepOutcome) -> list[GaitDecision]:
        """Take note of what the undercarriage did; on a refusal decide again without that action."""  # noqa: E501 (one-line summary; shortening would reword it)
        if 'next_step' in outcome.extras:
            self.segment = segment_from_extras(outcome.extras)
        try:
            next_stamp = int(outcome.extras['next_stamp_ns'])
            terrain = int(outcome.extras['terrain_stamp_ns'])
        except (KeyError, ValueError):
            next_stamp = terrain = None
        if next_stamp is not None and terrain is not None:
            self.gate.note(next_stamp, terrain)
            if self.waiting and self.model is not None and self.stance is not None \
                    and next_stamp == self.stance.stamp_ns:
                # The stance was waiting for word of its terrain.
                return self.take_stance(self.stance)
        if outcome.executed and self.last is not None \
                and outcome.stamp_ns == self.last[0].stamp_ns:
            if len(self.executed) > 64:  # confirmations nobody learnt from (learning off)
                self.executed.clear()
            self.executed[outcome.stamp_ns] = self.last[2].action
        if (outcome.executed or self.stance is None or self.last is None
                or (outcome.step, outcome.stamp_ns) != (self.stance.step, self.stance.stamp_ns)
                or outcome.reason.startswith('reset')):
            return []
        # The undercarriage refused our decision: try the best other move, once per action.
        action = self.last[2].action
        self.refused.add(action)
        self.log('warning', f'decision for step {outcome.step} refused ({outcome.reason}); '
                            'deciding again without that action')
        self.last = None
        decision, _ = self.decide(exclude=set(self.refused))
        return [decision] if decision is not None else []
