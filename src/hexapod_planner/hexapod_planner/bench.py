"""Benchmark of the walking model: transitions per second and full action evaluation time.

Prints figures, asserts nothing.  Single core, one process; the baseline is a plain dict
look-up of the same number of items, run in the same process, so the ratio travels
between machines better than the raw rate.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from hexapod_terrain.grid import Mine, Pose2D, Terrain
from .model import WalkingModel


def bench_terrain(seed: int = 1) -> Terrain:
    """Return a 5 m x 1.2 m minefield (1.5 mines per m^2) built without the generators."""
    rng = np.random.default_rng(seed)
    rows, cols = 60, 250
    terrain = Terrain(0.02, Pose2D(0.0, 0.0, 0.0), np.zeros((rows, cols), np.uint8),
                      np.zeros((rows, cols), np.float32), name='bench-minefield')
    terrain.mines = tuple(Mine(float(rng.uniform(1.2, 5.0)), float(rng.uniform(0, 1.2)), 0.04)
                          for _ in range(9))
    terrain.mark_mines()
    return terrain


def _random_walk_states(model: WalkingModel, count: int, rng: np.random.Generator) -> list:
    """Collect distinct stances by random admissible walks from the start."""
    states, state = [], model.initial_state()
    while len(states) < count:
        actions = model.admissible_actions(state)
        step = model.step(state, actions[int(rng.integers(len(actions)))])
        states.append(state)
        state = step.next_state if step.moved and not model.is_goal(step.next_state) \
            else model.initial_state()
    return states


def main(argv: list[str] | None = None) -> int:
    """Run the model benchmark and print its figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--states', type=int, default=2000, help='distinct stances to evaluate')
    parser.add_argument('--seed', type=int, default=1)
    args = parser.parse_args(argv)
    model = WalkingModel(bench_terrain(args.seed))
    states = _random_walk_states(model, args.states, np.random.default_rng(args.seed))
    pairs = [(s, a) for s in states for a in model.admissible_actions(s)]

    fresh = WalkingModel(model.terrain)
    start = time.perf_counter()
    for s, a in pairs:
        fresh._compute_step(s, a)
    uncached = len(pairs) / (time.perf_counter() - start)

    start = time.perf_counter()
    for _ in range(3):
        for s, a in pairs:
            fresh.step(s, a)
    cached = 3 * len(pairs) / (time.perf_counter() - start)

    table = {i: i for i in range(len(pairs))}
    start = time.perf_counter()
    for i in range(len(pairs)):
        table.get(i)
    baseline = len(pairs) / (time.perf_counter() - start)

    evaluator = WalkingModel(model.terrain, cache_size=0)
    start = time.perf_counter()
    for s in states:
        evaluator._cache.clear()
        evaluator.evaluate_all(s)
    full_eval_ms = (time.perf_counter() - start) / len(states) * 1e3

    print(f'terrain: {model.terrain.name}, stable actions: {len(model.actions)}, '
          f'stances: {len(states)}, transitions: {len(pairs)}')
    print(f'model transitions/s, uncached:     {uncached:12,.0f}  (target >= 50,000)')
    print(f'model transitions/s, cached:       {cached:12,.0f}')
    print(f'baseline dict look-ups/s:          {baseline:12,.0f}  '
          f'(uncached transition = {baseline / uncached:.0f} look-ups)')
    print(f'evaluate every admissible action:  {full_eval_ms:12.3f} ms per stance  '
          '(target < 0.5 ms)')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
