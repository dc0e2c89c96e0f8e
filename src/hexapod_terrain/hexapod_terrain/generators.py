"""Seeded terrain generators, the ``NAME:key=value,...`` spec parser, and ``--terrain`` for tools.

Every generator is a pure function of its keyword arguments: the same ``seed`` gives the same
terrain (numpy ``Generator``).  Each returns a terrain of ``length`` (x) by ``width`` (y)
metres with its origin at (0, 0), the start pose 0.45 m inside the left edge at mid-width
facing +x, and the goal line 0.45 m inside the right edge.  The robot's whole footprint
around the start pose, plus :data:`START_CLEARANCE`, is SAFE and flat; no feature touches
the band of :data:`GOAL_BAND` either side of the goal line.

With ``passable`` set (the default), a feature that would leave a stretch longer than
:data:`~hexapod_terrain.footholds.MAX_FOOTHOLD_SPACING` without a foothold on one of the
two foot tracks of a straight walk is drawn again elsewhere, so that the walking model can
cross the terrain; the metadata records how many were moved.

Specs, as given to ``--terrain`` or ``hexapod_terrain_gen``: ``'minefield'``,
``'minefield:seed=3,density=2.0,radius=0.04'``, ``'mixed'``, ``'flat:length=3'``.  A seed in
the spec wins over the ``seed`` keyword of :func:`generate` (it is the more specific one).
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
import functools
import inspect
import math
import os
from pathlib import Path
from typing import Any, Callable

import numpy as np

from hexapod_msgs_py.arguments import finite_float
from .files import default_terrain_path, load_terrain, path_from_url
from .footholds import FOOT_Y, FOOTPRINT_HALF_EXTENT, MAX_FOOTHOLD_SPACING
from .footholds import pad_cells, SAFETY_MARGIN_CELLS, track_reports
from .grid import CellClass, disc_mask, Mine, Pose2D, Terrain
from .limits import check_cells, check_features, check_resolution
from .noise import smooth_field

DEFAULT_SEED = 7
DEFAULT_RESOLUTION = 0.02
DEFAULT_LENGTH = 5.0
DEFAULT_WIDTH = 1.2
#: Distance of the start pose and of the goal line from the left and right edges.
EDGE_INSET = 0.45
#: Extra SAFE, flat ground around the robot's footprint at the start, metres.
START_CLEARANCE = 0.10
#: Half-width of the band around the goal line that no feature touches, metres.
GOAL_BAND = 0.10
#: Distance over which roughness fades in next to flat ground, metres.
ROUGH_RAMP = 0.30
#: How many draws a feature gets before the generator gives up on it.
ATTEMPTS_PER_FEATURE = 40

Generator = Callable[..., Terrain]
#: Generator functions by spec name.
GENERATORS: dict[str, Generator] = {}


def _register(name: str) -> Callable[[Generator], Generator]:
    """Register a generator under its spec name; its terrain is named by its non-default spec."""
    def decorate(function: Generator) -> Generator:
        signature = inspect.signature(function)

        @functools.wraps(function)
        def generator(**kwargs: Any) -> Terrain:
            bound = signature.bind(**kwargs)
            bound.apply_defaults()
            terrain = function(**bound.arguments)
            changed = [f'{key}={value}' for key, value in bound.arguments.items()
                       if key == 'seed' or value != signature.parameters[key].default]
            terrain.name = f'{name}:{",".join(changed)}'
            terrain.metadata = {'generator': name, 'params': dict(bound.arguments),
                                **terrain.metadata}
            return terrain

        GENERATORS[name] = generator
        return generator
    return decorate


# -- shared pieces ------------------------------------------------------------------------------
def _positive(**values: float) -> None:
    """Raise ValueError naming the first value that is not a finite number > 0."""
    for key, value in values.items():
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise ValueError(f'{key}: expected a number > 0, got {value!r}')


def _non_negative(**values: float) -> None:
    """Raise ValueError naming the first value that is not a finite number >= 0."""
    for key, value in values.items():
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
            raise ValueError(f'{key}: expected a number >= 0, got {value!r}')


@dataclass
class _Canvas:
    """A terrain being generated, with its random generator and cell-centre coordinates."""

    terrain: Terrain
    rng: np.random.Generator
    x: np.ndarray
    y: np.ndarray
    #: Elevation of the bare ground, before holes and rubble.
    ground: np.ndarray | None = None

    @property
    def start(self) -> Pose2D:
        """Return the start pose."""
        assert self.terrain.start is not None
        return self.terrain.start

    def start_area(self, grow: float = 0.0) -> tuple[float, float, float, float]:
        """Return the SAFE start rectangle ``(x_min, x_max, y_min, y_max)``, grown by ``grow``."""
        half_x = FOOTPRINT_HALF_EXTENT[0] + START_CLEARANCE + grow
        half_y = FOOTPRINT_HALF_EXTENT[1] + START_CLEARANCE + grow
        return (self.start.x - half_x, self.start.x + half_x,
                self.start.y - half_y, self.start.y + half_y)

    def start_mask(self) -> np.ndarray:
        """Return every cell that overlaps the start rectangle."""
        x0, x1, y0, y1 = self.start_area(grow=self.terrain.resolution / 2 - 1e-9)
        return (self.x > x0) & (self.x < x1) & (self.y > y0) & (self.y < y1)

    def distance_from_start_area(self) -> np.ndarray:
        """Return each cell centre's distance from the start rectangle (0 inside)."""
        x0, x1, y0, y1 = self.start_area(grow=self.terrain.resolution / 2)
        dx = np.maximum(np.maximum(x0 - self.x, self.x - x1), 0.0)
        dy = np.maximum(np.maximum(y0 - self.y, self.y - y1), 0.0)
        return np.hypot(dx, dy)

    def clear_of_start_and_goal(self, x: float, y: float, radius: float) -> bool:
        """Return whether a feature of ``radius`` at ``(x, y)`` keeps off the start and goal."""
        x0, x1, y0, y1 = self.start_area(grow=radius + self.terrain.resolution)
        if x0 <= x <= x1 and y0 <= y <= y1:
            return False
        goal = self.terrain.goal_line_x()
        return abs(x - goal) > GOAL_BAND + radius + self.terrain.resolution


def _canvas(*, length: float, width: float, resolution: float, seed: int) -> _Canvas:
    """Return an all-SAFE, flat terrain with start and goal, and the seeded generator."""
    _positive(length=length, width=width, resolution=resolution)
    # Checked before numpy allocates the grid: length=1e6 must not be a MemoryError.
    check_resolution(resolution, 'resolution')
    check_cells(round(length / resolution), round(width / resolution), 'length x width')
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f'seed: expected an integer >= 0, got {seed!r}')
    need_width = 2 * (FOOTPRINT_HALF_EXTENT[1] + START_CLEARANCE)
    if width < need_width:
        raise ValueError(f'width: the robot and its start clearance need {need_width:.2f} m, '
                         f'got {width!r}')
    need_length = 2 * EDGE_INSET + 0.1
    if length < need_length:
        raise ValueError(f'length: the start and goal insets need {need_length:.2f} m, '
                         f'got {length!r}')
    cols, rows = int(round(length / resolution)), int(round(width / resolution))
    # The start sits on a cell centre: the feet's tracks then run along cell centres, never
    # on a boundary where rounding picks one cell or the other.
    start = Pose2D((math.floor(EDGE_INSET / resolution) + 0.5) * resolution,
                   (rows // 2 + 0.5) * resolution, 0.0)
    terrain = Terrain(resolution=resolution, origin=Pose2D(0.0, 0.0, 0.0),
                      classes=np.zeros((rows, cols), dtype=np.uint8),
                      elevation=np.zeros((rows, cols), dtype=np.float32),
                      start=start, goal_x=cols * resolution - EDGE_INSET)
    row, col = np.mgrid[0:rows, 0:cols]
    return _Canvas(terrain, np.random.default_rng(seed),
                   (col + 0.5) * resolution, (row + 0.5) * resolution)


def _smoothstep(t: np.ndarray) -> np.ndarray:
    """Return the smooth 0..1 ramp ``3t^2 - 2t^3`` of ``t`` clipped to [0, 1]."""
    t = np.clip(t, 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def _add_roughness(canvas: _Canvas, *, amplitude: float, correlation: float,
                   weight: np.ndarray | None = None) -> None:
    """Add smooth random elevation of peak ``amplitude``, faded in away from the start area."""
    _non_negative(amplitude=amplitude)
    _positive(correlation=correlation)
    if amplitude == 0:
        return
    terrain = canvas.terrain
    field = smooth_field(canvas.rng, terrain.classes.shape,
                         correlation_cells=correlation / terrain.resolution)
    fade = _smoothstep(canvas.distance_from_start_area() / ROUGH_RAMP)
    if weight is not None:
        fade = fade * weight
    terrain.elevation += (amplitude * field * fade).astype(np.float32)
    canvas.ground = terrain.elevation.copy()


def _finish(canvas: _Canvas, **metadata: Any) -> Terrain:
    """Check the start area and return the terrain with its metadata."""
    terrain = canvas.terrain
    inside = canvas.start_mask()
    # Features keep off the start area by construction; this guards that promise.
    if np.any(terrain.classes[inside] != CellClass.SAFE) or np.any(terrain.elevation[inside]):
        raise AssertionError(f'{terrain.name}: a feature reached the start area')
    terrain.metadata.update(metadata)
    return terrain


class _Placer:
    """Adds features one by one, undoing any that would make a foot track impassable."""

    def __init__(self, canvas: _Canvas, *, passable: bool) -> None:
        """Remember the canvas and whether to keep the tracks passable."""
        self.canvas = canvas
        self.passable = passable
        self.placed = 0
        self.moved = 0
        self.dropped = 0

    def gap_ok(self) -> bool:
        """Return whether both foot tracks still have footholds close enough together."""
        terrain = self.canvas.terrain
        reports = track_reports(terrain)
        return all(report.longest_gap <= MAX_FOOTHOLD_SPACING + 1e-9 for report in reports)

    def place(self, draw: Callable[[], tuple[float, float, float] | None],
              apply: Callable[[float, float, float], Any]) -> bool:
        """Draw ``(x, y, size)`` until a feature fits, then apply it; False if none fits."""
        terrain = self.canvas.terrain
        for attempt in range(ATTEMPTS_PER_FEATURE):
            candidate = draw()
            if candidate is None:
                continue
            x, y, size = candidate
            if not self.canvas.clear_of_start_and_goal(x, y, size):
                continue
            if not self.passable:
                apply(x, y, size)
                self.placed += 1
                return True
            saved = terrain.classes.copy(), terrain.elevation.copy(), terrain.mines
            apply(x, y, size)
            if self.gap_ok():
                self.placed += 1
                self.moved += attempt > 0
                return True
            terrain.classes, terrain.elevation, terrain.mines = saved
        self.dropped += 1
        return False

    def summary(self) -> dict[str, int]:
        """Return the placement counts for the metadata."""
        return {'placed': self.placed, 'redrawn': self.moved, 'dropped': self.dropped}


def _uniform_draw(canvas: _Canvas, x_range: tuple[float, float], size: Callable[[], float],
                  accept: Callable[[float], float] | None = None,
                  ) -> Callable[[], tuple[float, float, float] | None]:
    """Return a draw of features uniform over ``x_range`` and the width (thinned by ``accept``)."""
    rng, width = canvas.rng, canvas.terrain.size_m[1]

    def draw() -> tuple[float, float, float] | None:
        radius = size()
        x = rng.uniform(x_range[0] + radius, x_range[1] - radius)
        y = rng.uniform(radius, width - radius)
        if accept is not None and rng.uniform() >= accept(x):
            return None
        return x, y, radius
    return draw


def _add_mine(canvas: _Canvas) -> Callable[[float, float, float], None]:
    """Return an ``apply`` that records a mine and marks its cells MINE."""
    terrain = canvas.terrain

    def apply(x: float, y: float, radius: float) -> None:
        # A tenth of a millimetre is far below the map's resolution and keeps files readable.
        x, y = round(float(x), 4), round(float(y), 4)
        terrain.mines = terrain.mines + (Mine(x, y, float(radius)),)
        terrain.classes[disc_mask(terrain, x, y, radius)] = CellClass.MINE
    return apply


def _place_mines(canvas: _Canvas, placer: _Placer, *, count: int, radius: float,
                 x_range: tuple[float, float], accept: Callable[[float], float] | None = None,
                 ) -> None:
    """Place ``count`` mines of ``radius`` over ``x_range`` (density thinned by ``accept``)."""
    check_features(count, 'mines', 'density')
    base = _uniform_draw(canvas, x_range, lambda: radius, accept)
    spacing = canvas.terrain.resolution
    terrain = canvas.terrain

    def draw() -> tuple[float, float, float] | None:
        candidate = base()
        if candidate is None:
            return None
        x, y, r = candidate
        if any(math.hypot(m.x - x, m.y - y) < m.radius + r + spacing for m in terrain.mines):
            return None
        return candidate

    for _ in range(count):
        placer.place(draw, _add_mine(canvas))


def _rectangle_touches(canvas: _Canvas, x: float, y: float, angle: float, half_x: float,
                       half_y: float) -> np.ndarray:
    """Return the cells whose closed square touches a rotated rectangle (conservative).

    Two convex shapes are disjoint exactly when their projections on some edge normal of
    one of them are (separating axes): here the grid's x and y and the rectangle's two axes.
    """
    half = canvas.terrain.resolution / 2
    cos, sin = abs(math.cos(angle)), abs(math.sin(angle))
    dx, dy = canvas.x - x, canvas.y - y
    along = math.cos(angle) * dx + math.sin(angle) * dy
    across = -math.sin(angle) * dx + math.cos(angle) * dy
    slack = 1e-9
    return ((np.abs(along) <= half_x + half * (cos + sin) + slack)
            & (np.abs(across) <= half_y + half * (cos + sin) + slack)
            & (np.abs(dx) <= half + half_x * cos + half_y * sin + slack)
            & (np.abs(dy) <= half + half_x * sin + half_y * cos + slack))


def _place_holes_and_rubble(canvas: _Canvas, placer: _Placer, *, count: int,
                            x_range: tuple[float, float], radius_min: float, radius_max: float,
                            depth: float, rubble: float, height: float) -> None:
    """Place ``count`` features: discs of HOLE sunk by ``depth``, or raised OBSTACLE blocks."""
    check_features(count, 'holes and rubble blocks', 'density')
    rng, terrain = canvas.rng, canvas.terrain
    ground = terrain.elevation.copy() if canvas.ground is None else canvas.ground
    draw = _uniform_draw(canvas, x_range, lambda: float(rng.uniform(radius_min, radius_max)))

    def hole(x: float, y: float, radius: float) -> None:
        inside = disc_mask(terrain, x, y, radius)
        terrain.classes[inside] = CellClass.HOLE
        # Against the bare ground, so that overlapping holes do not dig each other deeper.
        floor = ground[inside] - np.float32(depth * rng.uniform(0.7, 1.0))
        terrain.elevation[inside] = np.minimum(terrain.elevation[inside], floor)

    def block(x: float, y: float, radius: float) -> None:
        # A rotated rectangle whose half-diagonal is the drawn radius.
        angle, aspect = rng.uniform(0, math.pi), rng.uniform(0.4, 1.0)
        half_x, half_y = radius / math.hypot(1, aspect), radius * aspect / math.hypot(1, aspect)
        inside = _rectangle_touches(canvas, x, y, angle, half_x, half_y)
        # Like a mine's disc, a block always covers the cell of its centre.
        inside |= disc_mask(terrain, x, y, 0.0)
        terrain.classes[inside] = CellClass.OBSTACLE
        top = ground[inside] + np.float32(height * rng.uniform(0.5, 1.0))
        terrain.elevation[inside] = np.maximum(terrain.elevation[inside], top)

    for _ in range(count):
        placer.place(draw, block if rng.uniform() < rubble else hole)


def _feature_range(canvas: _Canvas, x_min: float, x_max: float) -> tuple[float, float]:
    """Clip a feature stretch to the grid and to beyond the start area."""
    start_end = canvas.start_area()[1]
    return max(x_min, start_end), min(x_max, canvas.terrain.size_m[0])


# -- the generators -----------------------------------------------------------------------------
@_register('flat')
def flat(*, length: float = DEFAULT_LENGTH, width: float = DEFAULT_WIDTH,
         resolution: float = DEFAULT_RESOLUTION, seed: int = DEFAULT_SEED) -> Terrain:
    """Return flat, all-SAFE ground: the easiest terrain (the seed changes nothing)."""
    return _finish(_canvas(length=length, width=width, resolution=resolution, seed=seed))


@_register('rough')
def rough(*, amplitude: float = 0.03, correlation: float = 0.15,
          length: float = DEFAULT_LENGTH, width: float = DEFAULT_WIDTH,
          resolution: float = DEFAULT_RESOLUTION, seed: int = DEFAULT_SEED) -> Terrain:
    """Return all-SAFE ground with smooth random elevation (peak and correlation length, m)."""
    canvas = _canvas(length=length, width=width, resolution=resolution, seed=seed)
    _add_roughness(canvas, amplitude=amplitude, correlation=correlation)
    return _finish(canvas)


@_register('minefield')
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


@_register('holes')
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


def _stone_cells(canvas: _Canvas, x: float, y: float, cells: int) -> tuple[slice, slice]:
    """Return the row and column slices of a square stone of ``cells`` centred near ``(x, y)``."""
    res = canvas.terrain.resolution
    col = int(round(x / res - cells / 2))
    row = int(round(y / res - cells / 2))
    return slice(max(row, 0), max(row + cells, 0)), slice(max(col, 0), max(col + cells, 0))


@_register('stones')
def stepping_stones(*, stone_size: float = 0.10, gap: float = 0.04, jitter: float = 0.02,
                    depth: float = 0.15, passable: bool = True, length: float = 3.0,
                    width: float = DEFAULT_WIDTH, resolution: float = DEFAULT_RESOLUTION,
                    seed: int = DEFAULT_SEED) -> Terrain:
    """Return a HOLE ``depth`` deep everywhere but on a jittered lattice of square SAFE stones.

    The lattice rows are spaced so that both foot tracks run along a row; with ``passable``,
    stones are added on a track wherever the lattice leaves footholds too far apart.  A stone
    needs ``2 * (pad + margin) + 1`` cells (0.10 m at 0.02 m) to carry a foot at all.
    """
    _positive(stone_size=stone_size, depth=depth)
    _non_negative(gap=gap, jitter=jitter)
    canvas = _canvas(length=length, width=width, resolution=resolution, seed=seed)
    terrain, rng = canvas.terrain, canvas.rng
    cells = max(1, int(round(stone_size / resolution)))
    need = 2 * (pad_cells(resolution) + SAFETY_MARGIN_CELLS) + 1
    if passable and cells < need:
        raise ValueError(f'stone_size: a foot needs stones of at least {need} cells '
                         f'({need * resolution:.2f} m) at resolution {resolution}; got '
                         f'{stone_size} (pass passable=false for an impassable field)')
    start_mask = canvas.start_mask()
    terrain.classes[~start_mask] = CellClass.HOLE
    terrain.elevation[~start_mask] = -depth
    pitch = cells * resolution + gap
    track_spacing = 2 * FOOT_Y
    pitch_y = track_spacing / max(1, round(track_spacing / pitch))
    first_x = canvas.start_area()[1] + gap + cells * resolution / 2
    xs = np.arange(first_x, length, pitch)
    # Rows at the left track +- whole pitches, which puts the right track on a row as well.
    top_row = canvas.start.y + FOOT_Y
    steps = np.arange(math.ceil(-top_row / pitch_y), math.floor((width - top_row) / pitch_y) + 1)
    ys = top_row + steps * pitch_y
    check_features(len(xs) * len(ys), 'stones', 'stone_size and gap')
    stones = 0
    for y in ys:
        for x in xs:
            dx, dy = rng.uniform(-jitter, jitter, size=2)
            rows, cols = _stone_cells(canvas, x + dx, y + dy, cells)
            terrain.classes[rows, cols] = CellClass.SAFE
            terrain.elevation[rows, cols] = 0.0
            stones += 1
    added = 0
    for _ in range(int(length / resolution) * 2 if passable else 0):
        worst = max(track_reports(terrain),
                    key=lambda report: report.longest_gap)
        if worst.longest_gap <= MAX_FOOTHOLD_SPACING + 1e-9:
            break
        # A new stone just within a step of the last foothold before the gap.
        x = canvas.start.x + worst.gap_start + MAX_FOOTHOLD_SPACING / 2
        rows, cols = _stone_cells(canvas, x, canvas.start.y + worst.offset, cells)
        terrain.classes[rows, cols] = CellClass.SAFE
        terrain.elevation[rows, cols] = 0.0
        added += 1
    terrain.classes[start_mask] = CellClass.SAFE
    terrain.elevation[start_mask] = 0.0
    return _finish(canvas, stones={'lattice': stones, 'added_on_tracks': added})


#: Where the mixed course's stretches end, as fractions of its length (6 m: 2.0, 2.8, 4.4 m).
MIXED_SECTION_ENDS = (1 / 3, 7 / 15, 11 / 15)
#: Where the mixed course's blocked patch starts, as a fraction of its length (6 m: 4.8 m).
MIXED_BLOCK_AT = 0.8
#: Length of the staggered-ditch stretch after the rubble of the default course, metres.
MIXED_DITCH_STRETCH = 1.2


@_register('mixed')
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


# -- the mixed course's complex stretch (issue 10) ----------------------------------------------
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


# -- route families (issue 11): fields a straight walk cannot cross -----------------------------
def _scatter_mines(canvas: _Canvas, *, cover: float, radius_min: float, radius_max: float,
                   x_range: tuple[float, float]) -> int:
    """Drop mines of uniform random radius over ``x_range`` until ``cover`` of it is MINE."""
    terrain, rng = canvas.terrain, canvas.rng
    width = terrain.size_m[1]
    apply = _add_mine(canvas)
    mean_area = math.pi * (radius_min ** 2 + radius_min * radius_max + radius_max ** 2) / 3
    count = int(round(cover * max(x_range[1] - x_range[0], 0.0) * width / mean_area))
    placed = 0
    for _ in range(count):
        radius = float(rng.uniform(radius_min, radius_max))
        x = float(rng.uniform(x_range[0] + radius, x_range[1] - radius))
        y = float(rng.uniform(radius, width - radius))
        if canvas.clear_of_start_and_goal(x, y, radius):
            apply(x, y, radius)
            placed += 1
    return placed


#: Families made for the route planner: a straight walk from the start pose cannot cross them,
#: and they are wider than the others (6 m x 3 m), so the straight-walk checks skip them.
ROUTE_FAMILIES = ('dense_minefield', 'mine_band')


@_register('dense_minefield')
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


@_register('mine_band')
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


# -- complex families (issue 10): terrain where the one-step heuristic is myopic ---------------
def _stripe(canvas: _Canvas, x0: float, x1: float, y0: float, y1: float, depth: float) -> None:
    """Sink every cell whose centre lies in ``[x0, x1) x [y0, y1)`` into a HOLE ``depth`` deep."""
    terrain = canvas.terrain
    inside = (canvas.x >= x0) & (canvas.x < x1) & (canvas.y >= y0) & (canvas.y < y1)
    terrain.classes[inside] = CellClass.HOLE
    terrain.elevation[inside] = np.minimum(terrain.elevation[inside], np.float32(-depth))


@_register('ditches')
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


@_register('clusters')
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


# -- specs --------------------------------------------------------------------------------------
def generator_parameters(name: str) -> dict[str, Any]:
    """Return the parameters of a generator and their defaults."""
    return {key: p.default for key, p in inspect.signature(GENERATORS[name]).parameters.items()}


def describe_generators() -> list[tuple[str, str, dict[str, Any]]]:
    """Return ``(name, summary, parameters)`` of every generator, for ``--list``."""
    return [(name, (inspect.getdoc(function) or '').splitlines()[0],
             generator_parameters(name)) for name, function in GENERATORS.items()]


def _convert(text: str, default: Any, where: str) -> Any:
    """Convert a spec value to the type of the parameter's default."""
    if isinstance(default, bool):
        lowered = text.lower()
        if lowered in ('1', 'true', 'yes', 'on'):
            return True
        if lowered in ('0', 'false', 'no', 'off'):
            return False
        raise ValueError(f'{where}: expected true or false, got {text!r}')
    if isinstance(default, str):
        # A range such as 'lo:hi'; the generator checks it.
        return text
    if isinstance(default, int):
        try:
            return int(text)
        except ValueError:
            raise ValueError(f'{where}: expected an integer, got {text!r}') from None
    try:
        value = float(text)
    except ValueError:
        raise ValueError(f'{where}: expected a number, got {text!r}') from None
    if not math.isfinite(value):
        raise ValueError(f'{where}: expected a finite number, got {text!r}')
    return value


def parse_spec(spec: str) -> tuple[str, dict[str, Any]]:
    """Split ``'NAME:key=value,...'`` into the generator name and typed keyword arguments."""
    name, _, rest = str(spec).strip().partition(':')
    name = name.strip().lower()
    if name not in GENERATORS:
        raise ValueError(f'unknown terrain generator {name!r} in {spec!r}; known: '
                         f'{", ".join(GENERATORS)} (or give a terrain .yaml file)')
    defaults = generator_parameters(name)
    params: dict[str, Any] = {}
    items = [part.strip() for part in rest.split(',')] if rest.strip() else []
    if '' in items:
        raise ValueError(f'{spec!r}: an empty item between commas; expected '
                         'NAME:key=value,key=value')
    for item in items:
        key, equals, value = item.partition('=')
        key = key.strip()
        if not equals or not key or not value.strip():
            raise ValueError(f'{spec!r}: expected key=value, got {item!r}')
        if key not in defaults:
            raise ValueError(f'{name}: unknown parameter {key!r}; accepted: '
                             f'{", ".join(defaults)}')
        if key in params:
            raise ValueError(f'{name}: parameter {key!r} given twice in {spec!r}')
        params[key] = _convert(value.strip(), defaults[key], f'{name}: {key}')
    return name, params


def generate(spec: str, *, seed: int | None = None) -> Terrain:
    """Generate the terrain a spec names; ``seed`` applies unless the spec has its own."""
    name, params = parse_spec(spec)
    if seed is not None:
        params.setdefault('seed', seed)
    try:
        return GENERATORS[name](**params)
    except ValueError as error:
        raise ValueError(f'{name}: {error}') from None


# -- the --terrain argument of every tool -------------------------------------------------------
def _is_file_argument(text: str) -> bool:
    """Return whether ``--terrain`` names a file rather than a generator spec."""
    return text.lower().endswith(('.yaml', '.yml')) or Path(text).expanduser().is_file()


def load_terrain_arg(file_or_spec: str | os.PathLike, *, start: Pose2D | None = None,
                     goal_x: float | None = None, seed: int | None = None) -> Terrain:
    """Load a terrain file or generate a spec, then apply ``--start`` / ``--goal-x``.

    An empty string is the shipped default course; ``seed`` only affects specs; a
    ``file://`` URL names a terrain file.
    """
    text = path_from_url(os.fspath(file_or_spec).strip())
    if not text:
        terrain = load_terrain(default_terrain_path())
    elif _is_file_argument(text):
        terrain = load_terrain(Path(text).expanduser())
    else:
        terrain = generate(text, seed=seed)
    return terrain.with_overrides(start=start, goal_x=goal_x)


def pose_argument(text: str) -> Pose2D:
    """Parse ``X,Y[,YAW]`` for argparse (an ArgumentTypeError carries the reason)."""
    try:
        return Pose2D.parse(text)
    except ValueError as error:
        # argparse names the option itself.
        raise argparse.ArgumentTypeError(str(error).removeprefix('--start: ')) from None


def add_terrain_arguments(parser: argparse.ArgumentParser, *,
                          default: str = '') -> argparse.ArgumentParser:
    """Add ``--terrain``, ``--seed``, ``--start`` and ``--goal-x`` to a tool's parser."""
    group = parser.add_argument_group('terrain')
    group.add_argument('--terrain', metavar='FILE_OR_SPEC', default=default,
                       help='map_server YAML file or generator spec such as '
                            "'minefield:density=2' (generators: "
                            f"{', '.join(GENERATORS)}); default: the shipped mixed course")
    group.add_argument('--seed', type=int, default=None,
                       help='seed of a generated terrain (a seed in the spec wins)')
    group.add_argument('--start', type=pose_argument, default=None, metavar='X,Y[,YAW]',
                       help="start pose in the map frame, overriding the terrain's")
    group.add_argument('--goal-x', type=finite_float, default=None, metavar='X',
                       help="goal line x in the map frame, overriding the terrain's")
    return parser


def terrain_from_args(args: argparse.Namespace, *,
                      parser: argparse.ArgumentParser | None = None) -> Terrain:
    """Return the terrain of parsed ``add_terrain_arguments`` options (errors via ``parser``)."""
    try:
        return load_terrain_arg(args.terrain or '', start=args.start, goal_x=args.goal_x,
                                seed=args.seed)
    except ValueError as error:  # TerrainError is a ValueError
        if parser is None:
            raise
        parser.error(str(error))
        raise  # parser.error exits; this keeps type checkers content
