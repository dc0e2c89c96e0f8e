"""Size limits of a terrain, checked before anything large is allocated or looped over.

A terrain file, a LoadMap request or a generator spec is input from outside: an image header
that claims 100000 x 100000 pixels, ``length=1e6``, ``resolution=1e-5`` or a mine density of
1e7 per m^2 must be refused with one clear line, not exhaust the memory or spin for hours.
The limits are generous for real maps: 4 million cells is 40 m x 40 m at 0.02 m, and the
walking model handles resolutions from a millimetre to decimetres.
"""

from __future__ import annotations

import math

from .grid import TerrainError

#: Most cells (= map image pixels) a terrain may have.
MAX_CELLS = 4_000_000
#: Finest and coarsest grid resolution accepted, metres per cell.
MIN_RESOLUTION = 0.001
MAX_RESOLUTION = 1.0
#: Most features (mines, holes, rubble, stones) a generator places in one terrain.
MAX_FEATURES = 5_000


def check_resolution(resolution: float, where: str) -> None:
    """Raise TerrainError unless ``resolution`` lies within the accepted bounds."""
    if not (isinstance(resolution, (int, float)) and math.isfinite(resolution)
            and MIN_RESOLUTION <= resolution <= MAX_RESOLUTION):
        raise TerrainError(f'{where}: {resolution!r} m per cell is outside the accepted '
                           f'{MIN_RESOLUTION}..{MAX_RESOLUTION} m')


def check_cells(cols: float, rows: float, where: str) -> None:
    """Raise TerrainError unless a ``cols`` x ``rows`` grid is within :data:`MAX_CELLS`."""
    if not (cols >= 1 and rows >= 1):
        raise TerrainError(f'{where}: the grid would have {cols} x {rows} cells (none)')
    if cols * rows > MAX_CELLS:
        raise TerrainError(f'{where}: {int(cols)} x {int(rows)} cells is more than the '
                           f'{MAX_CELLS:,} this package accepts')


def check_features(count: float, what: str, where: str) -> None:
    """Raise TerrainError unless ``count`` features stay within :data:`MAX_FEATURES`."""
    if count > MAX_FEATURES:
        raise TerrainError(f'{where}: {count:,.0f} {what} asked for; at most {MAX_FEATURES:,} '
                           'per terrain')
