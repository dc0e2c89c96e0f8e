"""The staggered-ditches family (issue 10): transverse ditches at the tripod stride."""

from __future__ import annotations

import math
from typing import Any

from .canvas import (_canvas, _finish, _non_negative, _positive, DEFAULT_LENGTH,
                     DEFAULT_RESOLUTION, DEFAULT_SEED, DEFAULT_WIDTH, GOAL_BAND)
from .features import _stripe
from .registry import register
from ..grid import Terrain


@register('ditches')
def staggered_ditches(*, pitch: float = 0.40, width_min: float = 0.08, width_max: float = 0.10,
                      near_shift: str = '0.08:0.16', far_shift: str = '0.24:0.32',
                      jitter: float = 0.0, depth: float = 0.10, length: float = DEFAULT_LENGTH,
                      width: float = DEFAULT_WIDTH, resolution: float = DEFAULT_RESOLUTION,
                      seed: int = DEFAULT_SEED) -> Terrain:
    """Return staggered transverse ditches at the tripod stride: no tripod timing clears all feet.

    Each side of the course (the right legs' half, ``y`` below the start, and the left legs'
    half) is crossed by HOLE stripes ``depth`` deep, one every ``pitch`` metres along ``x``,
    each ``width_min`` to ``width_max`` wide (drawn per stripe).  The left side's stripes are
    shifted forward against the right side's by one shift per terrain, drawn uniformly from
    ``near_shift`` or (with equal chance) ``far_shift`` (metres; give a spec value as
    ``lo:hi``, e.g. ``near_shift=0.08:0.16``).  ``jitter`` moves each stripe by up to that
    much.  Stripes keep off the start area and the goal band.  With the defaults (0.40 m
    pitch = two tripod strides of 0.20 m) the forward-most landing of the exact heuristic
    settles into a slow cycle that a planner looking a few steps ahead avoids.
    """
    near, far = _shift_range('near_shift', near_shift), _shift_range('far_shift', far_shift)
    _positive(pitch=pitch, width_min=width_min, width_max=width_max, depth=depth)
    _non_negative(jitter=jitter)
    if width_max < width_min:
        raise ValueError(f'width_max ({width_max}) must be >= width_min ({width_min})')
    if width_max >= pitch:
        raise ValueError(f'width_max ({width_max}) must be below pitch ({pitch})')
    canvas = _canvas(length=length, width=width, resolution=resolution, seed=seed)
    rng, terrain = canvas.rng, canvas.terrain
    low, high = near if rng.uniform() < 0.5 else far
    shift = float(rng.uniform(low, high))
    first = canvas.start_area()[1] + resolution
    last = terrain.goal_line_x() - GOAL_BAND - resolution
    mid = canvas.start.y
    stripes = []
    for side, (y0, y1), offset in ((-1, (0.0, mid), 0.0), (1, (mid, width), shift)):
        x = first + offset
        while True:
            x_here = x + float(rng.uniform(-jitter, jitter))
            w = float(rng.uniform(width_min, width_max))
            if x_here + w > last:
                break
            if x_here >= first:
                _stripe(canvas, x_here, x_here + w, y0, y1, depth)
                stripes.append({'side': 'left' if side > 0 else 'right',
                                'x': [round(x_here, 4), round(x_here + w, 4)]})
            x += pitch
    return _finish(canvas, shift=round(shift, 4), stripes=stripes)


def _shift_range(name: str, value: Any) -> tuple[float, float]:
    """Return a ``(low, high)`` shift range from a pair or a ``'lo:hi'`` string."""
    if isinstance(value, str):
        parts = value.split(':')
    else:
        parts = list(value) if isinstance(value, (tuple, list)) else [value]
    try:
        low, high = (float(parts[0]), float(parts[-1]))
    except (TypeError, ValueError, IndexError):
        raise ValueError(f'{name}: expected lo:hi metres, got {value!r}') from None
    if not (math.isfinite(low) and math.isfinite(high) and 0 <= low <= high):
        raise ValueError(f'{name}: expected 0 <= lo <= hi, got {value!r}')
    return low, high
