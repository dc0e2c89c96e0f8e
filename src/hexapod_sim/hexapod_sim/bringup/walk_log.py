"""The walk's step log: one JSON line per step, joined from the step loop's messages.

Pure Python over the domain values of :mod:`hexapod_msgs_py.domain`; the launcher's monitor
feeds it what it receives and it writes a record once the outcome of a step is in.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import json
import math
from pathlib import Path
from typing import Any, IO

from hexapod_msgs_py.domain import GaitDecision, LegState, StepOutcome
from hexapod_msgs_py.legs import action_names, action_to_index, LEG_NAMES
from ..execution.landing import landing_figures


@dataclass
class WalkSummary:
    """What the walk achieved so far."""

    steps: int = 0
    refused: int = 0
    distance: float = 0.0
    start_x: float | None = None
    body_x: float | None = None
    reached_goal: bool = False
    deadlock: bool = False
    forbidden_footholds: int = 0
    min_margin: float = math.inf
    methods: dict[str, int] = field(default_factory=dict)
    #: Routes: turns made, their steps, the smallest margin of a turn step, the last segment.
    turns: int = 0
    turn_steps: int = 0
    turn_min_margin: float = math.inf
    segment: int | None = None
    #: The landing check: the smallest measured pad-to-forbidden gap of the walk (metres,
    #: straight and turn steps), the measured feet found inside the safety margin, and the
    #: executed steps that reported no landing figures (nothing then proves the count).
    min_landing_gap: float = math.inf
    landing_inside: int = 0
    landing_unmeasured: int = 0

    def as_dict(self) -> dict[str, Any]:
        """Return the summary as JSON-ready values."""
        out = dict(self.__dict__)
        for key in ('min_margin', 'turn_min_margin', 'min_landing_gap'):
            out[key] = None if math.isinf(out[key]) else out[key]
        return out


class StepLog:
    """Joins leg states, decisions and outcomes by step index into JSON-line records."""

    def __init__(self, stream: IO[str] | None = None) -> None:
        """Write records to ``stream`` (or only keep them in memory)."""
        self.stream = stream
        self.states: dict[int, LegState] = {}
        self.decisions: dict[int, GaitDecision] = {}
        self.outcomes: list[StepOutcome] = []
        self.records: list[dict[str, Any]] = []
        self.summary = WalkSummary()

    def add_state(self, state: LegState) -> list[dict[str, Any]]:
        """Remember the leg state of a stance; return the records it completes."""
        self.states[state.step] = state
        if state.body is not None:
            if self.summary.start_x is None:
                self.summary.start_x = state.body[0]
            self.summary.body_x = state.body[0]
        return self._flush()

    def add_decision(self, decision: GaitDecision) -> list[dict[str, Any]]:
        """Remember the decision that answers a stance; return the records it completes."""
        self.decisions[decision.step] = decision
        return self._flush()

    def add_outcome(self, outcome: StepOutcome) -> list[dict[str, Any]]:
        """Count an outcome and return the records it completes (none for a reset outcome).

        The three parts of a step travel on three topics and may arrive in any order; a
        record is written once the decision and the outcome of a step and its leg state are in.
        """
        if outcome.reason.startswith('reset'):
            return []
        s = self.summary
        s.reached_goal = s.reached_goal or outcome.reached_goal
        s.deadlock = s.deadlock or outcome.deadlock
        if outcome.executed:
            s.steps += 1
            s.distance += outcome.body_advance
            s.min_margin = min(s.min_margin, outcome.margin)
            s.forbidden_footholds += int(outcome.forbidden_contact)
            gap, inside = landing_figures(outcome.extras)
            if gap is None:
                s.landing_unmeasured += 1
            else:
                s.min_landing_gap = min(s.min_landing_gap, gap)
            s.landing_inside += inside
            turn = _turn_of(outcome)
            if turn is not None:
                s.turns += 1
                s.turn_steps += turn['steps']
                if turn['min_margin'] is not None:
                    s.turn_min_margin = min(s.turn_min_margin, turn['min_margin'])
            segment = _number(outcome.extras.get('segment'), int)
            if segment is not None:
                s.segment = segment
        else:
            s.refused += 1
        self.outcomes.append(outcome)
        return self._flush()

    def _flush(self, *, force: bool = False) -> list[dict[str, Any]]:
        done, waiting = [], []
        for outcome in self.outcomes:
            decision = self.decisions.get(outcome.step)
            state = self.states.get(outcome.step)
            if decision is not None and (state is not None or force):
                done.append(self._record(outcome, decision, state))
            else:
                waiting.append(outcome)
        self.outcomes = waiting
        return done

    def close(self) -> list[dict[str, Any]]:
        """Write what is still waiting for its leg state (at the end of the walk)."""
        return self._flush(force=True)

    def _record(self, outcome: StepOutcome, decision: GaitDecision,
                state: LegState | None) -> dict[str, Any]:
        if outcome.executed:
            methods = self.summary.methods
            methods[decision.method] = methods.get(decision.method, 0) + 1
        index = action_to_index(decision.lift)
        record = {
            'step': outcome.step,
            'stamp_ns': outcome.stamp_ns,
            'state': None if state is None else {
                'p': dict(zip(LEG_NAMES, state.p)), 'r': dict(zip(LEG_NAMES, state.r)),
                'body': state.body, 'feet': dict(zip(LEG_NAMES, state.feet))},
            'decision': {
                'action': action_names(index), 'action_index': index,
                'lift': dict(zip(LEG_NAMES, decision.lift)), 'method': decision.method,
                'target_footholds': dict(zip(LEG_NAMES, decision.targets)),
                'predicted_advance': decision.body_advance, 'predicted_margin': decision.margin},
            'outcome': {
                'executed': outcome.executed, 'reason': outcome.reason,
                'body_advance': outcome.body_advance, 'margin': outcome.margin,
                'actual_footholds': dict(zip(LEG_NAMES, outcome.feet)),
                'forbidden_contact': outcome.forbidden_contact,
                'reached_goal': outcome.reached_goal, 'deadlock': outcome.deadlock},
            'landing': _landing_of(outcome.extras),
            'reward': float(outcome.extras.get('reward', outcome.body_advance)),
            'margin': outcome.margin,
        }
        after = _number(outcome.extras.get('segment'), int)
        if after is not None:
            # Routes: the segment the step was walked on; a step that ended a segment is
            # followed by the turn into the next one (its steps in the record).
            turn = _turn_of(outcome) if outcome.executed else None
            record['segment'] = after - 1 if turn is not None and after > 0 else after
            if turn is not None:
                record['turn'] = {'into_segment': after, **turn}
                feet = _turn_feet(outcome.extras)
                if feet is not None:
                    record['turn']['feet'] = feet
        self.records.append(record)
        if self.stream is not None:
            self.stream.write(json.dumps(record) + '\n')
            self.stream.flush()
        return record


def _number(text: Any, kind: type) -> Any:
    """Return ``text`` as a number of ``kind``, or None when it is missing or not one."""
    try:
        return kind(text) if text not in (None, '') else None
    except (TypeError, ValueError):
        return None


def _turn_of(outcome: StepOutcome) -> dict[str, Any] | None:
    """Return the turn a step outcome reports (steps, smallest margin), or None."""
    steps = _number(outcome.extras.get('turn_steps'), int)
    if steps is None:
        return None
    return {'steps': steps, 'min_margin': _number(outcome.extras.get('turn_min_margin'), float)}


def _landing_of(extras: dict[str, str]) -> dict[str, Any]:
    """Return the landing check a step outcome reports (gap, feet inside, placed again)."""
    gap, inside = landing_figures(extras)
    out: dict[str, Any] = {'gap': gap, 'inside': inside,
                           'replaced': [leg for leg in extras.get('landing_replaced', '')
                                        .split(',') if leg]}
    problem = extras.get('landing_problem') or extras.get('turn_landing_problem')
    if problem:
        out['problem'] = problem
    return out


def _turn_feet(extras: dict[str, str]) -> list[Any] | None:
    """Return every turn step's lifted legs, targets and measured feet, or None if not sent."""
    try:
        feet = json.loads(extras.get('turn_feet', ''))
    except ValueError:
        return None
    return feet if isinstance(feet, list) else None


def read_log(path: str | Path) -> list[dict[str, Any]]:
    """Read a step log written by :class:`StepLog`."""
    with open(path) as stream:
        return [json.loads(line) for line in stream if line.strip()]
