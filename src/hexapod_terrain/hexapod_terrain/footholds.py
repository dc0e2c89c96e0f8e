"""Terrain-wide foothold masks and the foot tracks of a straight walk, for generators and metrics.

The rule is the walking model's (``hexapod_planner.footholds.FootholdMap``): a foot centred
in a cell is allowed when no forbidden cell lies within the foot pad plus the safety margin
and the elevation spread under the pad is at most the foot's roughness limit.  It is
restated here because hexapod_planner depends on this package, not the other way round; the
defaults below mirror ``hexapod_planner.geometry.Geometry``.

The walking model walks straight from the start pose, each side's three feet on one track at
``start_y +- foot_y`` (in the start pose's frame) with a lateral reach either side, so a
terrain is passable when every track has footholds close enough together along ``x``.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from .grid import CellClass, Pose2D, Terrain
from .masks import dilate, window_max, window_min

#: Foot pad radius, metres (Geometry.foot_radius).
FOOT_RADIUS = 0.02
#: Largest elevation spread under one foot, metres (Geometry.max_foot_roughness).
MAX_FOOT_ROUGHNESS = 0.03
#: Safety margin around forbidden cells, cells (Geometry.safety_margin_cells).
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


def foothold_mask(terrain: Terrain, *, margin_cells: int = SAFETY_MARGIN_CELLS,
                  foot_radius: float = FOOT_RADIUS,
                  max_foot_roughness: float = MAX_FOOT_ROUGHNESS,
                  border: bool = True) -> np.ndarray:
    """Return True where a foot centred in the cell is allowed (the walking model's rule).

    With ``border`` (as in the walking model) cells whose clearance reaches past the grid's
    edge are not allowed either.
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


def track_reports(terrain: Terrain, *, start: Pose2D | None = None, goal_x: float | None = None,
                  mask: np.ndarray | None = None, foot_y: float = FOOT_Y,
                  lateral_reach: float = LATERAL_REACH) -> list[TrackReport]:
    """Report the right (-foot_y) and left (+foot_y) foot tracks from the start to the goal.

    The tracks run from the rear feet at the start to one step past the front feet at the
    goal line (the step that carries the body over it); each sample (one cell apart) counts
    as a foothold when some lateral offset within reach, in cell steps and with the same
    arithmetic as the walking model samples them, lands on an allowed cell.
    """
    start = start or terrain.start_pose()
    goal = terrain.goal_line_x() if goal_x is None else float(goal_x)
    ok = foothold_mask(terrain) if mask is None else mask
    step = terrain.resolution
    reach_x = FOOTPRINT_HALF_EXTENT[0]
    cos, sin = math.cos(start.yaw), math.sin(start.yaw)
    # Distance along the heading at which the body reaches the goal line.
    along_goal = (goal - start.x) / cos if abs(cos) > 1e-9 else 0.0
    s = np.arange(-reach_x, max(along_goal, 0.0) + reach_x + WORKSPACE_LENGTH + step / 2, step)
    reach = int(math.floor(lateral_reach / step + 1e-9))
    reports = []
    for side in (-1.0, 1.0):
        found = np.zeros(s.shape, dtype=bool)
        for k in range(-reach, reach + 1):
            u = side * foot_y + k * step
            x, y = start.x + cos * s - sin * u, start.y + sin * s + cos * u
            gc, gr = terrain.world_to_grid(x, y)
            col, row = np.floor(gc).astype(int), np.floor(gr).astype(int)
            inside = (row >= 0) & (row < terrain.rows) & (col >= 0) & (col < terrain.cols)
            hit = np.zeros(s.shape, dtype=bool)
            hit[inside] = ok[row[inside], col[inside]]
            found |= hit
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
        reports.append(TrackReport(side * foot_y, foothold_s, gap, gap_start))
    return reports


def longest_track_gap(terrain: Terrain, **kwargs) -> float:
    """Return the longest stretch without a foothold on either foot track, metres."""
    return max(report.longest_gap for report in track_reports(terrain, **kwargs))
