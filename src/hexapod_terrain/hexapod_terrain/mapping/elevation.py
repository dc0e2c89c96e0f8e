"""An elevation map fused from depth samples: per-cell mean, count and variance."""

from __future__ import annotations

import numpy as np

from ..grid import CELL_EPS, Terrain


class ElevationMap:
    """Sums of the samples falling in each cell (``grid`` gives only the geometry)."""

    def __init__(self, grid: Terrain) -> None:
        """Start with no sample anywhere."""
        self.grid = grid
        shape = grid.classes.shape
        self.count = np.zeros(shape, dtype=np.int32)
        self._sum = np.zeros(shape)
        self._sum_sq = np.zeros(shape)

    def update(self, x: np.ndarray, y: np.ndarray, z: np.ndarray) -> None:
        """Add samples (map points, metres); points outside the grid are ignored."""
        x, y, z = (np.asarray(a, dtype=float).ravel() for a in (x, y, z))
        gc, gr = self.grid.world_to_grid(x, y)
        col = np.floor(gc + CELL_EPS).astype(int)
        row = np.floor(gr + CELL_EPS).astype(int)
        inside = (row >= 0) & (row < self.grid.rows) & (col >= 0) & (col < self.grid.cols)
        row, col, z = row[inside], col[inside], z[inside]
        np.add.at(self.count, (row, col), 1)
        np.add.at(self._sum, (row, col), z)
        np.add.at(self._sum_sq, (row, col), z * z)

    def mean(self) -> np.ndarray:
        """Return the mean elevation of every cell (0 where there is no sample)."""
        with np.errstate(invalid='ignore', divide='ignore'):
            return np.where(self.count > 0, self._sum / np.maximum(self.count, 1), 0.0)

    def variance(self) -> np.ndarray:
        """Return the sample variance of every cell (inf with fewer than two samples)."""
        n = self.count
        mean = self.mean()
        with np.errstate(invalid='ignore', divide='ignore'):
            var = (self._sum_sq - n * mean * mean) / np.maximum(n - 1, 1)
        return np.where(n >= 2, np.maximum(var, 0.0), np.inf)
