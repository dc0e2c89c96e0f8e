"""Upper bounds on the radius of a reported mine, from the detector's radius estimates.

The detector reports a mine's radius as ``r_hat = max(floor, r + n)`` with ``n`` Gaussian of
standard deviation ``sigma_r`` (``radius_sigma``), independent between reports, and its
position with Gaussian noise ``sigma`` per axis.  So ``r_hat >= r + n`` always (the floor
only raises an estimate), and for ``m`` reports of one mine the mean of their estimates is
at least ``r + N(0, sigma_r^2 / m)``.

Bound of a cell.  Let ``Z(c)`` be the reports within the gate ``G`` of cell ``c``'s square.
A mine centred in ``c`` that the detector reported at least once has a set ``S`` of ``m >= 1``
own reports; each lies within ``G`` of its centre, hence of ``c``'s square, except with
probability ``exp(-G^2 / (2 sigma^2))`` (the Rayleigh tail).  Whatever ``S`` is, the mean of
its estimates is at most the mean of the ``m`` largest estimates in ``Z(c)``, so

    rho_c = max over m = 1..|Z(c)| of [ mean of the m largest r_hat in Z(c) + k sigma_r / sqrt(m) ]

is at least ``mean(r_hat over S) + k sigma_r / sqrt(|S|) >= r`` unless the mean noise of the
mine's own reports falls below ``-k sigma_r / sqrt(m)`` (probability ``Phi(-k)``) or its
first report falls outside the gate.  No association of reports to mines is needed: reports
of other mines and false alarms in ``Z(c)`` can only raise ``rho_c``.  With ``k`` and ``G``
chosen so that each failure has probability ``tail / 2``, the bound fails for a reported
mine with probability at most ``tail`` over the detector's noise (:mod:`.risk` counts that
in the risk of a foothold).  ``rho_c`` is capped at the survey's largest radius, and a cell
with no report in its gate gets the largest radius.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from ..grid import Terrain


def normal_quantile(upper: float) -> float:
    """Return ``k`` with ``P(N(0, 1) > k) = upper`` (bisection on erfc; no scipy)."""
    if not 0 < upper < 0.5:
        raise ValueError(f'upper tail: expected a probability in (0, 0.5), got {upper!r}')
    low, high = 0.0, 40.0
    for _ in range(200):
        mid = (low + high) / 2
        if 0.5 * math.erfc(mid / math.sqrt(2)) > upper:
            low = mid
        else:
            high = mid
    return high


def fused_bound(estimates: np.ndarray, k: float, radius_sigma: float) -> float:
    """Return ``max_m mean(m largest estimates) + k sigma_r / sqrt(m)`` (module docstring)."""
    ordered = np.sort(np.asarray(estimates, dtype=float))[::-1]
    if ordered.size == 0:
        raise ValueError('fused_bound: no estimates')
    m = np.arange(1, ordered.size + 1)
    return float(np.max(np.cumsum(ordered) / m + k * radius_sigma / np.sqrt(m)))


@dataclass(frozen=True)
class RadiusModel:
    """The radius noise the map assumes, and the tail it allows a bound to fail with."""

    #: Standard deviation of a report's radius estimate, metres.
    radius_sigma: float = 0.005
    #: Standard deviation of a report's position per axis, metres.
    position_sigma: float = 0.01
    #: Probability that a reported mine's radius exceeds its bound (module docstring).
    tail: float = 1e-7

    def __post_init__(self) -> None:
        """Reject a tail outside (0, 1) or negative noise."""
        if not 0 < self.tail < 1:
            raise ValueError(f'radius tail: expected a probability in (0, 1), got {self.tail!r}')
        for name in ('radius_sigma', 'position_sigma'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f'{name}: expected a finite number >= 0, got {value!r}')

    @property
    def k(self) -> float:
        """Return the radius noise multiple: ``Phi(-k) = tail / 2``."""
        return normal_quantile(self.tail / 2)

    @property
    def gate(self) -> float:
        """Return ``G``: a report falls farther from its mine with probability ``tail / 2``."""
        return self.position_sigma * math.sqrt(2 * math.log(2 / self.tail))


class RadiusBounds:
    """The reports of one map and the radius bound ``rho_c`` of its cells (cached)."""

    def __init__(self, grid: Terrain, model: RadiusModel, max_radius: float) -> None:
        """Start with no report: every cell's bound is the largest radius."""
        self.grid = grid
        self.model = model
        self.max_radius = float(max_radius)
        self._k = model.k
        self._reach = int(math.ceil(model.gate / grid.resolution)) + 1
        self._by_cell: dict[tuple[int, int], list[float]] = {}
        self._points: dict[tuple[int, int], list[tuple[float, float]]] = {}
        self._bound = np.full(grid.classes.shape, np.nan)

    def add(self, x: float, y: float, radius: float) -> None:
        """Take one report; the cells within its gate are recomputed when next asked."""
        col, row = (int(math.floor(float(v))) for v in self.grid.world_to_grid(x, y))
        self._by_cell.setdefault((row, col), []).append(float(radius))
        self._points.setdefault((row, col), []).append((float(x), float(y)))
        reach = self._reach
        self._bound[max(0, row - reach):max(0, row + reach + 1),
                    max(0, col - reach):max(0, col + reach + 1)] = np.nan

    def _in_gate(self, row: int, col: int) -> list[float]:
        """Return the estimates of the reports within the gate of cell ``(row, col)``."""
        half = self.grid.resolution / 2
        cx, cy = self.grid.cell_center(row + 0.0, col + 0.0)
        gate = self.model.gate + 1e-12
        found = []
        reach = self._reach
        for r in range(row - reach, row + reach + 1):
            for c in range(col - reach, col + reach + 1):
                for (x, y), estimate in zip(self._points.get((r, c), ()),
                                            self._by_cell.get((r, c), ())):
                    gap = math.hypot(max(abs(x - float(cx)) - half, 0.0),
                                     max(abs(y - float(cy)) - half, 0.0))
                    if gap <= gate:
                        found.append(estimate)
        return found

    def bounds(self, cells: np.ndarray) -> np.ndarray:
        """Return ``rho_c`` of every cell (the largest radius outside ``cells``)."""
        result = np.full(self.grid.classes.shape, self.max_radius)
        todo = np.argwhere(cells & np.isnan(self._bound))
        for row, col in todo:
            found = self._in_gate(int(row), int(col))
            self._bound[row, col] = (min(self.max_radius,
                                         fused_bound(np.array(found), self._k,
                                                     self.model.radius_sigma))
                                     if found else self.max_radius)
        known = cells & ~np.isnan(self._bound)
        result[known] = self._bound[known]
        return result
