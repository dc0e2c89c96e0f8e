"""Pairs the parts of one stance that arrive on separate topics, by the stance's stamp.

The simulator publishes each stance as footholds (PoseArray), odometry and the latched step
outcome that names the stance's step index, all stamped with the stance time.  Messages may
arrive in any order; a stance is complete when all three parts of one stamp are in.  Parts
of older stamps are dropped, so a consumer never mixes two stances.

A complete stance stamped after the consumer's clock is not delivered before its time: the
real publisher's stamps are never ahead of the clock on one host, so such a stance is held,
and dropped if a stance stamped in time completes meanwhile (it lost the race to the real
publisher); :meth:`StanceSync.tick` delivers it once its time has come and nothing else did.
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
        #: A complete stance stamped ahead of the clock, held until its time.
        self.held: Stance | None = None
        #: The held stance the last :meth:`add` dropped (for the consumer's log), else None.
        self.dropped: Stance | None = None

    def add(self, part: str, stamp_ns: int, value: Any,
            now_ns: int | None = None) -> Stance | None:
        """Store one part; return the stance once its three parts are in (each stance once).

        With ``now_ns`` (the consumer's clock), a stance stamped after it is held instead.
        """
        self.dropped = None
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
        stance = Stance(step=int(parts['step']), stamp_ns=stamp_ns, feet=tuple(parts['feet']),
                        body=tuple(parts['body']))
        if now_ns is not None and stamp_ns > now_ns:
            del self._parts[stamp_ns]
            if self.held is None or stamp_ns > self.held.stamp_ns:
                self.held = stance
            return None
        for stamp in [s for s in self._parts if s <= stamp_ns]:
            del self._parts[stamp]
        self.dropped, self.held = self.held, None
        self.last_stamp_ns = stamp_ns
        return stance

    def tick(self, now_ns: int) -> Stance | None:
        """Deliver the held stance once its time has come (each stance once), else None."""
        held = self.held
        if held is None or held.stamp_ns > now_ns:
            return None
        self.held = None
        if held.stamp_ns <= self.last_stamp_ns:
            return None
        for stamp in [s for s in self._parts if s <= held.stamp_ns]:
            del self._parts[stamp]
        self.last_stamp_ns = held.stamp_ns
        return held

    def reset(self) -> None:
        """Forget every part, the held stance and the last stamp (a new walk epoch began)."""
        self._parts.clear()
        self.held = None
        self.last_stamp_ns = -1


class StanceGate:
    """Knows which terrain each stance was made on, so a node uses a stance with its terrain.

    The simulator names, in its step outcome's extras, the stamp of the terrain a stance was
    made on (``terrain_stamp_ns``).  Terrain and stance travel on different topics, so after
    a LoadMap a node may hear of the new stance before the new terrain: it then waits
    (:meth:`status` ``'wait'``) instead of fitting the stance to the old terrain.
    """

    def __init__(self, keep: int = 64) -> None:
        """Remember the terrain of the ``keep`` newest stances."""
        self._terrain_of: dict[int, int] = {}
        self._keep = keep

    def note(self, stance_stamp_ns: int, terrain_stamp_ns: int) -> None:
        """Record that the stance of ``stance_stamp_ns`` was made on terrain ``terrain_stamp_ns``."""  # noqa: E501 (one-line summary; shortening would reword it)
        self._terrain_of[stance_stamp_ns] = terrain_stamp_ns
        while len(self._terrain_of) > self._keep:
            del self._terrain_of[min(self._terrain_of)]

    def terrain_of(self, stance_stamp_ns: int) -> int | None:
        """Return the stamp of the terrain the stance was made on, or None if not known."""
        return self._terrain_of.get(stance_stamp_ns)

    def is_before_walk(self, stance_stamp_ns: int, terrain_stamp_ns: int | None) -> bool:
        """Return whether a stance was made on a terrain older than ``terrain_stamp_ns``.

        False when the stance's terrain is not known (a stance that names none is kept).
        """
        made_on = self.terrain_of(stance_stamp_ns)
        return made_on is not None and terrain_stamp_ns is not None and made_on < terrain_stamp_ns

    def status(self, stance_stamp_ns: int, terrain_stamp_ns: int | None) -> str:
        """Return 'wait', 'older' or 'current' for a stance and the node's newest terrain stamp.

        'wait': the stance was made on a terrain this node has not received yet;
        'older': on an older terrain than the node's (the simulator will announce the stance
        it stands in on the new one); 'current': on this terrain, or not known.
        """
        made_on = self.terrain_of(stance_stamp_ns)
        if made_on is None:
            return 'current' if terrain_stamp_ns is not None else 'wait'
        if terrain_stamp_ns is None or made_on > terrain_stamp_ns:
            return 'wait'
        return 'older' if made_on < terrain_stamp_ns else 'current'
