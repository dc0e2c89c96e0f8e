"""``hexapod_evaluate``: run policies over terrains and compare them with the oracle.

Each policy walks each terrain from its start stance to the goal line (or a deadlock, a
failure of the policy, or ``--max-steps``), with a fresh policy per terrain (tables from
``--table`` loaded anew each time, with their exploration schedules, so results do not depend
on the order) and cold model caches (so decision times compare).  Every distance is capped
at the goal line.  Reported per policy and terrain: steps to the goal (the whole-walk
measure), the distance in the first K steps and the oracle's best K-step distance from the
same stance (their ratio), the whole walk's distance and distance left to the goal, goal
reached, deadlock, why the walk ended, forbidden footholds (must be 0), the
smallest stability margin and the decision time per step (mean and median, stance
evaluation included).  ``horizon_oracle`` (the receding-horizon oracle) is the whole-walk
limit.  With ``--cycles`` the walk is also
cut into K-step cycles and each is scored against the oracle from the cycle's first stance.

By default each terrain is walked along a planned route (:mod:`hexapod_planner.route`:
straight segments, turns in place between them; one walking model per segment, the policy's
tables carried over); ``--straight`` walks today's single straight line from the start pose
instead.  A terrain without a route is reported as such ("no route") and counted as not
reached.  Route rows add the route's segments, turns, length over the straight-line distance,
turn steps and the smallest turn margin; the oracle ratio is that of the first segment.

Example::

    hexapod_evaluate --policies heuristic,tmap,q,composed,tripod,random,oracle
        --terrain mixed --terrain minefield --seeds 100-109 --json results.json
(one command line)
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
import sys
from typing import Any, Mapping, Sequence, TextIO

from hexapod_msgs_py.arguments import finite_float, output_file, positive_int, seed_list
from hexapod_msgs_py.arguments import seed as seed_number
from hexapod_msgs_py.legs import LEG_NAMES
from hexapod_planner.model import WalkingModel, WalkState
from hexapod_terrain.walk_bounds import check_walk
from .common import json_ready, parse_overrides
from .sweep import add_sweep_arguments, run_sweep, sweep_exit, SweepError, SweepOptions, Unit
from ..config import LearnerConfig, load_learner_config
from ..episode import Episode, run_episode
from ..factory import canonical_name, LEARNERS, make_policy
from ..formulation import FORMULATIONS, make_model
from ..policies.oracle import best_distance, capped_advance
from ..policy import clear_caches, restore_learning
from ..tables import load_tables, TableFile

DEFAULT_POLICIES = 'heuristic,tmap,q,composed,tripod,random,oracle'


class OracleCache:
    """Oracle distances by (model, stance), shared by every policy of a terrain."""

    def __init__(self, horizon: int) -> None:
        """Set the horizon K."""
        self.horizon = horizon
        self._memo: dict[tuple[int, WalkState], tuple[float, bool]] = {}

    def __call__(self, model: WalkingModel, state: WalkState) -> tuple[float, bool]:
        """Return the oracle's best K-step distance from ``state`` and whether it is exact."""
        key = (id(model), state)
        if key not in self._memo:
            result = best_distance(model, state, horizon=self.horizon)
            self._memo[key] = (result.distance, result.exact)
        return self._memo[key]


def cycle_ratios(model: WalkingModel, episode: Episode, oracle: OracleCache) -> list[float]:
    """Return, per K-step cycle of the walk, its distance over the oracle's from its start."""
    states = episode.states
    k = oracle.horizon
    ratios = []
    for begin in range(0, max(len(states) - 1, 0), k):
        end = min(begin + k, len(states) - 1)
        best, _ = oracle(model, states[begin])
        if best > 1e-9:
            ratios.append(capped_advance(model, states[begin], states[end]) / best)
    return ratios


def evaluate_policy(name: str, model: WalkingModel, terrain_name: str, *,
                    config: LearnerConfig, tables: Sequence[TableFile], oracle: OracleCache,
                    max_steps: int, learn: bool, seed: int | None, cycles: bool,
                    log: TextIO | None = None) -> dict[str, Any]:
    """Walk one policy on one terrain and return its result row."""
    key = canonical_name(name)
    policy = make_policy(key, config, seed=seed, learning=learn if key in LEARNERS else None)
    for table in tables:
        apply_table(policy, table)
    clear_caches(model)

    def write(record: Any) -> None:
        if log is not None:
            log.write(json.dumps({'policy': name, 'terrain': terrain_name, **record.to_json()})
                      + '\n')

    episode = run_episode(model, policy, max_steps=max_steps, learn=learn,
                          horizon=oracle.horizon, on_step=write, terrain_name=terrain_name)
    summary = episode.summary
    best, exact = oracle(model, episode.states[0])
    row: dict[str, Any] = {'policy': name, **summary.to_json()}
    row['oracle_distance'] = best
    row['oracle_exact'] = exact
    row['ratio_to_oracle'] = summary.distance_in_horizon / best if best > 1e-9 else None
    if hasattr(policy, 'tmap'):
        row['tmap_hit_rate'] = policy.tmap.hit_rate
    elif hasattr(policy, 'hit_rate'):
        row['tmap_hit_rate'] = policy.hit_rate
    if cycles:
        ratios = cycle_ratios(model, episode, oracle)
        row['cycle_ratios'] = ratios
        row['cycle_ratio_mean'] = sum(ratios) / len(ratios) if ratios else None
        row['cycle_ratio_min'] = min(ratios) if ratios else None
    return row


def turn_records(steps: Sequence[Any]) -> list[dict[str, Any]]:
    """Return the step-log lines of a turn: every step's lifted legs and all six feet after it.

    So a route walk's turns can be audited from ``--log`` like its straight steps
    (``turn_step`` counts the steps of one turn from 0).
    """
    return [{'turn_step': k, 'lifted': [LEG_NAMES[leg] for leg in step.lifted],
             'feet': {name: [float(v) for v in foot]
                      for name, foot in zip(LEG_NAMES, step.feet_after)},
             'body_before': [step.body_before.x, step.body_before.y, step.body_before.yaw],
             'body_after': [step.body_after.x, step.body_after.y, step.body_after.yaw],
             'margin': float(step.margin)}
            for k, step in enumerate(steps)]


def apply_table(policy: Any, table_file: TableFile) -> None:
    """Load a copy of a table file's tables and its exploration schedule into a policy."""
    restore_learning(policy, _copied(table_file), table_file.meta.get('schedule'))


def evaluate_route_policy(name: str, terrain: Any, route: Any, terrain_name: str, *,
                          config: LearnerConfig, tables: Sequence[TableFile],
                          oracle: OracleCache, max_steps: int, learn: bool, seed: int | None,
                          log: TextIO | None = None,
                          model_class: type = WalkingModel) -> dict[str, Any]:
    """Walk one policy along a route on one terrain and return its result row."""
    from ..route_episode import run_route_episode

    key = canonical_name(name)
    policy = make_policy(key, config, seed=seed, learning=learn if key in LEARNERS else None)
    for table in tables:
        apply_table(policy, table)
    straight = route.goal_x - route.segments[0].start.x
    row: dict[str, Any] = {'policy': name, 'terrain': terrain_name,
                           'route_segments': len(route.segments),
                           'route_turns': len(route.turns), 'route_length': route.length,
                           'route_ratio': route.length / straight if straight > 0 else None}

    def write(segment: int, record: Any) -> None:
        if log is not None:
            log.write(json.dumps({'policy': name, 'terrain': terrain_name,
                                  'segment': segment, **record.to_json()}) + '\n')

    def write_turn(segment: int, steps: list) -> None:
        if log is not None:
            for record in turn_records(steps):
                log.write(json.dumps({'policy': name, 'terrain': terrain_name,
                                      'segment': segment, **record}) + '\n')

    result = run_route_episode(route, policy, terrain=terrain, max_steps=max_steps,
                               learn=learn, horizon=oracle.horizon, on_step=write,
                               on_turn=write_turn, terrain_name=terrain_name,
                               model_class=model_class)
    first = result.segments[0] if result.segments else None
    summaries = [e.summary for e in result.segments]
    steps = sum(s.steps for s in summaries)
    margins = [s.min_margin for s in summaries] + [result.turn_min_margin]
    row.update({
        'steps': steps, 'distance': sum(s.distance for s in summaries),
        'distance_to_goal': max(0.0, route.goal_x - result.final_position[0]),
        'reached_goal': result.reached_goal, 'end_reason': result.end_reason,
        'deadlocked': any(s.deadlocked for s in summaries),
        'forbidden_footholds': result.forbidden_footholds,
        'min_margin': min(margins) if math.isfinite(min(margins)) else None,
        'turn_steps': result.turn_steps,
        'turn_min_margin': (result.turn_min_margin if math.isfinite(result.turn_min_margin)
                            else None),
        'decision_time_mean': (sum(s.decision_time_mean * s.steps for s in summaries) / steps
                               if steps else 0.0),
        'distance_in_horizon': first.summary.distance_in_horizon if first else 0.0,
        'steps_to_goal': steps if result.reached_goal else None,
        'decision_time_median': (sorted(s.decision_time_median for s in summaries)[
            len(summaries) // 2] if summaries else 0.0)})
    if first is not None:
        best, exact = oracle(result.models[0], first.states[0])
        row['oracle_distance'], row['oracle_exact'] = best, exact
        row['ratio_to_oracle'] = row['distance_in_horizon'] / best if best > 1e-9 else None
    else:
        row['oracle_distance'], row['ratio_to_oracle'] = 0.0, None
    return row


def evaluate_terrain(shared: Mapping[str, Any], *, label: str, spec: str,
                     seed: int | None) -> list[dict[str, Any]]:
    """Sweep unit: every policy on one terrain (loaded anew from its spec or file)."""
    from hexapod_terrain.generators import load_terrain_arg

    s = shared
    terrain = load_terrain_arg(spec, start=s['start'], goal_x=s['goal_x'], seed=seed)
    model = make_model(terrain, s['formulation'])
    oracle = OracleCache(s['horizon'])
    route, no_route = None, ''
    if not s['straight']:
        from hexapod_planner.route import NoRouteError, plan_route
        try:
            route = plan_route(model.terrain, model.geometry, model.start, model.goal_x,
                               footholds=model.footholds)
        except NoRouteError as error:
            no_route = str(error)
    rows = []
    common = {'config': s['config'], 'tables': s['tables'], 'oracle': oracle,
              'max_steps': s['max_steps'], 'learn': s['learn'], 'seed': s['learner_seed']}
    for name in s['names']:
        if s['straight']:
            rows.append(evaluate_policy(name, model, label, cycles=s['cycles'], **common))
        elif route is None:
            rows.append(no_route_row(name, label, no_route))
        else:
            rows.append(evaluate_route_policy(name, model.terrain, route, label,
                                              model_class=type(model), **common))
    return rows


def format_route_summary(rows: Sequence[dict[str, Any]]) -> str:
    """Return one line per policy on its routes: goal, route length ratio, turns, margins."""
    lines = []
    by_policy: dict[str, list[dict[str, Any]]] = {}
    for row in rows:
        by_policy.setdefault(row['policy'], []).append(row)
    for name, items in by_policy.items():
        routed = [r for r in items if r.get('route_ratio') is not None]
        ratios = [r['route_ratio'] for r in routed]
        turn_steps = [n for r in routed for n in r.get('turn_steps', [])]
        margins = [r['turn_min_margin'] for r in routed if r.get('turn_min_margin') is not None]
        lines.append(
            f'{name}: routes {len(routed)}/{len(items)} terrains, goal '
            f'{sum(r["reached_goal"] for r in items)}/{len(items)}, route length / straight '
            f'distance mean {_number(sum(ratios) / len(ratios) if ratios else None)}, '
            f'turns {len(turn_steps)} (at most {max(turn_steps, default=0)} steps), '
            f'smallest turn margin '
            f'{"-" if not margins else f"{min(margins) * 1000:.1f} mm"}, forbidden footholds '
            f'{sum(r["forbidden_footholds"] for r in items)}')
    return '\n'.join(lines)


def no_route_row(name: str, terrain_name: str, reason: str) -> dict[str, Any]:
    """Return the result row of a terrain that has no route."""
    return {'policy': name, 'terrain': terrain_name, 'route_segments': 0, 'route_turns': 0,
            'route_length': None, 'route_ratio': None, 'steps': 0, 'distance': 0.0,
            'distance_to_goal': math.inf, 'reached_goal': False, 'end_reason': reason,
            'deadlocked': False, 'forbidden_footholds': 0, 'min_margin': None,
            'turn_steps': [], 'turn_min_margin': None, 'decision_time_mean': 0.0,
            'decision_time_median': 0.0, 'steps_to_goal': None, 'distance_in_horizon': 0.0,
            'oracle_distance': 0.0, 'ratio_to_oracle': None}


def _copied(table_file: TableFile) -> dict[str, Any]:
    """Return fresh copies of a loaded file's tables (each policy learns on its own copy)."""
    from ..tables import decode_tables, encode_tables

    data = encode_tables(table_file.tables, discretisation=table_file.discretisation,
                         actions=table_file.actions)
    return decode_tables(data).tables


def format_table(rows: Sequence[dict[str, Any]]) -> str:
    """Return the results as an aligned text table."""
    header = ('policy', 'terrain', 'd@K m', 'oracle', 'ratio', 'dist m', 'to goal', 'steps',
              'goal', 'end', 'forbid', 'margin mm', 'us/step', 'median us')
    lines = [header]
    for r in rows:
        margin = r['min_margin']
        ratio = r['ratio_to_oracle']
        lines.append((
            r['policy'], r['terrain'][:28], f'{r["distance_in_horizon"]:.2f}',
            f'{r["oracle_distance"]:.2f}', '-' if ratio is None else f'{ratio:.3f}',
            f'{r["distance"]:.2f}', f'{r["distance_to_goal"]:.2f}', str(r['steps']),
            'yes' if r['reached_goal'] else 'no', r['end_reason'][:24],
            str(r['forbidden_footholds']),
            '-' if margin is None else f'{margin * 1000:.1f}',
            f'{r["decision_time_mean"] * 1e6:.0f}',
            f'{r.get("decision_time_median", 0.0) * 1e6:.0f}'))
    widths = [max(len(line[i]) for line in lines) for i in range(len(header))]
    return '\n'.join('  '.join(cell.ljust(w) for cell, w in zip(line, widths)).rstrip()
                     for line in lines)


def aggregate(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Return per-policy aggregates over every terrain."""
    by_policy: dict[str, list[dict[str, Any]]] = {}
    for row in rows:
        by_policy.setdefault(row['policy'], []).append(row)
    result = []
    for name, items in by_policy.items():
        ratios = [r['ratio_to_oracle'] for r in items if r['ratio_to_oracle'] is not None]
        entry = {'policy': name, 'terrains': len(items),
                 'ratio_mean': sum(ratios) / len(ratios) if ratios else None,
                 'ratio_min': min(ratios) if ratios else None,
                 'reached_goal': sum(r['reached_goal'] for r in items),
                 'deadlocks': sum(r['deadlocked'] for r in items),
                 'forbidden_footholds': sum(r['forbidden_footholds'] for r in items),
                 'steps_mean': sum(r['steps'] for r in items) / len(items)}
        cycle = [r['cycle_ratio_min'] for r in items if r.get('cycle_ratio_min') is not None]
        if cycle:
            means = [r['cycle_ratio_mean'] for r in items if r.get('cycle_ratio_mean') is not None]
            entry['cycle_ratio_mean'] = sum(means) / len(means)
            entry['cycle_ratio_min'] = min(cycle)
        result.append(entry)
    return result


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser."""
    from hexapod_terrain.generators import pose_argument

    parser = argparse.ArgumentParser(
        prog='hexapod_evaluate', description=__doc__.split('\n\n')[0],
        formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--policies', default=DEFAULT_POLICIES,
                        help=f'comma-separated policy names (default {DEFAULT_POLICIES})')
    parser.add_argument('--terrain', action='append', default=None, metavar='FILE_OR_SPEC',
                        help='map_server YAML file or generator spec (repeatable; default '
                             'mixed and minefield)')
    parser.add_argument('--seed', type=seed_number, default=None,
                        help='seed of generated terrains')
    parser.add_argument('--seeds', type=seed_list, default=None, metavar='A-B',
                        help='evaluate each spec over several seeds, e.g. 100-109')
    parser.add_argument('--start', type=pose_argument, default=None, metavar='X,Y[,YAW]',
                        help="start pose in the map frame, overriding the terrain's")
    parser.add_argument('--goal-x', type=finite_float, default=None, metavar='X',
                        help="goal line x in the map frame, overriding the terrain's")
    parser.add_argument('--horizon', type=positive_int, default=11,
                        help='K of the distance in K steps')
    parser.add_argument('--max-steps', type=positive_int, default=300,
                        help='step budget of a walk')
    parser.add_argument('--table', action='append', default=[], metavar='FILE',
                        help='table file loaded into the learners (repeatable)')
    parser.add_argument('--config', default=None, metavar='YAML', help='learner parameters')
    parser.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                        help='override a parameter (repeatable)')
    parser.add_argument('--no-learn', action='store_true',
                        help='freeze the learners (default: they learn online while walking)')
    parser.add_argument('--learner-seed', type=int, default=0, help='seed of random parts')
    parser.add_argument('--cycles', action='store_true',
                        help='also score every K-step cycle of the walk against the oracle')
    parser.add_argument('--formulation', choices=FORMULATIONS, default='source',
                        help="decision formulation: the source's, the rich state key, or "
                             'the rich key with richer moves (free)')
    parser.add_argument('--straight', action='store_true',
                        help='walk one straight line from the start pose (default: walk a '
                             'planned route, turning where segments meet)')
    from ..sensed.options import add_sensing_arguments
    add_sensing_arguments(parser)
    parser.add_argument('--json', type=output_file, default=None, metavar='FILE',
                        help="write machine-readable results ('-' for stdout)")
    parser.add_argument('--log', type=output_file, default=None, metavar='FILE',
                        help='write every step as a JSON line')
    add_sweep_arguments(parser)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the tool."""
    parser = build_parser()
    args = parser.parse_args(argv)
    from hexapod_terrain.generators import load_terrain_arg

    try:
        names = [n.strip() for n in args.policies.split(',') if n.strip()]
        for name in names:
            canonical_name(name)
        seeds = args.seeds or [None]
        config = load_learner_config(args.config) if args.config else LearnerConfig()
        config = config.updated(parse_overrides(args.set))
    except ValueError as error:
        parser.error(str(error))
    if not names:
        parser.error('--policies: give at least one policy')
    specs = args.terrain or ['mixed', 'minefield']
    terrains = []
    jobs: list[Unit] = []
    for spec in specs:
        for seed in seeds:
            seed = args.seed if seed is None else seed
            try:
                terrain = load_terrain_arg(spec, start=args.start, goal_x=args.goal_x,
                                           seed=seed)
                check_walk(terrain)
                model = make_model(terrain, args.formulation)
                model.initial_state()
            except (ValueError, OSError) as error:
                parser.error(f'--terrain {spec!r}: {error}')
            label = spec if seed is None else f'{spec}#seed={seed}'
            terrains.append((label, model))
            jobs.append(Unit(label, {'label': label, 'spec': spec, 'seed': seed}))
    tables = []
    for path in args.table:
        try:
            tables.append(load_tables(path, discretisation=terrains[0][1].discretisation,
                                      actions=terrains[0][1].actions))
        except ValueError as error:
            print(f'hexapod_evaluate: {error}', file=sys.stderr)
            return 2
    if args.map == 'sensed':
        return _sensed_main(args, names, terrains, config)
    if args.resume and (not args.json or str(args.json) == '-'):
        parser.error('--resume: needs --json FILE (the finished terrains are kept beside it)')
    options = SweepOptions.from_args(args)
    log = open(args.log, 'w') if args.log else None
    rows = []
    # Every terrain is one sweep unit; a step log is one stream, so it is written in-process.
    sweep = log is None and len(terrains) > 1
    try:
        if sweep:
            shared = {'names': names, 'config': config, 'tables': tables,
                      'max_steps': args.max_steps, 'horizon': args.horizon,
                      'learn': not args.no_learn, 'cycles': args.cycles,
                      'learner_seed': None if args.learner_seed < 0 else args.learner_seed,
                      'straight': args.straight, 'start': args.start, 'goal_x': args.goal_x,
                      'formulation': args.formulation}
            record = Path(f'{args.json}.units.jsonl') if args.json and str(args.json) != '-' \
                else None
            try:
                found = run_sweep(evaluate_terrain, jobs, path=record, options=options,
                                  shared=shared, label='hexapod_evaluate')
            except (SweepError, KeyboardInterrupt) as error:
                return sweep_exit('hexapod_evaluate', error,
                                  'run again with --resume to keep the finished terrains')
            rows = [row for unit in jobs for row in found[unit.key]]
            for label in dict.fromkeys(r['terrain'] for r in rows
                                       if str(r['end_reason']).startswith('no route')):
                reason = next(r['end_reason'] for r in rows if r['terrain'] == label)
                print(f'  {label}: {reason}', file=sys.stderr)
        for label, model in ([] if sweep else terrains):
            oracle = OracleCache(args.horizon)
            route, no_route = None, ''
            if not args.straight:
                from hexapod_planner.route import NoRouteError, plan_route
                try:
                    route = plan_route(model.terrain, model.geometry, model.start, model.goal_x,
                                       footholds=model.footholds)
                except NoRouteError as error:
                    no_route = str(error)
                    print(f'  {label}: {no_route}', file=sys.stderr)
            for name in names:
                seed = None if args.learner_seed < 0 else args.learner_seed
                if args.straight:
                    rows.append(evaluate_policy(
                        name, model, label, config=config, tables=tables, oracle=oracle,
                        max_steps=args.max_steps, learn=not args.no_learn, seed=seed,
                        cycles=args.cycles, log=log))
                elif route is None:
                    rows.append(no_route_row(name, label, no_route))
                else:
                    rows.append(evaluate_route_policy(
                        name, model.terrain, route, label, config=config, tables=tables,
                        oracle=oracle, max_steps=args.max_steps, learn=not args.no_learn,
                        seed=seed, log=log, model_class=type(model)))
                print(f'  {label}: {name} done', file=sys.stderr)
    finally:
        if log is not None:
            log.close()
    print(format_table(rows))
    if not args.straight:
        print()
        print(format_route_summary(rows))
    summary = aggregate(rows)
    if len(terrains) > 1:
        print()
        for entry in summary:
            mean = _number(entry['ratio_mean'])
            low = _number(entry['ratio_min'])
            text = (f'{entry["policy"]}: ratio to oracle mean {mean}, min {low}; goal '
                    f'{entry["reached_goal"]}/{entry["terrains"]}, deadlocks '
                    f'{entry["deadlocks"]}, forbidden footholds {entry["forbidden_footholds"]}')
            if 'cycle_ratio_min' in entry:
                text += (f'; cycles: mean {entry["cycle_ratio_mean"]:.3f}, '
                         f'min {entry["cycle_ratio_min"]:.3f}')
            print(text)
    if args.json:
        document = {'horizon': args.horizon, 'max_steps': args.max_steps,
                    'learn': not args.no_learn, 'tables': args.table, 'results': rows,
                    'summary': summary}
        text = json.dumps(json_ready(document), indent=1)
        if str(args.json) == '-':
            print(text)
        else:
            Path(args.json).write_text(text + '\n')
    return 0


def _sensed_main(args: argparse.Namespace, names: Sequence[str],
                 terrains: Sequence[tuple[str, WalkingModel]], config: LearnerConfig) -> int:
    """Walk every policy on every terrain as sensed (``--map sensed``) and print the rows."""
    from ..sensed.options import format_sensed, sensed_row, sensing_config

    walk = sensing_config(args)
    rows = []
    for label, model in terrains:
        for name in names:
            seed = None if args.learner_seed < 0 else args.learner_seed
            rows.append(sensed_row(name, model.terrain, label, config=config,
                                   max_steps=args.max_steps, learn=not args.no_learn,
                                   seed=seed, walk=walk, model_class=type(model)))
            print(f'  {label}: {name} done (sensed)', file=sys.stderr)
    print(format_sensed(rows))
    if args.json:
        text = json.dumps(json_ready({'map': 'sensed', 'results': rows}), indent=1)
        if str(args.json) == '-':
            print(text)
        else:
            Path(args.json).write_text(text + '\n')
    return 0


def _number(value: float | None) -> str:
    """Format a ratio, or '-' when there is none."""
    return '-' if value is None else f'{value:.3f}'


if __name__ == '__main__':
    sys.exit(main())
