"""Console script ``hexapod_safety_audit_pybullet``: the safety audit of the measured feet.

The PyBullet mode of ``hexapod_safety_audit`` (it lives here because the learner may not
import the simulator).  On each seeded terrain it plans the route (straight segments and
turns in place), walks it on the PyBullet backend with the one-step heuristic, and after
every executed step (straight or turn) checks every *measured* foot with the audit's own
plain geometry (:class:`hexapod_learner.tools.audit_sweep.MetricCheck`, independent of the
walking model's foothold code and of the landing check), against the safety margin itself.
It counts the steps, the feet checked, the feet inside the margin and the smallest
measured gap; the walk's own landing check (:mod:`hexapod_sim.execution.landing`) is
counted beside it.

Name the held-out seeds before running (the default, ``dense_minefield`` seeds 5000-5059,
is never walked while tuning: 5000-5019 were named with the tool, 5020-5059 added on
2026-12-20 before any of them was walked, so that the audit reaches 2,000 steps).
``--json FILE`` is the checkpoint, rewritten after every terrain; ``--resume`` continues it,
so that a long audit runs in pieces.  Exit codes: 0 no
measured foot inside the margin, 1 some, 2 bad arguments, 130 interrupted.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
import shlex
import signal
import sys
import time
from typing import Any, Sequence


from hexapod_learner.tools.audit_report import measured_block, write_json
from hexapod_learner.tools.audit_sweep import MetricCheck
from hexapod_msgs_py.arguments import positive_int, seed_list
from hexapod_msgs_py.legs import LEG_NAMES
from hexapod_planner.geometry import Geometry
from hexapod_planner.model import WalkingModel
from hexapod_planner.route import NoRouteError, plan_route
from hexapod_terrain.generators import generate
from ..execution.backends import make_backend
from ..execution.landing import backend_placement_tolerance
from ..execution.walk import run_route

#: The held-out seeds of the default audit (named before any run; see the module docstring).
HELD_OUT = tuple(range(5000, 5060))
#: Slack of the check, metres (float rounding only).
SLACK = 1e-9


def new_figures() -> dict[str, Any]:
    """Return empty figures."""
    return {'steps': 0, 'straight_steps': 0, 'turn_steps': 0, 'feet_checked': 0,
            'inside': 0, 'min_gap_m': None, 'min_gap_at': '', 'landing_check_inside': 0,
            'replaced': 0, 'walks': [], 'seeds_done': 0, 'finished': False}


def audit_terrain(spec: str, figures: dict[str, Any], *, steps: int, geometry: Geometry,
                  options: dict[str, Any]) -> None:
    """Walk the planned route of one terrain on PyBullet and check every measured foot."""
    terrain = generate(spec)
    check = MetricCheck(terrain, geometry)
    walk: dict[str, Any] = {'terrain': spec, 'steps': 0, 'inside': 0, 'min_gap_m': None}
    figures['walks'].append(walk)
    try:
        route = plan_route(terrain, geometry)
    except NoRouteError as error:
        walk['skipped'] = str(error)
        return
    walk['turns'] = len(route.turns)
    model = WalkingModel(terrain, geometry, start=route.segments[0].start)
    backend = make_backend('pybullet', model, **options)
    execute, execute_turn = backend.execute, backend.execute_turn_step

    def measured(outcome: Any, kind: str) -> Any:
        if not outcome.executed:
            return outcome
        figures['steps'] += 1
        figures[f'{kind}_steps'] += 1
        walk['steps'] += 1
        for leg, (x, y, _) in enumerate(outcome.feet):
            gap = check.gap(float(x), float(y))
            figures['feet_checked'] += 1
            where = f'{spec} step {walk["steps"]} ({kind}) {LEG_NAMES[leg]} at ({x:.4f}, {y:.4f})'
            if figures['min_gap_m'] is None or gap < figures['min_gap_m']:
                figures['min_gap_m'], figures['min_gap_at'] = gap, where
            if walk['min_gap_m'] is None or gap < walk['min_gap_m']:
                walk['min_gap_m'] = gap
            if not (math.isfinite(gap) and gap >= geometry.safety_margin - SLACK):
                figures['inside'] += 1
                walk['inside'] += 1
                walk.setdefault('inside_at', []).append(f'{where}: gap {gap:.5f} m')
        figures['landing_check_inside'] += int(outcome.extras.get('landing_inside', 0) or 0)
        replaced = outcome.extras.get('landing_replaced', '')
        figures['replaced'] += len([leg for leg in replaced.split(',') if leg])
        return outcome

    backend.execute = lambda decision: measured(execute(decision), 'straight')
    backend.execute_turn_step = lambda step: measured(execute_turn(step), 'turn')
    try:
        log = run_route(backend, route, steps=steps, reset=False)
    finally:
        backend.close()
    walk['stopped'] = log.stopped


def render(data: dict[str, Any]) -> str:
    """Return the markdown of a PyBullet audit figures file (docs/safety.md's block)."""
    gap = data.get('min_gap_m')
    walks = data.get('walks', [])
    reached = sum(1 for w in walks if w.get('stopped') == 'goal')
    unrouted = sum(1 for w in walks if not w.get('stopped'))  # no route: never walked
    rows = [('terrains (held-out seeds)', f'{data.get("terrains", "")}'),
            ('terrains walked / without a route at the tolerance',
             f'{len(walks) - unrouted} / {unrouted}'),
            ('PyBullet steps (straight / turn)',
             f'{data["steps"]:,} ({data["straight_steps"]:,} / {data["turn_steps"]:,})'),
            ('walks that reached the goal', f'{reached} of {len(walks)}'),
            ('measured feet checked', f'{data["feet_checked"]:,}'),
            ('planned with placement tolerance',
             f'{data.get("placement_tolerance_m", 0.0) * 1000:g} mm'),
            ('measured feet inside the margin', str(data['inside'])),
            ('smallest measured gap', '-' if gap is None else f'{gap:.5f} m'),
            ('feet placed again by the landing check', str(data.get('replaced', 0))),
            ('finished', 'yes' if data.get('finished') else 'no (a chunk: resume it)')]
    return '\n'.join(['| figure | value |', '| --- | --- |']
                     + [f'| {a} | {b} |' for a, b in rows]) + '\n'


def render_summary(data: dict[str, Any]) -> str:
    """Return the two lines of a PyBullet audit summary file (README's safety paragraph)."""
    gap = data.get('min_gap_m')
    walks = data.get('walks', [])
    reached = sum(1 for w in walks if w.get('stopped') == 'goal')
    unrouted = sum(1 for w in walks if not w.get('stopped'))  # no route: never walked
    state = '' if data.get('finished') else f', {len(walks)} walked so far (the audit resumes)'
    return (f'PyBullet safety audit of the measured feet (held-out {data.get("terrains", "")}'
            f'{state}): **{data["steps"]:,} steps** ({data["turn_steps"]:,} of them turn '
            f'steps), {data["feet_checked"]:,} measured feet, **{data["inside"]} inside the '
            f'margin**, smallest measured gap {"-" if gap is None else f"{gap:.5f} m"}; planned '
            f'with a placement tolerance of {data.get("placement_tolerance_m", 0.0) * 1000:g} '
            f'mm, {reached} walks reached the goal and {unrouted} terrains had no route.\n')


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser."""
    parser = argparse.ArgumentParser(
        prog='hexapod_safety_audit_pybullet',
        description='Walk planned routes (with turns) on PyBullet and check every measured '
                    'foot against the safety margin with independent geometry.')
    parser.add_argument('--generator', default='dense_minefield',
                        help='terrain generator (default dense_minefield)')
    parser.add_argument('--seeds', type=seed_list, default=list(HELD_OUT), metavar='A-B',
                        help='held-out terrain seeds (default 5000-5059)')
    parser.add_argument('--steps', type=positive_int, default=150,
                        help='straight steps per walk at most (default 150)')
    parser.add_argument('--json', default=None, metavar='FILE',
                        help='write the figures (the checkpoint, after every terrain)')
    parser.add_argument('--summary-json', default=None, metavar='FILE',
                        help="also write the totals alone, for the README's safety paragraph")
    parser.add_argument('--resume', action='store_true',
                        help='continue the --json file where it stopped')
    parser.add_argument('--chunk-terrains', type=positive_int, default=None, metavar='N',
                        help='stop after N more terrains; resume later')
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the audit; exit 0 with no measured foot inside the margin, 1 with some."""
    parser = build_parser()
    args = parser.parse_args(argv)
    command = shlex.join(['hexapod_safety_audit_pybullet',
                          *(sys.argv[1:] if argv is None else argv)])
    if args.json and not Path(args.json).absolute().parent.is_dir():
        parser.error(f'--json: folder {Path(args.json).parent} does not exist')
    if args.summary_json and not Path(args.summary_json).absolute().parent.is_dir():
        parser.error(f'--summary-json: folder {Path(args.summary_json).parent} does not exist')
    if args.resume and not args.json:
        parser.error('--resume: needs --json FILE')
    data = new_figures()
    chunks: list[str] = []
    if args.resume and Path(args.json).exists():
        try:
            data = json.loads(Path(args.json).read_text())
            chunks = list(data['measured']['chunks'])
            int(data['seeds_done'])
        except (OSError, ValueError, KeyError, TypeError) as error:
            parser.error(f'--resume: {args.json} is not a checkpoint of this tool ({error!r})')
    # Planned as hexapod_launch --backend pybullet plans: with the backend's tolerance.
    geometry = Geometry().with_values(
        placement_tolerance=backend_placement_tolerance('pybullet'))
    if data.get('placement_tolerance_m', geometry.placement_tolerance) != \
            geometry.placement_tolerance:
        parser.error(f'--resume: {args.json} was planned with placement tolerance '
                     f'{data["placement_tolerance_m"]} m, not {geometry.placement_tolerance} m')
    data['placement_tolerance_m'] = geometry.placement_tolerance
    options = {'texture': False}
    began = time.perf_counter() - float(data.get('seconds', 0.0))

    def save() -> None:
        data['seconds'] = time.perf_counter() - began
        data['terrains'] = f'{args.generator} seeds {args.seeds[0]}-{args.seeds[-1]}' \
            if len(args.seeds) > 1 else f'{args.generator} seed {args.seeds[0]}'
        data['measured'] = {**measured_block(command), 'chunks': [*chunks, command]}
        data['renderer'] = 'hexapod_sim.benchmarks.pybullet_audit:render'
        if args.json:
            write_json(args.json, data)
        if args.summary_json:
            write_json(args.summary_json, {
                **{k: v for k, v in data.items() if k != 'walks'},
                'walks': [{'stopped': w.get('stopped', '')}  # '': no route
                          for w in data['walks']],
                'renderer': 'hexapod_sim.benchmarks.pybullet_audit:render_summary'})

    interrupted = False
    previous = signal.signal(signal.SIGTERM, _raise_interrupt)
    done_now = 0
    try:
        for seed in args.seeds[int(data['seeds_done']):]:
            if args.chunk_terrains is not None and done_now >= args.chunk_terrains:
                break
            spec = f'{args.generator}:seed={seed}'
            audit_terrain(spec, data, steps=args.steps, geometry=geometry, options=options)
            data['seeds_done'] += 1
            done_now += 1
            walk = data['walks'][-1]
            print(f'{spec}: {walk.get("stopped", walk.get("skipped"))}, {walk["steps"]} steps, '
                  f'{walk["inside"]} measured feet inside the margin; in all {data["steps"]} '
                  f'steps, {data["inside"]} inside ({time.perf_counter() - began:.0f} s)',
                  file=sys.stderr, flush=True)
            save()
        data['finished'] = data['seeds_done'] >= len(args.seeds)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        signal.signal(signal.SIGTERM, previous)
    if not interrupted:
        save()
    print(render(data), end='')
    if data['inside']:
        return 1
    return 130 if interrupted else 0


def _raise_interrupt(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt


if __name__ == '__main__':
    sys.exit(main())
