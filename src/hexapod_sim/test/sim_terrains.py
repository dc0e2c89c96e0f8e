"""Small hand-built terrains for the sim tests (no generator needed)."""

from __future__ import annotations

import numpy as np

from hexapod_terrain.grid import CellClass, mark_disc, Mine, Pose2D, Terrain


def flat_terrain(cols: int = 150, rows: int = 60, resolution: float = 0.02) -> Terrain:
    """Return a flat all-SAFE terrain of 3 m x 1.2 m, starting on a cell centre.

    On a cell centre every foothold of a straight walk is one too (and a heightfield vertex),
    so that the cell a foot stands on is never ambiguous.
    """
    start = Pose2D(25.5 * resolution, (rows // 2 + 0.5) * resolution, 0.0)
    return Terrain(resolution, Pose2D(0.0, 0.0, 0.0), np.zeros((rows, cols), np.uint8),
                   np.zeros((rows, cols), np.float32), start=start, name='flat')


def mined_terrain(mines: list[tuple[float, float, float]], cols: int = 150) -> Terrain:
    """Return a flat terrain with mines at (x, y, radius), their cells marked MINE."""
    terrain = flat_terrain(cols)
    terrain.mines = tuple(Mine(*mine) for mine in mines)
    for mine in terrain.mines:
        mark_disc(terrain, mine.x, mine.y, mine.radius, CellClass.MINE)
    terrain.name = 'mined'
    return terrain
