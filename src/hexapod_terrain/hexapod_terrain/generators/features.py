"""Placing features on a canvas: mines, holes, rubble blocks and ditch stripes, kept passable."""

from __future__ import annotations

import math
from typing import Any, Callable

import numpy as np

from .canvas import _Canvas, ATTEMPTS_PER_FEATURE
from .tracks import FootTracks
from ..footholds import MAX_FOOTHOLD_SPACING
from ..grid import CellClass, disc_mask, Mine
from ..limits import check_features


class _Placer:
    """Adds features one by one, undoing any that would make a foot track impassable."""

    def __init__(self, canvas: _Canvas, *, passable: bool) -> None:
        """Remember the canvas and whether to keep the tracks passable."""
        self.canvas = canvas
        self.passable = passable
        self.placed = 0
        self.moved = 0
        self.dropped = 0
        self._tracks: FootTracks | None = None

    def gap_ok(self) -> bool:
        """Return whether both foot tracks still have footholds close enough together."""
        terrain = self.canvas.terrain
        if self._tracks is None or self._tracks.terrain is not terrain:
            self._tracks = FootTracks(terrain)
        reports = self._tracks.reports()
        return all(report.longest_gap <= MAX_FOOTHOLD_SPACING + 1e-9 for report in reports)

    def place(self, draw: Callable[[], tuple[float, float, float] | None],
              apply: Callable[[float, float, float], Any]) -> bool:
        """Draw ``(x, y, size)`` until a feature fits, then apply it; False if none fits."""
        terrain = self.canvas.terrain
        for attempt in range(ATTEMPTS_PER_FEATURE):
            candidate = draw()
            if candidate is None:
                continue
            x, y, size = candidate
            if not self.canvas.clear_of_start_and_goal(x, y, size):
                continue
            if not self.passable:
                apply(x, y, size)
                self.placed += 1
                return True
            saved = terrain.classes.copy(), terrain.elevation.copy(), terrain.mines
            apply(x, y, size)
            if self.gap_ok():
                # The next feature's check starts from this terrain.
                self._tracks.keep()
                self.placed += 1
                self.moved += attempt > 0
                return True
            terrain.classes, terrain.elevation, terrain.mines = saved
        self.dropped += 1
        return False

    def summary(self) -> dict[str, int]:
        """Return the placement counts for the metadata."""
        return {'placed': self.placed, 'redrawn': self.moved, 'dropped': self.dropped}


def _uniform_draw(canvas: _Canvas, x_range: tuple[float, float], size: Callable[[], float],
                  accept: Callable[[float], float] | None = None,
                  ) -> Callable[[], tuple[float, float, float] | None]:
    """Return a draw of features uniform over ``x_range`` and the width (thinned by ``accept``)."""
    rng, width = canvas.rng, canvas.terrain.size_m[1]

    def draw() -> tuple[float, float, float] | None:
        radius = size()
        x = rng.uniform(x_range[0] + radius, x_range[1] - radius)
        y = rng.uniform(radius, width - radius)
        if accept is not None and rng.uniform() >= accept(x):
            return None
        return x, y, radius
    return draw


def _add_mine(canvas: _Canvas) -> Callable[[float, float, float], None]:
    """Return an ``apply`` that records a mine and marks its cells MINE."""
    terrain = canvas.terrain

    def apply(x: float, y: float, radius: float) -> None:
        # A tenth of a millimetre is far below the map's resolution and keeps files readable.
        x, y = round(float(x), 4), round(float(y), 4)
        terrain.mines = terrain.mines + (Mine(x, y, float(radius)),)
        terrain.classes[disc_mask(terrain, x, y, radius)] = CellClass.MINE
    return apply


def _place_mines(canvas: _Canvas, placer: _Placer, *, count: int, radius: float,
                 x_range: tuple[float, float], accept: Callable[[float], float] | None = None,
                 ) -> None:
    """Place ``count`` mines of ``radius`` over ``x_range`` (density thinned by ``accept``)."""
    check_features(count, 'mines', 'density')
    base = _uniform_draw(canvas, x_range, lambda: radius, accept)
    spacing = canvas.terrain.resolution
    terrain = canvas.terrain

    def draw() -> tuple[float, float, float] | None:
        candidate = base()
        if candidate is None:
            return None
        x, y, r = candidate
        if any(math.hypot(m.x - x, m.y - y) < m.radius + r + spacing for m in terrain.mines):
            return None
        return candidate

    for _ in range(count):
        placer.place(draw, _add_mine(canvas))


def _rectangle_touches(canvas: _Canvas, x: float, y: float, angle: float, half_x: float,
                       half_y: float) -> np.ndarray:
    """Return the cells whose closed square touches a rotated rectangle (conservative).

    Two convex shapes are disjoint exactly when their projections on some edge normal of
    one of them are (separating axes): here the grid's x and y and the rectangle's two axes.
    """
    half = canvas.terrain.resolution / 2
    cos, sin = abs(math.cos(angle)), abs(math.sin(angle))
    dx, dy = canvas.x - x, canvas.y - y
    along = math.cos(angle) * dx + math.sin(angle) * dy
    across = -math.sin(angle) * dx + math.cos(angle) * dy
    slack = 1e-9
    return ((np.abs(along) <= half_x + half * (cos + sin) + slack)
            & (np.abs(across) <= half_y + half * (cos + sin) + slack)
            & (np.abs(dx) <= half + half_x * cos + half_y * sin + slack)
            & (np.abs(dy) <= half + half_x * sin + half_y * cos + slack))


def _place_holes_and_rubble(canvas: _Canvas, placer: _Placer, *, count: int,
                            x_range: tuple[float, float], radius_min: float, radius_max: float,
                            depth: float, rubble: float, height: float) -> None:
    """Place ``count`` features: discs of HOLE sunk by ``depth``, or raised OBSTACLE blocks."""
    check_features(count, 'holes and rubble blocks', 'density')
    rng, terrain = canvas.rng, canvas.terrain
    ground = terrain.elevation.copy() if canvas.ground is None else canvas.ground
    draw = _uniform_draw(canvas, x_range, lambda: float(rng.uniform(radius_min, radius_max)))

    def hole(x: float, y: float, radius: float) -> None:
        inside = disc_mask(terrain, x, y, radius)
        terrain.classes[inside] = CellClass.HOLE
        # Against the bare ground, so that overlapping holes do not dig each other deeper.
        floor = ground[inside] - np.float32(depth * rng.uniform(0.7, 1.0))
        terrain.elevation[inside] = np.minimum(terrain.elevation[inside], floor)

    def block(x: float, y: float, radius: float) -> None:
        # A rotated rectangle whose half-diagonal is the drawn radius.
        angle, aspect = rng.uniform(0, math.pi), rng.uniform(0.4, 1.0)
        half_x, half_y = radius / math.hypot(1, aspect), radius * aspect / math.hypot(1, aspect)
        inside = _rectangle_touches(canvas, x, y, angle, half_x, half_y)
        # Like a mine's disc, a block always covers the cell of its centre.
        inside |= disc_mask(terrain, x, y, 0.0)
        terrain.classes[inside] = CellClass.OBSTACLE
        top = ground[inside] + np.float32(height * rng.uniform(0.5, 1.0))
        terrain.elevation[inside] = np.maximum(terrain.elevation[inside], top)

    for _ in range(count):
        placer.place(draw, block if rng.uniform() < rubble else hole)


def _scatter_mines(canvas: _Canvas, *, cover: float, radius_min: float, radius_max: float,
                   x_range: tuple[float, float]) -> int:
    """Drop mines of uniform random radius over ``x_range`` until ``cover`` of it is MINE."""
    terrain, rng = canvas.terrain, canvas.rng
    width = terrain.size_m[1]
    apply = _add_mine(canvas)
    mean_area = math.pi * (radius_min ** 2 + radius_min * radius_max + radius_max ** 2) / 3
    count = int(round(cover * max(x_range[1] - x_range[0], 0.0) * width / mean_area))
    placed = 0
    for _ in range(count):
        radius = float(rng.uniform(radius_min, radius_max))
        x = float(rng.uniform(x_range[0] + radius, x_range[1] - radius))
        y = float(rng.uniform(radius, width - radius))
        if canvas.clear_of_start_and_goal(x, y, radius):
            apply(x, y, radius)
            placed += 1
    return placed


def _stripe(canvas: _Canvas, x0: float, x1: float, y0: float, y1: float, depth: float) -> None:
    """Sink every cell whose centre lies in ``[x0, x1) x [y0, y1)`` into a HOLE ``depth`` deep."""
    terrain = canvas.terrain
    inside = (canvas.x >= x0) & (canvas.x < x1) & (canvas.y >= y0) & (canvas.y < y1)
    terrain.classes[inside] = CellClass.HOLE
    terrain.elevation[inside] = np.minimum(terrain.elevation[inside], np.float32(-depth))
