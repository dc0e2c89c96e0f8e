"""The undercarriage's memory of hazards: within one walk a known mine never becomes safe.

Defence in depth under the map rules of :mod:`hexapod_terrain.map_guard`: whatever maps
come in (of any walk epoch, forged or not), the sim's interlock lets no foot land within the
safety margin of a cell it has seen as a mine, hole or obstacle, or of a mine disc it has
seen, since the walk was last restarted from the start pose.  An UNKNOWN cell may become
known (it is not remembered: the current map keeps it forbidden while it is unknown); a
known hazard may not become safe.  On a real robot the map would come from its sensors, and
the body must not forget a mine because a message said so; in the sim, a restart from the
start pose (:meth:`HazardMemory.restart`) is the only way a mine can disappear.

In a sensed walk (``map:=sensed``) the memory also keeps the robot's own evidence of the
walk epoch (:meth:`HazardMemory.remember_sweep`): every cell its detector has swept and every
report it made.  No received map can then make the interlock place a foot within the margin
of a report of its own detector, or on a cell the detector never swept
(:meth:`HazardMemory.why_not`); only a new walk epoch of the truth
(:meth:`HazardMemory.restart_sensing`) forgets them.

Pure numpy: no rclpy.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
import math
from typing import Sequence

import numpy as np

from hexapod_terrain.clearance import Clearance
from hexapod_terrain.grid import CellClass, Mine, Terrain

#: The cell classes remembered as hazards.
HAZARDS: tuple[CellClass, ...] = (CellClass.MINE, CellClass.HOLE, CellClass.OBSTACLE)


def hazard_mask(terrain: Terrain) -> np.ndarray:
    """Return True on the cells of ``terrain`` that are a mine, a hole or an obstacle."""
    return np.isin(terrain.classes, [int(c) for c in HAZARDS])


@dataclass
class _Record:
    """The hazards remembered on one grid layout, and their clearance test."""

    terrain: Terrain
    clearance: Clearance


class HazardMemory:
    """Every hazard seen during one walk, on every grid layout it was seen on."""

    def __init__(self, *, foot_radius: float, safety_margin: float) -> None:
        """Remember nothing yet; a foot pad of ``foot_radius`` keeps ``safety_margin`` (m)."""
        self.foot_radius = float(foot_radius)
        self.safety_margin = float(safety_margin)
        self._records: list[_Record] = []
        #: A sensed walk's own evidence: the grid, the cells swept, the reports and their test.
        self._scan_grid: Terrain | None = None
        self._scanned: np.ndarray | None = None
        self._reports: dict[Mine, None] = {}
        self._own: _Record | None = None

    @property
    def cells(self) -> int:
        """The number of hazard cells remembered (over every layout)."""
        return int(sum(np.count_nonzero(hazard_mask(r.terrain)) for r in self._records))

    def restart(self) -> None:
        """Forget the maps' hazards: the walk starts again from the start pose.

        A sensed walk's own evidence stays until :meth:`restart_sensing` (a new walk epoch).
        """
        self._records = []

    def restart_sensing(self, grid: Terrain) -> None:
        """Begin a sensed walk on ``grid``'s layout: nothing swept, nothing reported yet."""
        self._scan_grid = replace(grid, classes=np.full(grid.classes.shape, CellClass.SAFE,
                                                        dtype=np.uint8),
                                  elevation=np.zeros(grid.classes.shape, dtype=np.float32),
                                  mines=(), metadata={})
        self._scanned = np.zeros(grid.classes.shape, dtype=bool)
        self._reports, self._own = {}, None

    @property
    def sensing(self) -> bool:
        """Whether the memory keeps a sensed walk's own evidence."""
        return self._scanned is not None

    def remember_sweep(self, scanned: np.ndarray, reports: Sequence[Mine]) -> None:
        """Add one sweep of the sim's own detector: the cells it swept and its reports."""
        if self._scanned is None or self._scan_grid is None:
            raise ValueError('remember_sweep: no sensed walk begun (restart_sensing)')
        self._scanned |= np.asarray(scanned, dtype=bool)
        new = [m for m in reports if m not in self._reports]
        if new:
            self._reports.update(dict.fromkeys(new))
            self._own = self._record(replace(self._scan_grid, mines=tuple(self._reports)))

    def unscanned(self, x: float, y: float) -> bool:
        """Return whether a pad centred at ``(x, y)`` touches a cell the detector never swept."""
        grid, scanned = self._scan_grid, self._scanned
        if grid is None or scanned is None:
            return False
        res, reach = grid.resolution, self.foot_radius
        span = int(math.ceil(reach / res)) + 1
        cell = grid.cell_of(x, y)
        if cell is None:
            return True
        row, col = cell
        for r in range(row - span, row + span + 1):
            for c in range(col - span, col + span + 1):
                cx, cy = grid.cell_center(r, c)
                gap = math.hypot(max(abs(cx - x) - res / 2, 0.0), max(abs(cy - y) - res / 2, 0.0))
                if gap > reach:
                    continue
                if not (0 <= r < grid.rows and 0 <= c < grid.cols) or not scanned[r, c]:
                    return True
        return False

    def remember(self, terrain: Terrain) -> None:
        """Add the hazards of ``terrain`` (its hazard cells and mine discs) to the memory."""
        mask = hazard_mask(terrain)
        for index, record in enumerate(self._records):
            old = record.terrain
            if (old.resolution, old.origin, old.classes.shape) != (
                    terrain.resolution, terrain.origin, terrain.classes.shape):
                continue
            merged = hazard_mask(old) | mask
            classes = np.where(hazard_mask(old), old.classes,
                               np.where(mask, terrain.classes, CellClass.SAFE)).astype(np.uint8)
            mines = tuple(dict.fromkeys((*old.mines, *terrain.mines)))
            if np.array_equal(merged, hazard_mask(old)) and len(mines) == len(old.mines):
                return
            self._records[index] = self._record(replace(old, classes=classes, mines=mines))
            return
        classes = np.where(mask, terrain.classes, CellClass.SAFE).astype(np.uint8)
        self._records.append(self._record(replace(
            terrain, classes=classes, elevation=terrain.elevation.copy(),
            mines=tuple(terrain.mines), metadata=dict(terrain.metadata))))

    def _record(self, terrain: Terrain) -> _Record:
        return _Record(terrain, Clearance(terrain, foot_radius=self.foot_radius,
                                          safety_margin=self.safety_margin, edge=False))

    def gap(self, x: float, y: float) -> float:
        """Return the gap in metres from a pad centred there to the nearest remembered hazard."""
        records = self._records + ([self._own] if self._own is not None else [])
        gaps = [float(np.asarray(r.clearance.gap(float(x), float(y))).item())
                for r in records]
        return min(gaps, default=float('inf'))

    def why_not(self, x: float, y: float) -> str:
        """Return why a foot may not land at ``(x, y)`` for a remembered hazard, or ''."""
        if self.unscanned(x, y):
            return (f'({x:.3f}, {y:.3f}): the pad would touch ground the mine detector never '
                    'swept in this walk')
        gap = self.gap(x, y)
        if gap >= self.safety_margin:
            return ''
        return (f'({x:.3f}, {y:.3f}) lies {gap:.4f} m from a hazard seen earlier in this walk '
                f'(at least {self.safety_margin:.3f} m; a hazard is forgotten only when the '
                'walk restarts from the start pose)')
