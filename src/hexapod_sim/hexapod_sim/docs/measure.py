"""The cheap measurements ``make docs`` reruns: the main job's walk and the suite's size.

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
        done = subprocess.run(argv, cwd=root, env=_env(), stdout=sys.stderr, check=False)
        summary_file = report / 'summary.json'
        if not summary_file.is_file():
            raise RuntimeError(f'the main job wrote no summary (exit code {done.returncode})')
        summary = json.loads(summary_file.read_text())
        if (report / 'walk.png').is_file():
            shutil.copyfile(report / 'walk.png', figures / 'main_job_walk.png')
    return write_figures(figures / 'main_job.json',
                         {'walk_command': 'make run', 'summary': summary,
                          'picture': 'docs/figures/main_job_walk.png'},
                         command=command, renderer='hexapod_sim.docs.renderers:main_job')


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


MEASUREMENTS = {'main_job': main_job, 'tests': test_count}
