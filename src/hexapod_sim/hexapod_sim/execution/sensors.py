"""The robot's own sensors in the simulator: a mine-detector sweep and depth samples per stance.

The mine detector (:class:`hexapod_terrain.sensing.MineDetector`: a strip ahead of the body,
detection probability, position noise, false alarms) and the depth sensor
(:class:`hexapod_terrain.sensing.DepthSensor`: the elevation plus noise around the body) read
the terrain the simulator was built from, the truth; what they report (:class:`SensorReport`)
is what the sim node publishes on ``/hexapod/detections``, ``/hexapod/scan_footprint`` and
``/hexapod/depth_points``, once at the start stance and after every executed step.  Both are
seeded (``sensor_seed``) and start again with each walk, so a walk's reports repeat.  The
controller does not read them yet: it walks the footprint map (issue 18).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hexapod_terrain.grid import Pose2D, Terrain
from hexapod_terrain.sensing import DepthSensor, MineDetector


@dataclass(frozen=True)
class SensorReport:
    """What the sensors report at one stance (map frame, metres)."""

    stamp_ns: int
    #: The detector's swept footprint, its corners in order.
    footprint: tuple[tuple[float, float], ...]
    #: One row per report: x, y, z, radius estimate, confidence.
    detections: tuple[tuple[float, float, float, float, float], ...]
    #: Depth samples, one row per sample: x, y, z.
    depth: np.ndarray


class Sensors:
    """The detector and the depth sensor of one walk on one terrain."""

    def __init__(self, terrain: Terrain, seed: int = 0) -> None:
        """Seed the detector with ``seed`` and the depth sensor with ``seed + 1``."""
        self.terrain = terrain
        self.detector = MineDetector(terrain, seed=seed)
        self.depth = DepthSensor(terrain, seed=seed + 1)

    def sweep(self, body: Pose2D, stamp_ns: int) -> SensorReport:
        """Sweep both sensors once at ``body``; the report carries ``stamp_ns``."""
        scan = self.detector.scan(body)
        rows = tuple((d.x, d.y, self._ground(d.x, d.y), d.radius, d.confidence)
                     for d in scan.detections)
        samples = self.depth.scan(body)
        return SensorReport(stamp_ns=stamp_ns,
                            footprint=tuple((float(x), float(y)) for x, y in scan.polygon),
                            detections=rows,
                            depth=np.column_stack([samples.x, samples.y, samples.z]))

    def _ground(self, x: float, y: float) -> float:
        """Return the true elevation under a point (0 off the grid)."""
        cell = self.terrain.cell_of(x, y)
        return 0.0 if cell is None else float(self.terrain.elevation[cell])
