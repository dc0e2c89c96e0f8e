"""The learner's step loop without ROS: stances in, gait decisions out, learning in between.

:class:`DecisionLoop` is what the learner node delegates to.  It takes each stance the
planner describes (a :class:`~hexapod_msgs_py.domain.LegState` carrying feet and body),
snaps it to the walking model, learns from the step that led there once the undercarriage
confirmed it executed that step, and decides for the new stance.  It knows which terrain
each stance was made on (:class:`~hexapod_planner.stance_sync.StanceGate`), so after a
LoadMap it waits for the new terrain instead of reporting that the stance does not fit, and
on a new walk epoch it forgets the old walk (the policy's per-walk state, the pending
decision) but keeps the tables.

A stance is fitted in the model of the route segment that the simulator's step outcome for
*that* stance names (by its stamp), never in the segment of whatever outcome came last, and
on a route it waits for that outcome: the planner's leg state can overtake the simulator's
outcome, and fitting a stance after a turn (or after a reset) in the previous segment's
model stalled the walk.  A stance that does not fit the model never replaces the current
one.  A stance that waits longer than :data:`STALL_WARN_S` is reported once as a WARN naming
what it waits for.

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

#: Seconds a stance may wait (for its outcome or terrain) before the wait is logged as a WARN.
STALL_WARN_S: float = 3.0
#: How many stances' segments are remembered.
SEGMENTS_KEPT: int = 64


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
        #: Stance stamp -> the route segment its step outcome named (None: the straight walk).
        self.segment_of: dict[int, Any] = {}
        #: The last step outcome named a route segment: a stance waits for its own outcome.
        self.on_route = False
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
        #: The current stance waits for the terrain it was made on, or for its step outcome.
        self.waiting = False
        #: Clock (ns) when the current wait began, and whether it was reported.
        self.waiting_since: int | None = None
        self.wait_reported = False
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
        self.model = self.segment_models.model(self._segment_of_stance())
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

    def _segment_of_stance(self) -> Any:
        """Return the route segment of the current stance (None: straight walk or unknown)."""
        return None if self.stance is None else self.segment_of.get(self.stance.stamp_ns)

    def waits_for(self) -> str:
        """Return what the current stance waits for, or '' when it does not wait."""
        if not self.waiting or self.stance is None:
            return ''
        if self.model is None:
            return 'the terrain (no map received yet)'
        if self.stance.stamp_ns not in self.segment_of and self.on_route:
            return "the simulator's step outcome that names its route segment"
        return f'the terrain of stamp {self.gate.terrain_of(self.stance.stamp_ns)} it was made on'

    def check_stall(self, now_ns: int) -> None:
        """Log once, as a WARN, a stance that has waited for more than :data:`STALL_WARN_S`."""
        if not self.waiting:
            self.waiting_since, self.wait_reported = None, False
            return
        if self.waiting_since is None:
            self.waiting_since = now_ns
        elif not self.wait_reported and now_ns - self.waiting_since > STALL_WARN_S * 1e9:
            self.wait_reported = True
            self.log('warning', f'stance {self.stance.step} has waited '
                                f'{(now_ns - self.waiting_since) / 1e9:.1f} s for '
                                f'{self.waits_for()}; no decision until it comes '
                                '(/hexapod/reset_episode restarts the walk)')

    # -- the step loop ------------------------------------------------------------------------
    def take_stance(self, stance: LegState) -> list[GaitDecision]:
        """Make ``stance`` current; learn from the last step and decide (auto_decide).

        A stance that does not fit the model leaves the current one in place.
        """
        previous = (self.stance, self.state, self.refused)
        self.stance = stance
        self.state = None
        self.refused = set()
        status = self.gate.status(stance.stamp_ns, self.terrain_stamp_ns)
        # On a route the stance's outcome names its segment: wait for it too.
        self.waiting = (self.model is None or status == 'wait'
                        or (self.on_route and stance.stamp_ns not in self.segment_of))
        if self.waiting:
            return []  # decided once its outcome and the terrain it was made on are in
        if len(stance.feet) != 6 or stance.body is None:
            self.log('error', f'leg state {stance.step} carries no stance (feet and body)')
            self.stance, self.state, self.refused = previous
            return []
        try:
            model = self.segment_models.model(self.segment_of.get(stance.stamp_ns))
            state = model.state_from_feet(stance.body[:2], stance.feet)
        except ValueError as error:
            if status == 'older':
                self.log('info', f'stance {stance.step} was made on an older terrain; waiting '
                                 "for the simulator's stance on the new one")
            else:
                self.log('error', f'stance {stance.step} does not fit the model ({error}): '
                                  'dropped, the current stance stays')
            self.stance, self.state, self.refused = previous
            return []
        self.model, self.state = model, state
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
        try:
            next_stamp = int(outcome.extras['next_stamp_ns'])
            terrain = int(outcome.extras['terrain_stamp_ns'])
            segment = segment_from_extras(outcome.extras)
        except (KeyError, ValueError):
            next_stamp = terrain = None
        if next_stamp is not None and terrain is not None:
            self.segment_of[next_stamp] = segment
            self.on_route = segment is not None
            while len(self.segment_of) > SEGMENTS_KEPT:
                del self.segment_of[min(self.segment_of)]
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
