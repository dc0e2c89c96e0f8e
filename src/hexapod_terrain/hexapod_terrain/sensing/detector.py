"""A simulated mine detector: detections, false alarms and the scanned cells of one sweep.

The head sweeps a :class:`~.footprint.Footprint` ahead of the body once per step.  Per true
mine whose centre lies inside it: detected with probability ``detection_probability`` (Pd),
reported at its true position plus Gaussian noise of ``position_sigma`` per axis, with a
radius estimate (true radius plus Gaussian noise ``radius_sigma``).  False alarms: a Poisson
process of ``false_alarm_rate`` per m^2 scanned, uniform over the footprint, each with a
radius drawn from ``false_alarm_radius``.  Every cell whose centre lies in the footprint is
scanned.  Sweeps are independent given the truth (a mine missed once is found with Pd the
next time): the mapping core and the risk bound assume the same (docs/sensing.md says what
changes when they are not).

The defaults: a strip from 0.35 m to 0.90 m ahead of the body centre (the front feet reach
0.42 m ahead, so the ground a front foot lands on has been swept before it lands) and 0.50 m
either side (both foot tracks at 0.30 m, their lateral reach of 0.04 m, and the feet's sweep
of a turn in place); Pd 0.98, sigma 0.01 m, 0.5 false alarms per m^2.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math

import numpy as np

from .footprint import Footprint
from ..grid import CellClass, disc_mask, Mine, Pose2D, Terrain

#: The default detector footprint (see the module docstring).
DETECTOR_FOOTPRINT = Footprint(near=0.35, far=0.90, half_width=0.50)


@dataclass(frozen=True)
class DetectorConfig:
    """Parameters of the simulated mine detector."""

    #: Probability that a mine inside the footprint is reported in one sweep (Pd).
    detection_probability: float = 0.98
    #: Standard deviation of the reported position, per axis, metres.
    position_sigma: float = 0.01
    #: False alarms per square metre scanned, per sweep.
    false_alarm_rate: float = 0.5
    #: Standard deviation of the radius estimate, metres.
    radius_sigma: float = 0.005
    #: Radii of false alarms: uniform between these, metres.
    false_alarm_radius: tuple[float, float] = (0.02, 0.04)
    #: Mines smaller than this are detected with ``small_detection_probability`` (m; 0: none).
    small_radius: float = 0.0
    #: Pd of mines below ``small_radius`` (a small or deep mine is harder to find).
    small_detection_probability: float = 0.9
    #: The ground swept ahead of the body.
    footprint: Footprint = field(default=DETECTOR_FOOTPRINT)

    def __post_init__(self) -> None:
        """Reject parameters outside their ranges with one clear message."""
        for name in ('detection_probability', 'small_detection_probability'):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and 0.0 <= value <= 1.0):
                raise ValueError(f'{name}: expected a probability in [0, 1], got {value!r}')
        for name in ('position_sigma', 'false_alarm_rate', 'radius_sigma', 'small_radius'):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ValueError(f'{name}: expected a finite number >= 0, got {value!r}')
        low, high = self.false_alarm_radius
        if not 0 < low <= high:
            raise ValueError(f'false_alarm_radius: expected 0 < low <= high, '
                             f'got {self.false_alarm_radius!r}')

    def pd_of(self, radius: float) -> float:
        """Return the detection probability of a mine of ``radius``."""
        if radius < self.small_radius:
            return self.small_detection_probability
        return self.detection_probability


@dataclass(frozen=True)
class Detection:
    """One reported mine: map position and radius estimate, metres."""

    x: float
    y: float
    radius: float
    #: The detector's confidence in [0, 1] (its Pd for a report of that radius).
    confidence: float = 1.0
    #: Truth, for evaluation only (never published): the report is a false alarm.
    false_alarm: bool = False
    #: Truth, for evaluation only: index of the true mine reported (-1: a false alarm).
    source: int = -1


@dataclass
class Scan:
    """One sweep: the body pose, the footprint's corners, the cells scanned and the reports."""

    body: Pose2D
    polygon: list[tuple[float, float]]
    scanned: np.ndarray
    detections: list[Detection]


def truth_mines(terrain: Terrain) -> list[Mine]:
    """Return the true mines: the terrain's discs, and one per MINE cell no disc touches.

    Some generators mark solid patches of mine cells without discs (a blocked patch); each
    such cell counts as a mine of half the cell size at its centre.
    """
    mines = list(terrain.mines)
    covered = np.zeros(terrain.classes.shape, dtype=bool)
    for mine in terrain.mines:
        covered |= disc_mask(terrain, mine.x, mine.y, mine.radius)
    loose = np.argwhere((terrain.classes == CellClass.MINE) & ~covered)
    if loose.size:
        x, y = terrain.cell_center(loose[:, 0] + 0.0, loose[:, 1] + 0.0)
        half = terrain.resolution / 2
        mines += [Mine(float(a), float(b), half) for a, b in zip(np.ravel(x), np.ravel(y))]
    return mines


class MineDetector:
    """The seeded detector of one truth terrain (see the module docstring)."""

    def __init__(self, terrain: Terrain, config: DetectorConfig | None = None, *,
                 seed: int | None = 0) -> None:
        """Keep the truth and draw every sweep from one seeded generator."""
        self.terrain = terrain
        self.config = config or DetectorConfig()
        self.rng = np.random.default_rng(seed)
        mines = truth_mines(terrain)
        self.mines = mines
        self._x = np.array([m.x for m in mines], dtype=float)
        self._y = np.array([m.y for m in mines], dtype=float)
        self._r = np.array([m.radius for m in mines], dtype=float)

    def scan(self, body: Pose2D) -> Scan:
        """Sweep the footprint of ``body`` once and return what the detector reports."""
        config, rng = self.config, self.rng
        footprint = config.footprint
        inside = footprint.contains(body, self._x, self._y)
        detections = []
        for index in np.flatnonzero(inside):
            radius = float(self._r[index])
            pd = config.pd_of(radius)
            if rng.random() >= pd:
                continue
            dx, dy = rng.normal(0.0, config.position_sigma, 2) if config.position_sigma else (
                0.0, 0.0)
            estimate = max(0.005, radius + float(rng.normal(0.0, config.radius_sigma)))
            detections.append(Detection(float(self._x[index] + dx), float(self._y[index] + dy),
                                        estimate, confidence=pd, source=int(index)))
        count = int(rng.poisson(config.false_alarm_rate * footprint.area))
        cos, sin = math.cos(body.yaw), math.sin(body.yaw)
        low, high = config.false_alarm_radius
        for _ in range(count):
            u = float(rng.uniform(footprint.near, footprint.far))
            v = float(rng.uniform(-footprint.half_width, footprint.half_width))
            detections.append(Detection(body.x + cos * u - sin * v, body.y + sin * u + cos * v,
                                        float(rng.uniform(low, high)),
                                        confidence=config.detection_probability,
                                        false_alarm=True))
        return Scan(body, footprint.polygon(body), footprint.cells(self.terrain, body),
                    detections)
