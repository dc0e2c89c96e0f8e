"""``hexapod_train``: train Alg. 2, Alg. 3 or the T-map over passes of the K-step cycle.

A *pass* is one K-step cycle (K = 11, the source's step cycle) from the start pose, with
learning on.  After each pass the learnt policy walks the same cycle again greedily, with
learning off (``greedy_distance``), which is what the learning curve and the targets read;
the oracle's best K-step distance from the same stance is the line it is scored against.
Every distance is capped at the goal line.  With ``--family N`` the passes cycle over N
seeded terrains of the spec; ``--family FILE_OR_SPEC`` (repeatable) adds a terrain file or
spec to the family instead.

Writes the table (versioned, atomic: see :mod:`hexapod_learner.tables`), a CSV with one row
per pass and a PNG learning curve in the style of the source's Figs. 9 to 11.

Example::

    hexapod_train --method q3 --passes 300 --terrain mixed --out train_out
"""

from __future__ import annotations

import argparse
import csv
from dataclasses import asdict, dataclass
import math
from pathlib import Path
import sys
import time
from typing import Any, Callable, Sequence

from hexapod_msgs_py.arguments import (output_file, output_file_problem, output_folder,
                                       positive_int)
from hexapod_planner.model import WalkingModel
from hexapod_terrain.walk_bounds import check_walk
from .common import parse_overrides
from .progress import ProgressBar
from .sweep import add_sweep_arguments, run_sweep, SweepError, SweepOptions, Unit
from ..config import LearnerConfig, load_learner_config
from ..episode import run_episode
from ..factory import canonical_name, load_policy_tables, make_policy, save_policy_tables
from ..policies.oracle import best_distance
from ..policy import Policy, policy_tables
from ..tables import check_table_file, TableError

TRAINABLE = ('qlearning', 'stochastic', 'tmap')


@dataclass
class PassResult:
    """One training pass."""

    #: Pass number, from 1.
    index: int
    terrain: str
    #: Body distance of the learning pass (with exploration), capped at the goal line, metres.
    distance: float
    #: Capped body distance of the greedy walk after the pass (learning off), metres; NaN if
    #: skipped.
    greedy_distance: float
    #: Oracle's best distance in the same number of steps from the same stance, metres.
    oracle_distance: float
    #: ``greedy_distance / oracle_distance`` (``distance / oracle`` if greedy was skipped).
    ratio: float
    steps: int
    #: Table entries after the pass.
    entries: int
    #: Model transitions the learner used in the pass: one per Q update (Alg. 3 explores
    #: several per step) or one per step for the T-map.
    transitions: int
    #: Wall time of the pass (learning pass only), seconds.
    seconds: float
    #: The exact heuristic's capped distance in the same steps from the same stance, metres.
    heuristic_distance: float = math.nan


def learner_transitions(policy: Policy) -> int:
    """Return the model transitions a learner has learnt from so far (its Q updates)."""
    parts = [policy, getattr(policy, 'learner', None)]
    return sum(part.updater.updates for part in parts if hasattr(part, 'updater'))


def table_entries(policy: Policy) -> int:
    """Return the number of entries of a learner's tables."""
    return sum(len(t) for t in policy_tables(policy).values())


def reference_distances(model: WalkingModel, *, horizon: int,
                        oracle: bool = True) -> tuple[float, float]:
    """Return the oracle's (NaN if skipped) and the heuristic's K-step distances from the start."""
    from ..policies.heuristic import HeuristicPolicy

    best = (best_distance(model, model.initial_state(), horizon=horizon).distance if oracle
            else math.nan)
    walked = run_episode(model, HeuristicPolicy(), max_steps=horizon, record=False,
                         check_footholds=False, horizon=horizon).summary.distance_in_horizon
    return best, walked


def train(policy: Policy, models: Sequence[tuple[str, WalkingModel]], *, passes: int,
          horizon: int = 11, greedy: bool = True, oracle: bool = True,
          on_pass: Callable[[PassResult], None] | None = None,
          references: Sequence[tuple[float, float]] | None = None) -> list[PassResult]:
    """Run ``passes`` learning passes over the models in turn; return one result per pass.

    ``references`` (one ``(oracle, heuristic)`` pair per model, from
    :func:`reference_distances`, e.g. computed by a sweep) spares their searches here.
    """
    oracles: dict[int, float] = {}
    heuristics: dict[int, float] = {}
    for (_, model), (best, walked) in zip(models, references or ()):
        if oracle:
            oracles[id(model)] = best
        heuristics[id(model)] = walked
    results = []
    for index in range(passes):
        name, model = models[index % len(models)]
        if id(model) not in heuristics:
            best, heuristics[id(model)] = reference_distances(model, horizon=horizon,
                                                              oracle=oracle)
            if oracle:
                oracles[id(model)] = best
        before = learner_transitions(policy)
        begin = time.perf_counter()
        episode = run_episode(model, policy, max_steps=horizon, learn=True, record=False,
                              check_footholds=False, horizon=horizon)
        seconds = time.perf_counter() - begin
        transitions = learner_transitions(policy) - before or episode.summary.steps
        greedy_distance = math.nan
        if greedy:
            learning = policy.learning
            policy.learning = False
            try:
                greedy_distance = run_episode(model, policy, max_steps=horizon, record=False,
                                              check_footholds=False,
                                              horizon=horizon).summary.distance_in_horizon
            finally:
                policy.learning = learning
        best = oracles.get(id(model), math.nan)
        walked = episode.summary.distance_in_horizon
        score = greedy_distance if greedy else walked
        result = PassResult(index + 1, name, walked, greedy_distance, best,
                            score / best if best and best > 0 else math.nan,
                            episode.summary.steps, table_entries(policy), transitions, seconds,
                            heuristics[id(model)])
        results.append(result)
        if on_pass is not None:
            on_pass(result)
    return results


def reference_unit(*, spec: str, seed: int | None, start: Any, goal_x: float | None,
                   horizon: int, oracle: bool) -> list[float]:
    """Sweep unit: one family terrain's oracle and heuristic K-step distances."""
    from hexapod_terrain.generators import load_terrain_arg

    model = WalkingModel(load_terrain_arg(spec, start=start, goal_x=goal_x, seed=seed))
    return list(reference_distances(model, horizon=horizon, oracle=oracle))


def first_pass_reaching(results: Sequence[PassResult], fraction: float) -> int | None:
    """Return the first pass whose ratio to the oracle is at least ``fraction``."""
    for result in results:
        if result.ratio >= fraction - 1e-9:
            return result.index
    return None


def write_csv(path: Path, results: Sequence[PassResult]) -> None:
    """Write one row per pass."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open('w', newline='') as stream:
        names = list(PassResult.__dataclass_fields__)
        writer = csv.DictWriter(stream, fieldnames=names)
        writer.writeheader()
        for result in results:
            writer.writerow(asdict(result))


def plot_learning_curve(path: Path, results: Sequence[PassResult], *, title: str,
                        horizon: int = 11) -> None:
    """Draw distance in the K-step cycle against passes, the oracle as a line (PNG)."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    passes = [r.index for r in results]
    oracles = {r.oracle_distance for r in results if math.isfinite(r.oracle_distance)}
    single = len(oracles) == 1
    fig, ax = plt.subplots(figsize=(7.0, 4.0), dpi=110)
    if single:
        ax.plot(passes, [r.distance for r in results], color='0.7', lw=0.8,
                label='learning pass (exploring)')
        if any(math.isfinite(r.greedy_distance) for r in results):
            # Above the oracle's line: a greedy walk that reaches the oracle stays visible.
            ax.plot(passes, [r.greedy_distance for r in results], color='tab:blue', lw=1.6,
                    label='greedy walk after the pass', zorder=3)
        best = oracles.pop()
        ax.axhline(best, color='tab:red', ls='--', lw=1.2, label=f'oracle ({best:.2f} m)')
        ax.axhline(0.95 * best, color='tab:red', ls=':', lw=0.8, label='95% of the oracle')
        heuristic = results[0].heuristic_distance
        if math.isfinite(heuristic):
            ax.axhline(heuristic, color='tab:green', ls='-.', lw=1.0,
                       label=f'exact heuristic ({heuristic:.2f} m)')
        ax.set_ylabel(f'capped distance in the {horizon}-step cycle (m)')
    else:
        ax.plot(passes, [r.distance / r.oracle_distance if r.oracle_distance else math.nan
                         for r in results], color='0.7', lw=0.8, label='learning pass')
        ax.plot(passes, [r.ratio for r in results], color='tab:blue', lw=1.6,
                label='greedy walk after the pass', zorder=3)
        ax.axhline(1.0, color='tab:red', ls='--', lw=1.2, label='oracle')
        ax.axhline(0.95, color='tab:red', ls=':', lw=0.8, label='95% of the oracle')
        ratios = [r.heuristic_distance / r.oracle_distance for r in results
                  if r.oracle_distance and math.isfinite(r.heuristic_distance)]
        if ratios:
            ax.axhline(sum(ratios) / len(ratios), color='tab:green', ls='-.', lw=1.0,
                       label='exact heuristic (mean)')
        ax.set_ylabel(f'capped {horizon}-step distance / oracle')
    if len(passes) > 300:
        # Most of the learning happens in the first passes: show them on a log axis.
        ax.set_xscale('log')
        ax.set_xlabel('passes (log scale)')
    else:
        ax.set_xlabel('passes')
    ax.set_title(title)
    # Room above the highest line (the oracle's, or a walk that reaches it).
    highest = max((float(y) for line in ax.get_lines() for y in line.get_ydata()
                   if math.isfinite(y)), default=1.0)
    ax.set_ylim(bottom=0, top=1.08 * highest if highest > 0 else None)
    ax.grid(alpha=0.3)
    ax.legend(loc='lower right', fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)


def parse_family(values: Sequence[str] | None) -> tuple[int, list[str]]:
    """Return ``(N, [])`` for ``--family N`` or ``(0, terrains)`` for files or specs."""
    if not values:
        return 1, []
    if len(values) == 1 and values[0].strip().lstrip('+-').isdigit():
        count = int(values[0])
        if count < 1:
            raise ValueError(f'argument --family: expected an integer >= 1 (or terrain files '
                             f'or specs), got {values[0]!r}')
        return count, []
    terrains = [value.strip() for value in values]
    if any(not item or item.lstrip('+').isdigit() for item in terrains):
        raise ValueError('argument --family: give one count N, or terrain files or specs '
                         f'(repeatable), not a mix: {list(values)!r}')
    return 0, terrains


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser."""
    from hexapod_terrain.generators import add_terrain_arguments

    parser = argparse.ArgumentParser(
        prog='hexapod_train', description=__doc__.split('\n\n')[0],
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument('--method', default='q3',
                        help='q3/stochastic (Alg. 3), q/qlearning (Alg. 2) or tmap (Alg. 1)')
    parser.add_argument('--passes', type=positive_int, default=300, help='learning passes')
    parser.add_argument('--horizon', type=positive_int, default=11, help='steps per pass (K)')
    parser.add_argument('--family', action='append', default=None, metavar='N|FILE_OR_SPEC',
                        help='train over N terrains of the spec, seeds --seed .. --seed+N-1; '
                             'or (repeatable) terrain files or specs to train over')
    parser.add_argument('--config', default=None, metavar='YAML',
                        help='learner parameter file (ROS 2 param file form)')
    parser.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                        help='override a parameter, e.g. qlearning.alpha0=0.3 (repeatable)')
    parser.add_argument('--learner-seed', type=int, default=0,
                        help='seed of the exploration (-1: from the operating system)')
    parser.add_argument('--out', type=output_folder, default='train_out',
                        help='folder of the outputs (created if missing, in a folder that '
                             'exists)')
    parser.add_argument('--table', default=None,
                        help='table file (default OUT/METHOD.table); an existing table is '
                             'replaced unless --resume, any other existing file is refused')
    parser.add_argument('--csv', type=output_file, default=None,
                        help='CSV file (default OUT/METHOD_passes.csv; in a folder that exists)')
    parser.add_argument('--plot', type=output_file, default=None,
                        help='PNG file (default OUT/METHOD_curve.png; in a folder that exists)')
    parser.add_argument('--resume', action='store_true',
                        help='start from the table file (if it exists)')
    parser.add_argument('--no-greedy', action='store_true',
                        help='skip the greedy walk after each pass')
    parser.add_argument('--no-oracle', action='store_true', help='skip the oracle search')
    parser.add_argument('--quiet', action='store_true', help='no progress bar')
    add_terrain_arguments(parser, default='mixed')
    # The passes learn one after the other; what is independent is each family terrain's
    # oracle search and heuristic walk, which run as sweep units before the passes.
    add_sweep_arguments(parser, resume=False)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the tool."""
    parser = build_parser()
    args = parser.parse_args(argv)
    from hexapod_terrain.generators import load_terrain_arg

    try:
        method = canonical_name(args.method)
    except ValueError as error:
        parser.error(str(error))
    if method not in TRAINABLE:
        parser.error(f'--method: {args.method!r} cannot be trained; use q3, q or tmap')
    try:
        count, family_terrains = parse_family(args.family)
    except ValueError as error:
        parser.error(str(error))
    try:
        config = load_learner_config(args.config) if args.config else LearnerConfig()
        config = config.updated(parse_overrides(args.set))
    except ValueError as error:
        parser.error(str(error))
    models = []
    units: list[Unit] = []
    jobs = ([(args.terrain, None if args.seed is None and count == 1 else (args.seed or 0) + k)
             for k in range(count)] if not family_terrains
            else [(item, args.seed) for item in family_terrains])
    for spec, seed in jobs:
        option = '--terrain' if not family_terrains else '--family'
        try:
            terrain = load_terrain_arg(spec, start=args.start, goal_x=args.goal_x, seed=seed)
            check_walk(terrain)
            model = WalkingModel(terrain)
            model.initial_state()
        except (ValueError, OSError) as error:
            parser.error(f'{option} {spec!r}: {error}')
        label = terrain.name if len(jobs) == 1 or seed is None else f'{terrain.name}#seed={seed}'
        models.append((label, model))
        units.append(Unit(f'{len(units)}:{label}', {
            'spec': spec, 'seed': seed, 'start': args.start, 'goal_x': args.goal_x,
            'horizon': args.horizon, 'oracle': not args.no_oracle}))
    family = len(models)
    out = Path(args.out)
    table_path = Path(args.table) if args.table else out / f'{method}.table'
    csv_path = Path(args.csv) if args.csv else out / f'{method}_passes.csv'
    plot_path = Path(args.plot) if args.plot else out / f'{method}_curve.png'
    # Checked before the training, so that a bad output never costs the passes.
    # Only OUT itself is created (its parent exists: --out checked it); --table, --csv and
    # --plot elsewhere must be in folders that exist.
    for option, path in (('--table', table_path), ('--csv', csv_path), ('--plot', plot_path)):
        problem = output_file_problem(path, create_folder=path.parent == out)
        if problem:
            parser.error(f'{option}: {problem}')
    try:
        check_table_file(table_path, discretisation=models[0][1].discretisation,
                         actions=models[0][1].actions)
    except TableError as error:
        print(f'hexapod_train: --table: {error}', file=sys.stderr)
        return 2
    seed = None if args.learner_seed < 0 else args.learner_seed
    policy = make_policy(method, config, seed=seed, learning=True)
    if args.resume and table_path.exists():
        try:
            load_policy_tables(table_path, policy, models[0][1])
        except ValueError as error:
            print(f'hexapod_train: {error}', file=sys.stderr)
            return 2
    bar = ProgressBar(args.passes, label=f'{method} ', enabled=not args.quiet)

    def show(result: PassResult) -> None:
        bar.update(result.index, f'd={result.distance:.2f} greedy={result.greedy_distance:.2f}'
                   f' oracle={result.oracle_distance:.2f} entries={result.entries}')

    begin = time.perf_counter()
    references = None
    if len(units) > 1:
        # Nothing is recorded (path None), so the table's --resume does not touch the sweep.
        options = SweepOptions.from_args(args)
        try:
            found = run_sweep(reference_unit, units, path=None, options=options,
                              label='family references')
        except SweepError as error:
            print(f'hexapod_train: {error}', file=sys.stderr)
            return 1
        references = [tuple(found[unit.key]) for unit in units]
    results = train(policy, models, passes=args.passes, horizon=args.horizon,
                    greedy=not args.no_greedy, oracle=not args.no_oracle, on_pass=show,
                    references=references)
    bar.close()
    elapsed = time.perf_counter() - begin
    save_policy_tables(table_path, policy, models[0][1], meta={
        'method': method, 'passes': args.passes, 'terrain': args.terrain,
        'family': family_terrains or family, 'seed': args.seed, 'horizon': args.horizon,
        'config': config.to_parameters()})
    write_csv(csv_path, results)
    title = f'{method} on {models[0][0]}' + (f' (+{family - 1} more)' if family > 1 else '')
    plot_learning_curve(plot_path, results, title=title, horizon=args.horizon)
    transitions = sum(r.transitions for r in results)
    train_seconds = sum(r.seconds for r in results)
    reach95 = first_pass_reaching(results, 0.95)
    last = results[-1]
    print(f'{method}: {args.passes} passes in {elapsed:.1f} s; '
          f'{transitions / max(train_seconds, 1e-9):,.0f} model transitions/s while learning; '
          f'table entries {last.entries}')
    print(f'last pass: distance {last.distance:.3f} m, greedy {last.greedy_distance:.3f} m, '
          f'oracle {last.oracle_distance:.3f} m, ratio {last.ratio:.3f}; '
          f'first pass at >= 95% of the oracle: {reach95 if reach95 else "none"}')
    print(f'wrote {table_path}, {csv_path}, {plot_path}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
