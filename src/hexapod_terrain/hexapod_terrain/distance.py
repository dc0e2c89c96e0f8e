"""The exact Euclidean distance transform of a mask, without importing scipy when it is cheap.

:class:`~.clearance.Clearance` needs, for every map a node or tool loads, the distance
transform of the forbidden mask. ``scipy.ndimage.distance_transform_edt`` computes it in
milliseconds, but importing ``scipy.ndimage`` costs about 0.75 CPU-s, in every node and tool
process that measures a gap: more than the transform of a few maps in numpy here.
:func:`distance_transform` gives the same numbers to the bit (a property test compares
them): integer squared distances, then one square root, as scipy computes them from its
feature transform. It works in two separable passes: the nearest zero cell along each column
(running maxima of indices), then, along each row, the minimum over every column of
``dc^2 + g^2``, which costs ``rows * cols^2`` (the shorter axis is the second pass).

It hands over to scipy when scipy is the cheaper choice: when ``scipy.ndimage`` is already
imported, for a map beyond :data:`BRUTE_LIMIT` of that work, and once a process has done
:data:`NUMPY_WORK` of it (about what the import costs: a sweep over many terrains pays the
import once, a node that loads a map or two never does).
"""

from __future__ import annotations

import sys

import numpy as np

#: Largest ``rows * cols * min(rows, cols)`` done here; beyond it scipy is faster.
BRUTE_LIMIT = 40_000_000
#: Work (``rows * cols * min(rows, cols)``) a process does here before it imports scipy:
#: about 0.75 CPU-s, what the import costs (a 150 x 500 map is 1.1e7, 0.1 s).
NUMPY_WORK = 80_000_000
#: Elements of one block of the row pass.
_BLOCK = 1 << 20
_done = {'work': 0}


def distance_transform(zero: np.ndarray) -> np.ndarray:
    """Return each cell's distance (in cells) to the nearest cell where ``zero`` holds.

    ``scipy.ndimage.distance_transform_edt(~zero)``: 0 on those cells; ``zero`` must hold
    somewhere.
    """
    zero = np.asarray(zero, dtype=bool)
    if not zero.any():
        raise ValueError('distance_transform: no cell to measure the distance to')
    rows, cols = zero.shape
    work = rows * cols * min(rows, cols)
    if work > BRUTE_LIMIT or _done['work'] + work > NUMPY_WORK or _scipy_imported():
        from scipy.ndimage import distance_transform_edt

        return distance_transform_edt(~zero)
    _done['work'] += work
    # The second pass runs along the shorter axis: transpose so that it is the columns.
    flip = cols > rows
    grid = zero.T if flip else zero
    squared = _row_pass(_column_distance(grid))
    distance = np.sqrt(squared.astype(float))
    return distance.T if flip else distance


def _scipy_imported() -> bool:
    """Return whether this process has imported scipy.ndimage already."""
    return 'scipy.ndimage' in sys.modules


def _column_distance(zero: np.ndarray) -> np.ndarray:
    """Return, per cell, the row distance to the nearest zero cell of its column (or a bound)."""
    rows = zero.shape[0]
    far = 2 * (rows + zero.shape[1]) + 1  # farther than any cell of the map
    index = np.arange(rows)[:, None]
    before = np.maximum.accumulate(np.where(zero, index, -far), axis=0)
    after = np.minimum.accumulate(np.where(zero, index, rows + far)[::-1], axis=0)[::-1]
    return np.minimum(index - before, after - index).astype(np.int64)


def _row_pass(column: np.ndarray) -> np.ndarray:
    """Return ``min over c' of (c - c')^2 + column[r, c']^2`` for every cell (int64)."""
    rows, cols = column.shape
    offsets = np.arange(cols)
    shift = (offsets[:, None] - offsets[None, :]) ** 2  # [c, c']
    g2 = column * column
    out = np.empty((rows, cols), dtype=np.int64)
    step = max(1, _BLOCK // (cols * cols))
    for start in range(0, rows, step):
        block = g2[start:start + step]
        out[start:start + step] = (block[:, None, :] + shift[None, :, :]).min(axis=2)
    return out
