"""The landing check: every measured foot keeps the metric safety margin right after a step.

The walking model plans footholds ``safety_margin + placement_tolerance`` from every
forbidden geometry (:class:`hexapod_terrain.clearance.Clearance`); a real foot lands within
the placement tolerance of its target, or slips by up to it while it stands.  What the
demining promise is about is the measured foot: right after every step (straight or turn,
both backends) :func:`check_landing` measures the gap of all six measured feet to the
forbidden geometry, in metres, and names those inside the safety margin itself.  The
backend then places such a foot again (PyBullet) or, if it stays inside, the walk stops:
the interlock refuses the next step with the check ``landing``
(:meth:`hexapod_sim.execution.interlock.SafetyInterlock.landing_problem`).

:func:`landing_extras` writes the result into a step outcome's extras, under the keys
documented in docs/wire.md (``landing_gap``, ``landing_inside``, ``landing_replaced``,
``landing_problem``).
"""

from __future__ import annotations

from dataclasses import dataclass
import json
import math
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from hexapod_msgs_py.legs import LEG_NAMES, NUM_LEGS
from hexapod_terrain.clearance import Clearance

#: The placement tolerance each backend's walks are planned with, metres: the rule of
#: ``hexapod_landing_error`` (:func:`hexapod_sim.benchmarks.landing_error.tolerance_from`)
#: applied to the backend's measured landing error (docs/safety.md).  The kinematic backend
#: lands every foot exactly; the trajectory backend drives an undercarriage nobody has
#: measured here, so it plans with the PyBullet figure, the only measured undercarriage.
BACKEND_PLACEMENT_TOLERANCE: dict[str, float] = {
    'kinematic': 0.0, 'pybullet': 0.010, 'trajectory': 0.010}


def backend_placement_tolerance(backend: str) -> float:
    """Return the placement tolerance (metres) that walks on ``backend`` are planned with."""
    try:
        return BACKEND_PLACEMENT_TOLERANCE[backend]
    except KeyError:
        raise ValueError(f'backend {backend!r}: expected one of '
                         f'{", ".join(BACKEND_PLACEMENT_TOLERANCE)}') from None


@dataclass(frozen=True)
class LandingReport:
    """The measured feet after one step: each foot's gap and those inside the margin."""

    #: Per leg, the gap from the measured pad's edge to the nearest forbidden geometry, m.
    gaps: tuple[float, ...]
    #: The legs whose measured foot is inside the safety margin, in leg order.
    inside: tuple[int, ...]
    #: Why the first of them is inside ('' when none is).
    problem: str = ''

    @property
    def min_gap(self) -> float:
        """Return the smallest measured gap of the six feet, metres."""
        return min(self.gaps) if self.gaps else math.inf

    @property
    def ok(self) -> bool:
        """Return whether every measured foot keeps the safety margin."""
        return not self.inside


def check_landing(clearance: Clearance, feet: np.ndarray,
                  legs: Iterable[int] | None = None) -> LandingReport:
    """Return the landing report of measured feet (6, 3); only ``legs`` (default all) count."""
    feet = np.asarray(feet, dtype=float).reshape(NUM_LEGS, 3)
    gaps = clearance.gap(feet[:, 0], feet[:, 1])
    checked = range(NUM_LEGS) if legs is None else sorted({int(leg) for leg in legs})
    # A NaN foot (a broken measurement) is never accepted.
    inside = tuple(leg for leg in checked
                   if not (math.isfinite(gaps[leg]) and gaps[leg] >= clearance.safety_margin))
    problem = ''
    if inside:
        leg = inside[0]
        x, y = float(feet[leg, 0]), float(feet[leg, 1])
        why = (clearance.why_not_landed(x, y) if math.isfinite(x) and math.isfinite(y)
               else f'({x}, {y}) is not a finite point')
        problem = f'{LEG_NAMES[leg]} landed foot {why}'
    return LandingReport(tuple(float(g) for g in gaps), inside, problem)


def landing_extras(report: LandingReport, replaced: Iterable[int] = ()) -> dict[str, str]:
    """Return the step-outcome extras of a landing report (and the legs placed again)."""
    extras = {'landing_gap': f'{report.min_gap:.6f}', 'landing_inside': str(len(report.inside))}
    replaced = list(replaced)
    if replaced:
        extras['landing_replaced'] = ','.join(LEG_NAMES[leg] for leg in replaced)
    if report.problem:
        extras['landing_problem'] = report.problem
    return extras


def turn_landing_extras(turns: Sequence[tuple[int, Sequence[Any], Sequence[Any]]]
                        ) -> dict[str, str]:
    """Return the extras of the turns a step was followed by: landing figures and every foot.

    ``turns`` are :attr:`RouteFollower.turns` entries ``(segment, steps, outcomes)``.
    ``turn_feet`` lists, per executed or refused turn step, the lifted legs, their targets
    and the measured feet after it (JSON), so a walk's turns can be audited from its log.
    """
    gaps, inside, problem, feet = [], 0, '', []
    for _, steps, outcomes in turns:
        for step, outcome in zip(steps, outcomes):
            extras = outcome.extras
            gap = _float(extras.get('landing_gap'))
            if gap is not None:
                gaps.append(gap)
            if 'landing_inside' in extras:
                count = _int(extras['landing_inside'])
                inside += 1 if count is None else count
            problem = problem or extras.get('landing_problem', '')
            feet.append({
                'executed': bool(outcome.executed),
                'lifted': [LEG_NAMES[leg] for leg in step.lifted],
                'targets': {LEG_NAMES[leg]: [round(float(v), 6) for v in step.feet_after[leg]]
                            for leg in step.lifted},
                'feet': {name: [round(float(v), 6) for v in foot]
                         for name, foot in zip(LEG_NAMES, outcome.feet)},
                'landing_gap': gap})
    if not feet:
        return {}
    extras = {'turn_landing_gap': f'{min(gaps):.6f}' if gaps else '',
              'turn_landing_inside': str(inside), 'turn_feet': json.dumps(feet)}
    if problem:
        extras['turn_landing_problem'] = problem
    return extras


def landing_figures(extras: Mapping[str, str]) -> tuple[float | None, int]:
    """Return (smallest measured gap or None, feet inside the margin) of outcome extras.

    The step's own figures and, for a step followed by a turn, the turn's count.  An
    unreadable count is taken for one foot inside, never for none.
    """
    gaps, inside = [], 0
    for prefix in ('', 'turn_'):
        gap = _float(extras.get(f'{prefix}landing_gap'))
        if gap is not None:
            gaps.append(gap)
        text = extras.get(f'{prefix}landing_inside')
        if text is not None:
            count = _int(text)
            inside += 1 if count is None else count
    return (min(gaps) if gaps else None), inside


def landing_stop(extras: Mapping[str, str]) -> str:
    """Return why the walk must stop after a step with these extras ('' when it may go on)."""
    _, inside = landing_figures(extras)
    if not inside:
        return ''
    return (extras.get('landing_problem') or extras.get('turn_landing_problem')
            or f'{inside} measured feet inside the safety margin')


def _float(text: Any) -> float | None:
    """Return ``text`` as a finite float, or None."""
    try:
        value = float(text)
    except (TypeError, ValueError):
        return None
    return value if math.isfinite(value) else None


def _int(text: Any) -> int | None:
    """Return ``text`` as an int >= 0, or None."""
    try:
        value = int(text)
    except (TypeError, ValueError):
        return None
    return value if value >= 0 else None
