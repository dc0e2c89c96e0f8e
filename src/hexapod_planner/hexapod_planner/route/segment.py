"""The route type: straight segments with a turn in place where two meet."""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Callable

import numpy as np

from hexapod_terrain.grid import Pose2D


#: A turn planner with the signature of ``hexapod_planner.turning.plan_turn``.
TurnPlanner = Callable[..., list]


class NoRouteError(ValueError):
    """No route reaches the goal line (the message says why)."""


@dataclass(frozen=True)
class Segment:
    """One straight stretch: the body walks ``length`` metres from ``start`` along its yaw."""

    start: Pose2D
    length: float

    @property
    def heading(self) -> float:
        """Return the yaw of the segment, radians."""
        return self.start.yaw

    @property
    def end(self) -> Pose2D:
        """Return the body pose at the segment's end."""
        return Pose2D(self.start.x + math.cos(self.heading) * self.length,
                      self.start.y + math.sin(self.heading) * self.length, self.heading)


@dataclass(frozen=True)
class Route:
    """A route: straight segments; the robot turns in place where two segments meet."""

    segments: tuple[Segment, ...]
    #: The goal line the last segment ends on (None: the last segment ends at its length).
    goal_x: float | None = None
    #: How the planner got it: candidates tried, timing, costs (for logs and benchmarks).
    info: dict = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        """Reject an empty route."""
        if not self.segments:
            raise ValueError('route: expected at least one segment')

    @property
    def length(self) -> float:
        """Return the total walked length, metres."""
        return sum(s.length for s in self.segments)

    @property
    def turns(self) -> tuple[float, ...]:
        """Return the signed heading change at each segment junction, radians."""
        return tuple(_wrap(b.heading - a.heading)
                     for a, b in zip(self.segments, self.segments[1:]))

    def waypoints(self) -> list[Pose2D]:
        """Return the start of every segment and the end of the last one."""
        return [s.start for s in self.segments] + [self.segments[-1].end]

    def segment_of(self, x: float, y: float) -> int:
        """Return the index of the segment nearest a map point."""
        return int(np.argmin([_distance_to_segment(s, x, y) for s in self.segments]))

    def is_last(self, index: int) -> bool:
        """Return whether ``index`` is the last segment."""
        return index == len(self.segments) - 1


def _wrap(angle: float) -> float:
    """Return ``angle`` wrapped to (-pi, pi]."""
    return math.atan2(math.sin(angle), math.cos(angle))


def _distance_to_segment(segment: Segment, x: float, y: float) -> float:
    """Return the distance of a map point from a segment's body line."""
    c, s = math.cos(segment.heading), math.sin(segment.heading)
    dx, dy = x - segment.start.x, y - segment.start.y
    along = min(max(dx * c + dy * s, 0.0), segment.length)
    return math.hypot(dx - along * c, dy - along * s)
