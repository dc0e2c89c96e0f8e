"""Measures of a sensed walk against the truth (evaluation only: the walk never reads them).

The gap of a foot is the distance from its pad's edge to the nearest true mine disc; a foot
is within the margin when the gap is below the safety margin (0.02 m).
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from hexapod_terrain.footholds import SAFETY_MARGIN
from hexapod_terrain.grid import Mine, Terrain
from hexapod_terrain.sensing import Scan

#: Pads measured at once (a block of pads times every mine stays small in memory).
BLOCK = 2048


class TruthGauge:
    """Counts detections, false alarms, missed mines and the feet's true gaps."""

    def __init__(self, truth: Terrain, mines: Sequence[Mine], *, foot_radius: float,
                 safety_margin: float = SAFETY_MARGIN) -> None:
        """Index the true mines of ``truth``."""
        self.truth = truth
        self.mines = list(mines)
        self.foot_radius = foot_radius
        self.safety_margin = safety_margin
        self._centres = np.array([(m.x, m.y) for m in self.mines]).reshape(-1, 2)
        self._radii = np.array([m.radius for m in self.mines])
        self.detected = np.zeros(len(self.mines), dtype=bool)
        self.swept = np.zeros(truth.classes.shape, dtype=bool)
        self.detections = 0
        self.false_alarms = 0
        self.gaps: list[float] = []

    def add_scan(self, scan: Scan) -> None:
        """Count one sweep's reports and the ground it covered."""
        self.swept |= scan.scanned
        for detection in scan.detections:
            self.detections += 1
            if detection.false_alarm:
                self.false_alarms += 1
            elif 0 <= detection.source < len(self.mines):
                self.detected[detection.source] = True

    def gap(self, x: float, y: float) -> float:
        """Return the gap from a pad at ``(x, y)`` to the nearest true mine disc, metres."""
        return float(self.gaps_of(np.array([x]), np.array([y]))[0])

    def gaps_of(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Return :meth:`gap` of many pads at once."""
        x, y = np.ravel(np.asarray(x, dtype=float)), np.ravel(np.asarray(y, dtype=float))
        if not self.mines or x.size == 0:
            return np.full(x.shape, math.inf)
        out = np.empty(x.shape)
        mx, my = self._centres[:, 0], self._centres[:, 1]
        for start in range(0, x.size, BLOCK):
            bx, by = x[start:start + BLOCK, None], y[start:start + BLOCK, None]
            edge = np.hypot(bx - mx, by - my) - self._radii
            out[start:start + BLOCK] = edge.min(axis=1) - self.foot_radius
        return out

    def add_landing(self, x: float, y: float) -> None:
        """Measure one foot landing."""
        self.gaps.append(self.gap(x, y))

    def missed(self) -> int:
        """Return the true mines whose centre lies on swept ground and were never reported."""
        count = 0
        for index, mine in enumerate(self.mines):
            cell = self.truth.cell_of(mine.x, mine.y)
            if cell is not None and self.swept[cell] and not self.detected[index]:
                count += 1
        return count

    def summary(self) -> dict[str, Any]:
        """Return the measures as plain values."""
        gaps = np.array(self.gaps) if self.gaps else np.array([math.inf])
        smallest = float(gaps.min())
        return {'detections': self.detections, 'false_alarms': self.false_alarms,
                'true_mines_swept': int(sum(
                    1 for m in self.mines if (c := self.truth.cell_of(m.x, m.y)) is not None
                    and self.swept[c])),
                'missed_mines': self.missed(), 'landings': len(self.gaps),
                'feet_within_margin': int(np.count_nonzero(gaps < self.safety_margin - 1e-9)),
                'min_true_gap': smallest if math.isfinite(smallest) else None}
