"""``hexapod_bench``: decision latency and training throughput, each beside a baseline.

Single process, single core.  Each figure is the median over several repeats of a timed
loop; next to it the same amount of plain work in the same process (a dictionary look-up,
the model's own ``evaluate_all``, raw ``model.step`` calls) shows what the policy adds.
*Warm* means the stance was seen before (the model and the learner's memo hold it), *cold*
a stance the model meets for the first time (a freshly built model of the same terrain).
Prints figures; asserts nothing.
"""

from __future__ import annotations

import argparse
import gc
import json
import statistics
import sys
import time
from typing import Any, Callable, Sequence

from hexapod_planner.bench import write_figure_file
from hexapod_planner.model import Transition, WalkingModel, WalkState
from ..config import LearnerConfig
from ..episode import run_episode
from ..factory import make_policy
from ..policies.heuristic import HeuristicPolicy
from ..policies.qlearning import greedy_move, QLearningConfig, QLearningPolicy
from ..policies.stochastic import StochasticConfig, StochasticQPolicy
from ..policies.tmap import TMapPolicy
from ..policy import cache_for, Decision, prepare_for
from ..tables import bytes_per_entry


def timed(function: Callable[[], Any], *, repeats: int = 5) -> float:
    """Return the median wall time of ``function()`` over ``repeats`` runs, seconds."""
    times = []
    for _ in range(repeats):
        gc.collect()
        begin = time.perf_counter()
        function()
        times.append(time.perf_counter() - begin)
    return statistics.median(times)


def sample_states(model: WalkingModel, *, limit: int) -> list[WalkState]:
    """Return up to ``limit`` distinct stances reachable from the start, breadth first."""
    seen: list[WalkState] = []
    frontier = [model.initial_state()]
    known = set(frontier)
    cache = cache_for(model)
    while frontier and len(seen) < limit:
        state = frontier.pop(0)
        seen.append(state)
        for transition in cache.moves(state):
            if transition.next_state not in known:
                known.add(transition.next_state)
                frontier.append(transition.next_state)
    return seen


def bench(terrain_spec: str, *, seed: int | None, states: int, repeats: int,
          passes: int) -> dict[str, float]:
    """Run every measurement; return the figures by name (seconds or per-second rates)."""
    from hexapod_terrain.generators import load_terrain_arg

    terrain = load_terrain_arg(terrain_spec, seed=seed)

    def fresh_model() -> WalkingModel:
        return WalkingModel(terrain)

    model = fresh_model()
    stances = sample_states(model, limit=states)
    n = len(stances)
    cache = cache_for(model)
    keys = [cache.key(s) for s in stances]
    figures: dict[str, float] = {'stances': n}

    # -- T-map hit -----------------------------------------------------------------------------
    tmap = TMapPolicy()
    for state in stances:
        tmap.decide(model, state)
    table = tmap.table
    plain = {key: table.best(key) for key in keys}
    figures['tmap_hit_from_key_s'] = timed(lambda: [table.best(k) for k in keys],
                                           repeats=repeats) / n
    figures['baseline_dict_get_s'] = timed(lambda: [plain.get(k) for k in keys],
                                           repeats=repeats) / n
    # The node's path: leg state (p, r) as received -> levels -> key -> stored action,
    # checked against the admissible action set received with it.
    discretisation, dks = model.discretisation, model.geometry.workspace_length
    messages = [(model.leg_state(s), frozenset(a for a in cache.transitions(s)))
                for s in stances]

    def from_leg_state() -> None:
        for (p, r), admissible in messages:
            tmap.lookup_admissible(discretisation.key(discretisation.levels(p, r, dks)),
                                   admissible)

    figures['tmap_hit_from_leg_state_s'] = timed(from_leg_state, repeats=repeats) / n
    tmap.reset()
    figures['tmap_hit_decide_warm_s'] = timed(
        lambda: [tmap.decide(model, s) for s in stances], repeats=repeats) / n
    figures['tmap_hit_rate_warm'] = tmap.hit_rate

    samples, rates = [], []
    for _ in range(repeats):
        other = fresh_model()
        cold = TMapPolicy(table=table)
        begin = time.perf_counter()
        for state in stances:
            cold.decide(other, state)
        samples.append(time.perf_counter() - begin)
        rates.append(cold.hit_rate)
    figures['tmap_hit_decide_cold_s'] = statistics.median(samples) / n
    figures['tmap_hit_rate_cold'] = rates[-1]
    figures['tmap_bytes_per_entry'] = bytes_per_entry(table)
    figures['tmap_entries'] = len(table)

    # -- heuristic full evaluation ------------------------------------------------------------
    def cold_run(work: Callable[[WalkingModel, WalkState], Any]) -> float:
        values = []
        for _ in range(repeats):
            other = fresh_model()
            begin = time.perf_counter()
            for state in stances:
                work(other, state)
            values.append(time.perf_counter() - begin)
        return statistics.median(values) / n

    heuristic = HeuristicPolicy()
    figures['heuristic_decide_cold_s'] = cold_run(heuristic.decide)
    figures['baseline_evaluate_all_cold_s'] = cold_run(lambda m, s: m.evaluate_all(s))
    figures['heuristic_decide_warm_s'] = timed(
        lambda: [heuristic.decide(model, s) for s in stances], repeats=repeats) / n
    figures['baseline_evaluate_all_warm_s'] = timed(
        lambda: [model.evaluate_all(s) for s in stances], repeats=repeats) / n

    # -- Q lookup and update ------------------------------------------------------------------
    learner = QLearningPolicy(QLearningConfig(seed=0))
    for state in stances:
        for transition in cache.moves(state):
            learner.updater.update(model, state, transition.action, transition.reward,
                                   transition.next_state)
    qtable = learner.table
    moves = [cache.moves(s) for s in stances]
    pairs = list(zip(keys, moves))
    figures['q_greedy_lookup_s'] = timed(
        lambda: [greedy_move(qtable, k, m) for k, m in pairs], repeats=repeats) / n
    shadow = {k: {t.action: 0.0 for t in m} for k, m in pairs}
    figures['baseline_dict_max_s'] = timed(
        lambda: [max(shadow[k].values()) for k in keys], repeats=repeats) / n
    steps = [(s, m[0]) for s, m in zip(stances, moves) if m]
    updater = learner.updater
    figures['q_update_s'] = timed(
        lambda: [updater.update(model, s, t.action, t.reward, t.next_state) for s, t in steps],
        repeats=repeats) / max(len(steps), 1)

    def plain_update() -> None:
        for key, (_, t) in zip(keys, steps):
            row = shadow[key]
            row[t.action] = row.get(t.action, 0.0) + 0.1 * (t.reward - row.get(t.action, 0.0))

    figures['baseline_dict_update_s'] = timed(plain_update, repeats=repeats) / max(len(steps), 1)
    figures['q_bytes_per_entry'] = bytes_per_entry(qtable)
    figures['q_entries'] = len(qtable)

    # -- training throughput -----------------------------------------------------------------
    for name, make in (('alg2', lambda: QLearningPolicy(QLearningConfig(seed=0))),
                       ('alg3', lambda: StochasticQPolicy(StochasticConfig(seed=0)))):
        for phase in ('cold', 'warm'):
            train_model = fresh_model()
            policy = make()
            count = passes if phase == 'cold' else 1
            if phase == 'warm':
                for _ in range(passes):
                    run_episode(train_model, policy, max_steps=11, learn=True, record=False,
                                check_footholds=False)
            before = policy.updater.updates
            begin = time.perf_counter()
            for _ in range(count if phase == 'cold' else passes):
                run_episode(train_model, policy, max_steps=11, learn=True, record=False,
                            check_footholds=False)
            elapsed = time.perf_counter() - begin
            figures[f'{name}_train_{phase}_transitions_per_s'] = (
                (policy.updater.updates - before) / elapsed)
    # Baseline: raw model.step on fresh and on cached (state, action) pairs.
    raw = fresh_model()
    pairs_raw = [(s, t.action) for s, m in zip(stances, moves) for t in m]
    begin = time.perf_counter()
    for state, action in pairs_raw:
        raw.step(state, action)
    figures['baseline_model_step_cold_per_s'] = len(pairs_raw) / (time.perf_counter() - begin)
    figures['baseline_model_step_warm_per_s'] = len(pairs_raw) / timed(
        lambda: [raw.step(s, a) for s, a in pairs_raw], repeats=repeats)
    return figures


class TimedPolicy:
    """A policy whose decisions (and learning from them) are timed in CPU time of the thread."""

    def __init__(self, policy: Any) -> None:
        """Wrap ``policy``; every decision adds one time and one action."""
        self.policy = policy
        self.name = policy.name
        self.times: list[float] = []
        self.actions: list[int | None] = []

    def decide(self, model: WalkingModel, state: WalkState) -> Decision:
        """Time the wrapped policy's decision."""
        begin = time.thread_time()
        decision = self.policy.decide(model, state)
        self.times.append(time.thread_time() - begin)
        self.actions.append(decision.action)
        return decision

    def learn(self, model: WalkingModel, transition: Transition, next_state: WalkState) -> None:
        """Time the wrapped policy's learning, as part of the decision's time (as the suite)."""
        begin = time.thread_time()
        self.policy.learn(model, transition, next_state)
        self.times[-1] += time.thread_time() - begin

    def reset(self) -> None:
        """Reset the wrapped policy."""
        self.policy.reset()

    def prepare(self, model: WalkingModel) -> None:
        """Let the wrapped policy prepare for the terrain (not timed, as in the nodes)."""
        prepare_for(self.policy, model)


#: The targets of issue 20: the composed controller's median decision (ms, CPU) on the complex
#: families, and Alg. 3's model transitions learnt from per CPU second.
DECISION_TARGET_MS = 1.0
THROUGHPUT_TARGET = 200_000
#: The paths of :func:`decision_bench`: name and the model's settings.  'fast' is the
#: pure-Python fast path (stance_eval's plans), 'compiled' the numba stance kernel.
DECISION_PATHS = (('reference', {'fast_evaluation': False}), ('fast', {'compiled': False}),
                  ('compiled', {'compiled': True}))


def decision_bench(families: Sequence[str], seeds: Sequence[int], *, max_steps: int = 400,
                   passes: int = 20, progress: Callable[[str], None] | None = None
                   ) -> dict[str, Any]:
    """Return the composed controller's decision times and steps on every path.

    On each terrain the controller (suite settings, an empty table, learning) walks once on
    the reference path (``fast_evaluation=False``: the reference stance evaluation, table key,
    per-stance memo and learner choices), once on the pure-Python fast one and, where numba
    is on, once on the compiled one (:data:`DECISION_PATHS`).  The same decisions must come
    out of all (the walks' actions are compared).  The Alg. 3 training throughput (default
    settings, a new model, ``passes`` passes of K = 11 steps) is measured on the first terrain
    of each family the same ways.
    """
    from hexapod_planner import jit
    from hexapod_terrain.generators import generate
    from ..formulation import make_model
    from .suite import LEARNER_SETTINGS

    config = LearnerConfig().updated(LEARNER_SETTINGS)
    paths = [(name, options) for name, options in DECISION_PATHS
             if name != 'compiled' or jit.enabled()]
    if jit.enabled():
        from hexapod_planner.stance_kernel import warm_up

        warm_up()  # the compile (or the cache load) is not a decision's time
    rows: list[dict[str, Any]] = []
    throughput: list[dict[str, Any]] = []
    for family in families:
        for index, seed in enumerate(seeds):
            terrain = generate(family, seed=seed)
            row: dict[str, Any] = {'family': family, 'seed': seed}
            actions = {}
            for path, options in paths:
                model = make_model(terrain, 'source', **options)
                policy = TimedPolicy(make_policy('composed', config, seed=0, learning=True))
                episode = run_episode(model, policy, max_steps=max_steps, learn=True,
                                      record=False, check_footholds=True)
                row[f'{path}_steps'] = episode.summary.steps
                row[f'{path}_goal'] = episode.summary.reached_goal
                row[f'{path}_median_ms'] = statistics.median(policy.times) * 1e3
                row[f'{path}_mean_ms'] = statistics.mean(policy.times) * 1e3
                actions[path] = policy.actions
            row['same_decisions'] = all(found == actions['reference']
                                        for found in actions.values())
            rows.append(row)
            if progress is not None:
                progress(f'{family} seed {seed}: ' + ' -> '.join(
                    f'{row[f"{path}_median_ms"]:.2f}' for path, _ in paths)
                    + ' ms (' + ', '.join(name for name, _ in paths) + '), steps '
                    + ' / '.join(str(row[f'{path}_steps']) for path, _ in paths))
            if index == 0:
                item: dict[str, Any] = {'family': family, 'seed': seed}
                for path, options in paths:
                    model = make_model(terrain, 'source', **options)
                    learner = StochasticQPolicy(StochasticConfig(seed=0))
                    begin = time.thread_time()
                    for _ in range(passes):
                        run_episode(model, learner, max_steps=11, learn=True, record=False,
                                    check_footholds=False)
                    elapsed = time.thread_time() - begin
                    item[f'{path}_transitions_per_s'] = learner.updater.updates / elapsed
                    item[f'{path}_updates'] = learner.updater.updates
                    item[f'{path}_table'] = len(learner.table)
                for path, _ in paths[1:]:
                    item[f'{path}_speedup'] = (item[f'{path}_transitions_per_s']
                                               / item['reference_transitions_per_s'])
                item['speedup'] = item['fast_speedup']
                throughput.append(item)
    summary = []
    for family in families:
        mine = [r for r in rows if r['family'] == family]
        entry: dict[str, Any] = {'family': family, 'terrains': len(mine),
                                 'same_decisions': sum(r['same_decisions'] for r in mine)}
        for path, _ in paths:
            entry[f'{path}_median_ms'] = statistics.median(r[f'{path}_median_ms'] for r in mine)
            entry[f'worst_{path}_median_ms'] = max(r[f'{path}_median_ms'] for r in mine)
            entry[f'{path}_steps_mean'] = statistics.mean(r[f'{path}_steps'] for r in mine)
        summary.append(entry)
    return {'seeds': [min(seeds), max(seeds)], 'paths': [name for name, _ in paths],
            'summary': summary, 'throughput': throughput, 'terrains': rows}


def render_decisions(data: dict[str, Any]) -> str:
    """Return the decision figures as markdown tables (the renderer of decision_bench.json)."""
    low, high = data['seeds']
    paths = data.get('paths', ['reference', 'fast'])
    label = {'reference': 'reference', 'fast': 'pure fast', 'compiled': 'compiled'}
    others = paths[1:]
    lines = [f'Composed controller, suite settings, empty table learning online, seeds '
             f'{low}-{high} of each family; median over the terrains of the median decision '
             'time of each walk (CPU time, stance evaluation and learning included); '
             '*pure fast* is the pure-Python fast path, *compiled* the numba stance kernel.',
             '',
             '| family | terrains | ' + ' | '.join(f'{label[p]} ms' for p in paths) + ' | '
             + ' | '.join(f'{label[p]} speed-up' for p in others) + f' | worst {label[paths[-1]]}'
             ' ms | steps (' + ' / '.join(label[p] for p in paths) + ') | same decisions |',
             '| --- | ---: |' + ' ---: |' * (2 * len(paths) + 2)]
    for row in data['summary']:
        worst = row.get(f'worst_{paths[-1]}_median_ms', row.get('worst_fast_median_ms'))
        steps = [row.get(f'{p}_steps_mean', 0.0) for p in paths]
        lines.append(f'| {row["family"]} | {row["terrains"]} | '
                     + ' | '.join(f'{row[f"{p}_median_ms"]:.3f}' for p in paths) + ' | '
                     + ' | '.join(f'{row["reference_median_ms"] / row[f"{p}_median_ms"]:.1f}x'
                                  for p in others)
                     + f' | {worst:.3f} | ' + ' / '.join(f'{v:.2f}' for v in steps)
                     + f' | {row["same_decisions"]} of {row["terrains"]} |')
    lines += ['', 'Alg. 3 training throughput (default settings, a new model, K = 11 passes), '
              'model transitions learnt from per CPU second:', '',
              '| terrain | ' + ' | '.join(label[p] for p in paths) + ' | '
              + ' | '.join(f'{label[p]} speed-up' for p in others) + ' |',
              '| --- |' + ' ---: |' * (2 * len(paths) - 1)]
    for row in data['throughput']:
        lines.append(f'| {row["family"]} seed {row["seed"]} | '
                     + ' | '.join(f'{row[f"{p}_transitions_per_s"]:,.0f}' for p in paths) + ' | '
                     + ' | '.join(f'{row.get(f"{p}_speedup", row.get("speedup")):.1f}x'
                                  for p in others) + ' |')
    best = paths[-1]
    reached = [row['family'] for row in data['summary']
               if row[f'{best}_median_ms'] <= DECISION_TARGET_MS]
    fastest = max(row[f'{best}_transitions_per_s'] for row in data['throughput'])
    lines += ['', f'Against the targets of issue 20, on the {label[best]} path: a median decision '
              f'of at most {DECISION_TARGET_MS:g} ms is met on '
              f'{", ".join(reached) if reached else "no family"} (of '
              f'{", ".join(row["family"] for row in data["summary"])}); Alg. 3 learns from at '
              f'most {fastest:,.0f} model transitions per CPU second, '
              f'{fastest / THROUGHPUT_TARGET:.0%} of the {THROUGHPUT_TARGET:,} targeted.']
    return '\n'.join(lines)


def report(figures: dict[str, float]) -> str:
    """Return the figures as readable lines."""
    us = 1e6

    def line(label: str, value: float, base_label: str, base: float) -> str:
        return f'  {label:<34} {value * us:9.2f} us    ({base_label}: {base * us:.2f} us)'

    f = figures
    lines = [f'stances sampled: {int(f["stances"])}', 'decision latency (per decision):',
             line('T-map hit, from the state key', f['tmap_hit_from_key_s'], 'dict.get',
                  f['baseline_dict_get_s']),
             line('T-map hit, from a (p, r) message', f['tmap_hit_from_leg_state_s'],
                  'dict.get', f['baseline_dict_get_s']),
             line('T-map hit, decide() warm stance', f['tmap_hit_decide_warm_s'], 'dict.get',
                  f['baseline_dict_get_s']),
             line('T-map hit, decide() new stance', f['tmap_hit_decide_cold_s'],
                  'heuristic on a new stance', f['heuristic_decide_cold_s']),
             f'    (hit rate warm {f["tmap_hit_rate_warm"]:.2f}, '
             f'new stances {f["tmap_hit_rate_cold"]:.2f})',
             line('heuristic full evaluation, new', f['heuristic_decide_cold_s'],
                  'model.evaluate_all', f['baseline_evaluate_all_cold_s']),
             line('heuristic full evaluation, warm', f['heuristic_decide_warm_s'],
                  'model.evaluate_all', f['baseline_evaluate_all_warm_s']),
             line('Q greedy look-up over the moves', f['q_greedy_lookup_s'], 'dict max',
                  f['baseline_dict_max_s']),
             line('Q update (incl. next-state max)', f['q_update_s'], 'dict update',
                  f['baseline_dict_update_s']),
             'table memory:',
             f'  T-map: {int(f["tmap_entries"])} entries, '
             f'{f["tmap_bytes_per_entry"]:.0f} bytes/entry',
             f'  Q:     {int(f["q_entries"])} entries, {f["q_bytes_per_entry"]:.0f} bytes/entry',
             'training throughput (model transitions learnt from per second):']
    for name in ('alg2', 'alg3'):
        lines.append(f'  {name}: new model {f[f"{name}_train_cold_transitions_per_s"]:,.0f}/s, '
                     f'repeated passes {f[f"{name}_train_warm_transitions_per_s"]:,.0f}/s')
    lines.append(f'  baseline model.step: new {f["baseline_model_step_cold_per_s"]:,.0f}/s, '
                 f'cached {f["baseline_model_step_warm_per_s"]:,.0f}/s')
    return '\n'.join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the tool."""
    parser = argparse.ArgumentParser(prog='hexapod_bench', description=__doc__.split('\n\n')[0])
    parser.add_argument('--terrain', default='mixed', help='terrain file or generator spec')
    parser.add_argument('--seed', type=int, default=None, help='seed of a generated terrain')
    parser.add_argument('--states', type=int, default=2000, help='stances to sample')
    parser.add_argument('--repeats', type=int, default=5, help='repeats of each timing')
    parser.add_argument('--passes', type=int, default=50, help='training passes timed')
    parser.add_argument('--json', action='store_true', help='print the figures as JSON')
    parser.add_argument('--decisions', nargs='+', default=[], metavar='FAMILY',
                        help='instead: decision times of the composed controller with the '
                             'reference and the fast stance evaluation on these terrain '
                             'families or generator specs (e.g. ditches clusters)')
    parser.add_argument('--seeds', default='700-719', help='seeds of --decisions (A-B or A,B,..)')
    parser.add_argument('--figures', default='', help='write the --decisions figures here')
    args = parser.parse_args(argv)
    if args.states < 1 or args.repeats < 1 or args.passes < 1:
        parser.error('--states, --repeats and --passes must be >= 1')
    if args.decisions:
        from .common import parse_seeds

        families = args.decisions
        try:
            seeds = parse_seeds(args.seeds)
        except ValueError as error:
            parser.error(str(error))
        try:
            data = decision_bench(families, seeds, passes=args.passes,
                                  progress=lambda line: print(line, file=sys.stderr))
        except ValueError as error:
            parser.error(str(error))
        print(json.dumps(data, indent=1) if args.json else render_decisions(data))
        if args.figures:
            write_figure_file(args.figures, data,
                              renderer='hexapod_learner.tools.bench:render_decisions')
        return 0 if all(r['same_decisions'] for r in data['terrains']) else 1
    try:
        figures = bench(args.terrain, seed=args.seed, states=args.states,
                        repeats=args.repeats, passes=args.passes)
    except ValueError as error:
        parser.error(str(error))
    print(json.dumps(figures, indent=1) if args.json else report(figures))
    return 0


if __name__ == '__main__':
    sys.exit(main())
