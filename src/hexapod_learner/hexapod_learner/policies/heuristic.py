"""The exact heuristic: evaluate every admissible action on the model, take the best step.

The best step is the one with the largest immediate reward ``c = l ** n`` (body advance).
Ties are broken deterministically by the larger forward foot progress of the swing legs and
then by the lower action index.  When every move has zero reward (the body cannot advance
until some legs are put forward), the foot-progress tie-break is what repositions the legs.
"""

from __future__ import annotations

from dataclasses import dataclass

from hexapod_planner.model import Transition, WalkingModel, WalkState
from ..policy import best_by_heuristic, cache_for, deadlock_decision, Decision


@dataclass
class HeuristicConfig:
    """The exact heuristic has no parameters; the class keeps the factory uniform."""


class HeuristicPolicy:
    """Largest immediate reward over every admissible move (see module docstring)."""

    name = 'heuristic'

    def __init__(self, config: HeuristicConfig | None = None) -> None:
        """Build the policy (stateless)."""
        self.config = config or HeuristicConfig()
        self.evaluations = 0

    def decide(self, model: WalkingModel, state: WalkState) -> Decision:
        """Return the move with the largest reward, or a deadlock decision."""
        moves = cache_for(model).moves(state)
        self.evaluations += 1
        if not moves:
            return deadlock_decision(self.name)
        best = best_by_heuristic(moves)
        return Decision(best.action, self.name, best, {'candidates': len(moves)})

    def learn(self, model: WalkingModel, transition: Transition, next_state: WalkState) -> None:
        """Do nothing: the heuristic does not learn."""

    def reset(self) -> None:
        """Do nothing: the heuristic keeps no per-walk state."""
