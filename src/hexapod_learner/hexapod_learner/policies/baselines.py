"""Baselines: the cyclic tripod gait and a uniform random choice among the moves.

The cyclic tripod lifts (R1, L2, R3) and (L1, R2, L3) in turn.  With ``fixed_footholds``
(the default, the classic cyclic gait of :mod:`hexapod_planner.tripod`) each swing foot goes
to the front limit of its workspace whatever lies there; otherwise the model's adaptive
landing is used but the leg sequence stays cyclic.  When the tripod of the phase is not
statically stable, needs a forbidden foothold or makes no progress, the decision carries no
transition and ``info['reason']`` says why: the deadlock and forbidden-foothold failures of
cyclic gaits on a minefield that the acyclic (free) gait avoids.
"""

from __future__ import annotations

from dataclasses import dataclass
import random

from hexapod_planner.actions import TRIPOD_A, TRIPOD_B
from hexapod_planner.model import Transition, WalkingModel, WalkState
from hexapod_planner.tripod import cyclic_tripod_step
from ..policy import cache_for, deadlock_decision, Decision


@dataclass
class TripodConfig:
    """Parameters of the cyclic tripod baseline."""

    #: Swing feet to the fixed front limit of their workspace (the classic cyclic gait);
    #: off: the model's forward-most foothold, with the cyclic leg sequence kept.
    fixed_footholds: bool = True


class TripodPolicy:
    """The cyclic tripod gait: TRIPOD_A on even steps, TRIPOD_B on odd ones."""

    name = 'tripod'

    def __init__(self, config: TripodConfig | None = None) -> None:
        """Start at phase 0 (TRIPOD_A)."""
        self.config = config or TripodConfig()
        self.phase = 0
        self.failures: list[str] = []

    def decide(self, model: WalkingModel, state: WalkState) -> Decision:
        """Return the tripod of the phase, or a decision without transition saying why not."""
        action = TRIPOD_A if self.phase % 2 == 0 else TRIPOD_B
        if self.config.fixed_footholds:
            step = cyclic_tripod_step(model, state, self.phase)
            transition, reason = step.transition, step.failure
        else:
            transition = cache_for(model).transitions(state).get(action)
            reason = ''
            if transition is None:
                reason = 'unstable: the tripod is not admissible in this stance'
            elif not transition.moved:
                transition, reason = None, 'deadlock'
        if transition is None:
            self.failures.append(reason)
            return Decision(action, self.name, None, {'reason': reason, 'phase': self.phase})
        self.phase += 1
        return Decision(action, self.name, transition, {'phase': self.phase - 1})

    def learn(self, model: WalkingModel, transition: Transition, next_state: WalkState) -> None:
        """Do nothing: the tripod does not learn."""

    def reset(self) -> None:
        """Start again at phase 0."""
        self.phase = 0
        self.failures = []


@dataclass
class RandomConfig:
    """Parameters of the random baseline."""

    #: Seed of the random generator (None: from the operating system).
    seed: int | None = None


class RandomPolicy:
    """A uniform random choice among the moves (admissible actions that change the stance)."""

    name = 'random'

    def __init__(self, config: RandomConfig | None = None) -> None:
        """Seed the generator."""
        self.config = config or RandomConfig()
        self.rng = random.Random(self.config.seed)

    def decide(self, model: WalkingModel, state: WalkState) -> Decision:
        """Return a uniformly drawn move."""
        moves = cache_for(model).moves(state)
        if not moves:
            return deadlock_decision(self.name)
        chosen = moves[self.rng.randrange(len(moves))]
        return Decision(chosen.action, self.name, chosen, {'candidates': len(moves)})

    def learn(self, model: WalkingModel, transition: Transition, next_state: WalkState) -> None:
        """Do nothing: the random policy does not learn."""

    def reset(self) -> None:
        """Re-seed the generator, so that a seeded walk repeats."""
        self.rng.seed(self.config.seed)
