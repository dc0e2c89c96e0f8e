"""Renderers of the figure files this package measures (``renderer`` entries point here)."""

from __future__ import annotations

from typing import Any


def _margin_mm(value: float | None) -> str:
    """Return a margin in metres as millimetres, or a dash when none was measured."""
    return '-' if value is None else f'{value * 1000:.1f} mm'


def main_job(data: dict[str, Any]) -> str:
    """Render the main job's walk summary (``docs/figures/main_job.json``) as a short table."""
    s = data['summary']
    outcome = ('reached the goal' if s['reached_goal'] else
               'deadlocked' if s['deadlock'] else 'did not reach the goal')
    turn_steps = s.get('turn_steps') or 0
    route = s.get('route') or []
    methods = ', '.join(f'{name} {count}' for name, count in sorted(s['methods'].items()))
    rows = [
        ('walk', f'{data.get("walk_command", "make run")}: {s["backend"]}, {s["method"]}, '
                 f'terrain `{s["terrain"]}`'),
        ('outcome', f'{outcome} (x = {s["goal_x"]:.2f} m) in **{s["steps"]} straight steps**'),
        ('turns in place', f'{s["turns"]}, of {turn_steps} steps in all' if s.get('turns')
         else 'none'),
        ('route', f'{len(route)} segments, {s["route_length"]:.2f} m'
                  if route else 'the straight line'),
        ('distance walked', f'{s["distance"]:.2f} m'),
        ('forbidden footholds', str(s['forbidden_footholds'])),
        ('refused decisions', str(s['refused'])),
        ('smallest stability margin', f'{_margin_mm(s["min_margin"])}; '
                                      f'turn steps {_margin_mm(s.get("turn_min_margin"))}'),
        ('straight steps decided by', methods or '-'),
        ('heuristic-only walk of the same course', '-' if s.get('heuristic_only_steps') is None
         else f'{s["heuristic_only_steps"]} straight steps (walking model)'),
        ('wall time of the walk', f'{s["wall_time_s"]:.0f} s (graph start to goal, without the '
                                  'pretraining)'),
    ]
    lines = ['| main job | measured |', '| --- | --- |']
    lines += [f'| {name} | {value} |' for name, value in rows]
    return '\n'.join(lines)


def test_count(data: dict[str, Any]) -> str:
    """Render the suite's size (``docs/figures/tests.json``): the total and per folder."""
    folders = ', '.join(f'`{folder}` {count}' for folder, count in data['by_folder'].items())
    return f'The suite holds **{data["tests"]} tests** ({folders}).'


def suite_time(data: dict[str, Any]) -> str:
    """Render how long ``make test`` took (``docs/figures/suite_time.json``)."""
    minutes, seconds = divmod(round(data['wall_s']), 60)
    workers = f' on {data["workers"]} pytest workers' if data.get('workers') else ''
    return (f'`make test` passed {data["counts"]["passed"]} tests in **{minutes} min '
            f'{seconds:02d} s**{workers} ({data["cpu_s"]:.0f} CPU-s).')


def transcript(data: dict[str, Any]) -> str:
    """Render what a command printed (``lines``) as a text block."""
    return '```text\n' + '\n'.join(data['lines']) + '\n```'
