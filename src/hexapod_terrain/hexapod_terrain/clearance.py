"""Metric clearance: how far, in metres, a foot pad's edge stays from every forbidden geometry.

The demining promise is metric: a foot centred at a point ``p`` with a pad of radius ``r`` is
allowed only if the *gap*, the distance from the pad's edge to the nearest forbidden
geometry, is at least the safety margin ``m`` in metres, whatever the heading of the walk or
the resolution of the map.  The forbidden geometry is

* every cell that is not SAFE, as its closed square (the map knows no more than the cell);
* every known mine, as its closed disc (the terrain's ``mines``, from a generator, a file or
  the mine markers), whether or not its cells are marked;
* everything outside the grid (unknown ground).

:class:`Clearance` computes the gap for many points at once.  It uses a Euclidean distance
transform of the forbidden mask (:func:`.distance.distance_transform`, to the bit
``scipy.ndimage.distance_transform_edt``) as a fast, proven lower bound, and measures the
exact point-to-square distances only where that bound cannot decide; see
:meth:`Clearance.square_distance` for the conversion from the transform's centre-to-centre
distances to a point-to-square distance, and its proof.
"""

from __future__ import annotations

import math

import numpy as np

from .distance import distance_transform
from .grid import CellClass, Terrain

#: Half the diagonal of a unit cell: every point of a cell's square lies within this
#: distance (in cells) of the cell's centre.
HALF_DIAGONAL = math.sqrt(0.5)


def window_cells(reach: float, resolution: float) -> int:
    """Return the half-size, in cells, of the window :class:`Clearance` measures exactly.

    Any forbidden square outside it is more than ``window`` cells (> ``reach``) away from a
    point of the window's centre cell; ``window * resolution`` is the horizon beyond which
    distances may be reported as that lower bound.
    """
    return int(math.ceil(reach / resolution)) + 1


class Clearance:
    """Gaps from a foot pad's edge to the forbidden cells, known mine discs and grid edge."""

    def __init__(self, terrain: Terrain, *, foot_radius: float, safety_margin: float,
                 placement_tolerance: float = 0.0, edge: bool = True) -> None:
        """Precompute the distance transform of the forbidden mask and the mine arrays.

        ``placement_tolerance`` (metres) is how far a foot may land from the point it was
        placed at: :meth:`points_ok` (the planning test) asks for ``safety_margin +
        placement_tolerance``, so that a foot landing anywhere within the tolerance of its
        target still keeps ``safety_margin``, which :meth:`landed_ok` (the test of a measured
        foot) asks for.  ``edge=False`` leaves the outside of the grid out of the forbidden
        geometry (for measures of the map itself, never for the foothold test of a walk).
        """
        for name, value in (('foot_radius', foot_radius), ('safety_margin', safety_margin),
                            ('placement_tolerance', placement_tolerance)):
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ValueError(f'{name}: expected a finite number >= 0, got {value!r}')
        self.terrain = terrain
        self.foot_radius = float(foot_radius)
        self.safety_margin = float(safety_margin)
        self.placement_tolerance = float(placement_tolerance)
        #: The gap a planned foothold must keep: the margin plus the placement tolerance, m.
        self.planning_margin = self.safety_margin + self.placement_tolerance
        #: Distance from a foot centre that the nearest forbidden geometry must keep, metres.
        self.reach = self.foot_radius + self.planning_margin
        self.edge = bool(edge)
        # scipy is imported here, not with the module, and only when needed (about 1.2 CPU-s
        # a process for scipy.spatial; .distance avoids scipy.ndimage's 0.75 where numpy is
        # cheaper): a tool that only parses its arguments (``--help``), never measures a gap
        # or walks a map with no mine outside its forbidden cells does not pay for them.
        self.forbidden = terrain.classes != CellClass.SAFE
        if self.forbidden.any():
            # Distance in cells from every cell centre to the nearest forbidden cell centre
            # (0 on a forbidden cell).
            self.edt = distance_transform(self.forbidden)
        else:
            self.edt = np.full(self.forbidden.shape, np.inf)
        # Half-size of the window searched exactly: any forbidden square outside it is more
        # than ``window`` cells (> reach) away from a point of the window's centre cell.
        self.window = window_cells(self.reach, terrain.resolution)
        #: Distances at or beyond this (metres, > reach) may be reported as this lower bound.
        self.horizon = self.window * terrain.resolution
        self._padded = np.pad(self.forbidden, self.window, mode='constant',
                              constant_values=False)
        # Window offsets whose square can come closer than the horizon to some point of the
        # centre cell (the others never matter).
        dr, dc = np.mgrid[-self.window:self.window + 1, -self.window:self.window + 1]
        near = np.hypot(np.maximum(np.abs(dr) - 1, 0), np.maximum(np.abs(dc) - 1, 0))
        keep = near < self.window
        self._dr, self._dc = dr[keep], dc[keep]
        mines = terrain.mines
        self._mx = np.array([m.x for m in mines], dtype=float)
        self._my = np.array([m.y for m in mines], dtype=float)
        self._mr = np.array([max(m.radius, 0.0) for m in mines], dtype=float)
        # A disc whose every touched cell is forbidden lies inside those squares, so it is
        # never nearer than they are: only the other discs need measuring as discs.
        open_discs = [i for i in range(len(mines)) if not self._covered(i)]
        self._open = np.array(open_discs, dtype=int)
        self._mine_tree = self._kd_tree = None
        if open_discs:
            from scipy.spatial import cKDTree

            self._kd_tree = cKDTree
            self._mine_tree = cKDTree(np.column_stack([self._mx[self._open],
                                                       self._my[self._open]]))

    def _covered(self, index: int) -> bool:
        """Return whether every cell mine ``index``'s closed disc touches is forbidden.

        Also False when the disc reaches past the grid and the grid's edge does not count.
        """
        terrain = self.terrain
        res = terrain.resolution
        gc, gr = terrain.world_to_grid(self._mx[index], self._my[index])
        gc, gr = float(gc), float(gr)
        reach = self._mr[index] / res + 1e-6
        c0, c1 = math.floor(gc - reach) - 1, math.floor(gc + reach) + 2
        r0, r1 = math.floor(gr - reach) - 1, math.floor(gr + reach) + 2
        if c0 < 0 or r0 < 0 or c1 > terrain.cols or r1 > terrain.rows:
            if not self.edge:
                return False
            c0, r0 = max(c0, 0), max(r0, 0)
            c1, r1 = min(c1, terrain.cols), min(r1, terrain.rows)
            if c0 >= c1 or r0 >= r1:
                return True  # wholly outside the grid: the edge is nearer than any of it
        rows, cols = np.mgrid[r0:r1, c0:c1]
        dx = np.maximum(np.maximum(cols - gc, gc - (cols + 1)), 0.0)
        dy = np.maximum(np.maximum(rows - gr, gr - (rows + 1)), 0.0)
        # Slightly more than the touched cells (the slack), so covered is never claimed wrongly.
        touched = np.hypot(dx, dy) <= reach
        return bool(np.all(self.forbidden[rows[touched], cols[touched]]))

    # -- distances ------------------------------------------------------------------------------
    def square_distance(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Return the distance (m) from each point to the nearest forbidden cell's square.

        Exact whenever the true distance is below ``reach`` (foot radius plus margin);
        otherwise possibly a lower bound that is itself at least ``reach``, so the foothold
        decision is always the exact one.  Points outside the grid give 0.

        Proof of the lower bound.  Let ``p`` lie in cell ``c`` (centre ``o_c``), let ``D`` be
        the transform's value at ``c`` (cells from ``o_c`` to the nearest forbidden centre),
        ``h`` = half a cell diagonal, and ``f`` any forbidden cell with centre ``o_f`` and
        square ``S_f``.  Every point ``q`` of ``S_f`` has ``|q - o_f| <= h``, and
        ``|o_c - o_f| >= D`` by the transform's definition, so by the triangle inequality
        ``|p - q| >= |o_c - o_f| - |p - o_c| - |q - o_f| >= D - |p - o_c| - h``.  Hence
        ``dist(p, S_f) >= D - |p - o_c| - h`` for every forbidden ``f``, at most ``2h`` (about
        1.41 cells) below the true distance.  Where this bound reaches ``reach`` the point is
        clear and the bound is returned.  Elsewhere every forbidden cell within ``window``
        cells of ``c`` is measured exactly (the closest point of an axis-aligned square:
        clamp ``p`` into it); a cell ``k > window`` columns (or rows) away from ``c`` lies
        more than ``k - 1 >= window`` cells from ``p``, since ``p`` is inside ``c``, and
        ``window * resolution > reach``, so no cell outside the window can be the one that
        violates.
        """
        terrain = self.terrain
        res = terrain.resolution
        gc, gr = np.broadcast_arrays(*terrain.world_to_grid(x, y))
        shape = gc.shape
        gc, gr = gc.ravel(), gr.ravel()
        result = np.zeros(gc.shape)
        inside = (gc >= 0) & (gc < terrain.cols) & (gr >= 0) & (gr < terrain.rows)
        index = np.flatnonzero(inside)
        col = np.floor(gc[index]).astype(int)
        row = np.floor(gr[index]).astype(int)
        off_centre = np.hypot(gc[index] - (col + 0.5), gr[index] - (row + 0.5))
        lower = self.edt[row, col] - off_centre - HALF_DIAGONAL
        result[index] = lower * res
        # Where the bound cannot decide, measure the squares in the window exactly.
        unsure = lower * res < self.reach
        if unsure.any():
            result[index[unsure]] = self._exact(gc[index[unsure]], gr[index[unsure]],
                                                col[unsure], row[unsure]) * res
        return result.reshape(shape)

    def _exact(self, gc: np.ndarray, gr: np.ndarray, col: np.ndarray,
               row: np.ndarray) -> np.ndarray:
        """Return, in cells, the distance to the nearest forbidden square within the window."""
        w = self.window
        c = col[:, None] + self._dc[None, :]
        r = row[:, None] + self._dr[None, :]
        hit = self._padded[r + w, c + w]
        px, py = gc[:, None], gr[:, None]
        dx = np.maximum(np.maximum(c - px, px - (c + 1)), 0.0)
        dy = np.maximum(np.maximum(r - py, py - (r + 1)), 0.0)
        distance = np.where(hit, np.hypot(dx, dy), np.inf)
        # Anything outside the window is farther than ``w`` cells (see square_distance).
        return np.minimum(distance.min(axis=1), float(w))

    def mine_distance(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Return the distance (m) from each point to the nearest known mine disc that matters.

        Discs whose touched cells are all forbidden are left out (the squares are nearer);
        exact below :attr:`horizon`, otherwise the horizon (a lower bound); 0 inside a disc.
        """
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        best = np.full(x.shape, self.horizon)
        if self._mine_tree is None or x.size == 0:
            return best
        points = self._kd_tree(np.column_stack([x.ravel(), y.ravel()]))
        # A disc can come within the horizon only if its centre is within horizon + radius.
        radii = self._mr[self._open]
        pairs = points.sparse_distance_matrix(self._mine_tree, self.horizon + float(radii.max()),
                                              output_type='ndarray')
        flat = best.ravel()
        if len(pairs):
            edge = np.maximum(pairs['v'] - radii[pairs['j']], 0.0)
            np.minimum.at(flat, pairs['i'], edge)
        return flat.reshape(x.shape)

    def edge_distance(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Return the distance (m) from each point to the outside of the grid (0 outside).

        Infinite when the clearance was built with ``edge=False``.
        """
        terrain = self.terrain
        gc, gr = terrain.world_to_grid(x, y)
        inner = np.minimum(np.minimum(gc, terrain.cols - gc), np.minimum(gr, terrain.rows - gr))
        if not self.edge:
            return np.full(np.shape(inner), np.inf)
        return np.maximum(inner, 0.0) * terrain.resolution

    # -- the foothold test ----------------------------------------------------------------------
    def gap(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Return the gap from a pad centred at each point to the nearest forbidden geometry, m.

        Negative when the pad overlaps it.  Exact when below the planning margin (safety
        margin plus placement tolerance); otherwise possibly a lower bound that is itself at
        least that margin (never more than the true gap).
        """
        nearest = np.minimum(np.minimum(self.square_distance(x, y), self.mine_distance(x, y)),
                             self.edge_distance(x, y))
        return nearest - self.foot_radius

    def points_ok(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Return whether a pad centred at each point keeps the planning margin (a foothold)."""
        return self.gap(x, y) >= self.planning_margin

    def landed_ok(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Return whether a pad measured at each point keeps the safety margin itself."""
        return self.gap(x, y) >= self.safety_margin

    def nearest(self, x: float, y: float) -> str:
        """Describe the forbidden geometry nearest a point, for refusal messages."""
        square = self.square_distance(x, y).item()
        mine = self.mine_distance(x, y).item()
        edge = self.edge_distance(x, y).item()
        if edge < min(square, mine):
            return 'the edge of the map'
        text = 'a forbidden cell'
        if self._mx.size:
            # Every disc, covered by its cells or not, to name the mine the cells belong to.
            discs = np.maximum(np.hypot(self._mx - x, self._my - y) - self._mr, 0.0)
            m = int(np.argmin(discs))
            if discs[m] < self.horizon:
                mine_text = (f'the mine at ({self._mx[m]:.4f}, {self._my[m]:.4f}, '
                             f'r {self._mr[m]:.3f})')
                text = mine_text if min(mine, discs[m]) <= square else f'{text} of {mine_text}'
        return text

    def why_not(self, x: float, y: float) -> str:
        """Return why a pad centred at ``(x, y)`` is no foothold (planning margin), or ''."""
        gap = self.gap(x, y).item()
        if gap >= self.planning_margin:
            return ''
        if self.placement_tolerance:
            limit = (f'below the {self.planning_margin:.4f} m planning margin '
                     f'({self.safety_margin:.3f} m safety margin + '
                     f'{self.placement_tolerance:.4f} m placement tolerance)')
        else:
            limit = f'below the {self.safety_margin:.3f} m safety margin'
        return (f'({x:.4f}, {y:.4f}): the pad edge is {gap:.4f} m from {self.nearest(x, y)}, '
                f'{limit}')

    def why_not_landed(self, x: float, y: float) -> str:
        """Return why a pad measured at ``(x, y)`` is inside the safety margin, or ''."""
        gap = self.gap(x, y).item()
        if gap >= self.safety_margin:
            return ''
        return (f'({x:.4f}, {y:.4f}): the pad edge is {gap:.4f} m from {self.nearest(x, y)}, '
                f'below the {self.safety_margin:.3f} m safety margin')
