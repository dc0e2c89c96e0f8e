"""The safe switch measured: the composed controller with and without it, in the same run.

``hexapod_safe_bench --figures docs/figures/safe_switch.json`` walks
the exact heuristic and the composed controller (suite settings, an empty table learning
online) with ``safe_switch`` off and on over validation seeds of a few families, on the
walking model, and reports per family and formulation the steps to the goal, how many
walks beat, tie or lose against the heuristic, the worst walk against it, the median
decision time (CPU time, stance evaluation and learning included), how many proposals the
switch overruled and how many stances its heuristic walks looked at (most of them already
evaluated for the decisions; the first walk, from the start, is made when the terrain loads
and is not in the decision times).  Progress on stderr.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from typing import Any, Callable, Sequence

from hexapod_planner.bench import write_figure_file
from .bench import TimedPolicy
from .common import parse_seeds

#: What is measured by default: validation seeds only (never the held-out ones).
FAMILIES = ('ditches', 'clusters', 'holes', 'minefield')
SEEDS = '100-104'
FORMULATIONS = ('rich', 'source')


def safe_bench(families: Sequence[str], seeds: Sequence[int], formulations: Sequence[str], *,
               max_steps: int = 400, progress: Callable[[str], None] | None = None
               ) -> dict[str, Any]:
    """Return the walks of the heuristic and the composed controller without and with the switch."""  # noqa: E501 (one-line summary; shortening would reword it)
    from hexapod_terrain.generators import generate
    from ..episode import run_episode
    from ..factory import make_policy
    from ..formulation import make_model
    from ..policies.heuristic import HeuristicPolicy
    from .suite import LEARNER_SETTINGS, suite_config

    rows: list[dict[str, Any]] = []
    total = len(families) * len(seeds) * len(formulations)
    begin = time.monotonic()
    for family in families:
        for formulation in formulations:
            for seed in seeds:
                terrain = generate(family, seed=seed)
                row: dict[str, Any] = {'family': family, 'formulation': formulation,
                                       'seed': seed}
                walked = run_episode(make_model(terrain, formulation), HeuristicPolicy(),
                                     max_steps=max_steps, record=False)
                row['heuristic_steps'] = walked.summary.steps_to_goal
                for switch in (False, True):
                    config = suite_config({**LEARNER_SETTINGS, 'composed.safe_switch': switch})
                    composed = make_policy('composed', config, seed=0, learning=True)
                    policy = TimedPolicy(composed)
                    walked = run_episode(make_model(terrain, formulation), policy,
                                         max_steps=max_steps, learn=True, record=False)
                    name = 'on' if switch else 'off'
                    row[f'{name}_steps'] = walked.summary.steps_to_goal
                    row[f'{name}_median_ms'] = statistics.median(policy.times) * 1e3
                    row[f'{name}_overruled'] = composed.overruled
                    row[f'{name}_rollout_stances'] = composed.steps_to_go.rolled
                rows.append(row)
                if progress is not None:
                    done = len(rows)
                    rate = done / max(time.monotonic() - begin, 1e-9)
                    progress(f'safe_bench {done}/{total} ({rate:.2f}/s, ETA '
                             f'{(total - done) / rate:.0f} s): {family} {formulation} {seed}: '
                             f'heuristic {row["heuristic_steps"]}, off {row["off_steps"]}, '
                             f'on {row["on_steps"]}')
    return {'seeds': [min(seeds), max(seeds)], 'summary': summarise(rows), 'terrains': rows}


def summarise(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Return one line per family and formulation (walks reaching the goal only)."""
    out = []
    keys = sorted({(r['family'], r['formulation']) for r in rows},
                  key=lambda k: ([r['family'] for r in rows].index(k[0]), k[1]))
    for family, formulation in keys:
        mine = [r for r in rows if (r['family'], r['formulation']) == (family, formulation)
                and r['heuristic_steps'] is not None]
        line: dict[str, Any] = {'family': family, 'formulation': formulation,
                                'terrains': len(mine),
                                'heuristic_steps': _mean(r['heuristic_steps'] for r in mine)}
        for name in ('off', 'on'):
            walks = [r for r in mine if r[f'{name}_steps'] is not None]
            diffs = [r[f'{name}_steps'] - r['heuristic_steps'] for r in walks]
            line[name] = {
                'steps': _mean(r[f'{name}_steps'] for r in walks),
                'goal': len(walks),
                'beats': sum(d < 0 for d in diffs), 'ties': sum(d == 0 for d in diffs),
                'loses': sum(d > 0 for d in diffs), 'worst': max(diffs) if diffs else None,
                'median_ms': _median(r[f'{name}_median_ms'] for r in mine),
                'overruled': sum(r[f'{name}_overruled'] for r in mine),
                'rollout_stances': sum(r[f'{name}_rollout_stances'] for r in mine)}
        out.append(line)
    return out


def _mean(values: Any) -> float | None:
    values = list(values)
    return statistics.mean(values) if values else None


def _median(values: Any) -> float | None:
    values = list(values)
    return statistics.median(values) if values else None


def render(data: dict[str, Any]) -> str:
    """Return the Markdown table of a safe-switch figure file."""
    low, high = data['seeds']
    lines = [f'Composed controller without and with the safe switch, suite settings, an empty '
             f'table learning online, validation seeds {low}-{high}, on the walking model; '
             'steps to the goal, walks against the heuristic-only walk, median decision time '
             '(CPU, stance evaluation and learning included); proposals the switch overruled and '
             "stances on its heuristic walks, over the family's walks.", '',
             '| family | key | heuristic | steps off / on | beats / ties / loses off '
             '| beats / ties / loses on | worst off / on | median ms off / on '
             '| overruled | rollout stances |',
             '| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |']
    for s in data['summary']:
        off, on = s['off'], s['on']

        def worst(x: dict[str, Any]) -> str:
            return '-' if x['worst'] is None else f'{x["worst"]:+d}'
        lines.append(
            f'| {s["family"]} | {s["formulation"]} | {s["heuristic_steps"]:.2f} '
            f'| {off["steps"]:.2f} / {on["steps"]:.2f} '
            f'| {off["beats"]} / {off["ties"]} / {off["loses"]} '
            f'| {on["beats"]} / {on["ties"]} / {on["loses"]} | {worst(off)} / {worst(on)} '
            f'| {off["median_ms"]:.2f} / {on["median_ms"]:.2f} | {on["overruled"]} '
            f'| {on["rollout_stances"]} |')
    measured = data.get('measured', {})
    lines += ['', f'<sub>Measured {measured.get("date", "?")} on {measured.get("machine", "?")} '
              f'by `{measured.get("command", "?")}`.</sub>']
    return '\n'.join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the tool."""
    parser = argparse.ArgumentParser(prog='hexapod_safe_bench',
                                     description=__doc__.split('\n\n')[0])
    parser.add_argument('--families', default=','.join(FAMILIES))
    parser.add_argument('--seeds', default=SEEDS, help='validation seeds (A-B or A,B,..)')
    parser.add_argument('--formulations', default=','.join(FORMULATIONS))
    parser.add_argument('--figures', default='', help='write the figure file here')
    args = parser.parse_args(argv)
    try:
        seeds = parse_seeds(args.seeds)
    except ValueError as error:
        parser.error(str(error))
    data = safe_bench(args.families.split(','), seeds, args.formulations.split(','),
                      progress=lambda line: print(line, file=sys.stderr, flush=True))
    if args.figures:
        write_figure_file(args.figures, data,
                          renderer='hexapod_learner.tools.safe_bench:render')
        with open(args.figures, encoding='utf-8') as stream:
            data = json.load(stream)
    print(render(data))
    return 0


if __name__ == '__main__':
    sys.exit(main())
