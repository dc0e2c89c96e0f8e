"""Planning a route: the corridor search, then the walking-model check, until one passes."""

from __future__ import annotations

import time
from typing import Callable

from hexapod_terrain.grid import Pose2D, Terrain, TerrainError
from .checks import _check
from .lattice import _Lattice, RouteConfig
from .segment import NoRouteError, Route, TurnPlanner
from ..footholds import FootholdMap
from ..geometry import Geometry
from ..model import WalkingModel


def plan_route(terrain: Terrain, geometry: Geometry | None = None, start: Pose2D | None = None,
               goal_x: float | None = None, *, config: RouteConfig | None = None,
               footholds: FootholdMap | None = None, turn_planner: TurnPlanner | None = None,
               progress: Callable[[str], None] | None = None) -> Route:
    """Plan a route from ``start`` to the goal line (see the module docstring).

    Raises NoRouteError with the reason when none exists.  ``turn_planner`` defaults to
    :func:`hexapod_planner.turning.plan_turn`.
    """
    started = time.perf_counter()
    geometry = geometry or Geometry()
    config = config or RouteConfig()
    start = start or terrain.start_pose()
    goal_x = float(goal_x if goal_x is not None else terrain.goal_line_x())
    footholds = footholds or FootholdMap(terrain, geometry)
    if turn_planner is None:
        from ..turning import plan_turn as turn_planner  # noqa: N813 (the interface's name)
    if start.x >= goal_x:
        raise NoRouteError(f'no route: the start x={start.x:.2f} m is already past the goal line '
                           f'x={goal_x:.2f} m')
    try:
        WalkingModel(terrain, geometry, start=start, footholds=footholds).initial_state()
    except TerrainError as error:
        raise NoRouteError(f'no route: {error}') from None
    lattice = _Lattice(terrain, geometry, start, goal_x, footholds, config)
    rejected: list[str] = []
    for candidate in range(1, config.max_candidates + 1):
        path, cost = lattice.search()
        if path is None:
            reason = (f'no route: no corridor of footholds reaches the goal line '
                      f'x={goal_x:.2f} m; the farthest reachable body position is '
                      f'x={lattice.farthest_reached():.2f} m')
            if rejected:
                reason += (f' after {len(rejected)} candidate(s) failed the walking-model '
                           f'check (last: {rejected[-1]})')
            raise NoRouteError(reason)
        route, failure = _check(terrain, geometry, start, goal_x, footholds, lattice, path,
                                turn_planner)
        if route is not None:
            info = {'candidates': candidate, 'cost': cost,
                    'seconds': time.perf_counter() - started, 'rejected': rejected}
            return Route(route.segments, goal_x=goal_x, info=info)
        rejected.append(failure)
        if progress is not None:
            progress(f'route candidate {candidate} rejected: {failure}')
        if time.perf_counter() - started > config.time_limit:
            break
    raise NoRouteError(f'no route: {len(rejected)} candidate route(s) failed the walking-model '
                       f'check (last: {rejected[-1]})')
