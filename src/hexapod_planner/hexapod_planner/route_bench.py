"""Benchmark of the route planner on 6 m x 3 m maps at 0.02 m: planning and "no route" times.

Prints figures, asserts nothing (``hexapod_route_bench``).  For each seed of the
``dense_minefield`` family (a patch of mines blocks the straight line) it plans a route and
reports the wall time, the candidates the walking-model check needed, segments, turns and
the route length over the straight-line distance; then it times the "no route" answer on a
solid band of mines (``mine_band``).  The baseline, run in the same process, is building one
straight :class:`~hexapod_planner.model.WalkingModel` of the same map, so the ratios travel
between machines better than the raw seconds.
"""

from __future__ import annotations

import argparse
import statistics
import time
from typing import Sequence

from hexapod_terrain.generators import generate
from .footholds import FootholdMap
from .geometry import Geometry
from .model import WalkingModel
from .route import NoRouteError, plan_route


def _baseline(terrain, geometry: Geometry, repeats: int = 5) -> float:
    """Return the median time of building one straight walking model of ``terrain``."""
    times = []
    for _ in range(repeats):
        begin = time.perf_counter()
        WalkingModel(terrain, geometry, footholds=FootholdMap(terrain, geometry))
        times.append(time.perf_counter() - begin)
    return statistics.median(times)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark and print its figures."""
    parser = argparse.ArgumentParser(prog='hexapod_route_bench',
                                     description=__doc__.split('\n\n')[0])
    parser.add_argument('--seeds', default='1000-1019', metavar='A-B',
                        help='seeds of the dense_minefield family (default 1000-1019)')
    parser.add_argument('--spec', default='dense_minefield', help='route terrain family spec')
    args = parser.parse_args(argv)
    try:
        low, _, high = args.seeds.partition('-')
        seeds = list(range(int(low), int(high or low) + 1))
    except ValueError:
        parser.error(f'--seeds: expected A-B, got {args.seeds!r}')
    geometry = Geometry()
    times, ratios, turns, failed = [], [], [], 0
    baseline = None
    for seed in seeds:
        terrain = generate(args.spec, seed=seed)
        if baseline is None:
            baseline = _baseline(terrain, geometry)
            print(f'map {terrain.size_m[0]:.1f} m x {terrain.size_m[1]:.1f} m at '
                  f'{terrain.resolution} m ({terrain.cols} x {terrain.rows} cells); baseline '
                  f'(one straight walking model) {baseline * 1000:.1f} ms')
        begin = time.perf_counter()
        try:
            route = plan_route(terrain, geometry)
        except NoRouteError as error:
            failed += 1
            print(f'  seed {seed}: {error} ({time.perf_counter() - begin:.2f} s)')
            continue
        elapsed = time.perf_counter() - begin
        times.append(elapsed)
        straight = terrain.goal_line_x() - terrain.start_pose().x
        ratios.append(route.length / straight)
        turns.append(len(route.turns))
        print(f'  seed {seed}: {elapsed:.2f} s ({elapsed / baseline:.0f} x baseline), '
              f'{route.info["candidates"]} candidate(s), {len(route.segments)} segments, '
              f'{len(route.turns)} turns, length / straight {route.length / straight:.3f}')
    if times:
        print(f'planning: {len(times)}/{len(seeds)} routes, median '
              f'{statistics.median(times):.2f} s, '
              f'max {max(times):.2f} s ({max(times) / baseline:.0f} x baseline); mean route '
              f'length / straight distance {statistics.mean(ratios):.3f}; mean turns '
              f'{statistics.mean(turns):.1f}; no route on {failed}')
    band = generate('mine_band')
    begin = time.perf_counter()
    try:
        plan_route(band, geometry)
        print('mine_band: a route was found (unexpected)')
    except NoRouteError as error:
        elapsed = time.perf_counter() - begin
        print(f'no route (mine_band): {elapsed:.2f} s ({elapsed / baseline:.0f} x baseline): '
              f'{error}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
