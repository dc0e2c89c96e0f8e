"""Whether a terrain describes a walk at all: a start inside the map, a goal line ahead of it.

The terrain node refuses a ``start`` or ``goal_x`` override that fails these checks, with a
one-line reason naming the parameter.  Pure Python: no rclpy.
"""

from __future__ import annotations

import math

from .grid import Terrain, TerrainError


def check_walk(terrain: Terrain) -> Terrain:
    """Return ``terrain`` if its start lies on the map and its goal line ahead; else TerrainError."""  # noqa: E501 (one-line summary; shortening would reword it)
    start = terrain.start_pose()
    if not all(math.isfinite(v) for v in (start.x, start.y, start.yaw)):
        raise TerrainError(f'start: {start} is not finite')
    if terrain.cell_of(start.x, start.y) is None:
        width, height = terrain.size_m
        raise TerrainError(f'start: ({start.x:.3f}, {start.y:.3f}) lies outside the map '
                           f'({terrain.origin.x:.3f}..{terrain.origin.x + width:.3f} x '
                           f'{terrain.origin.y:.3f}..{terrain.origin.y + height:.3f} m)')
    goal = terrain.goal_line_x()
    if not math.isfinite(goal):
        raise TerrainError(f'goal_x: {goal!r} is not a finite x')
    ahead = (goal - start.x) * math.cos(start.yaw)
    if ahead <= 0 or abs(math.cos(start.yaw)) < 1e-6:
        raise TerrainError(f'goal_x: the goal line x={goal:.3f} lies behind or beside the start '
                           f'({start.x:.3f}, {start.y:.3f}) heading yaw={start.yaw:.3f}; '
                           'the walk would never reach it')
    return terrain
