"""The basic families: flat, rough, minefield and holes (with rubble)."""

from __future__ import annotations

from .canvas import (_add_roughness, _canvas, _feature_range, _finish, _non_negative, _positive,
                     DEFAULT_LENGTH, DEFAULT_RESOLUTION, DEFAULT_SEED, DEFAULT_WIDTH)
from .features import _place_holes_and_rubble, _place_mines, _Placer
from .registry import register
from ..grid import Terrain


@register('flat')
def flat(*, length: float = DEFAULT_LENGTH, width: float = DEFAULT_WIDTH,
         resolution: float = DEFAULT_RESOLUTION, seed: int = DEFAULT_SEED) -> Terrain:
    """Return flat, all-SAFE ground: the easiest terrain (the seed changes nothing)."""
    return _finish(_canvas(length=length, width=width, resolution=resolution, seed=seed))


@register('rough')
def rough(*, amplitude: float = 0.03, correlation: float = 0.15,
          length: float = DEFAULT_LENGTH, width: float = DEFAULT_WIDTH,
          resolution: float = DEFAULT_RESOLUTION, seed: int = DEFAULT_SEED) -> Terrain:
    """Return all-SAFE ground with smooth random elevation (peak and correlation length, m)."""
    canvas = _canvas(length=length, width=width, resolution=resolution, seed=seed)
    _add_roughness(canvas, amplitude=amplitude, correlation=correlation)
    return _finish(canvas)


@register('minefield')
def minefield(*, density: float = 1.5, radius: float = 0.04, amplitude: float = 0.0,
              correlation: float = 0.15, passable: bool = True,
              length: float = DEFAULT_LENGTH, width: float = DEFAULT_WIDTH,
              resolution: float = DEFAULT_RESOLUTION, seed: int = DEFAULT_SEED) -> Terrain:
    """Return mines of ``radius`` (m) at ``density`` per m^2, on optionally rough ground."""
    _non_negative(density=density)
    _positive(radius=radius)
    canvas = _canvas(length=length, width=width, resolution=resolution, seed=seed)
    _add_roughness(canvas, amplitude=amplitude, correlation=correlation)
    x_range = _feature_range(canvas, 0.0, length)
    count = int(round(density * (x_range[1] - x_range[0]) * width))
    placer = _Placer(canvas, passable=passable)
    _place_mines(canvas, placer, count=count, radius=radius, x_range=x_range)
    return _finish(canvas, mines=placer.summary())


@register('holes')
def holes(*, density: float = 2.0, radius_min: float = 0.04, radius_max: float = 0.10,
          depth: float = 0.10, rubble: float = 0.4, height: float = 0.05,
          amplitude: float = 0.0, correlation: float = 0.15, passable: bool = True,
          length: float = DEFAULT_LENGTH, width: float = DEFAULT_WIDTH,
          resolution: float = DEFAULT_RESOLUTION, seed: int = DEFAULT_SEED) -> Terrain:
    """Return sunk HOLE discs and a ``rubble`` fraction of raised OBSTACLE blocks."""
    _non_negative(density=density, depth=depth, height=height)
    _positive(radius_min=radius_min, radius_max=radius_max)
    if radius_max < radius_min:
        raise ValueError(f'radius_max ({radius_max}) must be >= radius_min ({radius_min})')
    if not 0.0 <= rubble <= 1.0:
        raise ValueError(f'rubble: expected a fraction in [0, 1], got {rubble!r}')
    canvas = _canvas(length=length, width=width, resolution=resolution, seed=seed)
    _add_roughness(canvas, amplitude=amplitude, correlation=correlation)
    x_range = _feature_range(canvas, 0.0, length)
    count = int(round(density * (x_range[1] - x_range[0]) * width))
    placer = _Placer(canvas, passable=passable)
    _place_holes_and_rubble(canvas, placer, count=count, x_range=x_range, radius_min=radius_min,
                            radius_max=radius_max, depth=depth, rubble=rubble, height=height)
    return _finish(canvas, features=placer.summary())
