"""Turning model transitions into gait decisions, and a small step loop over a backend.

The sim node receives :class:`~hexapod_msgs_py.domain.GaitDecision` values from the
planner; tests, the benchmark and the picture tools need the same without a ROS graph, so
:func:`decision_from_transition` makes one from a model transition and :func:`run_walk`
closes the loop: snap the measured stance to the model, let a chooser pick a transition,
execute it, repeat.  :func:`run_route` walks a planned route the same way, segment by
segment, turning in place between segments (:func:`hexapod_planner.turning.plan_turn`
executed step by step through the backend's interlock) and switching the backend to each
segment's walking model.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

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
    #: Why the run stopped: 'steps', 'goal', 'deadlock', 'refused' or 'unrepresentable'
    #: (routes also 'turn_failed' and 'turn_refused').
    stopped: str = ''
    #: Routes: the segment index of each decision (same length as ``decisions``).
    segments: list[int] = field(default_factory=list)
    #: Routes: each turn as ``(segment index it leads into, turn steps, outcomes)``.
    turns: list[tuple[int, list[Any], list[SimOutcome]]] = field(default_factory=list)
    #: Routes: why a turn could not be planned (empty otherwise).
    detail: str = ''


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


def run_route(backend: Backend, route: Any, *, steps: int, choose: Chooser = greedy_choice,
              reset: bool = True, turn_planner: Callable[..., list] | None = None) -> WalkLog:
    """Walk ``route`` (a :class:`hexapod_planner.route.Route`) on ``backend``.

    Each segment is walked by :func:`run_walk` with that segment's walking model (its end at
    the segment's length, the last one's at the goal line); where the heading changes the
    robot turns in place (:class:`~hexapod_sim.execution.route_follow.RouteFollower`).  ``steps``
    bounds the straight-walk steps of the whole route.
    """
    from .route_follow import RouteFollower

    if reset:
        backend.reset()
    log = WalkLog(footholds=[(x, y, leg) for leg, (x, y, _) in enumerate(backend.feet)],
                  trail=[backend.body_position])
    follower = RouteFollower(backend, route, turn_planner=turn_planner)
    log.turns = follower.turns
    remaining, seen = steps, 0
    entered = follower.begin()
    while True:
        for turn in follower.turns[seen:]:
            _add_turn(log, turn)
        seen = len(follower.turns)
        if not entered:
            log.stopped = 'turn_refused' if 'refused' in follower.failure else 'turn_failed'
            log.detail = follower.failure
            return log
        part = run_walk(backend, steps=remaining, choose=choose, reset=False)
        remaining -= len(part.decisions)
        log.decisions += part.decisions
        log.outcomes += part.outcomes
        log.segments += [follower.segment] * len(part.decisions)
        log.footholds += part.footholds[6:]  # run_walk starts with the standing feet
        log.trail += part.trail[1:]
        log.stopped = part.stopped
        if part.stopped != 'goal' or follower.last:
            return log
        entered = follower.advance()


def _add_turn(log: WalkLog, turn: tuple[int, list[Any], list[SimOutcome]]) -> None:
    """Add the footholds and body positions of a turn's executed steps to the log."""
    _, plan, outcomes = turn
    for step, outcome in zip(plan, outcomes):
        if outcome.executed:
            log.footholds.extend((x, y, leg) for leg in step.lifted
                                 for x, y, _ in [step.feet_after[leg]])
            log.trail.append(outcome.body_position)
