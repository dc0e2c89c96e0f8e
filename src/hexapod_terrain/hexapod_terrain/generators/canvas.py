"""What every generator shares: the default sizes, the canvas a terrain is drawn on."""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any

import numpy as np

from ..footholds import FOOTPRINT_HALF_EXTENT
from ..grid import CellClass, Pose2D, Terrain
from ..limits import check_cells, check_resolution
from ..noise import smooth_field


DEFAULT_SEED = 7
DEFAULT_RESOLUTION = 0.02
DEFAULT_LENGTH = 5.0
DEFAULT_WIDTH = 1.2
#: Distance of the start pose and of the goal line from the left and right edges.
EDGE_INSET = 0.45
#: Extra SAFE, flat ground around the robot's footprint at the start, metres.
START_CLEARANCE = 0.10
#: Half-width of the band around the goal line that no feature touches, metres.
GOAL_BAND = 0.10
#: Distance over which roughness fades in next to flat ground, metres.
ROUGH_RAMP = 0.30
#: How many draws a feature gets before the generator gives up on it.
ATTEMPTS_PER_FEATURE = 40


def _positive(**values: float) -> None:
    """Raise ValueError naming the first value that is not a finite number > 0."""
    for key, value in values.items():
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise ValueError(f'{key}: expected a number > 0, got {value!r}')


def _non_negative(**values: float) -> None:
    """Raise ValueError naming the first value that is not a finite number >= 0."""
    for key, value in values.items():
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
            raise ValueError(f'{key}: expected a number >= 0, got {value!r}')


@dataclass
class _Canvas:
    """A terrain being generated, with its random generator and cell-centre coordinates."""

    terrain: Terrain
    rng: np.random.Generator
    x: np.ndarray
    y: np.ndarray
    #: Elevation of the bare ground, before holes and rubble.
    ground: np.ndarray | None = None

    @property
    def start(self) -> Pose2D:
        """Return the start pose."""
        assert self.terrain.start is not None
        return self.terrain.start

    def start_area(self, grow: float = 0.0) -> tuple[float, float, float, float]:
        """Return the SAFE start rectangle ``(x_min, x_max, y_min, y_max)``, grown by ``grow``."""
        half_x = FOOTPRINT_HALF_EXTENT[0] + START_CLEARANCE + grow
        half_y = FOOTPRINT_HALF_EXTENT[1] + START_CLEARANCE + grow
        return (self.start.x - half_x, self.start.x + half_x,
                self.start.y - half_y, self.start.y + half_y)

    def start_mask(self) -> np.ndarray:
        """Return every cell that overlaps the start rectangle."""
        x0, x1, y0, y1 = self.start_area(grow=self.terrain.resolution / 2 - 1e-9)
        return (self.x > x0) & (self.x < x1) & (self.y > y0) & (self.y < y1)

    def distance_from_start_area(self) -> np.ndarray:
        """Return each cell centre's distance from the start rectangle (0 inside)."""
        x0, x1, y0, y1 = self.start_area(grow=self.terrain.resolution / 2)
        dx = np.maximum(np.maximum(x0 - self.x, self.x - x1), 0.0)
        dy = np.maximum(np.maximum(y0 - self.y, self.y - y1), 0.0)
        return np.hypot(dx, dy)

    def clear_of_start_and_goal(self, x: float, y: float, radius: float) -> bool:
        """Return whether a feature of ``radius`` at ``(x, y)`` keeps off the start and goal."""
        x0, x1, y0, y1 = self.start_area(grow=radius + self.terrain.resolution)
        if x0 <= x <= x1 and y0 <= y <= y1:
            return False
        goal = self.terrain.goal_line_x()
        return abs(x - goal) > GOAL_BAND + radius + self.terrain.resolution


def _canvas(*, length: float, width: float, resolution: float, seed: int) -> _Canvas:
    """Return an all-SAFE, flat terrain with start and goal, and the seeded generator."""
    _positive(length=length, width=width, resolution=resolution)
    # Checked before numpy allocates the grid: length=1e6 must not be a MemoryError.
    check_resolution(resolution, 'resolution')
    check_cells(round(length / resolution), round(width / resolution), 'length x width')
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f'seed: expected an integer >= 0, got {seed!r}')
    need_width = 2 * (FOOTPRINT_HALF_EXTENT[1] + START_CLEARANCE)
    if width < need_width:
        raise ValueError(f'width: the robot and its start clearance need {need_width:.2f} m, '
                         f'got {width!r}')
    need_length = 2 * EDGE_INSET + 0.1
    if length < need_length:
        raise ValueError(f'length: the start and goal insets need {need_length:.2f} m, '
                         f'got {length!r}')
    cols, rows = int(round(length / resolution)), int(round(width / resolution))
    # The start sits on a cell centre: the feet's tracks then run along cell centres, never
    # on a boundary where rounding picks one cell or the other.
    start = Pose2D((math.floor(EDGE_INSET / resolution) + 0.5) * resolution,
                   (rows // 2 + 0.5) * resolution, 0.0)
    terrain = Terrain(resolution=resolution, origin=Pose2D(0.0, 0.0, 0.0),
                      classes=np.zeros((rows, cols), dtype=np.uint8),
                      elevation=np.zeros((rows, cols), dtype=np.float32),
                      start=start, goal_x=cols * resolution - EDGE_INSET)
    row, col = np.mgrid[0:rows, 0:cols]
    return _Canvas(terrain, np.random.default_rng(seed),
                   (col + 0.5) * resolution, (row + 0.5) * resolution)


def _smoothstep(t: np.ndarray) -> np.ndarray:
    """Return the smooth 0..1 ramp ``3t^2 - 2t^3`` of ``t`` clipped to [0, 1]."""
    t = np.clip(t, 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def _add_roughness(canvas: _Canvas, *, amplitude: float, correlation: float,
                   weight: np.ndarray | None = None) -> None:
    """Add smooth random elevation of peak ``amplitude``, faded in away from the start area."""
    _non_negative(amplitude=amplitude)
    _positive(correlation=correlation)
    if amplitude == 0:
        return
    terrain = canvas.terrain
    field = smooth_field(canvas.rng, terrain.classes.shape,
                         correlation_cells=correlation / terrain.resolution)
    fade = _smoothstep(canvas.distance_from_start_area() / ROUGH_RAMP)
    if weight is not None:
        fade = fade * weight
    terrain.elevation += (amplitude * field * fade).astype(np.float32)
    canvas.ground = terrain.elevation.copy()


def _finish(canvas: _Canvas, **metadata: Any) -> Terrain:
    """Check the start area and return the terrain with its metadata."""
    terrain = canvas.terrain
    inside = canvas.start_mask()
    # Features keep off the start area by construction; this guards that promise.
    if np.any(terrain.classes[inside] != CellClass.SAFE) or np.any(terrain.elevation[inside]):
        raise AssertionError(f'{terrain.name}: a feature reached the start area')
    terrain.metadata.update(metadata)
    return terrain


def _feature_range(canvas: _Canvas, x_min: float, x_max: float) -> tuple[float, float]:
    """Clip a feature stretch to the grid and to beyond the start area."""
    start_end = canvas.start_area()[1]
    return max(x_min, start_end), min(x_max, canvas.terrain.size_m[0])
