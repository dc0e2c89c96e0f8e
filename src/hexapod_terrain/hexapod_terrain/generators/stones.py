"""The stepping-stones family: a HOLE everywhere but on a jittered lattice of SAFE stones."""

from __future__ import annotations

import math

import numpy as np

from .canvas import (_Canvas, _canvas, _finish, _non_negative, _positive, DEFAULT_RESOLUTION,
                     DEFAULT_SEED, DEFAULT_WIDTH)
from .registry import register
from ..footholds import FOOT_Y, MAX_FOOTHOLD_SPACING, pad_cells, SAFETY_MARGIN_CELLS, track_reports
from ..grid import CellClass, Terrain
from ..limits import check_features


def _stone_cells(canvas: _Canvas, x: float, y: float, cells: int) -> tuple[slice, slice]:
    """Return the row and column slices of a square stone of ``cells`` centred near ``(x, y)``."""
    res = canvas.terrain.resolution
    col = int(round(x / res - cells / 2))
    row = int(round(y / res - cells / 2))
    return slice(max(row, 0), max(row + cells, 0)), slice(max(col, 0), max(col + cells, 0))


@register('stones')
def stepping_stones(*, stone_size: float = 0.10, gap: float = 0.04, jitter: float = 0.02,
                    depth: float = 0.15, passable: bool = True, length: float = 3.0,
                    width: float = DEFAULT_WIDTH, resolution: float = DEFAULT_RESOLUTION,
                    seed: int = DEFAULT_SEED) -> Terrain:
    """Return a HOLE ``depth`` deep everywhere but on a jittered lattice of square SAFE stones.

    The lattice rows are spaced so that both foot tracks run along a row; with ``passable``,
    stones are added on a track wherever the lattice leaves footholds too far apart.  A stone
    needs ``2 * (pad + margin) + 1`` cells (0.10 m at 0.02 m) to carry a foot at all.
    """
    _positive(stone_size=stone_size, depth=depth)
    _non_negative(gap=gap, jitter=jitter)
    canvas = _canvas(length=length, width=width, resolution=resolution, seed=seed)
    terrain, rng = canvas.terrain, canvas.rng
    cells = max(1, int(round(stone_size / resolution)))
    need = 2 * (pad_cells(resolution) + SAFETY_MARGIN_CELLS) + 1
    if passable and cells < need:
        raise ValueError(f'stone_size: a foot needs stones of at least {need} cells '
                         f'({need * resolution:.2f} m) at resolution {resolution}; got '
                         f'{stone_size} (pass passable=false for an impassable field)')
    start_mask = canvas.start_mask()
    terrain.classes[~start_mask] = CellClass.HOLE
    terrain.elevation[~start_mask] = -depth
    pitch = cells * resolution + gap
    track_spacing = 2 * FOOT_Y
    pitch_y = track_spacing / max(1, round(track_spacing / pitch))
    first_x = canvas.start_area()[1] + gap + cells * resolution / 2
    xs = np.arange(first_x, length, pitch)
    # Rows at the left track +- whole pitches, which puts the right track on a row as well.
    top_row = canvas.start.y + FOOT_Y
    steps = np.arange(math.ceil(-top_row / pitch_y), math.floor((width - top_row) / pitch_y) + 1)
    ys = top_row + steps * pitch_y
    check_features(len(xs) * len(ys), 'stones', 'stone_size and gap')
    stones = 0
    for y in ys:
        for x in xs:
            dx, dy = rng.uniform(-jitter, jitter, size=2)
            rows, cols = _stone_cells(canvas, x + dx, y + dy, cells)
            terrain.classes[rows, cols] = CellClass.SAFE
            terrain.elevation[rows, cols] = 0.0
            stones += 1
    added = 0
    for _ in range(int(length / resolution) * 2 if passable else 0):
        worst = max(track_reports(terrain),
                    key=lambda report: report.longest_gap)
        if worst.longest_gap <= MAX_FOOTHOLD_SPACING + 1e-9:
            break
        # A new stone just within a step of the last foothold before the gap.
        x = canvas.start.x + worst.gap_start + MAX_FOOTHOLD_SPACING / 2
        rows, cols = _stone_cells(canvas, x, canvas.start.y + worst.offset, cells)
        terrain.classes[rows, cols] = CellClass.SAFE
        terrain.elevation[rows, cols] = 0.0
        added += 1
    terrain.classes[start_mask] = CellClass.SAFE
    terrain.elevation[start_mask] = 0.0
    return _finish(canvas, stones={'lattice': stones, 'added_on_tracks': added})
