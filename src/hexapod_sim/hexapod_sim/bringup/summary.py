"""The launcher's output after the walk: the report folder and the printed summary.

:func:`write_report` writes the summary JSON, the top-down picture of the walk and the GIF;
:func:`print_summary` prints the short summary; :func:`make_printer` is the line printer
the launcher and its nodes' output share.
"""

from __future__ import annotations

import json
from pathlib import Path
import threading
from typing import Any

from .walk_log import StepLog


def write_report(report: Path, terrain: Any, log: StepLog, summary: dict, *, gif: bool,
                 printer: Any, picture: bool = True) -> None:
    """Write the summary, the top-down walk picture and the GIF into the report folder."""
    (report / 'summary.json').write_text(json.dumps(summary, indent=2, default=str) + '\n')
    if picture:
        _write_picture(report, terrain, log, summary, printer)
    frames = sorted((report / 'frames').glob('*.png')) if (report / 'frames').is_dir() else []
    if gif and frames:
        import imageio.v3 as iio

        from ..physics.camera import write_gif
        step = max(1, len(frames) // 300)
        write_gif([iio.imread(f) for f in frames[::step]], report / 'walk.gif', fps=8)


def _write_picture(report: Path, terrain: Any, log: StepLog, summary: dict,
                   printer: Any) -> None:
    """Draw the walk from above (footholds, body trail, route) into ``report/walk.png``."""
    from ..physics.camera import write_topdown
    footholds, trail = [], []
    for record in log.records:
        state = record['state']
        if state is not None and state['body'] is not None:
            trail.append(state['body'][:2])
        if record['outcome']['executed']:
            for leg, point in enumerate(record['outcome']['actual_footholds'].values()):
                if record['decision']['lift'][list(record['decision']['lift'])[leg]]:
                    footholds.append((point[0], point[1], leg))
    try:
        turns = (f', {summary["turns"]} turns in {summary["turn_steps"]} steps'
                 if summary.get('turns') else '')
        write_topdown(terrain, report / 'walk.png', footholds=footholds, trail=trail,
                      title=f'{terrain.name}: {summary["steps"]} steps{turns}, '
                            f'{footholds_text(summary)}',
                      route=summary.get('route'))
    except Exception as error:  # noqa: BLE001 - a picture must not hide the walk's result
        printer(f'hexapod_launch: could not draw the walk: {error}')


def heuristic_only_steps(terrain: Any, max_steps: int, route: Any = None,
                         geometry: Any = None) -> int | None:
    """Return the straight steps of a heuristic-only walk of the course (the walking model).

    ``geometry`` is the walk's own (its placement tolerance), so the two walks compare.
    """
    from hexapod_learner.episode import heuristic_steps
    try:
        if route is not None and len(route.segments) > 1:
            from hexapod_learner.policies.heuristic import HeuristicPolicy
            from hexapod_learner.route_episode import run_route_episode
            walked = run_route_episode(route, HeuristicPolicy(), terrain=terrain,
                                       geometry=geometry, max_steps=max_steps)
            return walked.steps if walked.reached_goal else None
        return heuristic_steps(terrain, max_steps=max_steps, geometry=geometry)
    except ValueError:  # a start the model cannot stand on: nothing to compare with
        return None


def print_summary(summary: dict, report: Path | None, printer: Any) -> None:
    """Print the short summary of the walk."""
    outcome = ('reached the goal' if summary['reached_goal'] else
               'deadlocked' if summary['deadlock'] else 'did not reach the goal')
    margin = summary['min_margin']
    printer(f'summary: {outcome} in {summary["steps"]} steps, {summary["distance"]:.2f} m walked, '
            f'{footholds_text(summary)}, {summary["refused"]} refused '
            f'decisions, minimum margin {margin if margin is None else round(margin, 3)} m, '
            f'methods {summary["methods"]}')
    if summary.get('heuristic_only_steps') is not None:
        printer(f'steps: this walk {summary["steps"]}, a heuristic-only walk of the same course '
                f'{summary["heuristic_only_steps"]} (walking model)')
    if report is not None:
        made = [name for name in ('steps.jsonl', 'summary.json', 'walk.png', 'learning_curve.png',
                                  'walk.gif', 'tables.hexq', 'walk.mcap')
                if (report / name).exists()]
        printer(f'report: {report}/ ({", ".join(made)})')


def make_printer() -> Any:
    """Return a print function safe to call from several threads (one line at a time)."""
    lock = threading.Lock()

    def emit(line: str) -> None:
        with lock:
            print(line, flush=True)
    return emit


def footholds_text(summary: dict) -> str:
    """Say what the walk's measured feet show; "0 forbidden footholds" only when proven.

    That needs no forbidden contact, no measured foot inside the safety margin and landing
    figures for every executed step; otherwise the counts are given as they are.
    """
    contacts = summary['forbidden_footholds']
    inside = summary.get('landing_inside', 0)
    unmeasured = summary.get('landing_unmeasured', summary['steps'])
    gap = summary.get('min_landing_gap')
    gap_text = '' if gap is None else f', smallest measured gap {gap:.4f} m'
    if inside:
        return (f'{contacts} forbidden contacts, {inside} measured feet INSIDE the safety '
                f'margin{gap_text}')
    if unmeasured:
        return (f'{contacts} forbidden contacts, {unmeasured} steps with no measured feet '
                f'check{gap_text}')
    return f'{contacts} forbidden footholds (0 measured feet inside the margin{gap_text})'
