"""Pairs the parts of one stance that arrive on separate topics, by the stance's stamp.

The simulator publishes each stance as footholds (PoseArray), odometry and the latched step
outcome that names the stance's step index, all stamped with the stance time.  Messages may
arrive in any order; a stance is complete when all three parts of one stamp are in.  Parts
of older stamps are dropped, so a consumer never mixes two stances.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Stance:
    """One complete stance as published by the simulator."""

    step: int
    stamp_ns: int
    feet: tuple[tuple[float, float, float], ...]
    body: tuple[float, float, float]


class StanceSync:
    """Collects ``feet``, ``body`` and ``step`` parts keyed by stamp; yields complete stances."""

    PARTS = ('feet', 'body', 'step')

    def __init__(self, keep: int = 8) -> None:
        """Keep at most ``keep`` incomplete stamps."""
        self._parts: dict[int, dict[str, Any]] = {}
        self._keep = keep
        self.last_stamp_ns = -1

    def add(self, part: str, stamp_ns: int, value: Any) -> Stance | None:
        """Store one part; return the stance once its three parts are in (each stance once)."""
        if part not in self.PARTS:
            raise ValueError(f'part: expected one of {self.PARTS}, got {part!r}')
        if stamp_ns <= self.last_stamp_ns:
            return None  # an older stance than one already delivered: stale
        parts = self._parts.setdefault(stamp_ns, {})
        parts[part] = value
        if len(parts) < len(self.PARTS):
            while len(self._parts) > self._keep:
                del self._parts[min(self._parts)]
            return None
        for stamp in [s for s in self._parts if s <= stamp_ns]:
            del self._parts[stamp]
        self.last_stamp_ns = stamp_ns
        return Stance(step=int(parts['step']), stamp_ns=stamp_ns, feet=tuple(parts['feet']),
                      body=tuple(parts['body']))
