"""The terrain node's own walk epochs: always the newest, re-asserted, one reset at a time.

Discovery is unauthenticated, so anyone on the domain can publish a map of a new walk epoch
(``info.map_load_time``).  The nodes hold every epoch to the clock (at most
:data:`~hexapod_msgs_py.validation.MAX_STAMP_AHEAD_NS` ahead), so a forged epoch is overtaken
within seconds; :class:`EpochGuard` makes sure the terrain node is never the one left behind:

* every epoch it opens lies after every epoch it has seen on its topics (:meth:`next_epoch`),
  so the nodes always accept the terrain node's next map;
* a newer epoch it did not open whose map differs from its terrain is foreign
  (:meth:`is_foreign`): the node re-asserts its terrain at once as a newer epoch;
* ``/hexapod/reset_episode`` is in progress from the call until the simulator reports a
  stance of the new epoch (or :data:`RESET_TIMEOUT_S` pass): a call meanwhile is refused with
  the reason (:meth:`reset_in_progress`) instead of piling up new epochs.

Pure Python: no rclpy.
"""

from __future__ import annotations

from typing import Any

from hexapod_msgs_py.validation import MAX_STAMP_AHEAD_NS
from .grid import Terrain
from .map_guard import same_content

#: Longest time a reset counts as in progress without word from the simulator, seconds.
RESET_TIMEOUT_S: float = 3.0
#: Request queue of the terrain node's services: a burst of calls is answered, not dropped.
SERVICE_QUEUE_DEPTH: int = 1000
#: How many of its own stamps the node remembers (its maps come back on its own topics).
OWN_STAMPS_KEPT: int = 64


def walk_epoch_of(outcome_msg: Any) -> int | None:
    """Return the ``walk_epoch_ns`` a step outcome message names, or None (no message parse)."""
    for status in getattr(outcome_msg, 'status', ()):
        for item in getattr(status, 'values', ()):
            if item.key == 'extras.walk_epoch_ns':
                try:
                    return int(item.value)
                except (TypeError, ValueError):
                    return None
    return None


class EpochGuard:
    """Epoch bookkeeping of the terrain node: the epochs it opened and the ones it saw."""

    def __init__(self) -> None:
        """Start with no epoch opened or seen."""
        self.own: list[int] = []
        #: The newest walk epoch seen on the terrain topics (its own or another's).
        self.newest_seen = 0
        self._reset: tuple[int, int] | None = None

    def next_epoch(self, now_ns: int) -> int:
        """Return a new epoch after every epoch opened or seen (at least ``now_ns``) and own it."""
        epoch = max(now_ns, self.newest_seen + 1, (self.own[-1] + 1) if self.own else 0)
        self.own.append(epoch)
        del self.own[:-OWN_STAMPS_KEPT]
        self.newest_seen = max(self.newest_seen, epoch)
        return epoch

    def is_foreign(self, stamp_ns: int | None, epoch_ns: int | None, new_walk: bool,
                   seen: Terrain, ours: Terrain | None) -> bool:
        """Return whether a map adopted from the topics opened an epoch that must be answered.

        True for a new walk epoch that this node did not open and whose map differs from
        ``ours``; the epoch is noted either way, so :meth:`next_epoch` lies after it.
        """
        if epoch_ns is None:
            return False
        self.newest_seen = max(self.newest_seen, epoch_ns)
        if not new_walk or stamp_ns in self.own or epoch_ns in self.own or ours is None:
            return False
        return not same_content(seen, ours)

    # -- reset_episode ------------------------------------------------------------------------
    def reset_started(self, epoch_ns: int, timeout_s: float = RESET_TIMEOUT_S) -> None:
        """Record that a reset opened ``epoch_ns``; it is in progress until confirmed or timed out."""  # noqa: E501 (one-line summary; shortening would reword it)
        self._reset = (epoch_ns, epoch_ns + int(timeout_s * 1e9))

    def note_outcome_epoch(self, epoch_ns: int | None) -> None:
        """Take the walk epoch a step outcome names: a stance of the reset's epoch ends it."""
        if self._reset is not None and epoch_ns is not None and epoch_ns >= self._reset[0]:
            self._reset = None

    def reset_in_progress(self, now_ns: int) -> str:
        """Return why a reset may not start now (one is in progress), or ''."""
        if self._reset is None:
            return ''
        epoch, deadline = self._reset
        if now_ns >= deadline or now_ns < epoch - MAX_STAMP_AHEAD_NS:
            self._reset = None
            return ''
        return (f'a reset is in progress: walk epoch {epoch / 1e9:.3f} s was opened '
                f'{max(now_ns - epoch, 0) / 1e9:.2f} s ago and the simulator has not reported '
                f'its start stance yet (at most {RESET_TIMEOUT_S:g} s); call again then')
