"""The track-mine-clusters family (issue 10): runs of mines along the foot tracks."""

from __future__ import annotations

from .canvas import (_canvas, _feature_range, _finish, _non_negative, _positive, DEFAULT_LENGTH,
                     DEFAULT_RESOLUTION, DEFAULT_SEED, DEFAULT_WIDTH, GOAL_BAND)
from .features import _add_mine, _Placer
from .registry import register
from ..footholds import FOOT_Y
from ..grid import Terrain


@register('clusters')
def track_mine_clusters(*, clusters: float = 3.0, size_min: int = 2, size_max: int = 4,
                        radius: float = 0.02, spacing: float = 0.16, lateral: float = 0.03,
                        passable: bool = True, length: float = DEFAULT_LENGTH,
                        width: float = DEFAULT_WIDTH, resolution: float = DEFAULT_RESOLUTION,
                        seed: int = DEFAULT_SEED) -> Terrain:
    """Return clusters of mines laid along the foot tracks: runs of short gaps one after another.

    ``clusters`` per metre of course, each on the right or the left foot track (chosen at
    random), ``size_min`` to ``size_max`` mines of ``radius`` in a row along ``x``,
    ``spacing`` metres apart (centre to centre), each up to ``lateral`` metres off the
    track.  A foot landing on the forward-most foothold often lands just before the next mine
    of the run and then has to make a short step; a better landing earlier or later crosses
    two gaps in one stride.  With ``passable`` no stretch of a track loses its footholds for
    more than the generators' spacing limit.
    """
    _non_negative(clusters=clusters, lateral=lateral)
    _positive(radius=radius, spacing=spacing)
    for key, value in (('size_min', size_min), ('size_max', size_max)):
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ValueError(f'{key}: expected an integer >= 1, got {value!r}')
    if size_max < size_min:
        raise ValueError(f'size_max ({size_max}) must be >= size_min ({size_min})')
    canvas = _canvas(length=length, width=width, resolution=resolution, seed=seed)
    rng = canvas.rng
    x_range = _feature_range(canvas, 0.0, canvas.terrain.goal_line_x() - GOAL_BAND)
    count = int(round(clusters * max(x_range[1] - x_range[0], 0.0)))
    placer = _Placer(canvas, passable=passable)
    add = _add_mine(canvas)
    for _ in range(count):
        size = int(rng.integers(size_min, size_max + 1))
        low = x_range[0] + radius
        first = float(rng.uniform(low, max(low, x_range[1] - radius)))
        track = canvas.start.y + FOOT_Y * (1 if rng.uniform() < 0.5 else -1)
        for index in range(size):
            x = first + index * spacing
            y = track + float(rng.uniform(-lateral, lateral))
            if x > x_range[1] - radius:
                break
            placer.place(lambda x=x, y=y: (x, y, radius), add)
    return _finish(canvas, mines=placer.summary())
