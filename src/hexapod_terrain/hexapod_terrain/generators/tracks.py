"""The foot tracks of a canvas being drawn, measured again only where a feature changed the map.

A generator that keeps the tracks passable asks after every feature it adds whether both
tracks still have footholds close enough together (:func:`..footholds.track_reports`).  A
foothold decision at a point reads the map only near the point: the cell grid's pre-filter
and the roughness window (a few cells), the metric test's exact window
(:class:`..clearance.Clearance`, ``window`` cells) and the mine discs within its horizon,
each of which reads the cells its disc touches.  So :class:`FootTracks` remembers every
sample's decision for the map it last kept and, for the next one, decides again only the
samples within :meth:`FootTracks.influence` columns of a changed cell or mine, on a strip of
the map that reaches that far again beyond them (so that nothing the decisions read is
missing from the strip, and the strip's own edges stay out of their reach).

The decisions are the whole-map ones: the pre-filter and roughness windows are the same
numbers on the strip; the exact window and the mine discs are the same geometry; only the
distance transform, which the metric test uses as a lower bound to skip the exact window,
can be larger on the strip, and only where the nearest forbidden cell lies beyond the strip,
far beyond the reach at which a foothold is decided (there both the strip's and the whole
map's bound clear the point).  ``test_generators.py`` checks the terrains against hashes of
the whole-map check's and the strip's decisions against the whole map's.
"""

from __future__ import annotations

import math

import numpy as np

from ..clearance import Clearance, window_cells
from ..footholds import (FOOT_RADIUS, foothold_points, grid_mask, pad_cells, SAFETY_MARGIN,
                         SAFETY_MARGIN_CELLS, track_report, track_samples, TrackReport)
from ..grid import Pose2D, Terrain

_State = tuple[np.ndarray, np.ndarray, tuple, list[np.ndarray]]


class FootTracks:
    """The straight walk's foot tracks over one terrain, decided again only where it changed."""

    def __init__(self, terrain: Terrain) -> None:
        """Sample the tracks of ``terrain`` (sampled again if its grid, start or goal change)."""
        self.terrain = terrain
        self._sample()

    def _layout(self) -> tuple:
        """Return what the samples depend on: the grid's size and place, the start, the goal."""
        t = self.terrain
        return t.classes.shape, t.resolution, t.origin, t.start, t.goal_x

    def _sample(self) -> None:
        """Sample the tracks and forget every decision."""
        terrain = self.terrain
        self.layout = self._layout()
        self.s, self.tracks = track_samples(terrain)
        res = terrain.resolution
        # The columns each sample's points (all lateral offsets) fall in.
        self._cols = [(np.floor(np.min(xs, axis=0) / res), np.floor(np.max(xs, axis=0) / res))
                      for _, xs, _ in self.tracks]
        self._known: _State | None = None
        self._pending: _State | None = None
        self._pending_reports: list[TrackReport] = []
        # Columns are counted from x = 0: a canvas's origin.
        self._windowed = terrain.origin == Pose2D(0.0, 0.0, 0.0)

    def reports(self) -> list[TrackReport]:
        """Return the reports of both tracks for the terrain as it is now."""
        terrain = self.terrain
        if self._layout() != self.layout:
            self._sample()
        pending = self._pending
        # A feature drawn again at the same place (a cluster's mine) gives the same terrain.
        if (pending is not None and pending[2] == terrain.mines
                and np.array_equal(pending[0], terrain.classes)
                and np.array_equal(pending[1], terrain.elevation)):
            return self._pending_reports
        known = self._known
        if known is None or not self._windowed:
            found = self._decide(terrain, [np.arange(self.s.size)] * len(self.tracks), None)
        else:
            found = self._update(known)
        self._pending = (terrain.classes.copy(), terrain.elevation.copy(), terrain.mines, found)
        self._pending_reports = [track_report(offset, self.s, hits)
                                 for (offset, _, _), hits in zip(self.tracks, found)]
        return self._pending_reports

    def keep(self) -> None:
        """Take the terrain of the last report as the one the next report is compared with."""
        self._known = self._pending

    def influence(self, mines: tuple) -> int:
        """Return how many columns from a change a foothold decision can read, with slack."""
        res = self.terrain.resolution
        # Clearance's exact window and horizon for this reach.
        window = window_cells(FOOT_RADIUS + SAFETY_MARGIN, res)
        horizon = window * res
        largest = max((max(m.radius, 0.0) for m in mines), default=0.0)
        grid = pad_cells(res, FOOT_RADIUS) + SAFETY_MARGIN_CELLS
        # A disc within the horizon of a point reads the cells it touches, plus two cells.
        return max(grid, window) + int(math.ceil((horizon + 2 * largest) / res)) + 3

    def _update(self, known: _State) -> list[np.ndarray]:
        """Return the decisions for the terrain now, deciding again what a change can reach."""
        terrain = self.terrain
        classes, elevation, mines, found = known
        changed = (terrain.classes != classes) | (terrain.elevation != elevation)
        cols = np.flatnonzero(changed.any(axis=0))
        moved = set(terrain.mines) ^ set(mines)
        res = terrain.resolution
        low = [float(cols[0])] if cols.size else []
        high = [float(cols[-1])] if cols.size else []
        for mine in moved:
            low.append(math.floor((mine.x - abs(mine.radius)) / res) - 1)
            high.append(math.floor((mine.x + abs(mine.radius)) / res) + 1)
        if not low:
            return found
        margin = self.influence(tuple(terrain.mines) + tuple(mines))
        first, last = min(low) - margin, max(high) + margin
        redo = [np.flatnonzero((top >= first) & (bottom <= last))
                for bottom, top in self._cols]
        return self._decide(terrain, redo, found)

    def _decide(self, terrain: Terrain, redo: list[np.ndarray],
                found: list[np.ndarray] | None) -> list[np.ndarray]:
        """Return ``found`` with the samples ``redo`` (per track) decided on the terrain now."""
        if found is None:
            found = [np.zeros(self.s.shape, dtype=bool) for _ in self.tracks]
            strip = terrain
        else:
            found = [hits.copy() for hits in found]
            if not any(index.size for index in redo):
                return found
            strip = self._strip(terrain, redo)
        grid = grid_mask(strip)
        clearance = Clearance(strip, foot_radius=FOOT_RADIUS, safety_margin=SAFETY_MARGIN)
        # Each point is decided on its own: all of them go to the test at once.
        x = np.concatenate([x[index] for (_, xs, _), index in zip(self.tracks, redo) for x in xs])
        y = np.concatenate([y[index] for (_, _, ys), index in zip(self.tracks, redo) for y in ys])
        allowed = foothold_points(strip, x, y, grid=grid, clearance=clearance)
        at = 0
        for (_, xs, _), index, hits in zip(self.tracks, redo, found):
            per_offset = allowed[at:at + len(xs) * index.size].reshape(len(xs), index.size)
            at += per_offset.size
            hits[index] = per_offset.any(axis=0)
        return found

    def _strip(self, terrain: Terrain, redo: list[np.ndarray]) -> Terrain:
        """Return the columns of ``terrain`` that the decisions of the samples ``redo`` read."""
        res = terrain.resolution
        bottom = min(cols[0][index].min() for cols, index in zip(self._cols, redo) if index.size)
        top = max(cols[1][index].max() for cols, index in zip(self._cols, redo) if index.size)
        margin = self.influence(terrain.mines)
        c0 = int(max(bottom - margin, 0))
        c1 = int(min(top + margin + 1, terrain.cols))
        if c0 == 0 and c1 == terrain.cols:
            return terrain
        x0, x1 = c0 * res, c1 * res
        mines = tuple(m for m in terrain.mines
                      if x0 - abs(m.radius) - res <= m.x <= x1 + abs(m.radius) + res)
        return Terrain(resolution=res, origin=Pose2D(x0, 0.0, 0.0),
                       classes=terrain.classes[:, c0:c1], elevation=terrain.elevation[:, c0:c1],
                       mines=mines, start=terrain.start, goal_x=terrain.goal_x)
