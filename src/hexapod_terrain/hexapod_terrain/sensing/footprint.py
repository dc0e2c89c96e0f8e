"""The ground a sensor covers: a rectangle fixed to the body, and the cells it scans."""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from ..grid import Pose2D, Terrain


@dataclass(frozen=True)
class Footprint:
    """A rectangle in the body frame: ``near``..``far`` ahead, ``half_width`` either side, m."""

    near: float
    far: float
    half_width: float

    def __post_init__(self) -> None:
        """Reject an empty or non-finite rectangle."""
        values = (self.near, self.far, self.half_width)
        if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in values):
            raise ValueError(f'footprint: expected finite numbers, got {values}')
        if self.far <= self.near or self.half_width <= 0:
            raise ValueError(f'footprint: expected near < far and half_width > 0, '
                             f'got {self.near}..{self.far} m, half width {self.half_width} m')

    @property
    def area(self) -> float:
        """Return the area of the rectangle, m^2."""
        return (self.far - self.near) * 2 * self.half_width

    def polygon(self, body: Pose2D) -> list[tuple[float, float]]:
        """Return the rectangle's four corners in the map frame, counter-clockwise."""
        cos, sin = math.cos(body.yaw), math.sin(body.yaw)
        corners = ((self.near, -self.half_width), (self.far, -self.half_width),
                   (self.far, self.half_width), (self.near, self.half_width))
        return [(body.x + cos * u - sin * v, body.y + sin * u + cos * v) for u, v in corners]

    def contains(self, body: Pose2D, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Return whether map points lie inside the rectangle (closed) of a body pose."""
        dx = np.asarray(x, dtype=float) - body.x
        dy = np.asarray(y, dtype=float) - body.y
        cos, sin = math.cos(body.yaw), math.sin(body.yaw)
        along, across = cos * dx + sin * dy, -sin * dx + cos * dy
        return ((along >= self.near) & (along <= self.far)
                & (np.abs(across) <= self.half_width))

    def cells(self, terrain: Terrain, body: Pose2D) -> np.ndarray:
        """Return the mask of the cells whose centre lies inside the rectangle."""
        mask = np.zeros(terrain.classes.shape, dtype=bool)
        corners = np.array(self.polygon(body))
        gc, gr = terrain.world_to_grid(corners[:, 0], corners[:, 1])
        # Only the cells of the corners' bounding box can hold a centre inside.
        c0, c1 = max(0, int(np.floor(gc.min())) - 1), min(terrain.cols, int(np.ceil(gc.max())) + 1)
        r0, r1 = max(0, int(np.floor(gr.min())) - 1), min(terrain.rows, int(np.ceil(gr.max())) + 1)
        if c0 >= c1 or r0 >= r1:
            return mask
        row, col = np.mgrid[r0:r1, c0:c1]
        x, y = terrain.cell_center(row + 0.0, col + 0.0)
        mask[r0:r1, c0:c1] = self.contains(body, x, y)
        return mask
