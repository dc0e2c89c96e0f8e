"""The grid terrain: elevation and a foothold class per cell, plus start pose and goal line.

Cells are indexed ``[row, col]`` with row 0 at the lowest ``y`` (the order of
``nav_msgs/OccupancyGrid.data``), so cell ``(row, col)`` covers
``x in [origin_x + col * resolution, origin_x + (col + 1) * resolution)`` when the
origin yaw is 0.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from enum import IntEnum
import math

import numpy as np


#: Distance of the default start pose and goal line from the grid's left and right edges:
#: the default robot's feet reach 0.42 m ahead of and behind its centre.
START_INSET = 0.5
#: Tolerance of cell look-ups: track sampling adds multiples of the resolution in floating point.
CELL_EPS = 1e-6


class CellClass(IntEnum):
    """Foothold class of a cell; only SAFE cells may carry a foot."""

    SAFE = 0
    MINE = 1
    HOLE = 2
    OBSTACLE = 3
    UNKNOWN = 4


#: OccupancyGrid value of each class: 0 = safe foothold, 100 = forbidden, -1 = unknown.
OCCUPANCY_OF_CLASS = {
    CellClass.SAFE: 0,
    CellClass.MINE: 100,
    CellClass.HOLE: 100,
    CellClass.OBSTACLE: 100,
    CellClass.UNKNOWN: -1,
}


class TerrainError(ValueError):
    """A terrain that cannot be built or loaded; the message names the source and the problem."""


@dataclass(frozen=True)
class Pose2D:
    """A pose in the ``map`` frame: metres and radians (REP 103: x forward, yaw about z)."""

    x: float
    y: float
    yaw: float = 0.0

    @classmethod
    def parse(cls, text: str) -> 'Pose2D':
        """Parse ``'X,Y,YAW'`` (or ``'X,Y'``) as given to ``--start``."""
        try:
            values = [float(part) for part in text.split(',')]
        except ValueError:
            raise ValueError(f'--start: expected X,Y[,YAW] in metres/radians, '
                             f'got {text!r}') from None
        if len(values) not in (2, 3) or not all(math.isfinite(v) for v in values):
            raise ValueError(f'--start: expected X,Y[,YAW] with finite numbers, got {text!r}')
        return cls(*values)


@dataclass(frozen=True)
class Mine:
    """A mine at ``(x, y)`` in the map frame with a radius, metres."""

    x: float
    y: float
    radius: float


@dataclass
class Terrain:
    """A grid terrain of foothold classes and elevations.

    ``classes`` is a ``uint8`` array of :class:`CellClass` values, ``elevation`` a
    ``float32`` array in metres, both of shape ``(rows, cols)``.
    """

    resolution: float
    origin: Pose2D
    classes: np.ndarray
    elevation: np.ndarray
    mines: tuple[Mine, ...] = ()
    start: Pose2D | None = None
    goal_x: float | None = None
    name: str = 'terrain'
    metadata: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        """Validate shapes, types and values so that a bad terrain fails where it is built."""
        where = f'terrain {self.name!r}'
        if not (isinstance(self.resolution, (int, float)) and math.isfinite(self.resolution)
                and self.resolution > 0):
            raise TerrainError(f'{where}: resolution must be a positive number, '
                               f'got {self.resolution!r}')
        self.resolution = float(self.resolution)
        self.classes = np.asarray(self.classes, dtype=np.uint8)
        self.elevation = np.asarray(self.elevation, dtype=np.float32)
        if self.classes.ndim != 2 or self.classes.size == 0:
            raise TerrainError(f'{where}: classes must be a non-empty 2-D array, '
                               f'got shape {self.classes.shape}')
        if self.elevation.shape != self.classes.shape:
            raise TerrainError(f'{where}: elevation shape {self.elevation.shape} differs from '
                               f'class shape {self.classes.shape}')
        if not np.all(np.isfinite(self.elevation)):
            bad = np.argwhere(~np.isfinite(self.elevation))[0]
            raise TerrainError(f'{where}: elevation is NaN or infinite at cell '
                               f'(row {bad[0]}, col {bad[1]})')
        if self.classes.max() > max(CellClass):
            raise TerrainError(f'{where}: unknown cell class {int(self.classes.max())}')

    # -- geometry ---------------------------------------------------------------------------
    @property
    def rows(self) -> int:
        """Number of cell rows (along y)."""  # noqa: D402 (prose, not a signature)
        return int(self.classes.shape[0])

    @property
    def cols(self) -> int:
        """Number of cell columns (along x)."""
        return int(self.classes.shape[1])

    @property
    def size_m(self) -> tuple[float, float]:
        """Width (x) and height (y) of the grid in metres."""
        return self.cols * self.resolution, self.rows * self.resolution

    def world_to_grid(self, x: np.ndarray | float,
                      y: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """Return continuous grid coordinates (col, row) of map points; floor them for a cell."""
        dx = np.asarray(x, dtype=float) - self.origin.x
        dy = np.asarray(y, dtype=float) - self.origin.y
        cos, sin = math.cos(self.origin.yaw), math.sin(self.origin.yaw)
        return (cos * dx + sin * dy) / self.resolution, (-sin * dx + cos * dy) / self.resolution

    def cell_center(self, row: int, col: int) -> tuple[float, float]:
        """Return the map coordinates of a cell's centre."""
        gx, gy = (col + 0.5) * self.resolution, (row + 0.5) * self.resolution
        cos, sin = math.cos(self.origin.yaw), math.sin(self.origin.yaw)
        return self.origin.x + cos * gx - sin * gy, self.origin.y + sin * gx + cos * gy

    def cell_of(self, x: float, y: float) -> tuple[int, int] | None:
        """Return ``(row, col)`` of the cell containing a map point, or None outside the grid."""
        gc, gr = self.world_to_grid(x, y)
        # A point on a cell boundary (up to float noise) belongs to the cell above it, always.
        col, row = int(math.floor(float(gc) + CELL_EPS)), int(math.floor(float(gr) + CELL_EPS))
        if 0 <= row < self.rows and 0 <= col < self.cols:
            return row, col
        return None

    def class_at(self, x: float, y: float) -> CellClass:
        """Return the class of the cell under a map point (UNKNOWN outside the grid)."""
        cell = self.cell_of(x, y)
        return CellClass.UNKNOWN if cell is None else CellClass(int(self.classes[cell]))

    def elevation_at(self, x: float, y: float) -> float:
        """Return the elevation under a map point (0 outside the grid)."""
        cell = self.cell_of(x, y)
        return 0.0 if cell is None else float(self.elevation[cell])

    # -- derived maps -------------------------------------------------------------------------
    def forbidden(self) -> np.ndarray:
        """Return a boolean mask of cells that can never carry a foot (everything not SAFE)."""
        return self.classes != CellClass.SAFE

    def occupancy(self) -> np.ndarray:
        """Return the footprint map as OccupancyGrid values: 0 safe, 100 forbidden, -1 unknown."""
        lookup = np.zeros(max(CellClass) + 1, dtype=np.int8)
        for cls, value in OCCUPANCY_OF_CLASS.items():
            lookup[cls] = value
        return lookup[self.classes]

    def start_pose(self) -> Pose2D:
        """Return the start pose: the file's, or just inside the left edge at mid-height, facing +x."""  # noqa: E501 (one-line summary; shortening would reword it)
        if self.start is not None:
            return self.start
        width, height = self.size_m
        inset = min(START_INSET, width / 4)
        return Pose2D(self.origin.x + inset, self.origin.y + height / 2, 0.0)

    def goal_line_x(self) -> float:
        """Return the goal line ``x``: the file's, or just inside the right edge."""
        if self.goal_x is not None:
            return float(self.goal_x)
        width, _ = self.size_m
        return self.origin.x + width - min(START_INSET, width / 4)

    def with_overrides(self, *, start: Pose2D | None = None,
                       goal_x: float | None = None) -> 'Terrain':
        """Return a copy with ``--start`` / ``--goal-x`` overrides applied (None keeps the value)."""  # noqa: E501 (one-line summary; shortening would reword it)
        return replace(self, start=start if start is not None else self.start,
                       goal_x=goal_x if goal_x is not None else self.goal_x,
                       classes=self.classes.copy(), elevation=self.elevation.copy(),
                       metadata=dict(self.metadata))

    def mark_mines(self) -> None:
        """Set every cell that any part of a mine's disc touches to MINE."""
        for mine in self.mines:
            mark_disc(self, mine.x, mine.y, mine.radius, CellClass.MINE)


#: Slack of the disc rasterisation, metres: a disc that misses a cell by less still marks it
#: (rounding must never leave a touched cell safe).
TOUCH_EPS = 1e-9


def disc_mask(terrain: Terrain, x: float, y: float, radius: float) -> np.ndarray:
    """Return a mask of the cells that any part of the closed disc at ``(x, y)`` touches.

    Conservative rasterisation: a cell is in the mask when the distance from the disc's
    centre to the cell's closed square is at most ``radius``, not only when the cell's centre
    is, so no part of the disc ever overhangs a cell outside the mask.  The cell containing
    the centre is always marked, however small the radius.
    """
    gc, gr = terrain.world_to_grid(x, y)
    inside = np.zeros((terrain.rows, terrain.cols), dtype=bool)
    r0, r1, c0, c1 = 0, terrain.rows, 0, terrain.cols
    reach = max(radius, 0.0) / terrain.resolution + 1.0
    if math.isfinite(float(gc)) and math.isfinite(float(gr)) and math.isfinite(reach):
        # Only the cells within the disc's bounding box (and a cell more) can be touched: a
        # cell beyond it is more than a cell farther than the radius from the centre.
        c0, c1 = max(c0, math.floor(gc - reach) - 1), min(c1, math.floor(gc + reach) + 2)
        r0, r1 = max(r0, math.floor(gr - reach) - 1), min(r1, math.floor(gr + reach) + 2)
    if r0 < r1 and c0 < c1:
        rows, cols = np.mgrid[r0:r1, c0:c1]
        # Distance from the centre to the nearest point of each cell's square, in cells.
        dx = np.maximum(np.maximum(cols - gc, gc - (cols + 1)), 0.0)
        dy = np.maximum(np.maximum(rows - gr, gr - (rows + 1)), 0.0)
        inside[r0:r1, c0:c1] = (np.hypot(dx, dy) * terrain.resolution
                                <= max(radius, 0.0) + TOUCH_EPS)
    cell = terrain.cell_of(x, y)
    if cell is not None:
        inside[cell] = True
    return inside


def mark_disc(terrain: Terrain, x: float, y: float, radius: float, cls: CellClass) -> None:
    """Set the class of every cell that any part of the disc at ``(x, y)`` touches."""
    terrain.classes[disc_mask(terrain, x, y, radius)] = cls
