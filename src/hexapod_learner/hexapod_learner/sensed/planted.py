"""A foothold map that also holds the feet already standing on the ground.

The walking model is rebuilt on every new sensed map; a foot that stands where the new map
would no longer put one (a later report nearby) must still be representable, at exactly the
point it stands on.  :class:`PlantedFootholds` allows those points and, at the same sample
along the heading, no other lateral offset, so that the rebuilt model's track puts each foot
back where it is.  Swing feet are checked against the plain map before a step is made.
"""

from __future__ import annotations

import math
from typing import Iterable

import numpy as np

from hexapod_planner.footholds import FootholdMap
from hexapod_planner.geometry import Geometry
from hexapod_terrain.grid import Terrain

#: Distance within which a queried point is the planted foot itself, metres.
SAME_POINT = 1e-6


class PlantedFootholds(FootholdMap):
    """The foothold map of a terrain plus the planted feet of a stance (see module docstring)."""

    def __init__(self, terrain: Terrain, geometry: Geometry, *, heading: float,
                 feet: Iterable[tuple[float, ...]]) -> None:
        """Build the plain map and remember the planted points and the heading."""
        super().__init__(terrain, geometry)
        self.heading = float(heading)
        self.planted = [(float(p[0]), float(p[1])) for p in feet]

    def points_ok(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Vectorised foothold test with the planted points forced (see the module docstring)."""
        result = super().points_ok(x, y)
        if not self.planted:
            return result
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        cos, sin = math.cos(self.heading), math.sin(self.heading)
        half_step = self.terrain.resolution / 2
        reach = self.geometry.lateral_reach + half_step
        for fx, fy in self.planted:
            dx, dy = x - fx, y - fy
            along, across = cos * dx + sin * dy, -sin * dx + cos * dy
            same_sample = (np.abs(along) < half_step) & (np.abs(across) <= reach)
            exact = np.hypot(dx, dy) <= SAME_POINT
            result = np.where(same_sample, exact, result)
        return result
