"""The route families: fields a straight walk cannot cross (issue 11), wider than the others."""

from __future__ import annotations

from .canvas import (_canvas, _feature_range, _finish, _non_negative, _positive,
                     DEFAULT_RESOLUTION, DEFAULT_SEED, GOAL_BAND)
from .features import _scatter_mines
from .registry import register
from ..grid import CellClass, Terrain


#: Families made for the route planner: a straight walk from the start pose cannot cross them,
#: and they are wider than the others (6 m x 3 m), so the straight-walk checks skip them.
ROUTE_FAMILIES = ('dense_minefield', 'mine_band')


@register('dense_minefield')
def dense_minefield(*, cover: float = 0.08, radius_min: float = 0.02, radius_max: float = 0.06,
                    clear: float = 2.0, block_length: float = 0.5, block_width: float = 0.9,
                    length: float = 6.0, width: float = 3.0,
                    resolution: float = DEFAULT_RESOLUTION, seed: int = DEFAULT_SEED) -> Terrain:
    """Return a wide field of random mines that blocks the straight line: a route must turn.

    Clean ground up to ``clear`` metres from the left edge, then mines of radius
    ``radius_min``..``radius_max`` covering about ``cover`` of the ground (not kept passable:
    some seeds have no route at all), and a solid patch of mines ``block_length`` long and
    ``block_width`` wide centred on the start line, at a random place in the field, that no
    straight walk from the start pose crosses.
    """
    _non_negative(cover=cover, clear=clear, block_length=block_length, block_width=block_width)
    _positive(radius_min=radius_min, radius_max=radius_max)
    if radius_max < radius_min:
        raise ValueError(f'radius_max ({radius_max}) must be >= radius_min ({radius_min})')
    if cover >= 1:
        raise ValueError(f'cover: expected a fraction below 1, got {cover!r}')
    canvas = _canvas(length=length, width=width, resolution=resolution, seed=seed)
    terrain = canvas.terrain
    x_range = _feature_range(canvas, clear, terrain.goal_line_x() - GOAL_BAND)
    placed = _scatter_mines(canvas, cover=cover, radius_min=radius_min, radius_max=radius_max,
                            x_range=x_range)
    block = None
    if block_length > 0 and block_width > 0 and x_range[1] - x_range[0] > block_length:
        x0 = float(canvas.rng.uniform(x_range[0], x_range[1] - block_length))
        y0 = canvas.start.y - block_width / 2
        inside = ((canvas.x >= x0) & (canvas.x <= x0 + block_length)
                  & (canvas.y >= y0) & (canvas.y <= y0 + block_width))
        terrain.classes[inside] = CellClass.MINE
        block = [round(x0, 4), round(y0, 4), block_length, block_width]
    return _finish(canvas, mines={'placed': placed}, blocked_patch=block)


@register('mine_band')
def mine_band(*, band_x: float = 3.0, band_length: float = 0.4, length: float = 6.0,
              width: float = 3.0, resolution: float = DEFAULT_RESOLUTION,
              seed: int = DEFAULT_SEED) -> Terrain:
    """Return flat ground with a solid band of mines across the whole width: no route exists."""
    _positive(band_length=band_length)
    canvas = _canvas(length=length, width=width, resolution=resolution, seed=seed)
    inside = (canvas.x >= band_x) & (canvas.x <= band_x + band_length)
    if not canvas.clear_of_start_and_goal(band_x, canvas.start.y, 0.0) or not inside.any():
        raise ValueError(f'band_x: the band must lie between the start area and the goal, '
                         f'got {band_x!r}')
    canvas.terrain.classes[inside] = CellClass.MINE
    return _finish(canvas, band=[band_x, band_length])
