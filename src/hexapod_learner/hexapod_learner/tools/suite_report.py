"""The suite's reporting: per-policy summaries against the heuristic, Markdown and PNG.

:func:`summarise` turns the suite's walk rows into one line per (family, formulation,
policy, mode) against the heuristic, the receding-horizon oracle and, where the headroom
references are known (:mod:`.headroom`), the best known walk and the proven lower bound;
:func:`markdown` and :func:`plot` render them; :func:`write_outputs` writes ``suite.json``,
``suite.md`` and ``suite.png``; :func:`combine` merges earlier runs.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
import statistics
import sys
from typing import Any, Mapping, Sequence

from hexapod_terrain.files import machine_description, write_text_atomic
from .common import json_ready, number as _number

LEARNERS = ('tmap', 'qlearning', 'stochastic', 'composed')
MODES = ('frozen', 'online', 'fresh')


def best_known(rows: Sequence[dict[str, Any]],
               references: Mapping[str, Mapping[str, Any]] | None) -> dict[tuple, int]:
    """Return the fewest steps to the goal known per terrain (any walk or reference)."""
    best: dict[tuple, int] = {}
    for row in rows:
        if row.get('goal'):
            key = (row['family'], row['seed'])
            best[key] = min(best.get(key, row['steps']), row['steps'])
    for key, entry in (references or {}).items():
        family, seed = key.rsplit('/', 1)
        if entry.get('best') is not None:
            terrain = (family, int(seed))
            best[terrain] = min(best.get(terrain, entry['best']), entry['best'])
    return best


def summarise(rows: Sequence[dict[str, Any]],
              references: Mapping[str, Mapping[str, Any]] | None = None) -> list[dict[str, Any]]:
    """Return one line per (family, formulation, policy, mode) against the heuristic.

    ``gap_closed`` is the fraction of the heuristic's gap to the best known walk of each
    terrain (the fewest steps of any walk of the suite, any formulation, and of the strong
    references when given) that a policy closes; ``rh_gap_closed`` is the same against the
    receding-horizon oracle alone (a weak reference: a policy can close more than all of it).
    With references, ``lower_bound_mean`` is the proven lower bound of the steps.
    """
    heuristic = {(r['family'], r['formulation'], r['seed']): r for r in rows
                 if r['policy'] == 'heuristic'}
    limit = {(r['family'], r['formulation'], r['seed']): r for r in rows
             if r['policy'] == 'horizon_oracle'}
    known = best_known(rows, references)
    groups: dict[tuple, list[dict[str, Any]]] = {}
    for row in rows:
        groups.setdefault((row['family'], row['formulation'], row['policy'], row['mode']),
                          []).append(row)
    lines = []
    for (family, formulation, policy, mode), items in groups.items():
        steps = [r['steps'] for r in items]
        base = [heuristic[(family, formulation, r['seed'])]['steps'] for r in items]
        # Without the receding-horizon oracle's walks (--no-horizon-oracle) its figures are None.
        rh = [limit[(family, formulation, r['seed'])]['steps'] for r in items
              if (family, formulation, r['seed']) in limit]
        best = [known.get((family, r['seed']), b) for r, b in zip(items, base)]
        diffs = [s - b for s, b in zip(steps, base)]
        gap = statistics.mean(base) - statistics.mean(best)
        rh_gap = statistics.mean(base) - statistics.mean(rh) if rh else 0.0
        gained = statistics.mean(base) - statistics.mean(steps)
        means = [r['cycle_mean'] for r in items if r.get('cycle_mean') is not None]
        lows = [r['cycle_min'] for r in items if r.get('cycle_min') is not None]
        line = {
            'family': family, 'formulation': formulation, 'policy': policy, 'mode': mode,
            'terrains': len(items), 'goals': sum(r['goal'] for r in items),
            'steps_mean': statistics.mean(steps), 'heuristic_steps_mean': statistics.mean(base),
            'oracle_steps_mean': statistics.mean(rh) if rh else None,
            'best_known_steps_mean': statistics.mean(best),
            'gap_closed': gained / gap if gap > 1e-9 else None,
            'rh_gap_closed': gained / rh_gap if rh_gap > 1e-9 else None,
            'worst_vs_heuristic': max(diffs),
            'beats': sum(d < 0 for d in diffs) / len(diffs),
            'ties': sum(d == 0 for d in diffs) / len(diffs),
            'loses': sum(d > 0 for d in diffs) / len(diffs),
            'cycle_mean': statistics.mean(means) if means else None,
            'cycle_min': min(lows) if lows else None,
            'time_median_ms': 1e3 * statistics.median(r['time_median'] for r in items),
            'forbidden_footholds': sum(r['forbidden_footholds'] for r in items)}
        if references:
            bounds = [references.get(f'{family}/{r["seed"]}', {}).get('lower_bound')
                      for r in items]
            line['lower_bound_mean'] = (statistics.mean(bounds) if None not in bounds
                                        else None)
        lines.append(line)
    return lines


def markdown(lines: Sequence[dict[str, Any]], times: Sequence[dict[str, Any]]) -> str:
    """Return the summary as Markdown tables."""
    out = ['| family | formulation | policy | mode | steps to goal | heuristic | '
           'RH oracle | best known | lower bound | gap closed | beats / ties / loses | '
           'worst vs heur. | cycle ratio mean / min | median ms |',
           '| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |']
    for r in lines:
        if r['policy'] == 'heuristic':
            continue
        out.append(
            f'| {r["family"]} | {r["formulation"]} | {r["policy"]} | {r["mode"]} | '
            f'{r["steps_mean"]:.2f} | {r["heuristic_steps_mean"]:.2f} | '
            f'{_number(r["oracle_steps_mean"], 2)} | {r["best_known_steps_mean"]:.2f} | '
            f'{_number(r.get("lower_bound_mean"), 2)} | {_number(r["gap_closed"], 2)} | '
            f'{r["beats"]:.2f} / {r["ties"]:.2f} / {r["loses"]:.2f} | '
            f'{r["worst_vs_heuristic"]:+d} | {_number(r["cycle_mean"])} / '
            f'{_number(r["cycle_min"])} | {r["time_median_ms"]:.2f} |')
    if times:
        out += ['', '| policy (cold model, ' + times[0]['terrain'] + ') | steps | '
                'median ms | mean ms |', '| --- | --- | --- | --- |']
        out += [f'| {t["policy"]} | {t["steps"]} | {t["time_median_ms"]:.3f} | '
                f'{t["time_mean_ms"]:.3f} |' for t in times]
    return '\n'.join(out) + '\n'


def plot(path: Path, lines: Sequence[dict[str, Any]]) -> None:
    """Draw steps to the goal relative to the heuristic per family, policy and mode (PNG)."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    families = list(dict.fromkeys(r['family'] for r in lines))
    formulations = list(dict.fromkeys(r['formulation'] for r in lines))
    fig, axes = plt.subplots(len(formulations), 1, figsize=(10.0, 3.4 * len(formulations)),
                             dpi=110, squeeze=False)
    labels = [('horizon_oracle', '-')] + [(p, m) for p in LEARNERS for m in MODES]
    colours = plt.get_cmap('tab20').colors
    # Alg. 2 exploring on a live walk loses tens of steps: clip the axis so that the small
    # differences stay readable, and write the clipped values on their bars.
    top, bottom = 10.0, -5.0
    for ax, formulation in zip(axes[:, 0], formulations):
        width = 0.8 / len(labels)
        for index, (policy, mode) in enumerate(labels):
            values = []
            for family in families:
                match = [r for r in lines if (r['family'], r['formulation'], r['policy'],
                                              r['mode']) == (family, formulation, policy, mode)]
                values.append(match[0]['steps_mean'] - match[0]['heuristic_steps_mean']
                              if match else math.nan)
            xs = [k + (index - len(labels) / 2 + 0.5) * width for k in range(len(families))]
            ax.bar(xs, [min(max(v, bottom), top) for v in values], width,
                   color=colours[index % len(colours)],
                   label=policy if mode == '-' else f'{policy} {mode}')
            for x, value in zip(xs, values):
                if math.isfinite(value) and value > top:
                    ax.text(x, top, f'+{value:.0f}', rotation=90, ha='center', va='top',
                            fontsize=6)
        ax.axhline(0.0, color='k', lw=0.8)
        ax.set_ylim(bottom, top)
        ax.set_xticks(range(len(families)), families)
        ax.set_ylabel('steps to goal - heuristic')
        ax.set_title(f'held-out seeds, {formulation} formulation (below 0: fewer steps)')
        ax.grid(axis='y', alpha=0.3)
    axes[0, 0].legend(fontsize=6, ncol=1, loc='upper left', bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)


def write_outputs(out: Path, rows: list[dict[str, Any]], times: list[dict[str, Any]],
                  facts: dict[str, Any], *,
                  references: Mapping[str, Mapping[str, Any]] | None = None) -> None:
    """Write suite.json, suite.md and suite.png and print the Markdown."""
    lines = summarise(rows, references)
    document = {**facts, 'summary': lines, 'timing': times, 'rows': rows}
    if references:
        document['references'] = references
    write_text_atomic(out / 'suite.json', json.dumps(json_ready(document), indent=1) + '\n')
    text = markdown(lines, times)
    write_text_atomic(out / 'suite.md', text)
    plot(out / 'suite.png', lines)
    print(text)
    print(f'wrote {out / "suite.json"}, {out / "suite.md"}, {out / "suite.png"}')


def seed_ranges(seeds: Sequence[int]) -> str:
    """Write seeds compactly: ``[1, 2, 3, 7]`` as ``'1-3, 7'``."""
    parts: list[str] = []
    for seed in sorted(seeds):
        if parts and '-' in parts[-1] and int(parts[-1].split('-')[1]) == seed - 1:
            parts[-1] = f'{parts[-1].split("-")[0]}-{seed}'
        elif parts and '-' not in parts[-1] and int(parts[-1]) == seed - 1:
            parts[-1] = f'{parts[-1]}-{seed}'
        else:
            parts.append(str(seed))
    return ', '.join(parts)


def seed_kind(data: Mapping[str, Any]) -> str:
    """Return what a run's test seeds are: 'Validation' (all of them), else 'Held-out'."""
    from .common import parse_seeds
    from .suite import VALIDATION_SEEDS

    validation = set(parse_seeds(VALIDATION_SEEDS))
    seeds = set(data['test_seeds']) | set(data['basic_test_seeds'])
    return 'Validation' if seeds and seeds <= validation else 'Held-out'


def render(data: dict[str, Any]) -> str:
    """Return a suite figure file's summary as Markdown (the docs' generated block)."""
    head = (f'{seed_kind(data)} seeds {seed_ranges(data["test_seeds"])} of the complex families, '
            f'{seed_ranges(data["basic_test_seeds"])} of the basic ones; families '
            f'{", ".join(data["families"])}, formulations '
            f'{", ".join(data["formulations"])}, settings {data["config"] or "of the suite"}; '
            f'{data["measured"]["machine"]}.')
    return head + '\n\n' + markdown(data['summary'], data['timing'])


def write_figure(path: str | Path, rows: Sequence[dict[str, Any]],
                 times: Sequence[dict[str, Any]], *, command: Sequence[str],
                 facts: dict[str, Any],
                 references: Mapping[str, Mapping[str, Any]] | None = None) -> None:
    """Write the suite's summary as a docs figure file (measured block, renderer)."""
    import shlex

    from .common import write_json
    from datetime import datetime, timezone

    write_json(path, {
        'measured': {'date': datetime.now(timezone.utc).isoformat(timespec='seconds'),
                     'machine': machine_description(), 'command': shlex.join(command)},
        'renderer': 'hexapod_learner.tools.suite_report:render', **facts,
        'summary': summarise(rows, references), 'timing': list(times)})


def combine(paths: Sequence[str], out: Path) -> int:
    """Combine the rows and timings of several suite.json files into one set of outputs."""
    rows: list[dict[str, Any]] = []
    times: list[dict[str, Any]] = []
    facts: dict[str, Any] = {'combined': list(paths)}
    references: dict[str, Any] = {}
    for path in paths:
        try:
            document = json.loads(Path(path).read_text())
            rows += document['rows']
            times += document.get('timing', [])
            references = {**references, **document.get('references', {})}
        except (OSError, ValueError, KeyError) as error:
            print(f'hexapod_eval_suite: {path}: not a suite result ({error})', file=sys.stderr)
            return 2
        for key in ('settings', 'train_seeds', 'test_seeds', 'basic_test_seeds', 'epochs'):
            facts.setdefault(key, document.get(key))
    out.mkdir(parents=True, exist_ok=True)
    write_outputs(out, rows, times, facts, references=references or None)
    return 0
