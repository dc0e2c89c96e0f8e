"""``hexapod_eval_suite``: train on seeds A, evaluate on held-out seeds B, for every policy.

For each terrain family (complex: ``ditches``, ``clusters``; basic: ``minefield``, ``holes``,
``stones``, ``rough``) and each formulation (``source``: the source's 12-D ``(p, r)`` key;
``rich``: :class:`~hexapod_learner.formulation.RichKeyModel`; ``free``, on request: the rich
key with richer moves, :class:`~hexapod_learner.formulation.FreeGaitModel`, scored against
the source's receding-horizon oracle because its own is too large to search), every
learner (T-map, Alg. 2,
Alg. 3, composed) is trained online over whole walks on the training seeds A, then walks
each held-out seed B three ways:

* ``frozen``: the trained tables, learning off;
* ``online``: the trained tables, learning on while it walks;
* ``fresh``: an empty table learning online (what the learner does with no training).

The heuristic is the baseline and the receding-horizon oracle (plan K steps, take the
first, plan again) the limit.  Scores, all capped at the goal line: steps to the goal, the
per-cycle ratio of each K-step cycle's distance to the oracle's best from the cycle's first
stance (mean and minimum), the fraction of terrains where a policy beats, ties or loses to
the heuristic in steps, and the fraction of the heuristic's gap to the receding-horizon
oracle it closes.  Decision times are measured separately on cold models of a 6 m x 3 m
map at 0.02 m (``mixed:width=3,ditch_stretch=0``), stance evaluation included.

Writes ``suite.json``, ``suite.md`` and ``suite.png`` to ``--out``; never tunes anything on
seeds B (the learner settings are fixed in :data:`LEARNER_SETTINGS`).

The default seeds are those of the learner README (training 0-19, held-out 300-319, basic
held-out 300-309).  The whole run takes about an hour on a 2-core machine, most of it the
receding-horizon oracle's walks (0.5-2 s a decision), which are kept in
``horizon_oracle_walks.json`` in ``--out`` and not walked again.

Example::

    hexapod_eval_suite --out report/suite
"""

from __future__ import annotations

import argparse
import copy
import json
import math
from pathlib import Path
import statistics
import sys
import time
from typing import Any, Sequence

from hexapod_msgs_py.arguments import positive_int
from hexapod_terrain.files import write_text_atomic
from hexapod_terrain.generators import generate
from .evaluate import cycle_ratios, json_ready, OracleCache, parse_seeds
from .progress import ProgressBar
from .train import parse_overrides
from ..config import LearnerConfig
from ..episode import run_episode
from ..factory import canonical_name, make_policy
from ..formulation import FORMULATIONS, make_model
from ..policy import clear_caches

#: The families of the suite: the complex ones (where the heuristic is myopic) first.
COMPLEX_FAMILIES = ('ditches', 'clusters')
BASIC_FAMILIES = ('minefield', 'holes', 'stones', 'rough')
LEARNERS = ('tmap', 'qlearning', 'stochastic', 'composed')
MODES = ('frozen', 'online', 'fresh')
#: The learner settings of the suite (fixed on the training seeds and on validation seeds
#: 100-119 before any test seed was walked): Q starts from the heuristic's one-step value,
#: Alg. 2 explores per state; Alg. 3 explores every move 11 steps deep and greedily after
#: the first move (e0 = 0: the explorations value walks the learner would make), updates
#: with a0 = 1 (the model is deterministic), backs its explorations up twice and leaves the
#: heuristic's move only for a gain of 0.03; the composed controller runs with its defaults
#: (explorations 4 steps deep).
LEARNER_SETTINGS = {
    'qlearning.q_init_mode': 'heuristic', 'qlearning.temperature_schedule': 'state',
    'qlearning.temperature_decay': 0.99, 'stochastic.q_init_mode': 'heuristic',
    'stochastic.alpha0': 1.0, 'stochastic.epsilon0': 0.0, 'stochastic.backups': 2,
    'stochastic.switch_margin': 0.03,
}


def walk(model: Any, policy: Any, *, learn: bool, max_steps: int, oracle: OracleCache | None,
         cold: bool = True, horizon: int = 11) -> dict[str, Any]:
    """Walk a policy to the goal and return its scores (from a cold model: fair times)."""
    if cold:
        clear_caches(model)
    episode = run_episode(model, policy, max_steps=max_steps, learn=learn, record=False,
                          check_footholds=True, horizon=horizon)
    summary = episode.summary
    row = {'steps': summary.steps, 'goal': summary.reached_goal,
           'steps_to_goal': summary.steps_to_goal, 'end': summary.end_reason,
           'forbidden_footholds': summary.forbidden_footholds,
           'time_median': summary.decision_time_median, 'time_mean': summary.decision_time_mean,
           'methods': dict(summary.methods)}
    if oracle is not None:
        ratios = cycle_ratios(model, episode, oracle)
        row['cycle_mean'] = sum(ratios) / len(ratios) if ratios else None
        row['cycle_min'] = min(ratios) if ratios else None
    return row


def train_learner(name: str, config: LearnerConfig, models: Sequence[Any], *, epochs: int,
                  max_steps: int) -> Any:
    """Return a learner trained online over whole walks of the models, ``epochs`` times."""
    policy = make_policy(name, config, seed=0, learning=True)
    for _ in range(epochs):
        for model in models:
            run_episode(model, policy, max_steps=max_steps, learn=True, record=False,
                        check_footholds=False)
    return policy


def run_family(family: str, formulation: str, *, config: LearnerConfig, learners: Sequence[str],
               modes: Sequence[str], train_seeds: Sequence[int], test_seeds: Sequence[int],
               epochs: int, horizon: int, max_steps: int, cycles: Sequence[str],
               rh_cache: dict[str, Any], bar: ProgressBar | None = None) -> list[dict[str, Any]]:
    """Train on the family's seeds A and walk every policy on its seeds B; one row per walk."""
    train_models = [make_model(generate(family, seed=seed), formulation) for seed in train_seeds]
    trained = {}
    for name in learners:
        begin = time.perf_counter()
        trained[name] = train_learner(name, config, train_models, epochs=epochs,
                                      max_steps=max_steps)
        trained[name + '#seconds'] = time.perf_counter() - begin
    rows = []
    for seed in test_seeds:
        terrain = generate(family, seed=seed)
        model = make_model(terrain, formulation)
        oracle = OracleCache(horizon)

        def scored(name: str) -> OracleCache | None:
            return oracle if name in cycles else None
        base = {'family': family, 'formulation': formulation, 'seed': seed,
                'terrain': terrain.name}
        heuristic = walk(model, make_policy('heuristic'), learn=False, max_steps=max_steps,
                         oracle=scored('heuristic'), horizon=horizon)
        rows.append({**base, 'policy': 'heuristic', 'mode': '-', **heuristic})
        label = f'{terrain.name}/K={horizon}'
        if label not in rh_cache:
            # The free formulation's moves make an exact search far too large (a few hundred
            # thousand stances per level): its limit is the source's receding-horizon oracle.
            limit_model = model if formulation != 'free' else make_model(terrain, 'source')
            rh_cache[label] = walk(limit_model, make_policy('horizon_oracle'), learn=False,
                                   max_steps=max_steps, oracle=scored('horizon_oracle'),
                                   horizon=horizon)
        rows.append({**base, 'policy': 'horizon_oracle', 'mode': '-', **rh_cache[label]})
        for name in learners:
            for mode in modes:
                if mode == 'fresh':
                    policy = make_policy(name, config, seed=0, learning=True)
                else:
                    policy = copy.deepcopy(trained[name])
                    policy.learning = mode == 'online'
                learn = mode != 'frozen'
                rows.append({**base, 'policy': name, 'mode': mode,
                             'train_seconds': trained[name + '#seconds'],
                             **walk(model, policy, learn=learn, max_steps=max_steps,
                                    oracle=scored(name), horizon=horizon)})
        if bar is not None:
            bar.update(bar.done + 1, f'{family}/{formulation} seed {seed}')
    return rows


def summarise(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Return one line per (family, formulation, policy, mode) against the heuristic."""
    heuristic = {(r['family'], r['formulation'], r['seed']): r for r in rows
                 if r['policy'] == 'heuristic'}
    limit = {(r['family'], r['formulation'], r['seed']): r for r in rows
             if r['policy'] == 'horizon_oracle'}
    groups: dict[tuple, list[dict[str, Any]]] = {}
    for row in rows:
        groups.setdefault((row['family'], row['formulation'], row['policy'], row['mode']),
                          []).append(row)
    lines = []
    for (family, formulation, policy, mode), items in groups.items():
        steps = [r['steps'] for r in items]
        base = [heuristic[(family, formulation, r['seed'])]['steps'] for r in items]
        best = [limit[(family, formulation, r['seed'])]['steps'] for r in items]
        diffs = [s - b for s, b in zip(steps, base)]
        gap = statistics.mean(base) - statistics.mean(best)
        means = [r['cycle_mean'] for r in items if r.get('cycle_mean') is not None]
        lows = [r['cycle_min'] for r in items if r.get('cycle_min') is not None]
        lines.append({
            'family': family, 'formulation': formulation, 'policy': policy, 'mode': mode,
            'terrains': len(items), 'goals': sum(r['goal'] for r in items),
            'steps_mean': statistics.mean(steps), 'heuristic_steps_mean': statistics.mean(base),
            'oracle_steps_mean': statistics.mean(best),
            'gap_closed': (statistics.mean(base) - statistics.mean(steps)) / gap
            if gap > 1e-9 else None,
            'worst_vs_heuristic': max(diffs),
            'beats': sum(d < 0 for d in diffs) / len(diffs),
            'ties': sum(d == 0 for d in diffs) / len(diffs),
            'loses': sum(d > 0 for d in diffs) / len(diffs),
            'cycle_mean': statistics.mean(means) if means else None,
            'cycle_min': min(lows) if lows else None,
            'time_median_ms': 1e3 * statistics.median(r['time_median'] for r in items),
            'forbidden_footholds': sum(r['forbidden_footholds'] for r in items)})
    return lines


def timing(config: LearnerConfig, policies: Sequence[str], *, spec: str, seed: int,
           max_steps: int) -> list[dict[str, Any]]:
    """Return each policy's median and mean decision time on a cold model of one map."""
    terrain = generate(spec, seed=seed)
    result = []
    for name in policies:
        model = make_model(terrain, 'source')
        policy = make_policy(name, config, seed=0, learning=canonical_name(name) in LEARNERS)
        row = walk(model, policy, learn=True, max_steps=max_steps, oracle=None, cold=True)
        result.append({'policy': name, 'terrain': terrain.name, 'steps': row['steps'],
                       'time_median_ms': row['time_median'] * 1e3,
                       'time_mean_ms': row['time_mean'] * 1e3, 'methods': row['methods']})
    return result


#: The learning curves of ``--curves``: (file stem, method, family, seed, passes, settings).
CURVES = (
    ('learning_curve_alg2_ditches_source', 'qlearning', 'ditches', 0, 3000, 'source'),
    ('learning_curve_alg2_ditches', 'qlearning', 'ditches', 0, 3000, 'suite'),
    ('learning_curve_alg3_ditches', 'stochastic', 'ditches', 0, 300, 'suite'),
    ('learning_curve_alg2_clusters', 'qlearning', 'clusters', 0, 3000, 'suite'),
    ('learning_curve_alg2_clusters_source', 'qlearning', 'clusters', 0, 3000, 'source'),
    ('learning_curve_alg3_clusters', 'stochastic', 'clusters', 0, 300, 'suite'),
)


def curves(out: Path, *, horizon: int, quiet: bool,
           only: Sequence[str] = ()) -> list[dict[str, Any]]:
    """Train Alg. 2 and Alg. 3 on single complex terrains (training seeds); write the curves.

    With ``only`` (file stems of :data:`CURVES`) just those are trained again; the other
    entries of an existing ``curves.json`` in ``out`` are kept.
    """
    from .train import first_pass_reaching, plot_learning_curve, train, write_csv

    found = []
    for stem, method, family, seed, passes, settings in CURVES:
        if only and stem not in only:
            continue
        config = LearnerConfig().updated(LEARNER_SETTINGS if settings == 'suite' else {})
        model = make_model(generate(family, seed=seed), 'source')
        policy = make_policy(method, config, seed=0, learning=True)
        bar = ProgressBar(passes, label=f'{stem} ', enabled=not quiet)
        results = train(policy, [(f'{family}#seed={seed}', model)], passes=passes,
                        horizon=horizon, on_pass=lambda r: bar.update(r.index))
        bar.close()
        write_csv(out / f'{stem}.csv', results)
        name = {'qlearning': 'Alg. 2', 'stochastic': 'Alg. 3'}[method]
        plot_learning_curve(out / f'{stem}.png', results, horizon=horizon,
                            title=f'{name} ({settings} settings) on {family}, seed {seed}')
        ratios = [r.ratio for r in results]
        found.append({'curve': stem, 'method': method, 'family': family, 'seed': seed,
                      'settings': settings, 'passes': passes,
                      'oracle': results[0].oracle_distance,
                      'heuristic': results[0].heuristic_distance,
                      'first_pass_95': first_pass_reaching(results, 0.95),
                      'best_ratio': max(ratios), 'final_ratio': ratios[-1]})
    written = found
    if only and (out / 'curves.json').exists():
        fresh = {entry['curve']: entry for entry in found}
        kept = json.loads((out / 'curves.json').read_text())
        written = [fresh.pop(entry['curve'], entry) for entry in kept] + list(fresh.values())
    write_text_atomic(out / 'curves.json', json.dumps(json_ready(written), indent=1) + '\n')
    return found


def headroom(families: Sequence[str], formulations: Sequence[str], seeds: Sequence[int], *,
             horizon: int, beam: int, cycles: int,
             bar: ProgressBar | None = None) -> list[dict[str, Any]]:
    """Return the heuristic's K-step distance against each formulation's oracle, per cycle.

    From the first stance of each of the first ``cycles`` K-step cycles of the heuristic's
    walk (the same stances for every formulation: the source's moves are among the free
    formulation's), each formulation's oracle searches K steps, exactly for the source's moves
    and with at most ``beam`` stances per level for the free formulation's (whose levels
    would hold hundreds of thousands), so the latter is a lower bound of its limit.
    """
    from ..policies.oracle import best_distance, capped_advance, OracleConfig

    exact = OracleConfig().max_states
    found = []
    for family in families:
        for seed in seeds:
            terrain = generate(family, seed=seed)
            models = {name: make_model(terrain, name) for name in formulations}
            source = models.get('source') or make_model(terrain, 'source')
            episode = run_episode(source, make_policy('heuristic'), max_steps=400, learn=False,
                                  record=False, check_footholds=False)
            starts = list(range(0, len(episode.states) - 1, horizon))[:cycles]
            for start in starts:
                first = episode.states[start]
                end = episode.states[min(start + horizon, len(episode.states) - 1)]
                walked = capped_advance(source, first, end)
                row = {'family': family, 'seed': seed, 'step': start, 'heuristic': walked}
                for name, model in models.items():
                    begin = time.perf_counter()
                    result = best_distance(model, first, horizon=horizon,
                                           max_states=beam if name == 'free' else exact)
                    row[name] = result.distance
                    row[name + '_exact'] = result.exact
                    row[name + '_seconds'] = time.perf_counter() - begin
                found.append(row)
                if bar is not None:
                    bar.update(bar.done + 1, f'{family} seed {seed} step {start}')
    return found


def headroom_markdown(rows: Sequence[dict[str, Any]], formulations: Sequence[str]) -> str:
    """Return the headroom per family and formulation as a Markdown table."""
    out = ['| family | cycles | heuristic m | ' + ' | '.join(
        f'{name} oracle m (heuristic / oracle, exact searches)' for name in formulations) + ' |',
        '| --- | --- | --- | ' + ' | '.join('---' for _ in formulations) + ' |']
    for family in dict.fromkeys(r['family'] for r in rows):
        items = [r for r in rows if r['family'] == family]
        heuristic = statistics.mean(r['heuristic'] for r in items)
        cells = []
        for name in formulations:
            best = statistics.mean(r[name] for r in items)
            exact = sum(r[name + '_exact'] for r in items)
            cells.append(f'{best:.3f} ({heuristic / best:.3f}, {exact}/{len(items)})')
        out.append(f'| {family} | {len(items)} | {heuristic:.3f} | ' + ' | '.join(cells) + ' |')
    return '\n'.join(out) + '\n'


def _number(value: Any, digits: int = 3) -> str:
    """Format a number for the Markdown table ('-' for None)."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return '-'
    return f'{value:.{digits}f}' if isinstance(value, float) else str(value)


def markdown(lines: Sequence[dict[str, Any]], times: Sequence[dict[str, Any]]) -> str:
    """Return the summary as Markdown tables."""
    out = ['| family | formulation | policy | mode | steps to goal | heuristic | '
           'RH oracle | gap closed | beats / ties / loses | worst vs heur. | '
           'cycle ratio mean / min | median ms |',
           '| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |']
    for r in lines:
        if r['policy'] == 'heuristic':
            continue
        out.append(
            f'| {r["family"]} | {r["formulation"]} | {r["policy"]} | {r["mode"]} | '
            f'{r["steps_mean"]:.2f} | {r["heuristic_steps_mean"]:.2f} | '
            f'{r["oracle_steps_mean"]:.2f} | {_number(r["gap_closed"], 2)} | '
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


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser."""
    parser = argparse.ArgumentParser(
        prog='hexapod_eval_suite', description=__doc__.split('\n\n')[0],
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument('--families', default=','.join(COMPLEX_FAMILIES + BASIC_FAMILIES),
                        help='comma-separated generator names')
    parser.add_argument('--basic-test-seeds', default='300-309',
                        help='held-out seeds B of the basic families')
    parser.add_argument('--train-seeds', default='0-19', help='training seeds A')
    parser.add_argument('--test-seeds', default='300-319',
                        help='held-out seeds B of the complex families')
    parser.add_argument('--formulations', default='source,rich',
                        help=f'comma-separated, of {", ".join(FORMULATIONS)}')
    parser.add_argument('--learners', default=','.join(LEARNERS))
    parser.add_argument('--modes', default=','.join(MODES))
    parser.add_argument('--epochs', type=int, default=1, help='training walks per seed A')
    parser.add_argument('--horizon', type=int, default=11, help='K')
    parser.add_argument('--max-steps', type=int, default=400, help='step budget of a walk')
    parser.add_argument('--cycle-policies', default='heuristic,composed,stochastic',
                        help='policies whose walks are also scored per K-step cycle against '
                             'the oracle (a K-step search per cycle; "" for none)')
    parser.add_argument('--curves', action='store_true',
                        help='only train the learning curves of Alg. 2 and Alg. 3 on single '
                             'complex terrains into --out (PNG, CSV, curves.json)')
    parser.add_argument('--curve', action='append', default=[], metavar='STEM',
                        choices=[entry[0] for entry in CURVES],
                        help='with --curves: only this curve (repeatable); the others in '
                             'curves.json are kept')
    parser.add_argument('--headroom', action='store_true',
                        help="only measure the heuristic against each formulation's K-step "
                             'oracle from the cycle starts of its walks on --test-seeds '
                             '(headroom.json, headroom.md in --out)')
    parser.add_argument('--beam', type=positive_int, default=2000,
                        help='stances per search level of --headroom (beyond: a lower bound)')
    parser.add_argument('--headroom-cycles', type=positive_int, default=3,
                        help='cycles per terrain of --headroom')
    parser.add_argument('--combine', nargs='+', default=None, metavar='SUITE_JSON',
                        help='only combine the suite.json files of earlier runs into --out')
    parser.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                        help='override a learner parameter (on top of the suite settings)')
    parser.add_argument('--timing-map', default='mixed:width=3,ditch_stretch=0',
                        help='map of the decision-time measurement ("" to skip)')
    parser.add_argument('--out', default='report/suite', help='folder of the outputs')
    parser.add_argument('--quiet', action='store_true', help='no progress bar')
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the suite."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        families = [f.strip() for f in args.families.split(',') if f.strip()]
        for family in families:
            generate(family, seed=0)
        formulations = [f.strip() for f in args.formulations.split(',') if f.strip()]
        for formulation in formulations:
            if formulation not in FORMULATIONS:
                raise ValueError(f'--formulations: unknown {formulation!r}; known: '
                                 f'{", ".join(FORMULATIONS)}')
        learners = [canonical_name(n) for n in args.learners.split(',') if n.strip()]
        modes = [m.strip() for m in args.modes.split(',') if m.strip()]
        if any(m not in MODES for m in modes):
            raise ValueError(f'--modes: expected some of {", ".join(MODES)}')
        train_seeds = parse_seeds(args.train_seeds)
        test_seeds = parse_seeds(args.test_seeds)
        basic_seeds = parse_seeds(args.basic_test_seeds)
        if set(train_seeds) & (set(test_seeds) | set(basic_seeds)):
            raise ValueError('--train-seeds and the test seeds must not overlap')
        config = LearnerConfig().updated({**LEARNER_SETTINGS, **parse_overrides(args.set)})
        cycles = [canonical_name(n) for n in args.cycle_policies.split(',') if n.strip()]
    except ValueError as error:
        parser.error(str(error))
    if args.combine:
        return combine(args.combine, Path(args.out))
    if args.headroom:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        bar = ProgressBar(len(families) * len(test_seeds) * args.headroom_cycles,
                          label='headroom ', enabled=not args.quiet)
        rows = headroom(families, formulations, test_seeds, horizon=args.horizon,
                        beam=args.beam, cycles=args.headroom_cycles, bar=bar)
        bar.close()
        write_text_atomic(out / 'headroom.json', json.dumps(json_ready(rows), indent=1) + '\n')
        text = headroom_markdown(rows, formulations)
        write_text_atomic(out / 'headroom.md', text)
        print(text)
        return 0
    if args.curves:
        Path(args.out).mkdir(parents=True, exist_ok=True)
        for found in curves(Path(args.out), horizon=args.horizon, quiet=args.quiet,
                            only=args.curve):
            print(f'{found["curve"]}: heuristic {found["heuristic"]:.2f} m, oracle '
                  f'{found["oracle"]:.2f} m; first pass >= 95%: {found["first_pass_95"]}; '
                  f'best {found["best_ratio"]:.3f}, final {found["final_ratio"]:.3f}')
        return 0
    if args.epochs < 1:
        parser.error('--epochs must be >= 1')
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    cache_path = out / 'horizon_oracle_walks.json'
    rh_cache = json.loads(cache_path.read_text()) if cache_path.exists() else {}
    work = sum(len(test_seeds if f in COMPLEX_FAMILIES else basic_seeds) for f in families)
    bar = ProgressBar(work * len(formulations), label='suite ', enabled=not args.quiet)
    rows: list[dict[str, Any]] = []
    begin = time.perf_counter()
    for family in families:
        seeds = test_seeds if family in COMPLEX_FAMILIES else basic_seeds
        for formulation in formulations:
            rows += run_family(family, formulation, config=config, learners=learners,
                               modes=modes, train_seeds=train_seeds, test_seeds=seeds,
                               epochs=args.epochs, horizon=args.horizon,
                               max_steps=args.max_steps, cycles=cycles,
                               rh_cache=rh_cache, bar=bar)
            write_text_atomic(cache_path, json.dumps(json_ready(rh_cache)))
    bar.close()
    times = (timing(config, ('heuristic', 'tmap', 'composed', 'stochastic', 'qlearning'),
                    spec=args.timing_map, seed=7, max_steps=args.max_steps)
             if args.timing_map else [])
    write_outputs(out, rows, times, {
        'settings': LEARNER_SETTINGS, 'overrides': args.set, 'train_seeds': train_seeds,
        'test_seeds': test_seeds, 'basic_test_seeds': basic_seeds, 'epochs': args.epochs,
        'horizon': args.horizon, 'seconds': time.perf_counter() - begin})
    return 0


def write_outputs(out: Path, rows: list[dict[str, Any]], times: list[dict[str, Any]],
                  facts: dict[str, Any]) -> None:
    """Write suite.json, suite.md and suite.png and print the Markdown."""
    lines = summarise(rows)
    document = {**facts, 'summary': lines, 'timing': times, 'rows': rows}
    write_text_atomic(out / 'suite.json', json.dumps(json_ready(document), indent=1) + '\n')
    text = markdown(lines, times)
    write_text_atomic(out / 'suite.md', text)
    plot(out / 'suite.png', lines)
    print(text)
    print(f'wrote {out / "suite.json"}, {out / "suite.md"}, {out / "suite.png"}')


def combine(paths: Sequence[str], out: Path) -> int:
    """Combine the rows and timings of several suite.json files into one set of outputs."""
    rows: list[dict[str, Any]] = []
    times: list[dict[str, Any]] = []
    facts: dict[str, Any] = {'combined': list(paths)}
    for path in paths:
        try:
            document = json.loads(Path(path).read_text())
            rows += document['rows']
            times += document.get('timing', [])
        except (OSError, ValueError, KeyError) as error:
            print(f'hexapod_eval_suite: {path}: not a suite result ({error})', file=sys.stderr)
            return 2
        for key in ('settings', 'train_seeds', 'test_seeds', 'basic_test_seeds', 'epochs'):
            facts.setdefault(key, document.get(key))
    out.mkdir(parents=True, exist_ok=True)
    write_outputs(out, rows, times, facts)
    return 0


if __name__ == '__main__':
    sys.exit(main())
