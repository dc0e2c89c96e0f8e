"""Small hand-built terrains and models for the learner tests (no generator needed)."""

from __future__ import annotations

import numpy as np

from hexapod_planner.model import WalkingModel
from hexapod_terrain.grid import CellClass, mark_disc, Mine, Pose2D, Terrain, TerrainError


def flat(cols: int = 150, rows: int = 60, resolution: float = 0.02, *,
         goal_x: float | None = None) -> Terrain:
    """Return a flat, all-safe terrain (3 m by 1.2 m by default)."""
    return Terrain(resolution, Pose2D(0.0, 0.0, 0.0), np.zeros((rows, cols), np.uint8),
                   np.zeros((rows, cols), np.float32), goal_x=goal_x, name='flat')


def with_mines(mines: list[tuple[float, float, float]], cols: int = 150,
               rows: int = 60) -> Terrain:
    """Return a flat terrain with mines at (x, y, radius)."""
    terrain = flat(cols, rows)
    terrain.mines = tuple(Mine(*m) for m in mines)
    terrain.mark_mines()
    terrain.name = 'mines'
    return terrain


def random_minefield(seed: int, count: int, cols: int = 150, rows: int = 60,
                     keep_clear: float = 1.0, radius: float = 0.03) -> Terrain:
    """Return a flat terrain with ``count`` random mines beyond ``keep_clear`` metres."""
    rng = np.random.default_rng(seed)
    terrain = flat(cols, rows)
    width, height = terrain.size_m
    for _ in range(count):
        x, y = float(rng.uniform(keep_clear, width)), float(rng.uniform(0, height))
        mark_disc(terrain, x, y, float(rng.uniform(0.0, radius)), CellClass.MINE)
    terrain.name = f'random_minefield_{seed}_{count}'
    return terrain


def walled(wall_x: float = 1.3, cols: int = 150, rows: int = 60) -> Terrain:
    """Return a flat terrain whose ground beyond ``wall_x`` is all mines (a certain deadlock)."""
    terrain = flat(cols, rows)
    col = int(wall_x / terrain.resolution)
    terrain.classes[:, col:] = CellClass.MINE
    terrain.name = 'walled'
    return terrain


def model_of(terrain: Terrain, **kwargs) -> WalkingModel:
    """Return the walking model of a terrain."""
    return WalkingModel(terrain, **kwargs)


def standing_minefield(seed: int, count: int, model_class: type = WalkingModel):
    """Return the model of a random minefield the robot can stand on at the start, else None."""
    try:
        model = model_class(random_minefield(seed, count))
        model.initial_state()
    except TerrainError:
        return None
    return model
