"""The mixed course, the default terrain: basic to complex, with a blocked stretch and ditches."""

from __future__ import annotations

import math

import numpy as np

from .canvas import (_add_roughness, _canvas, _feature_range, _finish, _non_negative, _positive,
                     _smoothstep, DEFAULT_RESOLUTION, DEFAULT_SEED, DEFAULT_WIDTH, EDGE_INSET,
                     GOAL_BAND, ROUGH_RAMP, START_CLEARANCE)
from .ditches import staggered_ditches
from .features import _place_holes_and_rubble, _place_mines, _Placer
from .registry import register
from ..footholds import FOOTPRINT_HALF_EXTENT
from ..grid import CellClass, Terrain


#: Where the mixed course's stretches end, as fractions of its length (6 m: 2.0, 2.8, 4.4 m).
MIXED_SECTION_ENDS = (1 / 3, 7 / 15, 11 / 15)
#: Where the mixed course's blocked patch starts, as a fraction of its length (6 m: 4.8 m).
MIXED_BLOCK_AT = 0.8
#: Length of the staggered-ditch stretch after the rubble of the default course, metres.
MIXED_DITCH_STRETCH = 1.2


@register('mixed')
def mixed_course(*, amplitude: float = 0.02, correlation: float = 0.15,
                 mine_density_min: float = 2.0, mine_density_max: float = 8.0,
                 mine_radius: float = 0.04, feature_density: float = 6.0,
                 radius_min: float = 0.04, radius_max: float = 0.08, depth: float = 0.10,
                 rubble: float = 0.5, height: float = 0.05, passable: bool = True,
                 block_length: float = 0.5, block_offset: float = 0.2,
                 length: float = 6.0, width: float = DEFAULT_WIDTH,
                 resolution: float = DEFAULT_RESOLUTION, seed: int = DEFAULT_SEED,
                 ditch_stretch: float = MIXED_DITCH_STRETCH) -> Terrain:
    """Return the default course, basic to complex: flat, rough, denser and denser mines, rubble.

    After the rubble comes a stretch of staggered ditches ``ditch_stretch`` metres long
    (see :func:`_insert_ditch_stretch`; 0 leaves it out), which makes the course that much
    longer than ``length``.

    Stretches (6 m course): flat 0-2.0 m (start at 0.45 m); rough ground from 2.0 m on
    (``amplitude`` faded in over 0.3 m); mines 2.8-4.4 m with density rising linearly from
    ``mine_density_min`` to ``mine_density_max`` per m^2; holes and rubble from 4.4 m to the
    goal band (``feature_density`` per m^2); the goal line 0.45 m before the end.  Late in the
    rubble stretch (from :data:`MIXED_BLOCK_AT` of the length) an unsurveyed strip (UNKNOWN,
    forbidden) ``block_length`` long covers the width from ``block_offset`` left of the start
    line: the left feet cannot pass it on the straight line, so the robot must turn and walk
    round it (a route; ``block_length=0`` leaves the course straight-passable).
    """
    _non_negative(mine_density_min=mine_density_min, mine_density_max=mine_density_max,
                  feature_density=feature_density, depth=depth, height=height,
                  block_length=block_length, block_offset=block_offset)
    _positive(mine_radius=mine_radius, radius_min=radius_min, radius_max=radius_max)
    if radius_max < radius_min:
        raise ValueError(f'radius_max ({radius_max}) must be >= radius_min ({radius_min})')
    if not 0.0 <= rubble <= 1.0:
        raise ValueError(f'rubble: expected a fraction in [0, 1], got {rubble!r}')
    canvas = _canvas(length=length, width=width, resolution=resolution, seed=seed)
    terrain = canvas.terrain
    flat_end, rough_end, mines_end = (round(f * length / resolution) * resolution
                                      for f in MIXED_SECTION_ENDS)
    goal = terrain.goal_line_x()
    flat_end = max(flat_end, canvas.start_area()[1])
    _add_roughness(canvas, amplitude=amplitude, correlation=correlation,
                   weight=_smoothstep((canvas.x - flat_end) / ROUGH_RAMP))
    placer = _Placer(canvas, passable=passable)
    mines_range = _feature_range(canvas, rough_end, mines_end)
    low, high = mine_density_min, mine_density_max
    mean_density = (low + high) / 2
    count = int(round(mean_density * (mines_range[1] - mines_range[0]) * width))
    span = max(mines_range[1] - mines_range[0], 1e-9)
    peak = max(low, high, 1e-9)

    def rising(x: float) -> float:
        return (low + (high - low) * (x - mines_range[0]) / span) / peak

    _place_mines(canvas, placer, count=count, radius=mine_radius, x_range=mines_range,
                 accept=rising)
    mines = placer.summary()
    placer = _Placer(canvas, passable=passable)
    rubble_range = _feature_range(canvas, mines_end, goal - GOAL_BAND)
    count = int(round(feature_density * max(rubble_range[1] - rubble_range[0], 0.0) * width))
    _place_holes_and_rubble(canvas, placer, count=count, x_range=rubble_range,
                            radius_min=radius_min, radius_max=radius_max, depth=depth,
                            rubble=rubble, height=height)
    features = placer.summary()
    blocked = None
    if block_length > 0:
        # Last, so that no feature placed after it is judged by the straight tracks it blocks.
        x0 = round(MIXED_BLOCK_AT * length / resolution) * resolution
        x1 = min(x0 + block_length, goal - GOAL_BAND - resolution)
        inside = ((canvas.x >= x0) & (canvas.x <= x1)
                  & (canvas.y >= canvas.start.y + block_offset))
        # Unsurveyed ground: forbidden like a mine, flat, so no swing path can clip it.
        terrain.classes[inside] = CellClass.UNKNOWN
        blocked = [round(x0, 6), round(x1, 6), round(canvas.start.y + block_offset, 6)]
    sections = [('flat', 0.0, flat_end), ('rough', flat_end, rough_end),
                ('minefield', rough_end, mines_end), ('rubble_and_holes', mines_end, goal),
                ('finish', goal, terrain.size_m[0])]
    terrain = _finish(canvas, mines=mines, features=features, blocked_stretch=blocked,
                      sections=[{'name': name, 'x': [round(a, 6), round(b, 6)]}
                                for name, a, b in sections])
    return _insert_ditch_stretch(terrain, ditch_stretch, seed=seed)


def _insert_ditch_stretch(terrain: Terrain, stretch: float, *, seed: int) -> Terrain:
    """Insert ``stretch`` metres of staggered ditches at the goal line; the goal moves on.

    The course before the goal line is kept cell for cell and the finish after it is moved
    along; the new stretch carries the ground of the goal line's column (so the elevation
    joins on both sides) and the ditches of :func:`staggered_ditches` drawn from ``seed``,
    a ``GOAL_BAND`` clear of both ends.
    """
    _non_negative(ditch_stretch=stretch)
    res = terrain.resolution
    cells = int(round(stretch / res))
    if cells == 0:
        return terrain
    goal = terrain.goal_line_x()
    cut = int(round(goal / res))
    # Long enough that its stripes run from its start area to the end of the stretch.
    clear = FOOTPRINT_HALF_EXTENT[0] + START_CLEARANCE
    ditches = staggered_ditches(length=2 * EDGE_INSET + clear + stretch, width=terrain.size_m[1],
                                resolution=res, seed=seed)
    # The ditch generator's stretch between its start area and its goal band, aligned so that
    # its first stripes begin GOAL_BAND after the old goal line.
    begin = int(round(ditches.start.x / res)) + int(round(clear / res))
    piece_classes = np.zeros((terrain.rows, cells), dtype=np.uint8)
    piece_elevation = np.repeat(terrain.elevation[:, cut:cut + 1], cells, axis=1)
    band = int(math.ceil(GOAL_BAND / res))
    usable = min(cells - 2 * band, ditches.cols - begin)
    source = ditches.classes[:, begin:begin + usable]
    hole = source == CellClass.HOLE
    piece_classes[:, band:band + usable][hole] = CellClass.HOLE
    sunk = ditches.elevation[:, begin:begin + usable][hole]
    piece_elevation[:, band:band + usable][hole] += sunk
    classes = np.concatenate([terrain.classes[:, :cut], piece_classes, terrain.classes[:, cut:]],
                             axis=1)
    elevation = np.concatenate([terrain.elevation[:, :cut], piece_elevation,
                                terrain.elevation[:, cut:]], axis=1)
    moved = stretch if cells * res == stretch else cells * res
    sections = []
    for section in terrain.metadata.get('sections', []):
        a, b = section['x']
        if a >= goal - 1e-9:
            a, b = a + moved, b + moved
        sections.append({'name': section['name'], 'x': [round(a, 6), round(b, 6)]})
    sections.insert(len(sections) - 1 if sections else 0,
                    {'name': 'ditches', 'x': [round(goal, 6), round(goal + moved, 6)]})
    metadata = dict(terrain.metadata, sections=sections,
                    ditches={'shift': ditches.metadata['shift'], 'length': round(moved, 6)})
    return Terrain(resolution=res, origin=terrain.origin, classes=classes, elevation=elevation,
                   mines=terrain.mines, start=terrain.start, goal_x=goal + moved,
                   name=terrain.name, metadata=metadata)
