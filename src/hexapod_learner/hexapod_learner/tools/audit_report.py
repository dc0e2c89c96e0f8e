"""The safety audit's report: its figures as text, progress lines and JSON files.

:func:`format_result` is what ``hexapod_safety_audit`` prints; :func:`write_json` writes
the figures (atomically) and :func:`progress_printer` the progress lines on stderr with a
JSON checkpoint; :func:`figures` wraps the figures for docs/figures/ (with the ``measured``
block) and :func:`render` turns such a file into the markdown of docs/safety.md.
"""

from __future__ import annotations

import datetime
import json
import math
import sys
import time
from typing import Any, Callable, Sequence, TextIO

from hexapod_terrain.files import machine_description, write_text_atomic
from .audit_sweep import AuditResult


def format_result(result: AuditResult) -> str:
    """Return the audit's figures as text, violations last."""
    gap = '-' if math.isinf(result.min_gap) else f'{result.min_gap:.4f} m'
    margin = '-' if math.isinf(result.min_margin) else f'{result.min_margin:.4f} m'
    turn_gap = '-' if math.isinf(result.turn_min_gap) else f'{result.turn_min_gap:.4f} m'
    lines = [
        f'steps checked: {result.steps} ({result.feet_checked} feet) in {result.walks} walks '
        f'on {result.terrains} terrains, {result.seconds:.0f} s',
        f'routes: {result.route_walks} route walks, {result.turns} turns in '
        f'{result.turn_steps} turn steps, smallest turn-stance gap {turn_gap}',
        'steps per policy: ' + ', '.join(f'{name} {count}' for name, count
                                         in sorted(result.policy_steps.items())),
        f'generators: {", ".join(sorted(result.generators))}; resolutions (m): '
        f'{", ".join(f"{r:g}" for r in sorted(result.resolutions))}',
        f'smallest pad-to-forbidden gap: {gap} ({result.min_gap_at})',
        f'smallest stability margin: {margin} ({result.min_margin_at})',
        f'skipped (no stable start stance, no route or bad spec): {len(result.skipped)}',
        f'violations: {result.violation_count}',
    ]
    lines += [v['line'] for v in result.earlier_violations if isinstance(v, dict) and 'line' in v]
    lines += [v.line() for v in result.violations]
    return '\n'.join(lines)


def measured_block(command: str) -> dict[str, str]:
    """Return the ``measured`` block of a docs/figures file: date, machine, command."""
    now = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds')
    return {'date': now, 'machine': machine_description(), 'command': command}


def figures(result: AuditResult, command: str, chunks: Sequence[str] = (), *,
            resumable: bool = True) -> dict[str, Any]:
    """Return what the audit writes as JSON: its result, how it was measured, its renderer.

    ``chunks`` are the command lines of the earlier chunks of a resumed audit;
    ``resumable`` is False for figures that stop inside a terrain (an interruption).
    """
    return {'measured': {**measured_block(command), 'chunks': [*chunks, command]},
            'renderer': 'hexapod_learner.tools.audit_report:render', **result.to_json(),
            'resumable': resumable}


def render(data: dict[str, Any]) -> str:
    """Return the markdown of a safety-audit figures file (docs/safety.md's blocks)."""
    gap = data.get('min_gap_m')
    turn_gap = data.get('turn_min_gap_m')
    margin = data.get('min_margin_m')
    fmt = (lambda v: '-' if v is None else f'{v:.5f} m')  # noqa: E731
    rows = [
        ('steps checked (straight and turn steps)', f'{data["steps"]:,}'),
        ('feet checked', f'{data["feet_checked"]:,}'),
        ('walks / route walks', f'{data["walks"]:,} / {data.get("route_walks", 0):,}'),
        ('turns / turn steps', f'{data.get("turns", 0):,} / {data.get("turn_steps", 0):,}'),
        ('terrains', f'{data["terrains"]:,}'),
        ('smallest pad-to-forbidden gap', fmt(gap)),
        ('smallest gap of a turn stance', fmt(turn_gap)),
        ('smallest stability margin', fmt(margin)),
        ('violations', str(len(data.get('violations', [])))),
        ('finished', 'yes' if data.get('finished') else 'no (a chunk: resume it)'),
    ]
    lines = ['| figure | value |', '| --- | --- |'] + [f'| {a} | {b} |' for a, b in rows]
    parts = data.get('measured', {}).get('parts', [])
    if parts:
        lines += ['', f'Added up from {len(parts)} audits over disjoint seeds, run side by side:']
        lines += [f'- `{part["command"]}`: {part["seeds_done"]} terrain seeds, measured '
                  f'{part["date"]}' for part in parts]
    return '\n'.join(lines) + '\n'


def render_summary(data: dict[str, Any]) -> str:
    """Return one line of a safety-audit figures file (the README's ``view=``)."""
    fmt = (lambda key: '-' if data.get(key) is None  # noqa: E731
           else f'{1000 * data[key]:.2f} mm')
    return (f'Walking-model audit: **{data["steps"]:,} steps** ({data.get("turn_steps", 0):,} '
            f'of them turn steps, {data.get("turns", 0):,} turns) of 8 policies on '
            f'{data["terrains"]:,} terrains, {data["feet_checked"]:,} feet checked: smallest '
            f'pad-to-forbidden gap {fmt("min_gap_m")} (margin 20 mm), smallest stability '
            f'margin {fmt("min_margin_m")}, **{len(data.get("violations", []))} violations**.\n')


def write_json(path: str, data: dict[str, Any]) -> None:
    """Write JSON to a file atomically, or to stdout for '-'."""
    text = json.dumps(data, indent=2) + '\n'
    if path == '-':
        sys.stdout.write(text)
        return
    write_text_atomic(path, text, mode=None)


def progress_printer(stream: TextIO | None, every: float) -> Callable[[AuditResult, int], None]:
    """Return a progress callback: a line on ``stream`` every ``every`` seconds."""
    last = [time.perf_counter()]
    began = last[0]
    first_steps: list[int] = []

    def show(result: AuditResult, target: int) -> None:
        now = time.perf_counter()
        if not first_steps:
            first_steps.append(result.steps)
        if now - last[0] < every or stream is None:
            return
        last[0] = now
        rate = (result.steps - first_steps[0]) / max(now - began, 1e-9)
        gap = '-' if math.isinf(result.min_gap) else f'{result.min_gap:.4f}'
        stream.write(f'{result.steps}/{target} steps ({100 * result.steps / target:.0f} %), '
                     f'{result.walks} walks, {result.route_walks} routes, {result.turns} turns, '
                     f'{result.terrains} terrains, smallest gap {gap} m, '
                     f'violations {result.violation_count}, {rate:.0f} steps/s\n')
        stream.flush()
    return show
