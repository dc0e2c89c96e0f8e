"""Turning model transitions into gait decisions, and a small step loop over a backend.

The sim node receives :class:`~hexapod_msgs_py.domain.GaitDecision` values from the
planner; tests, the benchmark and the picture tools need the same without a ROS graph, so
:func:`decision_from_transition` makes one from a model transition and :func:`run_walk`
closes the loop: snap the measured stance to the model, let a chooser pick a transition,
execute it, repeat.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

from hexapod_msgs_py.domain import GaitDecision, Point3
from hexapod_msgs_py.legs import index_to_action
from hexapod_planner.model import Transition, WalkingModel, WalkState
from .backends import Backend
from .outcome import SimOutcome

#: A chooser picks one transition among the admissible ones of a stance (None: stop).
Chooser = Callable[[WalkingModel, WalkState, list[Transition]], Transition | None]


def decision_from_transition(model: WalkingModel, transition: Transition, *, step: int,
                             stamp_ns: int = 0, method: str = 'heuristic') -> GaitDecision:
    """Return the gait decision that asks a backend to make a model transition."""
    return GaitDecision(step=step, stamp_ns=stamp_ns, lift=index_to_action(transition.action),
                        targets=model.feet_points(transition.next_state),
                        body_advance=transition.advance, method=method, margin=transition.margin)


def greedy_choice(model: WalkingModel, state: WalkState,
                  transitions: list[Transition]) -> Transition | None:
    """Pick the largest advance, then the most foot progress (the one-step heuristic)."""
    moving = [t for t in transitions if t.moved]
    if not moving:
        return None
    return max(moving, key=lambda t: (t.advance, t.foot_progress, -t.action))


@dataclass
class WalkLog:
    """What a run did: the decisions, their outcomes and every foothold used."""

    decisions: list[GaitDecision] = field(default_factory=list)
    outcomes: list[SimOutcome] = field(default_factory=list)
    #: The start stance's feet followed by every executed swing target: ``(x, y, leg)``.
    footholds: list[tuple[float, float, int]] = field(default_factory=list)
    #: Body positions after reset and after every executed step.
    trail: list[Point3] = field(default_factory=list)
    #: Why the run stopped: 'steps', 'goal', 'deadlock', 'refused' or 'unrepresentable'.
    stopped: str = ''


def run_walk(backend: Backend, *, steps: int, choose: Chooser = greedy_choice,
             reset: bool = True, stop_on_refusal: bool = True) -> WalkLog:
    """Walk up to ``steps`` steps on ``backend`` with ``choose`` picking each transition."""
    model = backend.model
    if reset:
        backend.reset()
    log = WalkLog(footholds=[(x, y, leg) for leg, (x, y, _) in enumerate(backend.feet)],
                  trail=[backend.body_position])
    for index in range(steps):
        state = backend.model_state()
        if state is None:
            log.stopped = 'unrepresentable'
            return log
        if model.is_goal(state):
            log.stopped = 'goal'
            return log
        transition = choose(model, state, model.evaluate_all(state))
        if transition is None:
            log.stopped = 'deadlock'
            return log
        decision = decision_from_transition(model, transition, step=backend.stance_index)
        outcome = backend.execute(decision)
        log.decisions.append(decision)
        log.outcomes.append(outcome)
        if not outcome.executed:
            if stop_on_refusal:
                log.stopped = 'refused'
                return log
            continue
        log.footholds.extend((x, y, leg) for leg, ((x, y, _), up)
                             in enumerate(zip(decision.targets, decision.lift)) if up)
        log.trail.append(outcome.body_position)
    log.stopped = 'steps'
    return log
