"""Terrain-wide foothold masks and the foot tracks of a straight walk, for generators and metrics.

The rule is the walking model's (``hexapod_planner.footholds.FootholdMap``): a foot centred at
a point is allowed when the gap from its pad's edge to every forbidden geometry (forbidden
cells as squares, known mines as discs, the grid's edge) is at least the safety margin in
metres (:mod:`hexapod_terrain.clearance`), when the cell grid's pre-filter allows the point's
cell (no forbidden cell within the pad plus ``margin_cells`` cells; never less strict than
the metric test, since both must pass), and when the elevation spread under the pad is at
most the foot's roughness limit.  It is restated here because hexapod_planner depends on this
package, not the other way round; the defaults below mirror ``hexapod_planner.geometry.Geometry``.

The walking model walks straight from the start pose, each side's three feet on one track at
``start_y +- foot_y`` (in the start pose's frame) with a lateral reach either side, so a
terrain is passable when every track has footholds close enough together along ``x``.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from .clearance import Clearance
from .grid import CELL_EPS, CellClass, Pose2D, Terrain
from .masks import dilate, window_max, window_min

#: Foot pad radius, metres (Geometry.foot_radius).
FOOT_RADIUS = 0.02
#: Largest elevation spread under one foot, metres (Geometry.max_foot_roughness).
MAX_FOOT_ROUGHNESS = 0.03
#: Safety margin from the pad's edge to every forbidden geometry, metres
#: (Geometry.safety_margin).
SAFETY_MARGIN = 0.02
#: Safety margin of the cell grid's pre-filter, cells (Geometry.safety_margin_cells).
SAFETY_MARGIN_CELLS = 1
#: Lateral distance of the foot tracks from the body centre line (Geometry.foot_y).
FOOT_Y = 0.30
#: How far a foot may land beside its track, either side (Geometry.lateral_reach).
LATERAL_REACH = 0.04
#: Leg workspace length along the walking direction (Geometry.workspace_length).
WORKSPACE_LENGTH = 0.20
#: Half extents (x, y) of the region the feet can occupy around the body centre, metres.
FOOTPRINT_HALF_EXTENT = (0.32, 0.36)
#: Longest distance between neighbouring footholds on a track that a generator accepts;
#: below the workspace length so that a leg always has a little choice.
MAX_FOOTHOLD_SPACING = 0.16


def pad_cells(resolution: float, foot_radius: float = FOOT_RADIUS) -> int:
    """Return how many cells a foot pad of ``foot_radius`` covers around its centre cell."""
    return max(0, math.ceil(foot_radius / resolution - 0.5))


def foot_spread(terrain: Terrain, *, foot_radius: float = FOOT_RADIUS) -> np.ndarray:
    """Return the elevation spread (max - min) under a foot centred in each cell, metres."""
    pad = pad_cells(terrain.resolution, foot_radius)
    return window_max(terrain.elevation, pad) - window_min(terrain.elevation, pad)


def grid_mask(terrain: Terrain, *, margin_cells: int = SAFETY_MARGIN_CELLS,
              foot_radius: float = FOOT_RADIUS, max_foot_roughness: float = MAX_FOOT_ROUGHNESS,
              border: bool = True) -> np.ndarray:
    """Return True where the cell grid's pre-filter and the roughness limit allow a foot.

    The pre-filter: no forbidden cell within the pad plus ``margin_cells`` cells (a square
    window) of the foot's cell.  With ``border`` (as in the walking model) cells whose window
    reaches past the grid's edge are not allowed either.
    """
    clearance = pad_cells(terrain.resolution, foot_radius) + int(margin_cells)
    blocked = dilate(terrain.classes != CellClass.SAFE, clearance)
    rough = foot_spread(terrain, foot_radius=foot_radius) > max_foot_roughness + 1e-9
    ok = ~(blocked | rough)
    # The clearance of a cell next to the border reaches outside the grid: unknown ground.
    if border and clearance:
        ok[:clearance, :] = ok[-clearance:, :] = False
        ok[:, :clearance] = ok[:, -clearance:] = False
    return ok


def cell_centres(terrain: Terrain) -> tuple[np.ndarray, np.ndarray]:
    """Return the map coordinates (x, y) of every cell's centre, each of the grid's shape."""
    row, col = np.mgrid[0:terrain.rows, 0:terrain.cols]
    gx, gy = (col + 0.5) * terrain.resolution, (row + 0.5) * terrain.resolution
    cos, sin = math.cos(terrain.origin.yaw), math.sin(terrain.origin.yaw)
    return terrain.origin.x + cos * gx - sin * gy, terrain.origin.y + sin * gx + cos * gy


def foothold_mask(terrain: Terrain, *, margin_cells: int = SAFETY_MARGIN_CELLS,
                  foot_radius: float = FOOT_RADIUS,
                  max_foot_roughness: float = MAX_FOOT_ROUGHNESS,
                  safety_margin: float = SAFETY_MARGIN, border: bool = True) -> np.ndarray:
    """Return True where a foot centred on the cell's centre is allowed (the walking model's rule).

    With ``border`` (as in the walking model) cells whose grid clearance reaches past the
    grid's edge are not allowed either; without it the metric test still keeps the pad and
    margin inside the grid.
    """  # noqa: E501 (one-line summary; shortening would reword it)
    ok = grid_mask(terrain, margin_cells=margin_cells, foot_radius=foot_radius,
                   max_foot_roughness=max_foot_roughness, border=border)
    metric = Clearance(terrain, foot_radius=foot_radius, safety_margin=safety_margin,
                       edge=border)
    x, y = cell_centres(terrain)
    # The metric test only where the pre-filter passes: it is the slower of the two.
    ok[ok] = metric.points_ok(x[ok], y[ok])
    return ok


def foothold_points(terrain: Terrain, x: np.ndarray, y: np.ndarray, *, grid: np.ndarray,
                    clearance: Clearance) -> np.ndarray:
    """Return whether a foot centred at each map point is allowed (the walking model's rule).

    ``grid`` is :func:`grid_mask` of the terrain, ``clearance`` its metric test; the metric
    test is applied at the point itself, not at its cell's centre.
    """
    gc, gr = terrain.world_to_grid(x, y)
    col, row = np.floor(gc + CELL_EPS).astype(int), np.floor(gr + CELL_EPS).astype(int)
    inside = (row >= 0) & (row < terrain.rows) & (col >= 0) & (col < terrain.cols)
    result = np.zeros(np.shape(gc), dtype=bool)
    result[inside] = grid[row[inside], col[inside]]
    # The metric test only where the pre-filter passes: it is the slower of the two.
    x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
    result[result] = clearance.points_ok(x[result], y[result])
    return result


@dataclass(frozen=True)
class TrackReport:
    """Footholds along one foot track of a straight walk."""

    #: Lateral offset of the track from the body centre line, metres (+ = left).
    offset: float
    #: Distance along the walk of every sample that has a foothold within lateral reach.
    foothold_s: np.ndarray
    #: Longest distance between neighbouring footholds (inf when there are fewer than two).
    longest_gap: float
    #: Distance along the walk where the longest gap begins.
    gap_start: float


def track_samples(terrain: Terrain, *, start: Pose2D | None = None,
                  goal_x: float | None = None, foot_y: float = FOOT_Y,
                  lateral_reach: float = LATERAL_REACH,
                  ) -> tuple[np.ndarray, list[tuple[float, list[np.ndarray], list[np.ndarray]]]]:
    """Return the distances sampled along the walk and, per track, its foot points.

    Each track is ``(offset, xs, ys)``: its lateral offset and, for every lateral step within
    reach, the map points of all the samples (see :func:`track_reports`).
    """
    start = start or terrain.start_pose()
    goal = terrain.goal_line_x() if goal_x is None else float(goal_x)
    step = terrain.resolution
    reach_x = FOOTPRINT_HALF_EXTENT[0]
    cos, sin = math.cos(start.yaw), math.sin(start.yaw)
    # Distance along the heading at which the body reaches the goal line.
    along_goal = (goal - start.x) / cos if abs(cos) > 1e-9 else 0.0
    s = np.arange(-reach_x, max(along_goal, 0.0) + reach_x + WORKSPACE_LENGTH + step / 2, step)
    reach = int(math.floor(lateral_reach / step + 1e-9))
    tracks = []
    for side in (-1.0, 1.0):
        xs, ys = [], []
        for k in range(-reach, reach + 1):
            u = side * foot_y + k * step
            xs.append(start.x + cos * s - sin * u)
            ys.append(start.y + sin * s + cos * u)
        tracks.append((side * foot_y, xs, ys))
    return s, tracks


def track_report(offset: float, s: np.ndarray, found: np.ndarray) -> TrackReport:
    """Return the report of one track from the samples ``s`` that have a foothold (``found``)."""
    foothold_s = s[found]
    if foothold_s.size < 2:
        gap, gap_start = math.inf, float(s[0])
    else:
        gaps = np.diff(foothold_s)
        worst = int(np.argmax(gaps))
        gap, gap_start = float(gaps[worst]), float(foothold_s[worst])
    # A track must also have footholds right at both ends of the walk.
    if foothold_s.size and (foothold_s[0] - s[0] > gap or s[-1] - foothold_s[-1] > gap):
        ends = (foothold_s[0] - s[0], s[-1] - foothold_s[-1])
        gap = float(max(ends))
        gap_start = float(s[0]) if ends[0] >= ends[1] else float(foothold_s[-1])
    return TrackReport(offset, foothold_s, gap, gap_start)


def track_reports(terrain: Terrain, *, start: Pose2D | None = None, goal_x: float | None = None,
                  mask: np.ndarray | None = None, clearance: Clearance | None = None,
                  foot_y: float = FOOT_Y, lateral_reach: float = LATERAL_REACH,
                  ) -> list[TrackReport]:
    """Report the right (-foot_y) and left (+foot_y) foot tracks from the start to the goal.

    The tracks run from the rear feet at the start to one step past the front feet at the
    goal line (the step that carries the body over it); each sample (one cell apart) counts
    as a foothold when some lateral offset within reach, in cell steps and with the same
    arithmetic as the walking model samples them, is allowed by :func:`foothold_points`
    (``mask``, default :func:`grid_mask`, and ``clearance``, default the metric test with the
    default margin).
    """
    s, tracks = track_samples(terrain, start=start, goal_x=goal_x, foot_y=foot_y,
                              lateral_reach=lateral_reach)
    grid = grid_mask(terrain) if mask is None else mask
    if clearance is None:
        clearance = Clearance(terrain, foot_radius=FOOT_RADIUS, safety_margin=SAFETY_MARGIN)
    reports = []
    for offset, xs, ys in tracks:
        found = np.zeros(s.shape, dtype=bool)
        for x, y in zip(xs, ys):
            found |= foothold_points(terrain, x, y, grid=grid, clearance=clearance)
        reports.append(track_report(offset, s, found))
    return reports


def longest_track_gap(terrain: Terrain, **kwargs) -> float:
    """Return the longest stretch without a foothold on either foot track, metres."""
    return max(report.longest_gap for report in track_reports(terrain, **kwargs))
