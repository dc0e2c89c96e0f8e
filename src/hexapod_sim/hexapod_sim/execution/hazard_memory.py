"""The undercarriage's memory of hazards: within one walk a known mine never becomes safe.

Defence in depth under the map rules of :mod:`hexapod_terrain.map_guard`: whatever maps
come in (of any walk epoch, forged or not), the sim's interlock lets no foot land within the
safety margin of a cell it has seen as a mine, hole or obstacle, or of a mine disc it has
seen, since the walk was last restarted from the start pose.  An UNKNOWN cell may become
known (it is not remembered: the current map keeps it forbidden while it is unknown); a
known hazard may not become safe.  On a real robot the map would come from its sensors, and
the body must not forget a mine because a message said so; in the sim, a restart from the
start pose (:meth:`HazardMemory.restart`) is the only way a mine can disappear.

Pure numpy: no rclpy.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from hexapod_terrain.clearance import Clearance
from hexapod_terrain.grid import CellClass, Terrain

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

    @property
    def cells(self) -> int:
        """The number of hazard cells remembered (over every layout)."""
        return int(sum(np.count_nonzero(hazard_mask(r.terrain)) for r in self._records))

    def restart(self) -> None:
        """Forget everything: the walk starts again from the start pose."""
        self._records = []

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
        gaps = [float(np.asarray(r.clearance.gap(float(x), float(y))).item())
                for r in self._records]
        return min(gaps, default=float('inf'))

    def why_not(self, x: float, y: float) -> str:
        """Return why a foot may not land at ``(x, y)`` for a remembered hazard, or ''."""
        gap = self.gap(x, y)
        if gap >= self.safety_margin:
            return ''
        return (f'({x:.3f}, {y:.3f}) lies {gap:.4f} m from a hazard seen earlier in this walk '
                f'(at least {self.safety_margin:.3f} m; a hazard is forgotten only when the '
                'walk restarts from the start pose)')
