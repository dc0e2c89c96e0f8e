"""Conservative rasterisation: no part of a mine disc or a feature ever overhangs a safe cell.

The checker measures, with plain float geometry written here, whether a point of the disc (or
of the rotated rectangle) lies in a cell left out of the mask; a centre-only rasterisation,
monkeypatched in, must fail it.
"""

from __future__ import annotations

import math

from hypothesis import given, settings, strategies as st
import numpy as np

from hexapod_terrain import generators, grid
from hexapod_terrain.generators.canvas import _canvas
from hexapod_terrain.generators.features import _rectangle_touches
from hexapod_terrain.grid import CellClass, Pose2D, Terrain


def _terrain(rows: int, cols: int, resolution: float, yaw: float) -> Terrain:
    return Terrain(resolution=resolution, origin=Pose2D(-0.3, 0.2, yaw),
                   classes=np.zeros((rows, cols), dtype=np.uint8),
                   elevation=np.zeros((rows, cols)))


def _cell_frame(terrain: Terrain, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return map points in the grid's frame, metres (written out here, not world_to_grid)."""
    cos, sin = math.cos(terrain.origin.yaw), math.sin(terrain.origin.yaw)
    dx, dy = x - terrain.origin.x, y - terrain.origin.y
    return cos * dx + sin * dy, -sin * dx + cos * dy


def square_distance(terrain: Terrain, x: float, y: float) -> np.ndarray:
    """Return the distance from a map point to every cell's square, metres, grid-shaped."""
    u, v = _cell_frame(terrain, np.float64(x), np.float64(y))
    res = terrain.resolution
    left = np.arange(terrain.cols) * res
    bottom = np.arange(terrain.rows) * res
    dx = np.maximum(np.maximum(left - u, u - (left + res)), 0.0)
    dy = np.maximum(np.maximum(bottom - v, v - (bottom + res)), 0.0)
    return np.hypot(dy[:, None], dx[None, :])


def disc_overhang(terrain: Terrain, mask: np.ndarray, x: float, y: float,
                  radius: float) -> list[tuple[int, int]]:
    """Return the cells outside ``mask`` that the closed disc reaches into (beyond 1e-9 m)."""
    near = square_distance(terrain, x, y) < radius - 1e-9
    return [tuple(int(i) for i in cell) for cell in np.argwhere(near & ~mask)]


def centre_only_disc_mask(terrain: Terrain, x: float, y: float, radius: float) -> np.ndarray:
    """The old rule, for the seeded defect: a cell counts only if its centre is in the disc."""
    rows, cols = np.mgrid[0:terrain.rows, 0:terrain.cols]
    gc, gr = terrain.world_to_grid(x, y)
    inside = np.hypot(cols + 0.5 - gc, rows + 0.5 - gr) * terrain.resolution <= radius
    cell = terrain.cell_of(x, y)
    if cell is not None:
        inside[cell] = True
    return inside


discs = st.tuples(st.floats(0.01, 0.05), st.floats(-math.pi, math.pi), st.floats(0.0, 1.0),
                  st.floats(0.0, 1.0), st.floats(0.0, 0.08))


@settings(max_examples=150, deadline=None)
@given(disc=discs)
def test_a_disc_never_overhangs_a_cell_outside_its_mask(disc):
    resolution, yaw, fx, fy, radius = disc
    terrain = _terrain(16, 20, resolution, yaw)
    # A centre anywhere over the middle of the grid (not on a cell centre).
    u, v = fx * 10 * resolution + 4 * resolution, fy * 6 * resolution + 4 * resolution
    x = terrain.origin.x + math.cos(yaw) * u - math.sin(yaw) * v
    y = terrain.origin.y + math.sin(yaw) * u + math.cos(yaw) * v
    mask = grid.disc_mask(terrain, x, y, radius)
    assert not disc_overhang(terrain, mask, x, y, radius)
    # ... and marks no cell the disc misses (beyond rounding).
    assert not np.any(mask & (square_distance(terrain, x, y) > radius + 1e-6))


def test_a_centre_only_rasterisation_fails_the_overhang_check(monkeypatch):
    monkeypatch.setattr(grid, 'disc_mask', centre_only_disc_mask)
    terrain = _terrain(16, 20, 0.02, 0.3)
    terrain.mines = (grid.Mine(0.0, 0.35, 0.02),)
    terrain.mark_mines()
    mine = terrain.mines[0]
    assert disc_overhang(terrain, terrain.classes == CellClass.MINE, mine.x, mine.y, mine.radius)


def test_generated_mines_are_marked_conservatively():
    terrain = generators.generate('minefield:density=16,radius=0.02,seed=737,length=2.0')
    mined = terrain.classes == CellClass.MINE
    for mine in terrain.mines:
        assert not disc_overhang(terrain, mined, mine.x, mine.y, mine.radius), mine


@settings(max_examples=80, deadline=None)
@given(angle=st.floats(0.0, math.pi), aspect=st.floats(0.4, 1.0), size=st.floats(0.02, 0.1),
       offset=st.tuples(st.floats(-0.01, 0.01), st.floats(-0.01, 0.01)),
       resolution=st.sampled_from([0.01, 0.02, 0.05]))
def test_a_rubble_block_never_overhangs_a_cell_outside_its_mask(
        angle, aspect, size, offset, resolution):
    canvas = _canvas(length=3.0, width=1.2, resolution=resolution, seed=1)
    x, y = 1.5 + offset[0], 0.6 + offset[1]
    half_x, half_y = size / math.hypot(1, aspect), size * aspect / math.hypot(1, aspect)
    mask = _rectangle_touches(canvas, x, y, angle, half_x, half_y)
    # Points of the rectangle, its corners and edges included, must all fall in marked cells.
    a, b = np.meshgrid(np.linspace(-1, 1, 41), np.linspace(-1, 1, 41))
    px = x + math.cos(angle) * a * half_x - math.sin(angle) * b * half_y
    py = y + math.sin(angle) * a * half_x + math.cos(angle) * b * half_y
    # The canvas's origin is (0, 0) with yaw 0: a point lies in cell (y // res, x // res).
    rows, cols = np.floor(py / resolution).astype(int), np.floor(px / resolution).astype(int)
    assert mask[rows, cols].all()
