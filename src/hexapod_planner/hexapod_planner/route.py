"""Route over the footprint map: straight segments with turns in place between them.

The robot's free gait walks straight: on each segment its six feet follow two lines (left
and right track) parallel to the heading.  :func:`plan_route` finds a sequence of segments
from the start pose to the goal line along which those tracks carry enough safe footholds,
in two stages:

1. **Corridor search.**  Body positions lie on a square lattice anchored at the start pose
   (spacing :attr:`RouteConfig.lattice_spacing`, axes along the start heading); headings are
   the directions of small integer lattice vectors, so a straight step always lands on a
   node.  For each heading the foothold map is resampled in that heading's frame and a
   lattice step is kept when both foot tracks, over the whole reach of the feet, have no run
   of non-footholds longer than :attr:`RouteConfig.max_gap`.  Consecutive windows overlap by
   the feet's whole reach, longer than any allowed gap, so a gap that two steps share is
   seen by one of them.  Dijkstra (``scipy.sparse.csgraph``) over (node, heading) states
   with turn edges between headings finds the cheapest route: length, plus a cost per turn
   and per radian turned, plus a clutter cost for tracks with few footholds.
2. **Walking-model check.**  Each segment of the candidate is walked with the walking model
   itself (a :class:`~hexapod_planner.model.WalkingModel` whose start is the segment start
   and whose ``stop_distance`` is the segment length), greedily, from the stance the
   previous turn leaves (the model's initial stance); each turn is planned with the turn
   planner (:func:`hexapod_planner.turning.plan_turn`) from the stance the walk ended in.
   A segment that deadlocks or a turn that fails removes the lattice edges concerned and
   the search runs again.

No route: :class:`NoRouteError` says why (how far the corridor reaches, or which checks
failed).  Pure numpy/scipy; no ROS.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
import time
from typing import Callable

import numpy as np
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from hexapod_msgs_py.legs import NUM_LEGS
from hexapod_terrain.grid import Pose2D, Terrain, TerrainError
from .footholds import FootholdMap
from .geometry import Geometry
from .model import WalkingModel, WalkState

#: A turn planner with the signature of ``hexapod_planner.turning.plan_turn``.
TurnPlanner = Callable[..., list]


class NoRouteError(ValueError):
    """No route reaches the goal line (the message says why)."""


@dataclass(frozen=True)
class Segment:
    """One straight stretch: the body walks ``length`` metres from ``start`` along its yaw."""

    start: Pose2D
    length: float

    @property
    def heading(self) -> float:
        """Return the yaw of the segment, radians."""
        return self.start.yaw

    @property
    def end(self) -> Pose2D:
        """Return the body pose at the segment's end."""
        return Pose2D(self.start.x + math.cos(self.heading) * self.length,
                      self.start.y + math.sin(self.heading) * self.length, self.heading)


@dataclass(frozen=True)
class Route:
    """A route: straight segments; the robot turns in place where two segments meet."""

    segments: tuple[Segment, ...]
    #: The goal line the last segment ends on (None: the last segment ends at its length).
    goal_x: float | None = None
    #: How the planner got it: candidates tried, timing, costs (for logs and benchmarks).
    info: dict = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        """Reject an empty route."""
        if not self.segments:
            raise ValueError('route: expected at least one segment')

    @property
    def length(self) -> float:
        """Return the total walked length, metres."""
        return sum(s.length for s in self.segments)

    @property
    def turns(self) -> tuple[float, ...]:
        """Return the signed heading change at each segment junction, radians."""
        return tuple(_wrap(b.heading - a.heading)
                     for a, b in zip(self.segments, self.segments[1:]))

    def waypoints(self) -> list[Pose2D]:
        """Return the start of every segment and the end of the last one."""
        return [s.start for s in self.segments] + [self.segments[-1].end]

    def segment_of(self, x: float, y: float) -> int:
        """Return the index of the segment nearest a map point."""
        return int(np.argmin([_distance_to_segment(s, x, y) for s in self.segments]))

    def is_last(self, index: int) -> bool:
        """Return whether ``index`` is the last segment."""
        return index == len(self.segments) - 1


@dataclass(frozen=True)
class RouteConfig:
    """How the planner searches; lengths in metres, angles in radians."""

    #: Spacing of the body-position lattice.
    lattice_spacing: float = 0.10
    #: Headings as lattice vectors (forward, left) relative to the start heading.
    directions: tuple[tuple[int, int], ...] = ((1, 0), (3, 1), (2, 1), (1, 1), (1, 2), (0, 1),
                                               (3, -1), (2, -1), (1, -1), (1, -2), (0, -1))
    #: Longest distance between two footholds along a foot track that a step may bridge.
    max_gap: float = 0.30
    #: Cost of one turn, in metres of walking.
    turn_cost: float = 0.4
    #: Cost of each radian turned, in metres of walking.
    turn_angle_cost: float = 0.3
    #: Extra cost per metre for a track window without any foothold (scaled by the share
    #: of samples that are not footholds): prefers open ground.
    clutter_cost: float = 1.0
    #: How many candidate routes the walking-model check may reject before giving up.
    max_candidates: int = 60
    #: Wall-clock budget of the whole planning, seconds.
    time_limit: float = 5.0
    #: Most greedy steps per metre of segment (a guard; a step advances a few centimetres).
    steps_per_metre: int = 200
    #: Search budget handed to the turn planner (``budget`` of ``plan_turn``): a turn the
    #: planner does not find within it counts as impossible here, which keeps a hopeless
    #: turn from eating the planning time (the walk itself plans turns with the default).
    turn_budget: int = 300

    def __post_init__(self) -> None:
        """Reject values that cannot plan anything."""
        for name in ('lattice_spacing', 'max_gap', 'time_limit'):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f'route.{name}: expected a number > 0, got {value!r}')
        for name in ('turn_cost', 'turn_angle_cost', 'clutter_cost'):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ValueError(f'route.{name}: expected a number >= 0, got {value!r}')
        if not self.directions or any(len(d) != 2 or d == (0, 0) or d[0] < 0
                                      for d in self.directions):
            raise ValueError('route.directions: expected non-zero (forward >= 0, left) pairs, '
                             f'got {self.directions!r}')
        if (1, 0) not in self.directions:
            raise ValueError('route.directions: must contain (1, 0), the start heading')
        if int(self.max_candidates) != self.max_candidates or self.max_candidates < 1:
            raise ValueError(f'route.max_candidates: expected an integer >= 1, '
                             f'got {self.max_candidates!r}')


# -- helpers -----------------------------------------------------------------------------------
def _wrap(angle: float) -> float:
    """Return ``angle`` wrapped to (-pi, pi]."""
    return math.atan2(math.sin(angle), math.cos(angle))


def _distance_to_segment(segment: Segment, x: float, y: float) -> float:
    """Return the distance of a map point from a segment's body line."""
    c, s = math.cos(segment.heading), math.sin(segment.heading)
    dx, dy = x - segment.start.x, y - segment.start.y
    along = min(max(dx * c + dy * s, 0.0), segment.length)
    return math.hypot(dx - along * c, dy - along * s)


def greedy_walk(model: WalkingModel, state: WalkState | None = None, *,
                max_steps: int = 10_000) -> tuple[WalkState, bool]:
    """Walk the model greedily (largest advance, then foot progress); return (stance, reached)."""
    state = state or model.initial_state()
    for _ in range(max_steps):
        if model.is_goal(state):
            return state, True
        moving = [t for t in model.evaluate_all(state) if t.moved]
        if not moving:
            return state, False
        state = max(moving, key=lambda t: (t.advance, t.foot_progress, -t.action)).next_state
    return state, model.is_goal(state)


def segment_model(terrain: Terrain, geometry: Geometry, route: Route, index: int, *,
                  footholds: FootholdMap | None = None, model_class: type = WalkingModel,
                  **options) -> WalkingModel:
    """Return the walking model of segment ``index``: its start, its stop or the goal line."""
    segment = route.segments[index]
    last = route.is_last(index) and route.goal_x is not None
    return model_class(terrain, geometry, start=segment.start,
                       goal_x=route.goal_x if route.goal_x is not None else None,
                       stop_distance=None if last else segment.length,
                       footholds=footholds, continuation=_continuation(route, index),
                       **options)


def _continuation(route: Route, index: int) -> Pose2D | None:
    """Return where the route goes on after segment ``index``: its end, the next heading."""
    if route.is_last(index):
        return None
    end = route.segments[index].end
    return Pose2D(end.x, end.y, route.segments[index + 1].heading)


def next_segment_model(terrain: Terrain, geometry: Geometry, route: Route, index: int,
                       body: Pose2D, *, footholds: FootholdMap | None = None,
                       model_class: type = WalkingModel, **options) -> WalkingModel:
    """Return segment ``index``'s model started where the body really is (after a turn).

    The start is the body's position with the segment's heading; the stop is the planned
    segment end projected on that heading (the last segment ends at the goal line), so a
    body a few millimetres off its planned place still ends where the route says.
    """
    segment = route.segments[index]
    start = Pose2D(body.x, body.y, segment.heading)
    last = route.is_last(index) and route.goal_x is not None
    stop = None
    if not last:
        end = segment.end
        along = ((end.x - body.x) * math.cos(segment.heading)
                 + (end.y - body.y) * math.sin(segment.heading))
        stop = max(0.0, round(along / terrain.resolution) * terrain.resolution)
    return model_class(terrain, geometry, start=start, goal_x=route.goal_x, stop_distance=stop,
                       footholds=footholds, continuation=_continuation(route, index),
                       **options)


#: Keys of a step outcome's extras that describe the walking model of the current segment
#: (``segment_next_yaw``: the heading after the segment's end, '' on the last segment).
SEGMENT_KEYS = ('segment', 'segment_x', 'segment_y', 'segment_yaw', 'segment_stop',
                'segment_next_yaw')

#: A segment named by step-outcome extras: (index, start pose, stop distance, next heading).
SegmentInfo = tuple[int, Pose2D, 'float | None', 'float | None']


def segment_extras(index: int, model: WalkingModel) -> dict[str, str]:
    """Return the extras that let another node rebuild ``model`` (segment_from_extras)."""
    stop = '' if model.stop_distance is None else repr(float(model.stop_distance))
    following = '' if model.continuation is None else repr(float(model.continuation.yaw))
    return {'segment': str(index), 'segment_x': repr(float(model.start.x)),
            'segment_y': repr(float(model.start.y)),
            'segment_yaw': repr(float(model.start.yaw)), 'segment_stop': stop,
            'segment_next_yaw': following}


def segment_from_extras(extras: dict) -> SegmentInfo | None:
    """Return the segment step-outcome extras name, or None when they name none."""
    try:
        index = int(extras['segment'])
        start = Pose2D(float(extras['segment_x']), float(extras['segment_y']),
                       float(extras['segment_yaw']))
        stop = float(extras['segment_stop']) if extras['segment_stop'] else None
        following = (float(extras['segment_next_yaw']) if extras.get('segment_next_yaw')
                     else None)
    except (KeyError, ValueError):
        return None
    numbers = [start.x, start.y, start.yaw] + ([] if following is None else [following])
    if not all(math.isfinite(v) for v in numbers) or index < 0 or (
            stop is not None and not (math.isfinite(stop) and stop >= 0)):
        return None
    return index, start, stop, following


class SegmentModels:
    """The walking model of each route segment a node is told of, built once per segment."""

    def __init__(self, base: WalkingModel) -> None:
        """Derive segment models from ``base`` (its terrain, geometry, goal and tables' key)."""
        self.base = base
        self._models: dict[tuple, WalkingModel] = {}

    def model(self, segment: SegmentInfo | None) -> WalkingModel:
        """Return the model of a segment from :func:`segment_from_extras` (None: the base)."""
        if segment is None:
            return self.base
        _, start, stop, following = segment
        key = (start, stop, following)
        if key not in self._models:
            if len(self._models) > 64:
                self._models.clear()
            base = self.base
            continuation = None
            if stop is not None and following is not None:
                continuation = Pose2D(start.x + math.cos(start.yaw) * stop,
                                      start.y + math.sin(start.yaw) * stop, following)
            # The base's class, so that a formulation's state key carries over.
            self._models[key] = type(base)(
                base.terrain, base.geometry, reward_exponent=base.reward_exponent,
                discretisation=base.discretisation, start=start, goal_x=base.goal_x,
                stop_distance=stop, footholds=base.footholds, continuation=continuation)
        return self._models[key]


# -- the corridor lattice --------------------------------------------------------------------
class _Lattice:
    """Body-position lattice, per-heading track windows and the search graph."""

    def __init__(self, terrain: Terrain, geometry: Geometry, start: Pose2D, goal_x: float,
                 footholds: FootholdMap, config: RouteConfig) -> None:
        self.terrain, self.geometry, self.start = terrain, geometry, start
        self.goal_x, self.config = goal_x, config
        d = config.lattice_spacing
        res = terrain.resolution
        self.headings = [start.yaw + math.atan2(b, a) for a, b in config.directions]
        self.step_lengths = [math.hypot(a, b) * d for a, b in config.directions]
        c0, s0 = math.cos(start.yaw), math.sin(start.yaw)
        # Lattice extent: the grid's corners in the lattice frame.
        corners = []
        width, height = terrain.size_m
        co, so = math.cos(terrain.origin.yaw), math.sin(terrain.origin.yaw)
        for gx, gy in ((0, 0), (width, 0), (0, height), (width, height)):
            x = terrain.origin.x + co * gx - so * gy - start.x
            y = terrain.origin.y + so * gx + co * gy - start.y
            corners.append((c0 * x + s0 * y, -s0 * x + c0 * y))
        along = [p[0] for p in corners]
        across = [p[1] for p in corners]
        self.i_range = (math.floor(min(along) / d), math.ceil(max(along) / d))
        self.j_range = (math.floor(min(across) / d), math.ceil(max(across) / d))
        ni = self.i_range[1] - self.i_range[0] + 1
        nj = self.j_range[1] - self.j_range[0] + 1
        self.shape = (len(self.headings), ni, nj)
        i, j = np.meshgrid(np.arange(self.i_range[0], self.i_range[1] + 1),
                           np.arange(self.j_range[0], self.j_range[1] + 1), indexing='ij')
        self.i, self.j = i, j
        self.x = start.x + (c0 * i - s0 * j) * d
        self.y = start.y + (s0 * i + c0 * j) * d
        # How far the feet reach ahead of and behind the body along the track.
        reach = max(max(abs(b), abs(f)) for b, f in
                    (geometry.workspace(leg) for leg in range(NUM_LEGS)))
        self.reach_cells = int(math.ceil(reach / res))
        self.max_run = max(0, int(math.floor(config.max_gap / res + 1e-9)) - 1)
        self.lateral_cells = int(math.floor(geometry.lateral_reach / res + 1e-9))
        # Each leg's workspace along the track in samples, right legs then left legs.
        sides: dict[bool, list[tuple[int, int]]] = {False: [], True: []}
        for leg in range(NUM_LEGS):
            back, front = geometry.workspace(leg)
            sides[geometry.side(leg) > 0].append((int(math.ceil(back / res - 1e-9)),
                                                  int(math.floor(front / res + 1e-9))))
        self.workspace_cells = sides
        self.track_cells = geometry.foot_y / res
        self.footholds = footholds
        self.removed_steps: set[tuple[int, int, int]] = set()
        self.removed_turns: set[tuple[int, int, int, int]] = set()
        self._windows = [self._heading_windows(h) for h in range(len(self.headings))]

    def _heading_windows(self, h: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return (step_ok, stance_ok, clutter) over the lattice for heading ``h``."""
        res = self.terrain.resolution
        yaw = self.headings[h]
        e = np.array([math.cos(yaw), math.sin(yaw)])
        n = np.array([-e[1], e[0]])
        rel_x, rel_y = self.x - self.start.x, self.y - self.start.y
        s_node = (rel_x * e[0] + rel_y * e[1]) / res
        u_node = (rel_x * n[0] + rel_y * n[1]) / res
        step_cells = self.step_lengths[h] / res
        pad = self.reach_cells + int(math.ceil(step_cells)) + 2
        s_lo = int(math.floor(s_node.min())) - pad
        s_hi = int(math.ceil(s_node.max())) + pad
        u_pad = int(math.ceil(self.track_cells)) + self.lateral_cells + 2
        u_lo = int(math.floor(u_node.min())) - u_pad
        u_hi = int(math.ceil(u_node.max())) + u_pad
        s = np.arange(s_lo, s_hi + 1) * res
        u = np.arange(u_lo, u_hi + 1) * res
        px = self.start.x + e[0] * s[None, :] + n[0] * u[:, None]
        py = self.start.y + e[1] * s[None, :] + n[1] * u[:, None]
        valid = self._cell_ok(px, py)
        if self.lateral_cells:
            # A foot may land up to lateral_reach beside its nominal line.
            valid = ndimage.maximum_filter1d(valid.astype(np.uint8), 2 * self.lateral_cells + 1,
                                             axis=0).astype(bool)
        columns = np.arange(valid.shape[1])
        last_valid = np.maximum.accumulate(np.where(valid, columns[None, :], -10 ** 6), axis=1)
        run = columns[None, :] - last_valid  # non-footholds ending at each sample
        window = 2 * self.reach_cells + int(math.ceil(step_cells)) + 1
        offsets = np.arange(window)
        s0 = np.rint(s_node).astype(int) - self.reach_cells - s_lo
        cols = s0[..., None] + offsets  # (ni, nj, window)
        worst = np.zeros(s_node.shape, dtype=int)
        stance = np.ones(s_node.shape, dtype=bool)
        empty = np.zeros(s_node.shape)
        centre = np.rint(s_node).astype(int) - s_lo
        for side in (-1.0, 1.0):
            rows = np.rint(u_node + side * self.track_cells).astype(int) - u_lo
            runs = run[rows[..., None], cols]
            # A run that began before the window counts only from the window's start.
            runs = np.minimum(runs, offsets + 1)
            worst = np.maximum(worst, runs.max(axis=-1))
            empty += (runs > 0).mean(axis=-1) / 2
            # A stance here: every leg of this side has a foothold in its workspace (the
            # interval [back, front] is not one run of non-footholds).
            for back, front in self.workspace_cells[side > 0]:
                stance &= run[rows, centre + front] < front - back + 1
        return worst <= self.max_run, stance, empty

    def _cell_ok(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Return the foothold test of the cell under each point (centre-of-cell answer).

        The corridor is a pre-filter; the walking-model check that follows uses the exact
        test at each foot, so the cheaper per-cell answer (computed once per map) does here.
        """
        terrain = self.terrain
        gc, gr = terrain.world_to_grid(x, y)
        col, row = np.floor(gc).astype(int), np.floor(gr).astype(int)
        inside = (row >= 0) & (row < terrain.rows) & (col >= 0) & (col < terrain.cols)
        result = np.zeros(np.shape(x), dtype=bool)
        result[inside] = self.footholds.ok[row[inside], col[inside]]
        return result

    # -- the graph ------------------------------------------------------------------------
    def node(self, h: int, i: int, j: int) -> int:
        """Return the graph index of the lattice position (i, j) at heading h."""
        _, ni, nj = self.shape
        return (h * ni + (i - self.i_range[0])) * nj + (j - self.j_range[0])

    def unpack(self, index: int) -> tuple[int, int, int]:
        """Return (h, i, j) of a graph index."""
        _, ni, nj = self.shape
        h, rest = divmod(int(index), ni * nj)
        a, b = divmod(rest, nj)
        return h, a + self.i_range[0], b + self.j_range[0]

    def search(self) -> tuple[list[tuple[int, int, int]] | None, float]:
        """Return the cheapest (h, i, j) path from the start to the goal line, and its cost."""
        config = self.config
        hs, ni, nj = self.shape
        count = hs * ni * nj
        sources, targets, costs = [], [], []
        flat_index = np.arange(ni * nj).reshape(ni, nj)
        for h, (a, b) in enumerate(config.directions):
            step_ok, _, clutter = self._windows[h]
            ok = step_ok.copy()
            # The step must land on the lattice.
            ok[max(0, ni - a):, :] = False
            if b > 0:
                ok[:, nj - b:] = False
            elif b < 0:
                ok[:, :-b] = False
            for (rh, ri, rj) in self.removed_steps:
                if rh == h:
                    ok[ri - self.i_range[0], rj - self.j_range[0]] = False
            src = flat_index[ok]
            ia, ja = np.nonzero(ok)
            dst = (ia + a) * nj + (ja + b)
            sources.append(h * ni * nj + src)
            targets.append(h * ni * nj + dst)
            costs.append(self.step_lengths[h] * (1.0 + config.clutter_cost * clutter[ok]))
        for h in range(hs):
            for g in range(hs):
                if g == h:
                    continue
                # The feet stand on footholds at every heading the body sweeps through: the
                # straight-walk stance of each lattice heading between the two must exist.
                both = self._windows[h][1] & self._windows[g][1]
                for k in self._between(h, g):
                    both = both & self._windows[k][1]
                for (rh, rg, ri, rj) in self.removed_turns:
                    if (rh, rg) == (h, g):
                        both[ri - self.i_range[0], rj - self.j_range[0]] = False
                angle = abs(_wrap(self.headings[g] - self.headings[h]))
                src = flat_index[both]
                sources.append(h * ni * nj + src)
                targets.append(g * ni * nj + src)
                costs.append(np.full(src.shape, config.turn_cost
                                     + config.turn_angle_cost * angle))
        # The goal: one sink reached from every node on or past the goal line.
        sink = count
        at_goal = flat_index[self.x >= self.goal_x - 1e-9]
        for h in range(hs):
            if math.cos(self.headings[h]) > 1e-9:
                sources.append(h * ni * nj + at_goal)
                targets.append(np.full(at_goal.shape, sink))
                costs.append(np.full(at_goal.shape, 1e-9))
        src = np.concatenate(sources)
        dst = np.concatenate(targets)
        weight = np.concatenate(costs)
        graph = coo_matrix((weight, (src, dst)), shape=(count + 1, count + 1)).tocsr()
        start = self.node(0, 0, 0)
        dist, pred = dijkstra(graph, directed=True, indices=start, return_predecessors=True)
        self.reached = np.isfinite(dist[:count]).reshape(hs, ni, nj).any(axis=0)
        if not np.isfinite(dist[sink]):
            return None, math.inf
        path = []
        k = pred[sink]
        while k >= 0:
            path.append(self.unpack(k))
            k = pred[k]
        return path[::-1], float(dist[sink])

    def _between(self, h: int, g: int) -> list[int]:
        """Return the lattice headings strictly between h and g, the short way round."""
        turn = _wrap(self.headings[g] - self.headings[h])
        inside = []
        for k, heading in enumerate(self.headings):
            part = _wrap(heading - self.headings[h])
            if k not in (h, g) and (0 < part < turn or turn < part < 0):
                inside.append(k)
        return inside

    def farthest_reached(self) -> float:
        """Return the largest body x the last search reached."""
        return float(self.x[self.reached].max()) if self.reached.any() else self.start.x

    def pose(self, h: int, i: int, j: int) -> Pose2D:
        """Return the body pose of a lattice state."""
        a, b = i - self.i_range[0], j - self.j_range[0]
        return Pose2D(float(self.x[a, b]), float(self.y[a, b]), self.headings[h])


# -- the planner -------------------------------------------------------------------------------
def _legs_of_path(path: list[tuple[int, int, int]]) -> list[list[tuple[int, int, int]]]:
    """Split a lattice path into runs of one heading (a turn between runs)."""
    runs: list[list[tuple[int, int, int]]] = []
    for state in path:
        if runs and runs[-1][-1][0] == state[0]:
            runs[-1].append(state)
        elif runs and runs[-1][-1][1:] == state[1:] and len(runs[-1]) == 1:
            runs[-1] = [state]  # two turns in a row at one node: keep the last heading
        else:
            runs.append([state])
    return runs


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
        from .turning import plan_turn as turn_planner  # noqa: N813 (the interface's name)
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


def _check(terrain: Terrain, geometry: Geometry, start: Pose2D, goal_x: float,
           footholds: FootholdMap, lattice: _Lattice, path: list[tuple[int, int, int]],
           turn_planner: TurnPlanner) -> tuple[Route | None, str]:
    """Walk a lattice path with the walking model; return the route, or None and why not.

    A failure removes the lattice step or turn concerned from the lattice's graph.
    """
    runs = _legs_of_path(path)
    segments: list[Segment] = []
    pose = start
    model = WalkingModel(terrain, geometry, start=start, footholds=footholds)
    state = model.initial_state()
    for index, run in enumerate(runs):
        h, i, j = run[0]
        heading = lattice.headings[h]
        if abs(_wrap(heading - pose.yaw)) > 1e-9:
            body = Pose2D(pose.x, pose.y, pose.yaw)
            try:
                turn_planner(terrain, geometry, body, model.feet_points(state), heading,
                             footholds=footholds, budget=lattice.config.turn_budget)
            except ValueError as error:
                previous = runs[index - 1][-1][0] if index else 0
                lattice.removed_turns.add((previous, h, i, j))
                return None, (f'turn at ({pose.x:.2f}, {pose.y:.2f}) to '
                              f'{math.degrees(heading):.0f} deg: {error}')
        last = index == len(runs) - 1
        end = lattice.pose(*run[-1])
        c, s = math.cos(heading), math.sin(heading)
        if last:
            length = (goal_x - pose.x) / c
        else:
            length = (end.x - pose.x) * c + (end.y - pose.y) * s
        length = max(0.0, round(length / terrain.resolution) * terrain.resolution)
        segment = Segment(Pose2D(pose.x, pose.y, heading), length)
        model = WalkingModel(terrain, geometry, start=segment.start, goal_x=goal_x,
                             stop_distance=None if last else length, footholds=footholds)
        try:
            state = model.initial_state()
        except TerrainError as error:
            lattice.removed_turns.add((runs[index - 1][-1][0] if index else 0, h, i, j))
            return None, f'segment {index}: {error}'
        max_steps = int(lattice.config.steps_per_metre * (length + 1.0))
        state, reached = greedy_walk(model, state, max_steps=max_steps)
        walked = model.body_distance(state)
        step = lattice.step_lengths[h]
        if not reached and not last and walked > 0 and length - walked < step / 2:
            # Stuck just short of a turn point: end the segment where the walk stands (the
            # next segment and its turn start from there).
            segment = Segment(segment.start, walked)
            reached = True
        if not reached:
            # Remove the lattice steps around where the walk stuck (steps leave run[0..-2]).
            if len(run) < 2:
                lattice.removed_turns.add((runs[index - 1][-1][0] if index else 0, h, i, j))
            k = min(int(walked // step), len(run) - 2)
            for m in {max(k, 0), min(k + 1, len(run) - 2)}:
                if m >= 0:
                    lattice.removed_steps.add(run[m])
            return None, (f'segment {index} (heading {math.degrees(heading):.0f} deg) deadlocks '
                          f'after {walked:.2f} of {length:.2f} m')
        segments.append(segment)
        end_pose = model.body_pose(state)
        pose = Pose2D(end_pose.x, end_pose.y, heading)
    return Route(tuple(segments), goal_x=goal_x), ''
