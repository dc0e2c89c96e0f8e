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

Reported mines by their estimated radius (:meth:`RiskBound.split_risk`, what the sensed map
uses).  Giving every cell the largest radius makes a reported mine forbid about
``r_max + R`` around it however small the detector says it is.  Split the event "a mine
centred in ``c'``" into (a) the mine was never reported and (b) it was reported at least
once.  (a): given a mine in ``c'`` missed by all ``n_c'`` sweeps of ``c'``, the reports are
explained by everything else exactly as with no mine in ``c'``, so the posterior odds of
(a) against "no mine in ``c'``" are the prior odds times ``(1 - Pd)^n_c'``, and
``P(a) <= u_c' = min(p_c', p(n_c'))`` with ``p(n)`` the probability of ground swept ``n``
times without a report.  A mine of (a) may have any radius up to ``r_max``.  (b): its radius
is at most ``rho_c'`` (:mod:`.radius`) except with probability ``eps`` (``tail``) over the
detector's noise.  With ``P(a) + P(b) = p_c'``, ``P(a) <= u_c'`` and ``rho_c' <= r_max``, the
chance that a mine centred in ``c'`` lies within the margin of the pad is at most

    u_c' [c' in N(c)] + (p_c' - u_c') ([c' in N_rho(c)] + eps [c' in N(c)])

for some touched cell ``c``, where ``N_rho(c)`` holds the cells ``c'`` whose square lies within
``rho_c'`` of ``c``'s (the argument above with ``r_max`` replaced by the mine's radius bound):
the worst split puts as much as it may on (a), the wider kernel.  Summing over ``c'`` gives
the split risk ``q_c``, compared with the same threshold ``t``: the union bound over
``S(x)`` is unchanged, so every allowed foothold still meets ``risk_per_foothold``.  (The
split ``q_c`` is at most ``1 + eps`` times the ``q_c`` above, since ``rho <= r_max``.)
Only (b)'s ``eps`` is a frequency over the detector's noise rather than a posterior; at the
default ``1e-7`` it is a few per cent of ``t`` even next to three reported mines.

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

    def levels(self) -> np.ndarray:
        """Return the distinct square-to-square gaps up to ``r_max`` (the kernels' radii)."""
        reach = int(math.ceil(self.max_mine_radius / self.resolution)) + 1
        a = np.arange(reach + 1)
        gaps = np.unique(np.hypot(*np.meshgrid(a, a)).ravel()) * self.resolution
        return gaps[gaps <= self.max_mine_radius + 1e-12]

    def split_risk(self, probability: np.ndarray, unreported: np.ndarray,
                   radius: np.ndarray, tail: float, *, reported_only: bool = False
                   ) -> np.ndarray:
        """Return ``q_c`` with reported mines counted at their radius bound (module docstring).

        ``unreported`` is ``p(n_c)``, ``radius`` is ``rho_c``; ``reported_only`` leaves out
        the never-reported part (the optimistic map of the route planner).
        """
        u = np.minimum(probability, unreported)
        reported = probability - u
        wide = tail * reported if reported_only else u + tail * reported
        total = neighbourhood_sum(wide, self.kernel)
        levels = self.levels()
        level = np.clip(np.searchsorted(levels, radius + 1e-12, side='right') - 1,
                        0, levels.size - 1)
        for index, gap in enumerate(levels):
            part = np.where(level == index, reported, 0.0)
            if part.any():
                total += neighbourhood_sum(part, neighbourhood(self.resolution, float(gap)))
        return total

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
