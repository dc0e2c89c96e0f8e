"""A simulated depth sensor on the kinematic backend: true elevation plus Gaussian noise.

It samples the centre of every cell inside its footprint (wider than the detector's: it
also sees the ground under and beside the body from its mast) and reports map points
``(x, y, z)``.  The PyBullet backend casts rays instead (hexapod_sim.sensing.raycast); both
give the mapping core the same :class:`DepthSamples`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math

import numpy as np

from .footprint import Footprint
from ..grid import Pose2D, Terrain

#: The default depth footprint: from behind the rear feet to past the detector's far edge.
DEPTH_FOOTPRINT = Footprint(near=-0.45, far=1.00, half_width=0.55)


@dataclass(frozen=True)
class DepthConfig:
    """Parameters of the simulated depth sensor."""

    #: Standard deviation of each elevation sample, metres.
    noise_sigma: float = 0.002
    #: The ground the sensor sees around the body.
    footprint: Footprint = field(default=DEPTH_FOOTPRINT)

    def __post_init__(self) -> None:
        """Reject a negative or non-finite noise."""
        if not (isinstance(self.noise_sigma, (int, float)) and math.isfinite(self.noise_sigma)
                and self.noise_sigma >= 0):
            raise ValueError(f'noise_sigma: expected a finite number >= 0, '
                             f'got {self.noise_sigma!r}')


@dataclass
class DepthSamples:
    """Elevation samples in the map frame, metres (equal-length 1-D arrays)."""

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray

    def __post_init__(self) -> None:
        """Reject arrays of different lengths or with NaN values."""
        self.x, self.y, self.z = (np.asarray(a, dtype=float).ravel()
                                  for a in (self.x, self.y, self.z))
        if not self.x.shape == self.y.shape == self.z.shape:
            raise ValueError(f'depth samples: x, y and z differ in length '
                             f'({self.x.size}, {self.y.size}, {self.z.size})')
        if not (np.all(np.isfinite(self.x)) and np.all(np.isfinite(self.y))
                and np.all(np.isfinite(self.z))):
            raise ValueError('depth samples: NaN or infinite values')


class DepthSensor:
    """The seeded kinematic depth sensor of one truth terrain."""

    def __init__(self, terrain: Terrain, config: DepthConfig | None = None, *,
                 seed: int | None = 0) -> None:
        """Keep the truth and draw the noise from one seeded generator."""
        self.terrain = terrain
        self.config = config or DepthConfig()
        self.rng = np.random.default_rng(seed)

    def scan(self, body: Pose2D) -> DepthSamples:
        """Sample the true elevation plus noise at every cell centre in the footprint."""
        cells = self.config.footprint.cells(self.terrain, body)
        rows, cols = np.nonzero(cells)
        x, y = self.terrain.cell_center(rows + 0.0, cols + 0.0)
        z = self.terrain.elevation[rows, cols].astype(float)
        if self.config.noise_sigma:
            z = z + self.rng.normal(0.0, self.config.noise_sigma, z.shape)
        return DepthSamples(np.asarray(x), np.asarray(y), z)
