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
of other mines and false alarms in ``Z(c)`` can only raise ``rho_c``.

Sweeps of the cell.  The maximum over ``m`` from 1 lets a lone large estimate nearby decide
the bound of a mine seen six times.  A mine centred in ``c`` swept ``n`` times has
``Binomial(n, Pd)`` own reports; counting one sweep fewer (a mine centre near the strip's
edge may lie outside it when its cell's centre is in, the approximation the sweep count
makes throughout), each sweep independently gives it an own report inside the gate with
probability ``Pd (1 - g)``, ``g = exp(-G^2 / (2 sigma^2))``, so it has fewer than ``m0`` of
them with probability ``P(Binomial(n - 1, Pd (1 - g)) < m0)``.  So the maximum runs over
``m >= m0(n)``, the largest ``m0`` whose binomial tail is within ``tail / 3`` (1 when ``n`` is
small); with fewer than ``m0`` reports in the gate it runs from 1.

With ``k`` and ``G`` chosen so that ``Phi(-k) = g = tail / 3``, the bound fails for a
reported mine (radius tail, first report outside the gate, too few own reports in it) with
probability at most ``tail`` over the detector's noise (:mod:`.risk` counts that in the risk
of a foothold).  ``rho_c`` is capped
at the survey's largest radius, and a cell with no report in its gate gets the largest
radius.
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


def fused_bound(estimates: np.ndarray, k: float, radius_sigma: float, least: int = 1) -> float:
    """Return ``max_{m >= least} mean(m largest estimates) + k sigma_r / sqrt(m)`` (module docstring)."""  # noqa: E501 (one-line summary; shortening would reword it)
    ordered = np.sort(np.asarray(estimates, dtype=float))[::-1]
    if ordered.size == 0:
        raise ValueError('fused_bound: no estimates')
    m = np.arange(1, ordered.size + 1)
    values = np.cumsum(ordered) / m + k * radius_sigma / np.sqrt(m)
    start = least - 1 if least <= ordered.size else 0
    return float(np.max(values[max(0, start):]))


def least_reports(sweeps: int, detection_probability: float, tail: float) -> int:
    """Return ``m0``: a mine swept ``sweeps`` times has fewer own reports with P <= ``tail``."""
    n, pd = sweeps - 1, detection_probability
    least, below = 1, 0.0
    for m in range(1, n + 1):
        # P(Binomial(n, pd) < m) = P(<= m - 1)
        below += math.comb(n, m - 1) * pd ** (m - 1) * (1 - pd) ** (n - m + 1)
        if below > tail:
            break
        least = m
    return least


@dataclass(frozen=True)
class RadiusModel:
    """The radius noise the map assumes, and the tail it allows a bound to fail with."""

    #: Standard deviation of a report's radius estimate, metres.
    radius_sigma: float = 0.005
    #: Standard deviation of a report's position per axis, metres.
    position_sigma: float = 0.01
    #: Probability that a reported mine's radius exceeds its bound (module docstring).
    tail: float = 1e-7
    #: Probability that a mine in a swept cell is reported in one sweep (Pd).
    detection_probability: float = 0.98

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
        """Return the radius noise multiple: ``Phi(-k) = tail / 3``."""
        return normal_quantile(self.tail / 3)

    @property
    def gate(self) -> float:
        """Return ``G``: a report falls farther from its mine with probability ``tail / 3``."""
        return self.position_sigma * math.sqrt(2 * math.log(3 / self.tail))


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
        self._least = np.zeros(grid.classes.shape, dtype=np.int32)
        self._gated: dict[tuple[int, int], np.ndarray] = {}
        self._least_of: dict[int, int] = {}

    def add(self, x: float, y: float, radius: float) -> None:
        """Take one report; the cells within its gate are recomputed when next asked."""
        col, row = (int(math.floor(float(v))) for v in self.grid.world_to_grid(x, y))
        self._by_cell.setdefault((row, col), []).append(float(radius))
        self._points.setdefault((row, col), []).append((float(x), float(y)))
        reach = self._reach
        rows = slice(max(0, row - reach), max(0, row + reach + 1))
        cols = slice(max(0, col - reach), max(0, col + reach + 1))
        self._bound[rows, cols] = np.nan
        for r in range(rows.start, max(rows.start, rows.stop)):
            for c in range(cols.start, max(cols.start, cols.stop)):
                self._gated.pop((r, c), None)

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

    def least(self, sweeps: int) -> int:
        """Return ``m0`` of a cell swept ``sweeps`` times (cached)."""
        if sweeps not in self._least_of:
            # An own report counts when the detector makes it and it falls in the gate.
            inside = self.model.detection_probability * (1 - self.model.tail / 3)
            self._least_of[sweeps] = least_reports(sweeps, inside, self.model.tail / 3)
        return self._least_of[sweeps]

    def bounds(self, cells: np.ndarray, sweeps: np.ndarray) -> np.ndarray:
        """Return ``rho_c`` of every cell swept ``sweeps`` times (the largest outside ``cells``)."""  # noqa: E501 (one-line summary; shortening would reword it)
        result = np.full(self.grid.classes.shape, self.max_radius)
        least = np.vectorize(self.least, otypes=[np.int32])(np.maximum(sweeps, 0))
        todo = np.argwhere(cells & (np.isnan(self._bound) | (self._least != least)))
        for row, col in todo:
            key = (int(row), int(col))
            found = self._gated.get(key)
            if found is None:
                found = self._gated[key] = np.array(self._in_gate(*key))
            self._least[row, col] = least[row, col]
            self._bound[row, col] = (min(self.max_radius,
                                         fused_bound(found, self._k, self.model.radius_sigma,
                                                     int(least[row, col])))
                                     if found.size else self.max_radius)
        known = cells & ~np.isnan(self._bound)
        result[known] = self._bound[known]
        return result
