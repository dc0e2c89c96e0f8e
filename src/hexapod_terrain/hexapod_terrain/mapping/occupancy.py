"""Bayesian occupancy mapping of mines in log-odds, at the terrain's resolution.

The hidden variable of cell ``c`` is ``m_c``: a mine's centre lies in the cell.  Its prior
is ``pi = 1 - exp(-rho * A)`` for an expected density ``rho`` of mines per m^2 and a cell
area ``A``.  One sweep of the detector reports a set ``Z`` of positions: each mine in the
footprint is reported with probability ``Pd`` at its position plus Gaussian noise ``sigma``,
and false alarms are a Poisson process of rate ``far`` per m^2.  For a scanned cell, the
likelihood ratio of the sweep between "a mine in c" and "no mine in c" is then

    LR_c = (1 - Pd) + Pd * sum_z g_c(z) / far

where ``g_c(z)`` is the density (per m^2) of a report at ``z`` of a mine uniform in cell
``c``: ``(1/A) * prod over both axes of [Phi((hi - z) / sigma) - Phi((lo - z) / sigma)]``
(for ``sigma = 0``: ``1/A`` inside the cell, 0 outside).  A sweep with no report near the
cell multiplies its odds by ``1 - Pd``; a report on it multiplies them by about
``Pd / (far * 2 pi sigma^2)``.  The log-odds update is ``l_c += log(LR_c)``.  Cells are
treated as independent and sweeps as independent given the truth (docs/sensing.md).

Shared explanation (``shared=True``, the default).  The formula above explains a report
either by a mine in ``c`` or by a false alarm, so every cell within about 4 sigma of a mine
reported ``k`` times is raised ``k`` times over: the disc of raised cells never shrinks, however
often the mine is seen.  A report can also come from a mine in a neighbouring cell, which
the map already believes in.  With that third explanation the ratio becomes the Bayes update
of the probability hypothesis density (the first moment of the mines' positions) for
Poisson false alarms:

    LR_c = (1 - Pd) + Pd * sum_z g_c(z) / kappa_c(z),
    kappa_c(z) = far + Pd * sum_{c' != c, c' scanned} g_c'(z) p_c'

(every term from the map before the sweep).  One report then adds about one mine's worth of
probability in all, spread over the cells its error covers, and ``k`` reports of one mine
concentrate it as a position estimate of error ``sigma / sqrt(k)`` does.  With
``sigma = 0`` both updates agree (no other cell can explain a report).  The sum of ``p_c``
over a region estimates the expected number of mines in it, which bounds the probability
of one there (Markov), so the union bound of :mod:`.risk` applies unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Iterable, Iterator

import numpy as np

from ..grid import Terrain

#: Log-odds are kept within +-LOG_ODDS_LIMIT: a probability of 1 or 0 is never reached, so
#: later evidence can always move it.
LOG_ODDS_LIMIT = 40.0
#: A report influences cells within this many sigmas (plus one cell) of it.
SIGMA_REACH = 5.0


@dataclass(frozen=True)
class DetectorModel:
    """What the map assumes of the detector (may differ from the sensor it runs with)."""

    #: Probability that a mine in the footprint is reported in one sweep (Pd).
    detection_probability: float = 0.98
    #: Standard deviation of a report's position, per axis, metres.
    position_sigma: float = 0.01
    #: False alarms per m^2 per sweep.
    false_alarm_rate: float = 0.5
    #: Standard deviation of a report's radius estimate, metres.
    radius_sigma: float = 0.005

    def __post_init__(self) -> None:
        """Reject values the log-odds update cannot use."""
        if not 0.0 <= self.detection_probability <= 1.0:
            raise ValueError(f'detection_probability: expected [0, 1], '
                             f'got {self.detection_probability!r}')
        for name in ('position_sigma', 'false_alarm_rate', 'radius_sigma'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f'{name}: expected a finite number >= 0, got {value!r}')


def logit(p: float) -> float:
    """Return the log-odds of a probability (clamped to the limit)."""
    if p <= 0:
        return -LOG_ODDS_LIMIT
    if p >= 1:
        return LOG_ODDS_LIMIT
    return max(-LOG_ODDS_LIMIT, min(LOG_ODDS_LIMIT, math.log(p / (1 - p))))


def cell_prior(density: float, resolution: float) -> float:
    """Return the prior probability that a cell holds a mine's centre at ``density`` per m^2."""
    return 1.0 - math.exp(-max(density, 0.0) * resolution * resolution)


class MineMap:
    """Per-cell log-odds of a mine, the number of sweeps of each cell, for one grid."""

    def __init__(self, grid: Terrain, model: DetectorModel | None = None, *,
                 prior: float = 0.0064, shared: bool = True) -> None:
        """Start every cell at the prior (``grid`` gives only the geometry: no truth is read)."""
        self.grid = grid
        self.model = model or DetectorModel()
        self.prior = float(prior)
        #: Explain a report by the mines of neighbouring cells too (module docstring).
        self.shared = bool(shared)
        self.log_odds = np.full(grid.classes.shape, logit(self.prior))
        self.scans = np.zeros(grid.classes.shape, dtype=np.int32)

    def probability(self) -> np.ndarray:
        """Return the mine probability of each cell."""
        return 1.0 / (1.0 + np.exp(-self.log_odds))

    def unreported(self) -> np.ndarray:
        """Return ``p(n_c)``: the probability of a mine its ``n_c`` sweeps all missed (bound)."""
        miss = 1.0 - self.model.detection_probability
        with np.errstate(divide='ignore'):
            step = math.log(miss) if miss > 0 else -np.inf
        log_odds = np.clip(logit(self.prior) + self.scans * step, -LOG_ODDS_LIMIT,
                           LOG_ODDS_LIMIT)
        return 1.0 / (1.0 + np.exp(-log_odds))

    def clear(self, mask: np.ndarray) -> None:
        """Mark cells as known to hold no mine (the start area the robot was set down on)."""
        self.log_odds[mask] = -LOG_ODDS_LIMIT
        self.scans[mask] = np.maximum(self.scans[mask], 1)

    def _report_windows(self, points: Iterable[tuple[float, float]]
                        ) -> Iterator[tuple[slice, slice, np.ndarray]]:
        """Yield, per report, the window of cells it reaches and ``g_c(z)`` on it (per m^2)."""
        grid = self.grid
        res = grid.resolution
        sigma = self.model.position_sigma
        reach = int(math.ceil(SIGMA_REACH * sigma / res)) + 1
        for x, y in points:
            gc, gr = grid.world_to_grid(x, y)
            gc, gr = float(gc), float(gr)
            col0, row0 = int(math.floor(gc)), int(math.floor(gr))
            if sigma == 0:
                if 0 <= row0 < grid.rows and 0 <= col0 < grid.cols:
                    yield (slice(row0, row0 + 1), slice(col0, col0 + 1),
                           np.full((1, 1), 1.0 / (res * res)))
                continue
            c_lo, c_hi = max(0, col0 - reach), min(grid.cols, col0 + reach + 1)
            r_lo, r_hi = max(0, row0 - reach), min(grid.rows, row0 + reach + 1)
            if c_lo >= c_hi or r_lo >= r_hi:
                continue
            cols = np.arange(c_lo, c_hi)
            rows = np.arange(r_lo, r_hi)
            # scipy.special costs ~0.6 CPU-s to import (its array-API layer loads all of
            # numpy): only a walk that has a report to spread pays it.
            from scipy.special import ndtr
            scale = sigma / res
            along = ndtr((cols + 1 - gc) / scale) - ndtr((cols - gc) / scale)
            across = ndtr((rows + 1 - gr) / scale) - ndtr((rows - gr) / scale)
            yield slice(r_lo, r_hi), slice(c_lo, c_hi), np.outer(across, along) / (res * res)

    def report_density(self, points: Iterable[tuple[float, float]]) -> np.ndarray:
        """Return ``sum_z g_c(z)`` for every cell (per m^2), see the module docstring."""
        total = np.zeros(self.grid.classes.shape)
        for rows, cols, density in self._report_windows(points):
            total[rows, cols] += density
        return total

    def explained_density(self, scanned: np.ndarray,
                          points: Iterable[tuple[float, float]]) -> np.ndarray:
        """Return ``sum_z g_c(z) / kappa_c(z)`` for every cell (shared explanation)."""
        pd, far = self.model.detection_probability, self.model.false_alarm_rate
        probability = np.where(scanned, self.probability(), 0.0)
        total = np.zeros(self.grid.classes.shape)
        for rows, cols, density in self._report_windows(points):
            own = pd * density * probability[rows, cols]
            # kappa_c(z): false alarms plus every other scanned cell's mines reported at z.
            kappa = far + float(own.sum()) - own
            with np.errstate(divide='ignore', invalid='ignore'):
                total[rows, cols] += np.where(density > 0, density / kappa, 0.0)
        return total

    def likelihood_ratio(self, scanned: np.ndarray,
                         points: Iterable[tuple[float, float]]) -> np.ndarray:
        """Return ``LR_c`` of one sweep over the scanned cells (1 elsewhere)."""
        pd, far = self.model.detection_probability, self.model.false_alarm_rate
        points = list(points)
        with np.errstate(divide='ignore', invalid='ignore'):
            if self.shared:
                ratio = (1.0 - pd) + pd * self.explained_density(scanned, points)
            elif far > 0:
                ratio = (1.0 - pd) + pd * self.report_density(points) / far
            else:
                ratio = np.where(self.report_density(points) > 0, np.inf, 1.0 - pd)
        return np.where(scanned, ratio, 1.0)

    def update(self, scanned: np.ndarray, points: Iterable[tuple[float, float]]) -> None:
        """Fuse one sweep: the cells it scanned and the positions it reported."""
        scanned = np.asarray(scanned, dtype=bool)
        if scanned.shape != self.log_odds.shape:
            raise ValueError(f"scanned mask: shape {scanned.shape} differs from the map's "
                             f'{self.log_odds.shape}')
        ratio = self.likelihood_ratio(scanned, list(points))
        with np.errstate(divide='ignore'):
            step = np.log(ratio)
        self.log_odds = np.clip(self.log_odds + step, -LOG_ODDS_LIMIT, LOG_ODDS_LIMIT)
        self.scans[scanned] += 1
