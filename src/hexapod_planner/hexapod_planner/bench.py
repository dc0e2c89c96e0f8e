"""``hexapod_model_bench``: the walking model's transition rate and full stance evaluation.

Prints figures, asserts nothing.  Single core, one process.  Every figure is the best of
``--repeats`` passes in CPU time of the thread (``time.thread_time``, so time other processes
hold the core does not count), and stands beside its baseline in the same run: the reference
path (:meth:`WalkingModel.reference_evaluate_all`, today's step-by-step code) for the fast
stance evaluation, a plain dict look-up for the transitions.  The stances are distinct ones
from random admissible walks over the 6 m x 3 m map at 0.02 m (``mixed:width=3,ditch_stretch=0``).

The pure-Python fast path is measured three ways: a *new stance* on a model that has
evaluated the other stances of the run (the situation of a walk: the per-configuration plans
of earlier stances are reused where the feet sit alike relative to the body); *plans cold*,
every plan cleared (support polygons still shared); and *all cold*, every memo of the model
cleared before each stance.  The compiled path (:mod:`.stance_kernel`, where numba is on)
keeps no memo but the evaluated stances, so a new stance is all it has.  ``--figures PATH``
writes the figures as a docs figure file.
"""

from __future__ import annotations

import argparse
from datetime import datetime, timezone
import json
from pathlib import Path
import shlex
import sys
import time
from typing import Any, Callable, Sequence

import numpy as np

from hexapod_terrain.files import atomic_write, machine_description
from .model import WalkingModel, WalkState

#: The map of the benchmark: 6 m x 3 m at 0.02 m, the suite's timing map.
BENCH_SPEC = 'mixed:width=3,ditch_stretch=0'


def write_figure_file(path: str | Path, figures: dict[str, Any], *, renderer: str,
                      program: str = '') -> Path:
    """Write ``figures`` as a docs figure file (atomically) with its ``measured`` stamp.

    The stamp's command is ``program`` (default: the script's name) and the arguments.
    """
    command = ' '.join([program or shlex.quote(Path(sys.argv[0]).name),
                        *map(shlex.quote, sys.argv[1:])])
    data = {'measured': {'date': datetime.now(timezone.utc).isoformat(timespec='seconds'),
                         'machine': machine_description(), 'command': command},
            'renderer': renderer, **figures}
    text = json.dumps(data, indent=2) + '\n'
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return atomic_write(path, lambda stream: stream.write(text.encode()))


def random_walk_states(model: WalkingModel, count: int, rng: np.random.Generator,
                       *, walks: int = 10_000) -> list[WalkState]:
    """Return up to ``count`` distinct stances met by random admissible walks from the start."""
    seen: dict[WalkState, None] = {}
    state = model.initial_state()
    for _ in range(walks * 50):
        if len(seen) >= count:
            break
        seen.setdefault(state, None)
        moves = [t for t in model.reference_evaluate_all(state) if t.moved]
        if not moves or model.is_goal(state):
            state = model.initial_state()
            continue
        state = moves[int(rng.integers(len(moves)))].next_state
    return list(seen)


def best_time(work: Callable[[], Any], prepare: Callable[[], Any], repeats: int) -> float:
    """Return the least CPU time of ``work()`` over ``repeats`` runs, each after ``prepare()``."""
    best = float('inf')
    for _ in range(repeats):
        prepare()
        begin = time.thread_time()
        work()
        best = min(best, time.thread_time() - begin)
    return best


def bench(*, states: int, seed: int, repeats: int, spec: str = BENCH_SPEC) -> dict[str, Any]:
    """Run every measurement; return the figures by name."""
    from hexapod_terrain.generators import generate

    terrain = generate(spec, seed=seed)
    model = WalkingModel(terrain, fast_evaluation=False)
    stances = random_walk_states(model, states, np.random.default_rng(seed))
    pairs = [(s, a) for s in stances for a in model.admissible_actions(s)]
    n = len(stances)

    reference = WalkingModel(terrain, fast_evaluation=False, footholds=model.footholds)

    def reference_each() -> None:
        for s in stances:
            reference.clear_cache()
            reference.evaluate_all(s)

    fast = WalkingModel(terrain, footholds=model.footholds, compiled=False)
    evaluator = fast._evaluator
    expected = [reference.reference_evaluate_all(s) for s in stances]
    mismatches = sum(fast.evaluate_all(s) != e for s, e in zip(stances, expected))
    compiled = WalkingModel(terrain, footholds=model.footholds, compiled=True)
    if compiled.compiled:
        compiled_mismatches = sum(compiled.evaluate_all(s) != e
                                  for s, e in zip(stances, expected))

    def fast_all() -> None:
        for s in stances:
            fast.evaluate_all(s)

    def fast_each_cold() -> None:
        for s in stances:
            fast.clear_cache()
            fast.evaluate_all(s)

    figures: dict[str, Any] = {'terrain': terrain.name, 'stable_actions': len(model.actions),
                               'stances': n, 'transitions': len(pairs),
                               'mismatches': mismatches}
    figures['reference_ms'] = best_time(reference_each, lambda: None, repeats) / n * 1e3
    figures['fast_new_stance_ms'] = best_time(fast_all, evaluator._stances.clear,
                                              repeats) / n * 1e3
    fast.clear_cache()
    fast_all()
    figures['plan_hit_rate'] = evaluator.plan_hits / max(n, 1)

    def plans_cold() -> None:
        evaluator._stances.clear()
        evaluator._plans.clear()

    figures['fast_plans_cold_ms'] = best_time(fast_all, plans_cold, repeats) / n * 1e3
    figures['fast_all_cold_ms'] = best_time(fast_each_cold, lambda: None, repeats) / n * 1e3
    for name in ('new_stance', 'plans_cold', 'all_cold'):
        figures[f'speedup_{name}'] = figures['reference_ms'] / figures[f'fast_{name}_ms']
    if compiled.compiled:
        # Compiled when the mismatches were counted (or loaded from the disk cache).
        figures['compiled_mismatches'] = compiled_mismatches
        figures['compiled_new_stance_ms'] = best_time(
            lambda: [compiled.evaluate_all(s) for s in stances], compiled.clear_cache,
            repeats) / n * 1e3
        figures['speedup_compiled'] = figures['reference_ms'] / figures['compiled_new_stance_ms']

    fresh = WalkingModel(terrain, fast_evaluation=False, footholds=model.footholds)
    figures['transitions_per_s_uncached'] = len(pairs) / best_time(
        lambda: [fresh._compute_step(s, a) for s, a in pairs], lambda: None, repeats)
    for s, a in pairs:
        fresh.step(s, a)
    figures['transitions_per_s_cached'] = len(pairs) / best_time(
        lambda: [fresh.step(s, a) for s, a in pairs], lambda: None, repeats)
    table = {i: i for i in range(len(pairs))}
    figures['baseline_dict_gets_per_s'] = len(pairs) / best_time(
        lambda: [table.get(i) for i in range(len(pairs))], lambda: None, repeats)
    return figures


def render_markdown(data: dict[str, Any]) -> str:
    """Return the model figures as a markdown table (the renderer of model_bench.json)."""
    rows = [
        ('reference path (step by step), every memo cleared', data['reference_ms'], 1.0),
        ('pure-Python fast path, a new stance in a walk', data['fast_new_stance_ms'],
         data['speedup_new_stance']),
        ('pure-Python fast path, every plan cleared', data['fast_plans_cold_ms'],
         data['speedup_plans_cold']),
        ('pure-Python fast path, every memo cleared', data['fast_all_cold_ms'],
         data['speedup_all_cold']),
    ]
    compiled = 'compiled_new_stance_ms' in data
    if compiled:
        rows.append(('compiled kernel (numba), a new stance', data['compiled_new_stance_ms'],
                     data['speedup_compiled']))
    differ = (f'{data["mismatches"]} and {data["compiled_mismatches"]} stances whose '
              'transitions differ from the reference on the pure and the compiled path'
              if compiled else f'{data["mismatches"]} stances whose transitions differ '
              'between the paths')
    lines = [f'{data["stances"]} distinct stances of random walks on `{data["terrain"]}` '
             f'({data["stable_actions"]} stable actions, {data["transitions"]} transitions; '
             f'{differ}; a plan built for an earlier stance served '
             f'{data["plan_hit_rate"]:.0%} of them on the pure path).', '',
             '| full evaluation of a stance | ms (CPU) | speed-up |', '| --- | ---: | ---: |']
    lines += [f'| {label} | {ms:.4f} | {ratio:.1f}x |' for label, ms, ratio in rows]
    lines += ['', '| model step | per second |', '| --- | ---: |',
              f'| uncached transition (reference) | {data["transitions_per_s_uncached"]:,.0f} |',
              f'| cached transition | {data["transitions_per_s_cached"]:,.0f} |',
              f'| baseline: dict look-up | {data["baseline_dict_gets_per_s"]:,.0f} |']
    return '\n'.join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the model benchmark and print its figures."""
    parser = argparse.ArgumentParser(prog='hexapod_model_bench',
                                     description=__doc__.split('\n\n')[0])
    parser.add_argument('--states', type=int, default=1000, help='distinct stances to evaluate')
    parser.add_argument('--seed', type=int, default=1)
    parser.add_argument('--repeats', type=int, default=7, help='passes; the best one counts')
    parser.add_argument('--figures', default='', help='write the figures to this JSON file')
    args = parser.parse_args(argv)
    if args.states < 1 or args.repeats < 1:
        parser.error('--states and --repeats must be >= 1')
    print(f'hexapod_model_bench: evaluating {args.states} stances, {args.repeats} passes...',
          file=sys.stderr)
    figures = bench(states=args.states, seed=args.seed, repeats=args.repeats)
    print(render_markdown(figures))
    if args.figures:
        write_figure_file(args.figures, figures, renderer='hexapod_planner.bench:render_markdown')
    return 1 if figures['mismatches'] or figures.get('compiled_mismatches') else 0


if __name__ == '__main__':
    raise SystemExit(main())
