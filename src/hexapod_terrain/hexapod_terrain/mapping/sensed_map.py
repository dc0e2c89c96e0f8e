"""The footprint map as sensed: the mine map, the elevation map and the rules that join them.

A cell of the sensed :class:`~hexapod_terrain.grid.Terrain` is

* UNKNOWN when the detector has never swept it or the depth sensor has no sample of it;
* MINE when its risk ``q_c`` (:mod:`.risk`) is above the threshold of the risk bound;
* HOLE or OBSTACLE when its elevation lies more than ``step_limit`` below or above the mean
  of the sensed ground within ``reference_radius`` (holes and rubble come from the
  elevation, not from the truth's classes);
* SAFE otherwise.

Too steep or rough ground is left to the walking model's own tests on the sensed elevation
(roughness under a pad, step height).  With ``keep_detections`` every report the detector
ever made stays a mine disc of its estimated radius in the terrain: the walking model keeps
its margin from it even after later sweeps have lowered the cell's probability (the robot
does not forget a mine because a later sweep missed it).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Iterable

import numpy as np

from .elevation import ElevationMap
from .occupancy import cell_prior, DetectorModel, MineMap
from .radius import RadiusBounds, RadiusModel
from .risk import RiskBound
from ..grid import CellClass, Mine, Pose2D, Terrain


@dataclass(frozen=True)
class SensedMapConfig:
    """How the sensed map is built."""

    #: What the map assumes of the detector.
    detector: DetectorModel = field(default_factory=DetectorModel)
    #: Expected mines per m^2 of unswept ground (sets the prior): 16 is the densest field.
    prior_density: float = 16.0
    #: The bound on the probability of a mine within the margin of a foot pad.
    risk_per_foothold: float = 1e-4
    #: Largest mine radius the field may hold, metres.
    max_mine_radius: float = 0.06
    #: Elevation step from the surrounding ground that makes a hole or rubble, metres.
    step_limit: float = 0.04
    #: Radius of the surrounding ground a cell's elevation is compared with, metres.
    reference_radius: float = 0.15
    #: Keep every report as a mine disc (see the module docstring).
    keep_detections: bool = True
    #: Count a reported mine at its radius bound from the estimates (:mod:`.radius`), not
    #: at the largest radius.
    radius_estimates: bool = True
    #: Probability that a reported mine's radius exceeds its bound.
    radius_tail: float = 1e-7


def blank_grid(terrain: Terrain) -> Terrain:
    """Return a terrain with the geometry, start and goal of ``terrain`` and nothing else."""
    return Terrain(resolution=terrain.resolution, origin=terrain.origin,
                   classes=np.full(terrain.classes.shape, CellClass.UNKNOWN, dtype=np.uint8),
                   elevation=np.zeros(terrain.classes.shape, dtype=np.float32),
                   start=terrain.start, goal_x=terrain.goal_x, name=f'{terrain.name} (sensed)')


def box_mean(values: np.ndarray, weights: np.ndarray, cells: int) -> np.ndarray:
    """Return the weighted mean of ``values`` over each cell's square window of half-size ``cells``."""  # noqa: E501 (one-line summary; shortening would reword it)
    def box(grid: np.ndarray) -> np.ndarray:
        padded = np.pad(grid, ((cells + 1, cells), (cells + 1, cells)))
        total = padded.cumsum(0).cumsum(1)
        k = 2 * cells + 1
        return total[k:, k:] - total[:-k, k:] - total[k:, :-k] + total[:-k, :-k]
    weight = box(weights.astype(float))
    with np.errstate(invalid='ignore', divide='ignore'):
        return np.where(weight > 0, box(values * weights) / np.maximum(weight, 1e-12), 0.0)


class SensedMap:
    """The robot's own map of one field (its grid's geometry, no truth)."""

    def __init__(self, grid: Terrain, config: SensedMapConfig | None = None) -> None:
        """Start with every cell unswept at the prior."""
        self.grid = blank_grid(grid)
        self.config = config or SensedMapConfig()
        self.prior = cell_prior(self.config.prior_density, grid.resolution)
        self.mines = MineMap(self.grid, self.config.detector, prior=self.prior)
        self.elevation = ElevationMap(self.grid)
        self.risk = RiskBound(grid.resolution, self.config.risk_per_foothold,
                              max_mine_radius=self.config.max_mine_radius)
        model = self.config.detector
        self.radii = RadiusBounds(self.grid, RadiusModel(model.radius_sigma,
                                                         model.position_sigma,
                                                         self.config.radius_tail,
                                                         model.detection_probability),
                                  self.config.max_mine_radius)
        self._kept: dict[tuple, Mine] = {}
        self.sweeps = 0
        self._cached: Terrain | None = None

    @property
    def detections(self) -> list[Mine]:
        """Return the reports kept as mine discs (one per cell)."""
        return list(self._kept.values())

    # -- fusion -----------------------------------------------------------------------------
    def clear_area(self, mask: np.ndarray) -> None:
        """Mark cells as known clear of mines (where the robot was set down)."""
        self.mines.clear(np.asarray(mask, dtype=bool))
        self._cached = None

    def add_sweep(self, scanned: np.ndarray,
                  reports: Iterable[tuple[float, float, float]]) -> None:
        """Fuse one detector sweep: the scanned cells and the reports ``(x, y, radius)``."""
        reports = [(float(x), float(y), float(r)) for x, y, r in reports]
        for x, y, r in reports:
            if not all(np.isfinite((x, y, r))) or r < 0:
                raise ValueError(f'detection ({x}, {y}, radius {r}): NaN, infinite or '
                                 'negative value')
        self.mines.update(scanned, [(x, y) for x, y, _ in reports])
        for x, y, r in reports:
            self.radii.add(x, y, r)
        if self.config.keep_detections:
            for x, y, r in reports:
                # One kept disc per cell (the largest): repeated reports of one mine do not
                # pile up; a disc of the largest estimate covers the smaller ones' cells.
                cell = self.grid.cell_of(x, y)
                key = cell if cell is not None else (round(x, 3), round(y, 3))
                kept = self._kept.get(key)
                if kept is None or r > kept.radius:
                    self._kept[key] = Mine(x, y, r)
        self.sweeps += 1
        self._cached = None

    def add_depth(self, x: np.ndarray, y: np.ndarray, z: np.ndarray) -> None:
        """Fuse depth samples (map points, metres)."""
        self.elevation.update(x, y, z)
        self._cached = None

    # -- derived maps ----------------------------------------------------------------------------
    def swept(self) -> np.ndarray:
        """Return the cells both sensors have seen."""
        return (self.mines.scans > 0) & (self.elevation.count > 0)

    def probability(self) -> np.ndarray:
        """Return the per-cell mine probability."""
        return self.mines.probability()

    def mine_risk(self, *, reported_only: bool = False) -> np.ndarray:
        """Return ``q_c`` of every cell (:mod:`.risk`; ``reported_only``: reported mines)."""
        probability = self.probability()
        if not self.config.radius_estimates:
            if reported_only:
                # Only evidence of a mine (a report raised the cell above its prior) counts.
                probability = np.where(probability > self.prior * (1 + 1e-9), probability, 0.0)
            return self.risk.cell_risk(probability)
        unreported = self.mines.unreported()
        # Cells whose reported part could matter get their own radius bound; the others keep
        # the largest radius, which is always a valid bound (only a cost, never a risk).
        reported = probability - np.minimum(probability, unreported)
        near = reported > self.risk.threshold * 1e-3
        radius = self.radii.bounds(near, self.mines.scans)
        return self.risk.split_risk(probability, unreported, radius, self.config.radius_tail,
                                    reported_only=reported_only)

    def classes(self, *, optimistic: bool = False) -> np.ndarray:
        """Return the sensed foothold class of every cell (see the module docstring).

        ``optimistic`` counts only reported mines (cells above their prior) in the risk,
        and leaves unswept ground SAFE (for planning routes).
        """
        swept = self.swept()
        classes = np.full(swept.shape, CellClass.SAFE, dtype=np.uint8)
        mean = self.elevation.mean()
        cells = max(1, int(round(self.config.reference_radius / self.grid.resolution)))
        reference = box_mean(mean, swept, cells)
        step = self.config.step_limit
        classes[swept & (mean < reference - step)] = CellClass.HOLE
        classes[swept & (mean > reference + step)] = CellClass.OBSTACLE
        # Optimistic: only evidence of a mine counts; ground swept too few times yet is
        # assumed to clear, as unswept ground is.
        classes[self.mine_risk(reported_only=optimistic) > self.risk.threshold] = CellClass.MINE
        classes[~swept] = CellClass.SAFE if optimistic else CellClass.UNKNOWN
        return classes

    def terrain(self) -> Terrain:
        """Return the sensed terrain the walking model reads (cached until the next fusion)."""
        if self._cached is None:
            self._cached = replace(self.grid, classes=self.classes(),
                                   elevation=self.elevation.mean().astype(np.float32),
                                   mines=tuple(self.detections), metadata={})
        return self._cached

    def optimistic(self, body: Pose2D | None = None, near: float = 0.0) -> Terrain:
        """Return the sensed terrain with unswept ground SAFE (for planning routes).

        Within ``near`` metres of ``body`` the terrain is the sensed one: the robot plans its
        next turn on ground it knows.
        """
        sensed = self.terrain()
        classes = self.classes(optimistic=True)
        if body is not None and near > 0:
            row, col = np.mgrid[0:self.grid.rows, 0:self.grid.cols]
            x, y = self.grid.cell_center(row + 0.0, col + 0.0)
            close = np.hypot(x - body.x, y - body.y) <= near
            classes[close] = sensed.classes[close]
        return replace(sensed, classes=classes, elevation=sensed.elevation.copy(),
                       metadata={})

    def occupancy(self) -> np.ndarray:
        """Return the footprint map as OccupancyGrid values (0 safe, 100 forbidden, -1 unknown)."""  # noqa: E501 (one-line summary; shortening would reword it)
        return self.terrain().occupancy()

    def probability_percent(self) -> np.ndarray:
        """Return the mine probability as OccupancyGrid values 0-100 (-1 unswept)."""
        percent = np.rint(self.probability() * 100).astype(np.int8)
        percent[self.mines.scans == 0] = -1
        return percent
