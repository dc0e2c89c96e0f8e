"""Morphology on cell masks and elevation grids (numpy only, no scipy)."""

from __future__ import annotations

import numpy as np


def _window_reduce(grid: np.ndarray, cells: int, pad_value: float, reduce) -> np.ndarray:
    """Reduce each cell's ``(2 cells + 1)^2`` square window with ``reduce`` (max or min)."""
    if cells <= 0:
        return grid.copy()
    padded = np.pad(grid, cells, mode='constant', constant_values=pad_value)
    rows, cols = grid.shape
    width = 2 * cells + 1
    # Separable: a square window is a row window followed by a column window (each a
    # reduction over shifted views of the padded grid).
    line = padded[:, :cols].copy()
    for shift in range(1, width):
        reduce(line, padded[:, shift:shift + cols], out=line)
    result = line[:rows].copy()
    for shift in range(1, width):
        reduce(result, line[shift:shift + rows], out=result)
    return result


def dilate(mask: np.ndarray, cells: int) -> np.ndarray:
    """Return ``mask`` grown by ``cells`` in every direction (square structuring element)."""
    grown = _window_reduce(np.asarray(mask, dtype=bool).astype(np.uint8), int(cells), 0,
                           np.maximum)
    return grown.astype(bool)


def window_max(grid: np.ndarray, cells: int) -> np.ndarray:
    """Return the maximum of each cell's square window of half-size ``cells``."""
    return _window_reduce(np.asarray(grid, dtype=float), int(cells), -np.inf, np.maximum)


def window_min(grid: np.ndarray, cells: int) -> np.ndarray:
    """Return the minimum of each cell's square window of half-size ``cells``."""
    return _window_reduce(np.asarray(grid, dtype=float), int(cells), np.inf, np.minimum)
