"""The T-map production system (the source's Alg. 1): remember what the heuristic decided.

``T(p, r, t)`` counts, for each 12-D state key, how often action ``t`` was stored.  On a known
key the most counted action is used with no search (a *hit*); otherwise the exact heuristic
decides and ``T(p, r, t) += 1`` stores its choice (a *miss*).  Because the key is a coarse
discretisation of the stance, a stored action may not be admissible, or may not move, in the
exact stance at hand: such a hit is *refused* and handled as a miss, so the T-map never
makes an unsafe step.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Collection

from hexapod_planner.model import Transition, WalkingModel, WalkState
from .heuristic import HeuristicPolicy
from ..policy import cache_for, Decision
from ..tables import CountTable


@dataclass
class TMapConfig:
    """Parameters of the T-map."""

    #: Store the heuristic's decision on a miss (``T += 1``); off: use the table read-only.
    learning: bool = True


class TMapPolicy:
    """Alg. 1: stored action on a hit, the exact heuristic (and ``T += 1``) on a miss."""

    name = 'tmap'

    def __init__(self, config: TMapConfig | None = None, *,
                 table: CountTable | None = None) -> None:
        """Build the policy over a (possibly pre-filled) table."""
        self.config = config or TMapConfig()
        self.table = table if table is not None else CountTable()
        self.heuristic = HeuristicPolicy()
        self.hits = 0
        self.misses = 0
        self.refused = 0

    @property
    def learning(self) -> bool:
        """Whether misses are stored."""
        return self.config.learning

    @learning.setter
    def learning(self, value: bool) -> None:
        self.config.learning = bool(value)

    @property
    def hit_rate(self) -> float:
        """Fraction of decisions that were hits (0 before the first decision)."""
        total = self.hits + self.misses
        return self.hits / total if total else 0.0

    def lookup(self, key: int) -> int | None:
        """Return the stored action of a state key, None if the key is unknown."""
        return self.table.best(key)

    def lookup_admissible(self, key: int, admissible: Collection[int]) -> int | None:
        """Return the stored action of a key if it is in ``admissible``, else None.

        The hit path of a node that receives the leg state ``(p, r)`` and the admissible
        action set as messages: no model needed; count a miss and fall back on None.
        """
        action = self.table.best(key)
        if action is not None and action in admissible:
            self.hits += 1
            return action
        self.misses += 1
        if action is not None:
            self.refused += 1
        return None

    def decide(self, model: WalkingModel, state: WalkState) -> Decision:
        """Return the stored action on a hit, else the heuristic's (stored when learning)."""
        cache = cache_for(model)
        key = cache.key(state)
        action = self.table.best(key)
        if action is not None:
            transition = cache.move(state, action)
            if transition is not None:
                self.hits += 1
                return Decision(action, 'tmap', transition, {'hit': True, 'key': key})
            self.refused += 1
        self.misses += 1
        decision = self.heuristic.decide(model, state)
        if decision.transition is not None and self.config.learning:
            self.table.add(key, decision.action)
        info = dict(decision.info, hit=False, key=key, refused=action is not None)
        return Decision(decision.action, decision.method, decision.transition, info)

    def learn(self, model: WalkingModel, transition: Transition, next_state: WalkState) -> None:
        """Do nothing: the T-map learns in :meth:`decide`, on each miss."""

    def reset(self) -> None:
        """Zero the hit statistics of this walk (the table is kept)."""
        self.hits = self.misses = self.refused = 0

    @property
    def tables(self) -> dict[str, CountTable]:
        """The tables to save, by name."""
        return {'tmap': self.table}

    def set_tables(self, tables: dict) -> None:
        """Replace the tables with loaded ones (missing names keep the current table)."""
        if 'tmap' in tables:
            self.table = tables['tmap']

    def stats(self) -> dict[str, float]:
        """Return hit statistics and the table size."""
        return {'hits': self.hits, 'misses': self.misses, 'refused': self.refused,
                'hit_rate': self.hit_rate, 'entries': len(self.table),
                'states': self.table.states}
