"""Small hand-built terrains for the planner tests (no generator needed)."""

from __future__ import annotations

import numpy as np

from hexapod_terrain.grid import CellClass, mark_disc, Mine, Pose2D, Terrain


def flat(cols: int = 250, rows: int = 60, resolution: float = 0.02) -> Terrain:
    """Return a flat, all-safe terrain."""
    return Terrain(resolution, Pose2D(0.0, 0.0, 0.0), np.zeros((rows, cols), np.uint8),
                   np.zeros((rows, cols), np.float32), name='flat')


def with_mines(mines: list[tuple[float, float, float]], cols: int = 250,
               rows: int = 60) -> Terrain:
    """Return a flat terrain with mines at (x, y, radius)."""
    terrain = flat(cols, rows)
    terrain.mines = tuple(Mine(*m) for m in mines)
    terrain.mark_mines()
    return terrain


def random_minefield(rng: np.random.Generator, count: int, cols: int = 200, rows: int = 60,
                     resolution: float = 0.02, keep_clear: float = 1.0) -> Terrain:
    """Return a flat terrain with ``count`` random mines beyond ``keep_clear`` metres."""
    terrain = flat(cols, rows, resolution)
    width, height = terrain.size_m
    mines = []
    for _ in range(count):
        x = float(rng.uniform(keep_clear, width))
        y = float(rng.uniform(0, height))
        radius = float(rng.uniform(0.0, 0.05))
        mines.append(Mine(x, y, radius))
        mark_disc(terrain, x, y, radius, CellClass.MINE)
    terrain.mines = tuple(mines)
    return terrain
