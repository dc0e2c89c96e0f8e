"""Plain float geometry for the metric safety tests, written apart from the code under test.

The gap of a foot is the distance from its pad's edge (a disc of the foot radius around the
foot point) to the nearest forbidden geometry: every cell that is not SAFE as its closed
square, every mine as its closed disc, and the outside of the grid.
"""

from __future__ import annotations

import math

import numpy as np

# The class value of a SAFE cell (hexapod_terrain.grid.CellClass.SAFE); written out so that
# nothing here depends on the code under test.
SAFE = 0


def foot_gaps(terrain, points, foot_radius: float) -> np.ndarray:
    """Return the metric gap (m) of a pad centred at each map point (x, y[, z])."""
    res = float(terrain.resolution)
    yaw = float(terrain.origin.yaw)
    cos, sin = math.cos(yaw), math.sin(yaw)
    rows, cols = np.nonzero(np.asarray(terrain.classes) != SAFE)
    width, height = terrain.classes.shape[1] * res, terrain.classes.shape[0] * res
    mines = [(float(m.x), float(m.y), float(m.radius)) for m in terrain.mines]
    gaps = []
    for point in points:
        x, y = float(point[0]), float(point[1])
        # The point in the grid's own frame, metres from the grid's corner.
        dx, dy = x - float(terrain.origin.x), y - float(terrain.origin.y)
        u, v = cos * dx + sin * dy, -sin * dx + cos * dy
        nearest = max(0.0, min(u, width - u, v, height - v))
        if rows.size:
            # Closest point of each square [c res, (c+1) res] x [r res, (r+1) res].
            ex = np.maximum(np.maximum(cols * res - u, u - (cols + 1) * res), 0.0)
            ey = np.maximum(np.maximum(rows * res - v, v - (rows + 1) * res), 0.0)
            nearest = min(nearest, float(np.min(np.hypot(ex, ey))))
        for mx, my, mr in mines:
            nearest = min(nearest, max(0.0, math.hypot(x - mx, y - my) - mr))
        gaps.append(nearest - foot_radius)
    return np.array(gaps)


def model_footholds(model) -> list[tuple[float, float, float]]:
    """Return every point the walking model may put a foot on (every valid track sample)."""
    return [model.foot_point(leg, k) for leg, track in enumerate(model.tracks)
            for k, valid in enumerate(track.valid) if valid]
