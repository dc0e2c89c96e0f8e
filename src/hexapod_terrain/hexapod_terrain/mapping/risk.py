"""The risk bound per foothold, and the mine-probability threshold that guarantees it.

Bound: the probability that a true mine (undetected, or detected and misplaced) lies within
the safety margin of a foot pad is at most ``risk_per_foothold`` (default 1e-4).

Derivation.  Let ``p_c`` be the map's posterior that a mine's centre lies in cell ``c``
(:mod:`.occupancy`), ``R = foot_radius + safety_margin`` and ``r_max`` the largest mine
radius the field may hold.  A mine of radius ``r <= r_max`` lies within the margin of a pad
centred at ``x`` when its disc meets the disc of radius ``R`` around ``x``; that point lies
in some cell ``c`` the disc touches, and the mine's centre lies in a cell ``c'`` within
``r_max`` of ``c`` (square to square).  By the union bound

    P(a mine within the margin) <= sum_{c in S(x)} q_c,   q_c = sum_{c' in N(c)} p_c'

where ``S(x)`` is the set of cells the disc of radius ``R`` touches (at most ``|S|`` cells,
:func:`touched_cells`) and ``N(c)`` the cells within ``r_max`` of ``c`` (``|N|`` cells,
:func:`neighbourhood`).  The walking model keeps every pad and margin off forbidden cells,
so forbidding each cell with ``q_c > t`` for

    t = risk_per_foothold / |S|

makes every foothold the model may choose satisfy the bound.  The union bound needs no
independence between cells; the posterior ``p_c`` does assume independent sweeps.

Scans needed.  A cell swept ``k`` times without a report near it has odds
``pi / (1 - pi) * (1 - Pd)^k``; ground with no report is allowed once
``|N| * p_k <= t``: :meth:`RiskBound.scans_needed`.  At the defaults (resolution 0.02 m,
R = 0.04 m, r_max = 0.06 m, prior 0.0064 from 16 mines per m^2, Pd 0.98) that is 3 sweeps;
at Pd 0.90, 5.  With a single sweep the bound is out of reach unless
``|N| * pi * (1 - Pd) <= t``.

Correlated sweeps.  If a mine missed once is missed again with probability ``q > 1 - Pd``
(a small or deep mine), the true miss probability after ``k`` sweeps is
``(1 - Pd) * q^(k - 1)``, not ``(1 - Pd)^k``: the bound then needs
``k >= 1 + log(t / (|N| * pi * (1 - Pd))) / log(q)`` sweeps, and is unreachable for any
``k`` when ``q = 1``.  The simulated detector draws sweeps independently, so the measured
figures (docs/sensing.md) test the independent case only.
"""

from __future__ import annotations

from dataclasses import dataclass
import functools
import math

import numpy as np

from .occupancy import logit
from ..footholds import FOOT_RADIUS, SAFETY_MARGIN

#: The largest mine radius the default fields hold (dense_minefield's radius_max), metres.
MAX_MINE_RADIUS = 0.06
#: Positions of a disc's centre inside its cell sampled by :func:`touched_cells`, per axis.
PLACEMENTS = 21


@functools.lru_cache(maxsize=64)
def touched_cells(resolution: float, radius: float) -> int:
    """Return the largest number of cells a closed disc of ``radius`` touches, anywhere."""
    reach = int(math.ceil(radius / resolution)) + 1
    offsets = np.arange(-reach, reach + 1)
    cols, rows = np.meshgrid(offsets, offsets)
    best = 0
    for fx in np.linspace(0.0, 1.0, PLACEMENTS):
        for fy in np.linspace(0.0, 1.0, PLACEMENTS):
            dx = np.maximum(np.maximum(cols - fx, fx - (cols + 1)), 0.0)
            dy = np.maximum(np.maximum(rows - fy, fy - (rows + 1)), 0.0)
            best = max(best, int(np.count_nonzero(np.hypot(dx, dy) * resolution
                                                  <= radius + 1e-12)))
    return best


@functools.lru_cache(maxsize=64)
def neighbourhood(resolution: float, radius: float) -> np.ndarray:
    """Return the kernel of cells whose square lies within ``radius`` of the centre cell's."""
    reach = int(math.ceil(radius / resolution)) + 1
    offsets = np.arange(-reach, reach + 1)
    cols, rows = np.meshgrid(offsets, offsets)
    gap = np.hypot(np.maximum(np.abs(cols) - 1, 0), np.maximum(np.abs(rows) - 1, 0))
    kernel = gap * resolution <= radius + 1e-12
    kernel.setflags(write=False)
    return kernel


def neighbourhood_sum(values: np.ndarray, kernel: np.ndarray) -> np.ndarray:
    """Return, for every cell, the sum of ``values`` over the kernel around it (0 outside)."""
    reach = kernel.shape[0] // 2
    rows, cols = values.shape
    padded = np.pad(values, reach)
    total = np.zeros(values.shape)
    for i, j in np.argwhere(kernel):
        total += padded[i:i + rows, j:j + cols]
    return total


@dataclass(frozen=True)
class RiskBound:
    """The threshold on ``q_c`` that keeps every foothold within ``risk_per_foothold``."""

    resolution: float
    risk_per_foothold: float = 1e-4
    foot_radius: float = FOOT_RADIUS
    safety_margin: float = SAFETY_MARGIN
    max_mine_radius: float = MAX_MINE_RADIUS

    def __post_init__(self) -> None:
        """Reject a bound outside (0, 1) or negative sizes."""
        if not 0 < self.risk_per_foothold < 1:
            raise ValueError(f'risk_per_foothold: expected a probability in (0, 1), '
                             f'got {self.risk_per_foothold!r}')
        if min(self.foot_radius, self.safety_margin, self.max_mine_radius) < 0:
            raise ValueError('risk bound: sizes must be >= 0')

    @property
    def touched(self) -> int:
        """Return ``|S|``: the cells a pad and its margin may touch."""
        return touched_cells(self.resolution, self.foot_radius + self.safety_margin)

    @property
    def kernel(self) -> np.ndarray:
        """Return the neighbourhood ``N`` (cells within the largest mine radius)."""
        return neighbourhood(self.resolution, self.max_mine_radius)

    @property
    def threshold(self) -> float:
        """Return ``t``: the largest allowed ``q_c`` of a cell under a pad or its margin."""
        return self.risk_per_foothold / self.touched

    def cell_risk(self, probability: np.ndarray) -> np.ndarray:
        """Return ``q_c`` of every cell from the per-cell mine probability."""
        return neighbourhood_sum(probability, self.kernel)

    def scans_needed(self, prior: float, detection_probability: float,
                     limit: int = 1000) -> int | None:
        """Return the sweeps without a report that clear ground, or None if none do."""
        size = int(np.count_nonzero(self.kernel))
        target = self.threshold / size
        if prior <= target:
            return 0
        miss = 1.0 - detection_probability
        if miss >= 1.0:
            return None
        if miss <= 0.0:
            return 1
        # Odds after k sweeps: prior odds * miss^k; solve p_k <= target for k.
        needed = (logit(target) - logit(prior)) / math.log(miss)
        k = max(0, int(math.ceil(needed - 1e-9)))
        return k if k <= limit else None

    def explain(self, prior: float, detection_probability: float, available: int) -> str:
        """Return '' when ``available`` sweeps reach the bound, else why they do not."""
        needed = self.scans_needed(prior, detection_probability)
        if needed is None:
            return (f'the bound {self.risk_per_foothold:g} per foothold is unreachable: '
                    f'Pd {detection_probability:g} never clears ground of prior {prior:.4g}')
        if needed > available:
            return (f'the bound {self.risk_per_foothold:g} per foothold needs {needed} sweeps '
                    f'of a cell at Pd {detection_probability:g} and prior {prior:.4g}; the '
                    f'detector gives a cell about {available}')
        return ''
