"""Footholds: which places on the terrain may carry a foot, and each leg's track of them.

A point is a foothold only if the gap from the foot pad's edge to every forbidden geometry
(cells that are not SAFE, as squares; known mines, as discs; the grid's edge) is at least
the safety margin in metres, at the point itself (:class:`hexapod_terrain.clearance.Clearance`),
and the elevation under the foot is flat enough.  A cell grid pre-filter runs first: the
point's cell must have no forbidden cell within the pad plus ``safety_margin_cells`` cells;
both tests must pass, so the pre-filter never makes the rule less strict than the metric
test.  Each leg walks along a track parallel to the walking direction; :class:`LegTrack`
samples the foothold test along it once, at exactly the points the model puts the feet on,
so that the walking model only does integer look-ups.
"""

from __future__ import annotations

from dataclasses import dataclass
import functools
import math

import numpy as np

from hexapod_terrain.clearance import Clearance
from hexapod_terrain.grid import CELL_EPS, CellClass, Pose2D, Terrain
from hexapod_terrain.masks import dilate, window_max, window_min
from .geometry import Geometry


class FootholdMap:
    """Foothold test for one terrain and geometry: the grid pre-filter, then the metric test."""

    def __init__(self, terrain: Terrain, geometry: Geometry) -> None:
        """Precompute the grown forbidden mask, the roughness under a foot and the clearance."""
        self.terrain = terrain
        self.geometry = geometry
        # Wherever the foot centre lies in its cell, a square of ceil(r / res) cells around that
        # cell covers the whole pad; the safety margin grows it further.
        self.pad_cells = max(0, math.ceil(geometry.foot_radius / terrain.resolution - 1e-9))
        self.clearance_cells = self.pad_cells + int(geometry.safety_margin_cells)
        forbidden = terrain.classes != CellClass.SAFE
        self.blocked = dilate(forbidden, self.clearance_cells)
        spread = (window_max(terrain.elevation, self.pad_cells)
                  - window_min(terrain.elevation, self.pad_cells))
        self.rough = spread > geometry.max_foot_roughness + 1e-9
        #: True where the grid pre-filter allows a foot in the cell (the metric test decides).
        self.grid_ok = ~(self.blocked | self.rough)
        # Cells near the grid border would need cells outside the grid: unknown, never safe.
        c = self.clearance_cells
        if c:
            self.grid_ok[:c, :] = self.grid_ok[-c:, :] = False
            self.grid_ok[:, :c] = self.grid_ok[:, -c:] = False
        #: The metric test: pad edge to forbidden squares, mine discs and the grid's edge.
        self.clearance = Clearance(terrain, foot_radius=geometry.foot_radius,
                                   safety_margin=geometry.safety_margin,
                                   placement_tolerance=geometry.placement_tolerance)

    @functools.cached_property
    def ok(self) -> np.ndarray:
        """Return True where a foot centred on the cell's centre is allowed (both tests)."""
        ok = self.grid_ok.copy()
        centres = np.argwhere(ok)
        if centres.size:
            x, y = self.terrain.cell_center(centres[:, 0] + 0.0, centres[:, 1] + 0.0)
            ok[ok] = self.clearance.points_ok(x, y)
        return ok

    def is_foothold(self, x: float, y: float) -> bool:
        """Return whether a foot centred at map point ``(x, y)`` is allowed."""
        return bool(self.points_ok(np.array([x], dtype=float), np.array([y], dtype=float))[0])

    def gap(self, x: float, y: float) -> float:
        """Return, in metres, the gap from a pad centred at ``(x, y)`` to the nearest forbidden geometry."""  # noqa: E501 (one-line summary; shortening would reword it)
        return self.clearance.gap(float(x), float(y)).item()

    def why_not(self, x: float, y: float) -> str:
        """Return why ``(x, y)`` is not a foothold, or '' when it is one."""
        cell = self.terrain.cell_of(x, y)
        if cell is None:
            return f'({x:.3f}, {y:.3f}) is outside the terrain'
        if self.terrain.classes[cell] != CellClass.SAFE:
            name = CellClass(int(self.terrain.classes[cell])).name.lower()
            return f'({x:.3f}, {y:.3f}) lies on a forbidden cell ({name}) at {cell}'
        if self.blocked[cell] or (not self.grid_ok[cell] and not self.rough[cell]):
            return (f'({x:.3f}, {y:.3f}) lies within the safety margin '
                    f'({self.clearance_cells} cells) of a forbidden cell or the map edge')
        if self.rough[cell]:
            return f'({x:.3f}, {y:.3f}) is too rough for the foot'
        return self.clearance.why_not(float(x), float(y))

    def points_ok(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Vectorised :meth:`is_foothold` over arrays of map points."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        gc, gr = self.terrain.world_to_grid(x, y)
        col, row = np.floor(gc + CELL_EPS).astype(int), np.floor(gr + CELL_EPS).astype(int)
        inside = (row >= 0) & (row < self.terrain.rows) & (col >= 0) & (col < self.terrain.cols)
        result = np.zeros(np.shape(x), dtype=bool)
        result[inside] = self.grid_ok[row[inside], col[inside]]
        # The metric test at the point itself, where the pre-filter passes.
        result[result] = self.clearance.points_ok(x[result], y[result])
        return result


@dataclass
class LegTrack:
    """Footholds of one leg sampled along its track.

    Index ``k`` is the distance ``(k - origin_index) * step`` along the walking direction
    from the start pose.  Lists, not arrays: the model reads single items in its hot loop.
    """

    valid: list[bool]
    #: Lateral offset from the nominal track of the chosen foothold at each sample.
    lateral: list[float]
    elevation: list[float]
    #: Largest valid index <= k, or -1.
    prev_valid: list[int]


def build_tracks(footholds: FootholdMap, start: Pose2D, step: float, origin_index: int,
                 count: int) -> list[LegTrack]:
    """Sample each leg's track: for each distance, the foothold nearest its nominal line."""
    geometry = footholds.geometry
    terrain = footholds.terrain
    s = (np.arange(count) - origin_index) * step
    cos, sin = math.cos(start.yaw), math.sin(start.yaw)
    # Lateral candidates nearest the nominal track first: 0, +d, -d, +2d, -2d, ...
    reach_cells = int(math.floor(geometry.lateral_reach / step + 1e-9))
    offsets = [0.0]
    for k in range(1, reach_cells + 1):
        offsets += [k * step, -k * step]
    # Every candidate of every leg in one foothold test (each point is decided on its own).
    xs, ys = [], []
    for leg in range(6):
        nominal = geometry.side(leg) * geometry.foot_y
        for offset in offsets:
            u = nominal + offset
            xs.append(start.x + cos * s - sin * u)
            ys.append(start.y + sin * s + cos * u)
    allowed = footholds.points_ok(np.concatenate(xs), np.concatenate(ys)).reshape(
        6, len(offsets), count)
    tracks = []
    for leg in range(6):
        nominal = geometry.side(leg) * geometry.foot_y
        valid = np.zeros(count, dtype=bool)
        lateral = np.zeros(count)
        for index, offset in enumerate(offsets):
            ok = allowed[leg, index] & ~valid
            lateral[ok] = offset
            valid |= ok
        u = nominal + lateral
        # The elevation under each chosen foothold (Terrain.elevation_at, for all at once).
        gc, gr = terrain.world_to_grid(start.x + cos * s - sin * u, start.y + sin * s + cos * u)
        col, row = np.floor(gc + CELL_EPS).astype(int), np.floor(gr + CELL_EPS).astype(int)
        under = (valid & (row >= 0) & (row < terrain.rows) & (col >= 0)
                 & (col < terrain.cols))
        elevation = np.zeros(count)
        elevation[under] = terrain.elevation[row[under], col[under]]
        prev = np.where(valid, np.arange(count), -1)
        prev = np.maximum.accumulate(prev)
        tracks.append(LegTrack(valid.tolist(), lateral.tolist(), elevation.tolist(),
                               prev.tolist()))
    return tracks
