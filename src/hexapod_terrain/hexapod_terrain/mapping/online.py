"""The mapping node's core: the sensors' messages of each stance fused into the map it publishes.

The simulator publishes, at each stance, the detector's reports, the swept footprint and the
depth samples, all stamped with the stance (and the stance's feet on ``/hexapod/footholds``).
:class:`OnlineMap` collects them by stamp, fuses each complete sweep into a
:class:`~.sensed_map.SensedMap` of the current walk epoch, and derives the footprint map the
controller walks on.  A cell of that map is

* 100 (MINE, HOLE, OBSTACLE): a hazard the robot's own sensors found: a cell a reported
  mine's disc covers, or a hole or rubble in the sensed elevation.  Once published it stays a
  hazard until the walk epoch ends (the guards refuse a map that frees it,
  :mod:`hexapod_terrain.map_guard`);
* -1 (UNKNOWN): not shown safe: never swept by both sensors, or its risk ``q_c`` still above
  the threshold of the risk bound (too few sweeps, or near a report);
* 0 (SAFE): swept, and within the risk bound per foothold (:mod:`.risk`).

So within an epoch a cell only goes UNKNOWN -> SAFE, UNKNOWN -> hazard or SAFE -> UNKNOWN /
hazard, by this core's own evidence.  Two rules keep the robot's planted feet representable
(a stance the walking model cannot represent would stop the walk): ground within a pad and
its margin of a planted foot that was published SAFE stays SAFE while the foot stands there,
and a report within the margin of a planted foot is published once no foot stands near it.
Neither frees anything; the simulator keeps every report of its own detector at once
(``hexapod_sim.execution.hazard_memory``), so no foot is ever placed near it.

Every mine report stays a mine disc of its estimated radius in the published terrain (the
markers), so the walking model keeps its margin from it whatever later sweeps say.

Pure numpy: no rclpy, no messages.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
import math
from typing import Any, Sequence

import numpy as np

from .sensed_map import blank_grid, SensedMap, SensedMapConfig
from ..footholds import FOOT_RADIUS, FOOTPRINT_HALF_EXTENT, SAFETY_MARGIN
from ..generators.canvas import START_CLEARANCE
from ..grid import CellClass, Mine, Terrain
from ..map_guard import HAZARD_CLASSES
from ..sensing.footprint import Footprint

#: Ground around the start pose that counts as cleared of mines (the robot was set down on
#: it), as in the model-level sensed walk: the robot's footprint plus START_CLEARANCE, the
#: rectangle every generator keeps SAFE and no mine disc touches.  It was 0.5 m either way,
#: wider than that guarantee: a mine 0.46 m ahead of the start lay in "cleared" ground that
#: no report could raise, and a held-out sensed walk put a foot 0.010 m from it.
START_AREA = Footprint(near=-(FOOTPRINT_HALF_EXTENT[0] + START_CLEARANCE),
                       far=FOOTPRINT_HALF_EXTENT[0] + START_CLEARANCE,
                       half_width=FOOTPRINT_HALF_EXTENT[1] + START_CLEARANCE)
#: The parts of one sweep, by the topic they come from.
SWEEP_PARTS = ('footprint', 'detections', 'depth')
#: Sweeps kept waiting for their missing parts (older ones are dropped).
PENDING_KEPT = 16


def polygon_cells(grid: Terrain, corners: Sequence[Sequence[float]]) -> np.ndarray:
    """Return the mask of cells whose centre lies inside a convex polygon (map frame, closed)."""
    points = np.asarray(corners, dtype=float)[:, :2]
    rows, cols = np.mgrid[0:grid.rows, 0:grid.cols]
    x, y = grid.cell_center(rows + 0.0, cols + 0.0)
    area = 0.5 * np.sum(points[:, 0] * np.roll(points[:, 1], -1)
                        - np.roll(points[:, 0], -1) * points[:, 1])
    sign = 1.0 if area >= 0 else -1.0
    inside = np.ones(grid.classes.shape, dtype=bool)
    for (x0, y0), (x1, y1) in zip(points, np.roll(points, -1, axis=0)):
        cross = (x1 - x0) * (y - y0) - (y1 - y0) * (x - x0)
        inside &= sign * cross >= -1e-9
    return inside


def disc_cells(grid: Terrain, mines: Sequence[Mine]) -> np.ndarray:
    """Return the mask of cells whose square meets one of the mine discs."""
    mask = np.zeros(grid.classes.shape, dtype=bool)
    half = grid.resolution / 2
    rows, cols = np.mgrid[0:grid.rows, 0:grid.cols]
    x, y = grid.cell_center(rows + 0.0, cols + 0.0)
    for mine in mines:
        gap = np.hypot(np.maximum(np.abs(x - mine.x) - half, 0.0),
                       np.maximum(np.abs(y - mine.y) - half, 0.0))
        mask |= gap <= mine.radius + 1e-12
    return mask


@dataclass
class _Parts:
    """The parts of one stamped sweep received so far."""

    values: dict[str, Any] = field(default_factory=dict)


class OnlineMap:
    """One walk epoch's map, fused from the sensors' messages (see the module docstring)."""

    def __init__(self, config: SensedMapConfig | None = None, *,
                 foot_radius: float = FOOT_RADIUS, safety_margin: float = SAFETY_MARGIN) -> None:
        """Start with no epoch: nothing is fused before :meth:`start_epoch`."""
        self.config = config or SensedMapConfig()
        self.foot_radius = float(foot_radius)
        self.safety_margin = float(safety_margin)
        self.map: SensedMap | None = None
        #: The walk epoch of the map, and the stamp of the newest sweep fused into it.
        self.epoch_ns: int | None = None
        self.stamp_ns: int | None = None
        #: The stance feet (x, y) by stamp, and the latest.
        self._feet: dict[int, list[tuple[float, float]]] = {}
        #: Stamps of the epoch's first sweep and first stance feet (sweeps before those feet
        #: were made at the start pose, before the robot stood: they have no feet).
        self._first_sweep_ns: int | None = None
        self._first_feet_ns: int | None = None
        self._pending: dict[int, _Parts] = {}
        self._published: Terrain | None = None
        self._mines: dict[Mine, None] = {}
        self._latched: np.ndarray | None = None
        self._latched_classes: np.ndarray | None = None

    # -- input ---------------------------------------------------------------------------------
    def start_epoch(self, survey: Terrain, epoch_ns: int) -> None:
        """Begin a new walk on ``survey``'s grid, start and goal (nothing else of it is read)."""
        self.map = SensedMap(blank_grid(survey), self.config)
        self.map.clear_area(START_AREA.cells(self.map.grid, survey.start_pose()))
        self.epoch_ns, self.stamp_ns = int(epoch_ns), None
        self._feet, self._pending = {}, {}
        self._first_sweep_ns = self._first_feet_ns = None
        self._published, self._mines = None, {}
        shape = self.map.grid.classes.shape
        self._latched = np.zeros(shape, dtype=bool)
        self._latched_classes = np.full(shape, CellClass.SAFE, dtype=np.uint8)

    def add_feet(self, stamp_ns: int, feet: Sequence[Sequence[float]]) -> bool:
        """Take the stance feet of ``stamp_ns``; return whether a sweep waiting for them was fused."""  # noqa: E501 (one-line summary; shortening would reword it)
        if self.map is None or self._first_sweep_ns is None or stamp_ns <= self._first_sweep_ns:
            # Feet from before the epoch's first sweep are the previous walk's last stance.
            return False
        if not self._feet:
            self._first_feet_ns = int(stamp_ns)
        self._feet[int(stamp_ns)] = [(float(p[0]), float(p[1])) for p in feet]
        for old in sorted(self._feet)[:-PENDING_KEPT]:
            del self._feet[old]
        return self._try_fuse(int(stamp_ns))

    def add(self, kind: str, stamp_ns: int, value: Any) -> bool:
        """Take one part of the sweep of ``stamp_ns``; return whether a sweep was fused.

        ``kind`` is 'footprint' (corners), 'detections' (rows x, y, z, radius, confidence) or
        'depth' ((x, y, z) arrays).  Parts of a sweep not newer than the last one fused, or
        before any epoch, are dropped.
        """
        if kind not in SWEEP_PARTS:
            raise ValueError(f'kind: expected one of {", ".join(SWEEP_PARTS)}, got {kind!r}')
        stamp = int(stamp_ns)
        if self.map is None or (self.stamp_ns is not None and stamp <= self.stamp_ns):
            return False
        self._pending.setdefault(stamp, _Parts()).values[kind] = value
        for old in sorted(self._pending)[:-PENDING_KEPT]:
            del self._pending[old]
        return self._try_fuse(stamp)

    def _try_fuse(self, stamp: int) -> bool:
        """Fuse the sweep of ``stamp`` if all its parts (and its feet, after the first) are in."""
        parts = self._pending.get(stamp)
        if parts is None or self.map is None or len(parts.values) < len(SWEEP_PARTS):
            return False
        # The sweeps at the start pose come before the robot stands: they have no feet.
        standing = self._first_feet_ns is not None and stamp >= self._first_feet_ns
        if standing and stamp not in self._feet:
            return False
        values = self._pending.pop(stamp).values
        for old in [s for s in self._pending if s < stamp]:
            del self._pending[old]
        scanned = polygon_cells(self.map.grid, values['footprint'])
        self.map.add_sweep(scanned, [(row[0], row[1], row[3]) for row in values['detections']])
        x, y, z = values['depth']
        self.map.add_depth(x, y, z)
        self.stamp_ns = stamp
        if self._first_sweep_ns is None:
            self._first_sweep_ns = stamp
        return True

    # -- output --------------------------------------------------------------------------------
    def feet(self) -> list[tuple[float, float]]:
        """Return the stance feet of the newest fused sweep ([] before the robot stands)."""
        return self._feet.get(self.stamp_ns, []) if self.stamp_ns is not None else []

    def terrain(self) -> Terrain:
        """Return the footprint map to publish now (see the module docstring)."""
        if self.map is None:
            raise ValueError('no walk epoch yet: the map has no grid')
        sensed = self.map.terrain()
        classes = sensed.classes.copy()
        classes[classes == CellClass.MINE] = CellClass.UNKNOWN  # above the bound: not shown safe
        feet = self.feet()
        for mine in self.map.detections:
            if mine not in self._mines and not self._near_feet(mine, feet):
                self._mines[mine] = None
        mines = tuple(self._mines)
        classes[disc_cells(self.map.grid, mines)] = CellClass.MINE
        if self._published is not None and feet:
            planted = self._planted_cells(feet) & (self._published.classes == CellClass.SAFE)
            classes[planted] = CellClass.SAFE
        hazards = np.isin(classes, [int(c) for c in HAZARD_CLASSES]) & ~self._latched
        self._latched_classes[hazards] = classes[hazards]
        self._latched |= hazards
        classes[self._latched] = self._latched_classes[self._latched]
        self._published = replace(sensed, classes=classes, elevation=sensed.elevation.copy(),
                                  mines=mines, metadata={})
        return self._published

    def probability_percent(self) -> np.ndarray:
        """Return the mine probability as OccupancyGrid values 0-100 (-1 never swept)."""
        if self.map is None:
            raise ValueError('no walk epoch yet: the map has no grid')
        return self.map.probability_percent()

    def _near_feet(self, mine: Mine, feet: list[tuple[float, float]]) -> bool:
        """Return whether a mine disc lies within a pad and its margin of a planted foot."""
        reach = self.foot_radius + self.safety_margin + mine.radius
        return any(math.hypot(mine.x - x, mine.y - y) < reach for x, y in feet)

    def _planted_cells(self, feet: list[tuple[float, float]]) -> np.ndarray:
        """Return the cells whose square lies within a pad and its margin of a planted foot."""
        reach = self.foot_radius + self.safety_margin
        return disc_cells(self.map.grid, [Mine(x, y, reach) for x, y in feet])
