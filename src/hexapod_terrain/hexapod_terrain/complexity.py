"""Terrain complexity: how constrained the footholds are in the region ahead of the robot.

For the cells whose centres lie in the rectangle ``[0, ahead) x [-half_width, half_width)``
of the pose's frame (cells outside the grid are left out):

* ``blocked`` is the fraction of cells that cannot carry a foot under the walking model's
  rule (:func:`~hexapod_terrain.footholds.foothold_mask`: forbidden cells grown by the foot
  pad plus ``margin_cells``, or more than ``max_foot_roughness`` of elevation spread under
  the pad);
* ``roughness`` is the mean, over the cells that can carry a foot, of the spread under the
  pad divided by ``max_foot_roughness`` (0 on flat ground, 1 at the limit);

and ``complexity = blocked + (1 - blocked) * ROUGHNESS_WEIGHT * roughness``, in [0, 1].
Flat ground gives 0, rough but walkable ground at most ``ROUGHNESS_WEIGHT``, and ground with
no foothold at all gives 1.  A region wholly outside the grid counts as 1.
"""

from __future__ import annotations

import math

import numpy as np

from .footholds import FOOT_RADIUS, foot_spread, foothold_mask, MAX_FOOT_ROUGHNESS
from .footholds import SAFETY_MARGIN_CELLS
from .grid import Pose2D, Terrain

#: Weight of elevation roughness against lost footholds: rough ground is harder than flat
#: ground, but not as hard as ground where feet cannot go at all.
ROUGHNESS_WEIGHT = 0.5
DEFAULT_AHEAD = 0.8
DEFAULT_HALF_WIDTH = 0.45


class _Maps:
    """Per-cell foothold and roughness maps of one terrain, computed once per profile."""

    def __init__(self, terrain: Terrain, *, margin_cells: int, foot_radius: float,
                 max_foot_roughness: float) -> None:
        """Compute the usable mask, the normalised roughness and the cell centres."""
        _check(margin_cells=margin_cells, foot_radius=foot_radius,
               max_foot_roughness=max_foot_roughness)
        self.usable = foothold_mask(terrain, margin_cells=margin_cells, foot_radius=foot_radius,
                                    max_foot_roughness=max_foot_roughness, border=False)
        spread = foot_spread(terrain, foot_radius=foot_radius)
        self.roughness = np.clip(spread / max(max_foot_roughness, 1e-9), 0.0, 1.0)
        row, col = np.mgrid[0:terrain.rows, 0:terrain.cols]
        gx, gy = (col + 0.5) * terrain.resolution, (row + 0.5) * terrain.resolution
        cos, sin = math.cos(terrain.origin.yaw), math.sin(terrain.origin.yaw)
        self.x = terrain.origin.x + cos * gx - sin * gy
        self.y = terrain.origin.y + sin * gx + cos * gy

    def region(self, pose: Pose2D, ahead: float, half_width: float) -> np.ndarray:
        """Return the cells whose centres lie in the rectangle ahead of ``pose``."""
        dx, dy = self.x - pose.x, self.y - pose.y
        cos, sin = math.cos(pose.yaw), math.sin(pose.yaw)
        along = cos * dx + sin * dy
        across = -sin * dx + cos * dy
        # Half-open, with a little slack, so that a pose on a cell centre counts exactly
        # ahead / resolution columns whatever the rounding of the centres.
        eps = 1e-9
        return ((along >= -eps) & (along < ahead - eps)
                & (across >= -half_width - eps) & (across < half_width - eps))

    def complexity(self, pose: Pose2D, ahead: float, half_width: float) -> float:
        """Return the complexity of the region ahead of ``pose`` (see the module docstring)."""
        region = self.region(pose, ahead, half_width)
        cells = int(region.sum())
        if cells == 0:
            return 1.0
        usable = self.usable & region
        blocked = 1.0 - usable.sum() / cells
        roughness = float(self.roughness[usable].mean()) if usable.any() else 0.0
        return float(np.clip(blocked + (1.0 - blocked) * ROUGHNESS_WEIGHT * roughness, 0, 1))


def _check(**values: float) -> None:
    """Raise ValueError for a non-finite or negative parameter."""
    for key, value in values.items():
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
            raise ValueError(f'{key}: expected a number >= 0, got {value!r}')


def terrain_complexity(terrain: Terrain, pose: Pose2D, *, ahead: float = DEFAULT_AHEAD,
                       half_width: float = DEFAULT_HALF_WIDTH,
                       margin_cells: int = SAFETY_MARGIN_CELLS,
                       foot_radius: float = FOOT_RADIUS,
                       max_foot_roughness: float = MAX_FOOT_ROUGHNESS) -> float:
    """Return how constrained the footholds ahead of ``pose`` are, 0 (flat) to 1 (none)."""
    _check(ahead=ahead, half_width=half_width)
    maps = _Maps(terrain, margin_cells=margin_cells, foot_radius=foot_radius,
                 max_foot_roughness=max_foot_roughness)
    return maps.complexity(pose, ahead, half_width)


def complexity_profile(terrain: Terrain, *, step: float = 0.1, start: Pose2D | None = None,
                       goal_x: float | None = None, ahead: float = DEFAULT_AHEAD,
                       half_width: float = DEFAULT_HALF_WIDTH,
                       margin_cells: int = SAFETY_MARGIN_CELLS, foot_radius: float = FOOT_RADIUS,
                       max_foot_roughness: float = MAX_FOOT_ROUGHNESS,
                       ) -> tuple[np.ndarray, np.ndarray]:
    """Return body ``x`` positions from the start to the goal line and the complexity at each.

    The body keeps the start pose's ``y`` and heads along +x (the course direction).
    """
    _check(step=step, ahead=ahead, half_width=half_width)
    if step <= 0:
        raise ValueError(f'step: expected a number > 0, got {step!r}')
    start = start or terrain.start_pose()
    goal = terrain.goal_line_x() if goal_x is None else float(goal_x)
    maps = _Maps(terrain, margin_cells=margin_cells, foot_radius=foot_radius,
                 max_foot_roughness=max_foot_roughness)
    xs = np.arange(start.x, max(goal, start.x) + step / 2, step)
    values = np.array([maps.complexity(Pose2D(float(x), start.y, 0.0), ahead, half_width)
                       for x in xs])
    return xs, values


def course_complexity(terrain: Terrain, **kwargs: float) -> float:
    """Return the mean complexity along the course from the start to the goal line."""
    _, values = complexity_profile(terrain, **kwargs)
    return float(values.mean()) if values.size else 0.0
