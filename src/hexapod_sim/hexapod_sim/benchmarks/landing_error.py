"""Console script ``hexapod_landing_error``: how far the feet land and stand from where they were placed.

The placement tolerance of the foothold rule (:attr:`hexapod_planner.geometry.Geometry.
placement_tolerance`) must cover the worst distance between the point a foot is placed at
and where the backend measures it afterwards.  This tool walks planned routes (straight
segments and the turns in place between them, the one-step heuristic) on the chosen
backends and, after every executed step, measures every foot against the point it was last
placed at:

* ``landed``: the feet lifted in this step, against their targets (the swing landing error);
* ``standing``: the other feet, against the target they were placed at steps ago (stance
  slip, accumulated);

each for straight steps and turn steps apart.  It also runs the landing check on every
measured foot (:mod:`hexapod_sim.execution.landing`): the smallest measured gap and the
feet found inside the margin.  The rule that turns the measurement into the default
tolerance is :func:`tolerance_from`: the worst error of all four kinds, rounded up to the
next whole :data:`ROUNDING` (half a millimetre), plus one more of it as headroom.

``--json FILE`` writes the figures with a ``measured`` block and a ``renderer``
(:func:`render`) for the docs tool; progress goes to stderr.  Figures only: nothing is
asserted.  The measured default needs only::

    hexapod_landing_error --json docs/figures/landing_error.json
"""  # noqa: E501 (the summary names the tool)

from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import sys
import time
from typing import Any, Sequence

import numpy as np

from hexapod_msgs_py.arguments import positive_int, seed_list
from hexapod_msgs_py.legs import NUM_LEGS
from hexapod_planner.geometry import Geometry
from hexapod_planner.model import WalkingModel
from hexapod_planner.route import NoRouteError, plan_route
from hexapod_terrain.files import machine_description, write_text_atomic
from hexapod_terrain.generators import generate
from ..execution.backends import Backend, BACKENDS, make_backend
from ..execution.walk import run_route

#: Rounding step of the tolerance rule, metres.
ROUNDING = 0.0005
#: Default terrains: dense minefields of tuning seeds (the audit's held-out seeds are
#: 5000 onward and never walked here), and the issue's seed 5.
DEFAULT_SEEDS = (5, 100, 101, 102, 103)
KINDS = ('landed_straight', 'standing_straight', 'landed_turn', 'standing_turn')


def tolerance_from(worst: float) -> float:
    """Return the tolerance the rule chooses for a worst measured error (metres).

    Rounded up to the next whole :data:`ROUNDING`, plus one :data:`ROUNDING` of headroom
    for what the measured walks did not meet.
    """
    steps = math.ceil(max(worst, 0.0) / ROUNDING - 1e-9) + 1
    return round(steps * ROUNDING, 6)


class Recorder:
    """Wraps a backend's execute calls and measures every foot against where it was placed."""

    def __init__(self, backend: Backend) -> None:
        """Start from the backend's current stance (the feet placed where the model put them)."""
        self.backend = backend
        model = backend.model
        self.placed = np.array(model.feet_points(model.initial_state()), dtype=float)
        self.errors: dict[str, list[float]] = {kind: [] for kind in KINDS}
        self.gaps: list[float] = []
        self.inside = 0
        self.replaced = 0
        self.steps = {'straight': 0, 'turn': 0}
        execute, turn = backend.execute, backend.execute_turn_step

        def execute_straight(decision: Any) -> Any:
            outcome = execute(decision)
            self.add(outcome, np.array(decision.lift, dtype=bool),
                     np.array(decision.targets, dtype=float), 'straight')
            return outcome

        def execute_turn(step: Any) -> Any:
            outcome = turn(step)
            lift = np.zeros(NUM_LEGS, dtype=bool)
            lift[list(step.lifted)] = True
            self.add(outcome, lift, np.array(step.feet_after, dtype=float), 'turn')
            return outcome

        backend.execute = execute_straight  # type: ignore[method-assign]
        backend.execute_turn_step = execute_turn  # type: ignore[method-assign]

    def add(self, outcome: Any, lift: np.ndarray, targets: np.ndarray, kind: str) -> None:
        """Measure one executed step's feet."""
        if not outcome.executed:
            return
        self.steps[kind] += 1
        self.placed[lift] = targets[lift]
        feet = np.array(outcome.feet, dtype=float)
        error = np.hypot(*(feet - self.placed)[:, :2].T)
        self.errors[f'landed_{kind}'] += [float(e) for e in error[lift]]
        self.errors[f'standing_{kind}'] += [float(e) for e in error[~lift]]
        gap = outcome.extras.get('landing_gap')
        if gap:
            self.gaps.append(float(gap))
        self.inside += int(outcome.extras.get('landing_inside', '0') or 0)
        replaced = outcome.extras.get('landing_replaced', '')
        self.replaced += len([leg for leg in replaced.split(',') if leg])


def walk_case(spec: str, backend_name: str, geometry: Geometry, steps: int) -> dict[str, Any]:
    """Walk the planned route of one terrain on one backend; return its figures."""
    terrain = generate(spec)
    try:
        route = plan_route(terrain, geometry)
    except NoRouteError as error:
        return {'terrain': spec, 'backend': backend_name, 'skipped': str(error)}
    model = WalkingModel(terrain, geometry, start=route.segments[0].start)
    backend = make_backend(backend_name, model)
    try:
        recorder = Recorder(backend)
        log = run_route(backend, route, steps=steps, reset=False)
    finally:
        backend.close()
    return {'terrain': spec, 'backend': backend_name, 'stopped': log.stopped,
            'turns': len(route.turns), 'steps': dict(recorder.steps),
            'errors': recorder.errors, 'min_gap': min(recorder.gaps, default=None),
            'inside': recorder.inside, 'replaced': recorder.replaced}


def summarise(cases: list[dict[str, Any]], geometry: Geometry) -> dict[str, Any]:
    """Return the figures per backend and kind, and the tolerance the rule chooses."""
    backends: dict[str, Any] = {}
    for case in cases:
        if 'errors' not in case:
            continue
        entry = backends.setdefault(case['backend'], {
            'kinds': {kind: [] for kind in KINDS}, 'min_gap': None, 'inside': 0,
            'replaced': 0, 'steps': 0})
        for kind in KINDS:
            entry['kinds'][kind] += case['errors'][kind]
        gaps = [g for g in (entry['min_gap'], case['min_gap']) if g is not None]
        entry['min_gap'] = min(gaps) if gaps else None
        entry['inside'] += case['inside']
        entry['replaced'] += case['replaced']
        entry['steps'] += sum(case['steps'].values())
    worst = 0.0
    for entry in backends.values():
        kinds = {}
        for kind, values in entry['kinds'].items():
            array = np.array(values, dtype=float)
            kinds[kind] = ({'feet': int(array.size), 'max_m': float(array.max()),
                            'p99_m': float(np.percentile(array, 99)),
                            'mean_m': float(array.mean())} if array.size else {'feet': 0})
            if array.size:
                worst = max(worst, float(array.max()))
        entry['kinds'] = kinds
    return {'backends': backends, 'worst_m': worst, 'tolerance_m': tolerance_from(worst),
            'rule': f'worst error of every kind, rounded up to the next {ROUNDING * 1000:g} mm, '
                    f'plus {ROUNDING * 1000:g} mm',
            'walked_with_tolerance_m': geometry.placement_tolerance,
            'safety_margin_m': geometry.safety_margin}


def render(data: dict[str, Any]) -> str:
    """Return the figures of a ``landing_error.json`` as a markdown table and the rule."""
    summary = data['summary']
    lines = ['| backend | kind | feet | max (mm) | p99 (mm) | mean (mm) |',
             '| --- | --- | ---: | ---: | ---: | ---: |']
    for name, entry in sorted(summary['backends'].items()):
        for kind, figures in entry['kinds'].items():
            if not figures['feet']:
                lines.append(f'| {name} | {kind} | 0 | - | - | - |')
                continue
            lines.append(f'| {name} | {kind} | {figures["feet"]} | '
                         f'{figures["max_m"] * 1000:.2f} | {figures["p99_m"] * 1000:.2f} | '
                         f'{figures["mean_m"] * 1000:.2f} |')
    lines.append('')
    for name, entry in sorted(summary['backends'].items()):
        gap = '-' if entry['min_gap'] is None else f'{entry["min_gap"]:.5f} m'
        lines.append(f'- {name}: {entry["steps"]} steps, smallest measured gap {gap}, '
                     f'{entry["inside"]} measured feet inside the margin, '
                     f'{entry["replaced"]} feet placed again')
    lines.append(f'- walked with placement tolerance {summary["walked_with_tolerance_m"]} m; '
                 f'worst error {summary["worst_m"] * 1000:.2f} mm; the rule ({summary["rule"]}) '
                 f'gives **{summary["tolerance_m"] * 1000:g} mm**')
    return '\n'.join(lines) + '\n'


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser."""
    parser = argparse.ArgumentParser(
        prog='hexapod_landing_error',
        description='Walk planned routes (straight steps and turns) on the backends and '
                    'measure every foot against where it was placed: the placement tolerance.')
    parser.add_argument('--seeds', type=seed_list, default=list(DEFAULT_SEEDS), metavar='A-B',
                        help='dense_minefield seeds (default 5,100-103)')
    parser.add_argument('--generator', default='dense_minefield',
                        help='terrain generator (default dense_minefield)')
    parser.add_argument('--backends', default=','.join(BACKENDS),
                        help='comma list of backends (default kinematic,pybullet)')
    parser.add_argument('--steps', type=positive_int, default=80,
                        help='straight steps per walk at most (default 80)')
    parser.add_argument('--tolerance', type=float, default=0.0, metavar='METRES',
                        help='placement tolerance the routes are planned with (default 0: '
                             'the bare landing error)')
    parser.add_argument('--json', default=None, metavar='FILE', help='write the figures')
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the measurement; exit 2 on bad arguments."""
    parser = build_parser()
    args = parser.parse_args(argv)
    names = [n.strip() for n in args.backends.split(',') if n.strip()]
    unknown = [n for n in names if n not in BACKENDS]
    if unknown or not names:
        parser.error(f'--backends: unknown {", ".join(unknown) or "(none)"}; '
                     f'known: {", ".join(BACKENDS)}')
    if not (math.isfinite(args.tolerance) and args.tolerance >= 0):
        parser.error(f'--tolerance: expected a finite number >= 0, got {args.tolerance}')
    if args.json and not os.path.isdir(os.path.dirname(os.path.abspath(args.json))):
        parser.error(f'--json: folder {os.path.dirname(args.json) or "."} does not exist')
    geometry = Geometry().with_values(placement_tolerance=args.tolerance)
    cases = []
    began = time.perf_counter()
    for seed in args.seeds:
        for name in names:
            spec = f'{args.generator}:seed={seed}'
            case = walk_case(spec, name, geometry, args.steps)
            cases.append(case)
            worst = max((max(v) for v in case.get('errors', {}).values() if v), default=0.0)
            print(f'{spec} {name}: {case.get("stopped", case.get("skipped"))}, '
                  f'{sum(case.get("steps", {}).values())} steps, worst error '
                  f'{worst * 1000:.2f} mm, {case.get("inside", 0)} feet inside the margin '
                  f'({time.perf_counter() - began:.0f} s)', file=sys.stderr, flush=True)
    summary = summarise(cases, geometry)
    data = {'measured': {'date': datetime.datetime.now(datetime.timezone.utc).isoformat(
                timespec='seconds'), 'machine': machine_description(),
                'command': 'hexapod_landing_error ' + ' '.join(
                    sys.argv[1:] if argv is None else argv)},
            'renderer': 'hexapod_sim.benchmarks.landing_error:render',
            'summary': summary,
            'cases': [{k: v for k, v in case.items() if k != 'errors'} for case in cases]}
    print(render(data), end='')
    if args.json:
        write_text_atomic(args.json, json.dumps(data, indent=2) + '\n', mode=None)
    return 0


if __name__ == '__main__':
    sys.exit(main())
