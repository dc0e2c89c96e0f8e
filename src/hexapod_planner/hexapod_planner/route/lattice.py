"""The corridor search: a lattice of body positions and headings, searched with Dijkstra."""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from hexapod_msgs_py.legs import NUM_LEGS
from hexapod_terrain.grid import Pose2D, Terrain
from .segment import _wrap
from ..footholds import FootholdMap
from ..geometry import Geometry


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
        self.footholds = footholds
        self.removed_steps: set[tuple[int, int, int]] = set()
        self.removed_turns: set[tuple[int, int, int, int]] = set()
        # The foothold map with a border of non-footholds: a point off the grid lands on it.
        self._padded_ok = np.pad(footholds.ok, 1, constant_values=False)
        self._windows = [self._heading_windows(h) for h in range(len(self.headings))]

    def _heading_windows(self, h: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return (step_ok, stance_ok, clutter) over the lattice for heading ``h``.

        Each node's two tracks are sampled at their exact positions (every resolution step
        along the heading, from the reach behind the node to the reach ahead of the next
        node, and every resolution step up to ``lateral_reach`` to either side).  Rounding
        the nodes to a common resampled grid instead shifts a diagonal track by up to half a
        cell, which hid a 0.34 m gap (``dense_minefield:seed=463``).
        """
        res = self.terrain.resolution
        yaw = self.headings[h]
        e = (math.cos(yaw), math.sin(yaw))
        n = (-e[1], e[0])
        window = 2 * self.reach_cells + int(math.ceil(self.step_lengths[h] / res)) + 1
        samples = np.arange(window)
        along = (samples - self.reach_cells) * res
        lateral = np.arange(-self.lateral_cells, self.lateral_cells + 1) * res
        worst = np.zeros(self.x.shape, dtype=int)
        stance = np.ones(self.x.shape, dtype=bool)
        empty = np.zeros(self.x.shape)
        node_col, node_row = (a.astype(np.float32)[..., None, None]
                              for a in self.terrain.world_to_grid(self.x, self.y))
        for side in (-1.0, 1.0):
            u = side * self.geometry.foot_y + lateral
            # The sample offsets from a node, in grid cells (world_to_grid is affine).
            origin_col, origin_row = self.terrain.world_to_grid(0.0, 0.0)
            off_col, off_row = self.terrain.world_to_grid(e[0] * along[:, None] + n[0] * u,
                                                          e[1] * along[:, None] + n[1] * u)
            # A foot may land up to lateral_reach beside its nominal line.
            valid = self._cells_ok(node_col + (off_col - origin_col).astype(np.float32),
                                   node_row + (off_row - origin_row).astype(np.float32)).any(
                                       axis=-1)
            # Non-footholds ending at each sample; a run that began before the window counts
            # only from the window's start (consecutive windows overlap by the whole reach).
            last_valid = np.maximum.accumulate(np.where(valid, samples, -1), axis=-1)
            runs = samples - last_valid
            worst = np.maximum(worst, runs.max(axis=-1))
            empty += (~valid).mean(axis=-1) / 2
            # A stance here: every leg of this side has a foothold in its workspace.
            for back, front in self.workspace_cells[side > 0]:
                stance &= valid[..., self.reach_cells + back:self.reach_cells + front + 1].any(
                    axis=-1)
        return worst <= self.max_run, stance, empty

    def _cells_ok(self, col: np.ndarray, row: np.ndarray) -> np.ndarray:
        """Return the foothold test of the cell under each point (continuous grid coordinates).

        The answer is the cell's (computed once per map), not the exact test at the point:
        the corridor is a pre-filter, and the walking-model check that follows tests each
        foot exactly.  A point off the grid is no foothold.
        """
        ok = self._padded_ok
        # Truncating col + 1 is floor(col) + 1 wherever it is >= 0; below, the clip puts the
        # point on the border either way.  (In place, and one flat look-up: these arrays are
        # the route planner's largest.)
        c = (col + 1).astype(np.int32)
        np.clip(c, 0, ok.shape[1] - 1, out=c)
        r = (row + 1).astype(np.int32)
        np.clip(r, 0, ok.shape[0] - 1, out=r)
        r *= ok.shape[1]
        r += c
        return ok.ravel().take(r)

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
        # Imported here: a node or tool that never plans a route does not pay for scipy.
        from scipy.sparse import coo_matrix
        from scipy.sparse.csgraph import dijkstra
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
