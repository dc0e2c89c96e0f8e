"""Safe policy improvement over the exact heuristic: leave its move only where no step is lost.

``H(s)`` is the number of steps the exact heuristic takes from stance ``s`` to the goal on
the walking model (None when it never gets there: a deadlock, a step that changes nothing,
a cycle).  The heuristic is a fixed function of the stance and the model is deterministic,
so ``H(s) = 1 + H(h(s))`` for the stance ``h(s)`` its move reaches, and one walk of the
heuristic gives ``H`` of every stance on it (:class:`HeuristicStepsToGo` keeps them per
model).

The rule (:func:`safe_move`): at a stance ``s`` where ``H(s)`` is known, a proposed move to
``s'`` is taken only if ``1 + H(s') <= H(s)``; otherwise the heuristic's move is.  Either
way ``steps so far + H(current stance)`` never grows along the walk, so a walk that starts
at ``s0`` reaches the goal in at most ``H(s0)`` steps: it never takes more steps than the
heuristic-only walk from the same stance (the rollout algorithm's improvement property,
Bertsekas).  Where ``H(s)`` is None the heuristic does not reach the goal from ``s`` and any
proposal is taken.  The guarantee holds on the model; a robot whose measured feet put it in
another stance than the model predicted starts the comparison again from that stance.
"""

from __future__ import annotations

from typing import Optional
import weakref

from hexapod_planner.model import Transition, WalkingModel, WalkState
from ..policy import cache_for

#: Steps a heuristic walk is followed for at most (beyond it: never reaches the goal).
MAX_ROLLOUT = 10_000


class HeuristicStepsToGo:
    """``H(s)``: the heuristic's steps from a stance to the goal, memoised per model."""

    def __init__(self) -> None:
        """Start with no model known."""
        self._memo: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
        #: Stances whose heuristic move this measure evaluated (its cost, for the benchmarks).
        self.rolled = 0

    def table(self, model: WalkingModel) -> dict[WalkState, Optional[int]]:
        """Return the memo of a model (stance -> ``H``)."""
        memo = self._memo.get(model)
        if memo is None:
            memo = self._memo[model] = {}
        return memo

    def __call__(self, model: WalkingModel, state: WalkState) -> Optional[int]:
        """Return ``H(state)``; walk the heuristic on the model until a known stance."""
        memo = self.table(model)
        if state in memo:
            return memo[state]
        info_of = cache_for(model).info
        path: list[WalkState] = []
        on_path: set[WalkState] = set()
        current = state
        value: Optional[int] = None
        while True:
            if current in memo:
                value = memo[current]
                break
            if current in on_path or len(path) >= MAX_ROLLOUT:
                value = None  # a cycle, or a walk that does not end: never the goal
                break
            info = info_of(current)
            self.rolled += 1
            if info.goal:
                value = memo[current] = 0
                break
            if not info.ranked:
                value = memo[current] = None
                break
            path.append(current)
            on_path.add(current)
            current = info.ranked[0].next_state
        for stance in reversed(path):
            value = None if value is None else value + 1
            memo[stance] = value
        return memo[state]


def loses_no_step(steps_to_go: HeuristicStepsToGo, model: WalkingModel, state: WalkState,
                  move: Transition) -> bool:
    """Return whether ``1 + H(s') <= H(s)`` for a move (or ``H(s)`` is None: nothing to lose)."""
    here = steps_to_go(model, state)
    if here is None:
        return True
    after = steps_to_go(model, move.next_state)
    return after is not None and after + 1 <= here


def safe_move(steps_to_go: HeuristicStepsToGo, model: WalkingModel, state: WalkState,
              proposed: Transition) -> tuple[Transition, bool]:
    """Return the move to make and whether the proposal was overruled (module docstring)."""
    heuristic = cache_for(model).info(state).ranked[0]
    if proposed.action == heuristic.action or loses_no_step(steps_to_go, model, state,
                                                            proposed):
        return proposed, False
    return heuristic, True
