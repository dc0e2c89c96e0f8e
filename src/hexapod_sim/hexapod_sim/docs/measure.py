"""The cheap measurements ``make docs`` reruns: main job, suite size, turns, routes, sim bench.

Each writes one figure file under docs/figures/ (atomically) and reports its progress on
stderr; the slow figures (the safety audit, the held-out suite) are rerun by their own
commands, and the docs tool only renders them again.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
import re
import shutil
import subprocess
import sys
import tempfile
from typing import Callable

from .figures import write_figures

Printer = Callable[[str], None]


def _env() -> dict[str, str]:
    """Return the environment of a measured child: localhost discovery unless overridden."""
    env = dict(os.environ)
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    return env


def main_job(root: Path, command: str, printer: Printer,
             launcher: str = 'hexapod_launch') -> Path:
    """Walk the main job as ``make run`` does; write main_job.json and its walk picture."""
    executable = shutil.which(launcher, path=str(Path(sys.executable).parent)) or launcher
    figures = root / 'docs' / 'figures'
    with tempfile.TemporaryDirectory(prefix='hexapod_docs_') as folder:
        report = Path(folder) / 'report'
        argv = [executable, '--report', str(report), '--no-gif', '--no-record']
        printer(f'hexapod_docs: main job: {" ".join(argv[1:])} (a few minutes)')
        lines, code = _run_echoed(argv, root)
        summary_file = report / 'summary.json'
        if not summary_file.is_file():
            raise RuntimeError(f'the main job wrote no summary (exit code {code})')
        summary = json.loads(summary_file.read_text())
        if (report / 'walk.png').is_file():
            shutil.copyfile(report / 'walk.png', figures / 'main_job_walk.png')
    lines = [line.replace(f'{root}/', '') for line in transcript(lines)]
    write_figures(figures / 'main_job_transcript.json', {'lines': lines},
                  command=command, renderer='hexapod_sim.docs.renderers:transcript')
    return write_figures(figures / 'main_job.json',
                         {'walk_command': 'make run', 'summary': summary,
                          'picture': 'docs/figures/main_job_walk.png'},
                         command=command, renderer='hexapod_sim.docs.renderers:main_job')


def _run_echoed(argv: list[str], root: Path) -> tuple[list[str], int]:
    """Run a child, echoing its output on stderr; return its output lines and exit code."""
    with subprocess.Popen(argv, cwd=root, env=_env(), stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True) as child:
        assert child.stdout is not None
        lines = []
        for line in child.stdout:
            sys.stderr.write(line)
            lines.append(line.rstrip('\n'))
    return lines, child.returncode


def transcript(lines: list[str], *, steps: int = 2) -> list[str]:
    """Return what the launcher prints, shortened: its own lines and the first steps."""
    kept: list[str] = []
    shown = 0
    for line in lines:
        if line.startswith('step '):
            shown += 1
            if shown <= steps:
                kept.append(line)
            elif shown == steps + 1:
                kept.append('...')
        elif line.startswith(('hexapod_launch:', 'summary:', 'steps:')):
            kept.append(line)
    return kept


def count_tests(collected: str) -> dict[str, int]:
    """Return tests per folder from ``pytest --collect-only -q`` output."""
    counts: dict[str, int] = {}
    for line in collected.splitlines():
        if '::' not in line:
            continue
        path = line.split('::', 1)[0]
        match = re.match(r'src/([^/]+)/', path)
        folder = match.group(1) if match else path.split('/', 1)[0] + '/'
        counts[folder] = counts.get(folder, 0) + 1
    return counts


def test_count(root: Path, command: str, printer: Printer) -> Path:
    """Count the suite's tests (pytest's collection); write tests.json."""
    printer('hexapod_docs: counting the tests (pytest --collect-only)')
    done = subprocess.run([sys.executable, '-m', 'pytest', '--collect-only', '-q',
                           '-p', 'no:cacheprovider', '-p', 'no:xdist'],
                          cwd=root, env=_env(), capture_output=True, text=True, check=False)
    counts = count_tests(done.stdout)
    if done.returncode != 0 or not counts:
        raise RuntimeError(f'pytest could not collect the suite (exit code {done.returncode})')
    return write_figures(root / 'docs' / 'figures' / 'tests.json',
                         {'tests': sum(counts.values()), 'by_folder': counts},
                         command=command, renderer='hexapod_sim.docs.renderers:test_count')


def turns(root: Path, command: str, printer: Printer) -> Path:
    """Plan the flat turns of ``hexapod_turn_bench``, walk its PyBullet one; write turns.json."""
    from hexapod_planner.geometry import Geometry
    from ..benchmarks.turn_bench import flat_figures, pybullet_figures

    printer("hexapod_docs: planning the flat-ground turns (hexapod_turn_bench's first figures)")
    lines = flat_figures(Geometry())
    printer('hexapod_docs: a quarter turn in PyBullet on flat ground (under a minute)')
    lines += pybullet_figures(Geometry())
    return write_figures(root / 'docs' / 'figures' / 'turns.json',
                         {'lines': [line.strip() for line in lines]},
                         command=command, renderer='hexapod_sim.docs.renderers:transcript')


def routes(root: Path, command: str, printer: Printer) -> Path:
    """Run ``hexapod_route_bench`` (20 held-out seeds); write its summary lines as routes.json."""
    executable = shutil.which('hexapod_route_bench', path=str(Path(sys.executable).parent))
    printer('hexapod_docs: hexapod_route_bench (planning on 20 dense minefields, a minute or two)')
    lines, code = _run_echoed([executable or 'hexapod_route_bench'], root)
    kept = [line for line in lines if line.startswith(('map ', 'planning:', 'no route'))]
    if code != 0 or not kept:
        raise RuntimeError(f'hexapod_route_bench failed (exit code {code})')
    return write_figures(root / 'docs' / 'figures' / 'routes.json', {'lines': kept},
                         command=command, renderer='hexapod_sim.docs.renderers:transcript')


def sim_bench(root: Path, command: str, printer: Printer) -> Path:
    """Run ``hexapod_sim_bench`` (both backends on three terrains); write sim_bench.json."""
    executable = shutil.which('hexapod_sim_bench', path=str(Path(sys.executable).parent))
    printer('hexapod_docs: hexapod_sim_bench (both backends on three terrains, about a minute)')
    lines, code = _run_echoed([executable or 'hexapod_sim_bench'], root)
    kept = [line for line in lines if line.strip()]
    if code != 0 or len(kept) < 3:
        raise RuntimeError(f'hexapod_sim_bench failed (exit code {code})')
    return write_figures(root / 'docs' / 'figures' / 'sim_bench.json', {'lines': kept},
                         command=command, renderer='hexapod_sim.docs.renderers:transcript')


def suite_summary(lines: list[str]) -> dict[str, int]:
    """Return pytest's final counts (``passed``, ``failed``, ...) from its output lines."""
    for line in reversed(lines):
        found = re.findall(r'(\d+) (passed|failed|errors?|skipped|xfailed|xpassed)', line)
        if found and line.strip().startswith('=') and ' in ' in line:
            return {kind.rstrip('s') if kind.startswith('error') else kind: int(count)
                    for count, kind in found}
    return {}


def suite_time(root: Path, command: str, printer: Printer) -> Path:
    """Run ``make test`` as a user does; write its wall and CPU seconds to suite_time.json."""
    import resource
    import time

    printer('hexapod_docs: make test (the whole suite, a few minutes)')
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    begin = time.perf_counter()
    lines, code = _run_echoed(['make', 'test'], root)
    wall = time.perf_counter() - begin
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    counts = suite_summary(lines)
    if code != 0 or not counts.get('passed') or counts.get('failed') or counts.get('error'):
        raise RuntimeError(f'make test failed (exit code {code}, {counts or "no summary"})')
    workers = next((m.group(1) for line in lines
                    for m in [re.search(r'pytest -n (\d+)', line)] if m), '')
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return write_figures(root / 'docs' / 'figures' / 'suite_time.json',
                         {'wall_s': round(wall, 1), 'cpu_s': round(cpu, 1), 'counts': counts,
                          'workers': int(workers) if workers else None},
                         command=command, renderer='hexapod_sim.docs.renderers:suite_time')


MEASUREMENTS = {'main_job': main_job, 'tests': test_count, 'turns': turns, 'routes': routes,
                'sim_bench': sim_bench, 'suite_time': suite_time}
#: Measurements ``--measure all`` (``make docs``) leaves out: each is its own command.
SLOW = ('suite_time',)
