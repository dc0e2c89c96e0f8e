"""``hexapod_sweep_bench``: one audit-like sweep in-process, on local Ray and on a cluster.

The sweep: ``--units`` units, each walking ``--walks`` seeded terrains of ``--family`` with
the exact heuristic and the composed controller (learning online) with every foothold
checked, as the safety audit's walk batches do.  It runs in-process (``--workers 1``, no
Ray), on a local Ray instance with ``--workers N`` (timed with and without Ray's start-up)
and, with ``--ray-address``, on an existing cluster; every run's results (timings aside)
must be identical, and the figure says whether they were.  Speed-ups are ratios against the
in-process run of the same invocation.

Writes the figures as JSON (``--figure``, e.g. ``docs/figures/sweep_speedup.json``) with
the command line, the date and the machine; :func:`render` turns them into Markdown.

Example::

    hexapod_sweep_bench --units 8 --walks 2 --figure docs/figures/sweep_speedup.json
"""

from __future__ import annotations

import argparse
from datetime import datetime, timezone
import json
import shlex
import sys
import time
from typing import Any, Sequence

from hexapod_msgs_py.arguments import positive_int
from hexapod_terrain.files import machine_description
from hexapod_terrain.generators import generate
from .common import write_json
from .sweep import ray_session, run_sweep, SweepOptions, Unit, unit_seed, without_timings
from ..episode import run_episode
from ..factory import make_policy
from ..formulation import make_model


def audit_unit(*, family: str, index: int, walks: int, max_steps: int) -> dict[str, Any]:
    """Sweep unit: one batch of checked walks on terrains seeded from the batch's index."""
    begin = time.perf_counter()
    steps, forbidden, goals = 0, 0, 0
    for walk in range(walks):
        terrain = generate(family, seed=unit_seed(family, index, walk) % 100_000 + 10_000)
        for name in ('heuristic', 'composed'):
            model = make_model(terrain, 'source')
            summary = run_episode(model, make_policy(name, seed=0), max_steps=max_steps,
                                  learn=True, record=False, check_footholds=True).summary
            steps += summary.steps
            forbidden += summary.forbidden_footholds
            goals += summary.reached_goal
    return {'steps': steps, 'forbidden_footholds': forbidden, 'goals': goals,
            'seconds': time.perf_counter() - begin}


def timed_run(units: Sequence[Unit],
              options: SweepOptions) -> tuple[dict[str, Any], float, float]:
    """Return a sweep's results, its wall time with Ray's start-up, and without it."""
    begin = time.perf_counter()
    with ray_session(options):
        ready = time.perf_counter()
        found = run_sweep(audit_unit, units, path=None, options=options, label='bench')
        end = time.perf_counter()
    return found, time.perf_counter() - begin, end - ready


def run_bench(*, family: str, units: int, walks: int, max_steps: int, workers: int,
              address: str | None, progress: bool) -> dict[str, Any]:
    """Run the sweep every way asked and return the figures."""
    work = [Unit(f'{family}/{k}',
                 {'family': family, 'index': k, 'walks': walks, 'max_steps': max_steps})
            for k in range(units)]
    runs: list[dict[str, Any]] = []
    reference = None
    ways = [('in-process', SweepOptions(workers=1, progress=progress)),
            (f'local Ray, {workers} workers', SweepOptions(workers=workers, progress=progress))]
    if address:
        cluster = SweepOptions(address=address, progress=progress)
        ways.append((f'Ray cluster at {address}', cluster))
    for label, options in ways:
        found, total, sweep = timed_run(work, options)
        digest = json.dumps(without_timings(found), sort_keys=True)
        reference = reference or digest
        runs.append({'run': label, 'seconds': total, 'sweep_seconds': sweep,
                     'same_results': digest == reference,
                     'unit_seconds': sum(r['seconds'] for r in found.values())})
    base = runs[0]['seconds']
    for run in runs:
        run['speedup'] = base / run['seconds']
        run['sweep_speedup'] = base / run['sweep_seconds']
    checked = json.loads(reference)
    return {'family': family, 'units': units, 'walks_per_unit': walks,
            'steps': sum(r['steps'] for r in checked.values()),
            'forbidden_footholds': sum(r['forbidden_footholds'] for r in checked.values()),
            'runs': runs}


def render(data: dict[str, Any]) -> str:
    """Return the figures as a Markdown table (the docs' generated block)."""
    lines = [f'{data["units"]} units of {data["walks_per_unit"]} `{data["family"]}` terrains '
             f'(heuristic and composed walks, every foothold checked: {data["steps"]} steps, '
             f'{data["forbidden_footholds"]} forbidden footholds); {data["measured"]["machine"]}.',
             '',
             '| run | wall s | speed-up | sweep s (Ray up) | speed-up | same JSON |',
             '| --- | --- | --- | --- | --- | --- |']
    for run in data['runs']:
        lines.append(f'| {run["run"]} | {run["seconds"]:.1f} | {run["speedup"]:.2f} | '
                     f'{run["sweep_seconds"]:.1f} | {run["sweep_speedup"]:.2f} | '
                     f'{"yes" if run["same_results"] else "NO"} |')
    return '\n'.join(lines) + '\n'


def measured(argv: Sequence[str]) -> dict[str, str]:
    """Return the ``measured`` block of a figure file: date, machine, command line."""
    return {'date': datetime.now(timezone.utc).isoformat(timespec='seconds'),
            'machine': machine_description(),
            'command': shlex.join(['hexapod_sweep_bench', *argv])}


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser."""
    parser = argparse.ArgumentParser(
        prog='hexapod_sweep_bench', description=__doc__.split('\n\n')[0],
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument('--family', default='minefield', help='generator of the terrains')
    parser.add_argument('--units', type=positive_int, default=8, help='units of the sweep')
    parser.add_argument('--walks', type=positive_int, default=2, help='terrains per unit')
    parser.add_argument('--max-steps', type=positive_int, default=300)
    parser.add_argument('--workers', type=positive_int, default=2,
                        help='workers of the local Ray run')
    parser.add_argument('--ray-address', default=None, metavar='ADDRESS',
                        help='also run on this existing cluster')
    parser.add_argument('--figure', default=None, metavar='JSON', help='write the figures')
    parser.add_argument('--quiet', action='store_true', help='no progress on stderr')
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the tool."""
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        generate(args.family, seed=0)
    except ValueError as error:
        parser.error(f'--family: {error}')
    data = run_bench(family=args.family, units=args.units, walks=args.walks,
                     max_steps=args.max_steps, workers=args.workers, address=args.ray_address,
                     progress=not args.quiet)
    data = {'measured': measured(argv), 'renderer': 'hexapod_learner.tools.sweep_bench:render',
            **data}
    print(render(data))
    if args.figure:
        write_json(args.figure, data)
        print(f'wrote {args.figure}')
    return 0 if all(run['same_results'] for run in data['runs']) else 1


if __name__ == '__main__':
    sys.exit(main())
