"""Console script ``hexapod_turn_bench``: turning in place, measured.

Prints:

* flat ground: the steps and planning time of turns of 45, 90 and 180 degrees (target: a
  quarter turn in at most 12 steps);
* dense minefields (``dense_minefield``, held-out seeds 200 onward by default): at random
  poses among the mines where a straight-walk stance exists, turns to random headings and
  quarter turns: how many are planned, how many fail because no stance exists at the new
  heading, the rest that fail; steps, smallest margin, planning time; every planned turn
  is run on the kinematic backend, whose interlock must pass every step;
* PyBullet, a quarter turn on flat ground: the largest stance-foot slip and swing-foot
  landing error per step, the heading error, simulated and wall seconds.

``--picture PATH`` draws one turn among the mines (footholds of every step, the body at the
start and the end) as a PNG.  Figures only: nothing is asserted.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from typing import Sequence

import numpy as np

from hexapod_planner.geometry import Geometry
from hexapod_planner.model import WalkingModel
from hexapod_planner.turning import plan_turn, TurnError, TurnStep
from hexapod_terrain.generators import generate
from hexapod_terrain.grid import Pose2D, Terrain, TerrainError
from ..execution.backends import KinematicBackend, PyBulletBackend


def flat_figures(geometry: Geometry) -> list[str]:
    """Return the lines of the flat-ground turns."""
    terrain = generate('flat:length=3.0,width=3.0')
    body = Pose2D(1.5, 1.5, 0.0)
    model = WalkingModel(terrain, geometry, start=body)
    feet = model.feet_points(model.initial_state())
    lines = []
    for degrees in (45, 90, 180):
        started = time.perf_counter()
        steps = plan_turn(terrain, geometry, body, feet, math.radians(degrees))
        took = time.perf_counter() - started
        lines.append(f'  flat {degrees:3d} deg: {len(steps):2d} steps, smallest margin '
                     f'{min(s.margin for s in steps):.3f} m, planned in {took * 1000:.0f} ms')
    return lines


def minefield_figures(geometry: Geometry, seeds: Sequence[int], poses: int,
                      picture: str | None) -> list[str]:
    """Return the lines of the minefield turns (and draw one if asked)."""
    rng = np.random.default_rng(2026)
    planned, no_stance, failed, refused = 0, 0, 0, 0
    counts, margins, times, quarter = [], [], [], []
    drawn = picture is None
    for seed in seeds:
        terrain = generate(f'dense_minefield:seed={seed}')
        for _ in range(poses):
            body, feet = _random_stance(terrain, geometry, rng)
            if body is None:
                continue
            for target in (body.yaw + math.pi / 2, float(rng.uniform(-math.pi, math.pi))):
                started = time.perf_counter()
                try:
                    steps = plan_turn(terrain, geometry, body, feet, target)
                except TurnError as error:
                    if 'no straight-walk stance' in str(error):
                        no_stance += 1
                    else:
                        failed += 1
                    continue
                times.append(time.perf_counter() - started)
                planned += 1
                counts.append(len(steps))
                if target == body.yaw + math.pi / 2:
                    quarter.append(len(steps))
                margins.append(min((s.margin for s in steps), default=math.inf))
                refused += not _runs(terrain, geometry, body, target, steps)
                if not drawn and len(steps) >= 6:
                    _draw(picture, terrain, geometry, body, target, steps)
                    drawn = True
    tried = planned + no_stance + failed
    return [
        f'  dense minefields, seeds {seeds[0]}..{seeds[-1]}: {tried} turns tried, '
        f'{planned} planned, {no_stance} with no stance at the new heading, '
        f'{failed} not found',
        f'    steps mean {np.mean(counts):.1f}, max {max(counts)}; quarter turns mean '
        f'{np.mean(quarter):.1f}, max {max(quarter)}; smallest margin {min(margins):.3f} m '
        f'(minimum {geometry.stability_margin:.3f} m)',
        f'    planning mean {np.mean(times) * 1000:.0f} ms, max {max(times) * 1000:.0f} ms; '
        f'kinematic runs refused by the interlock: {refused}']


def _random_stance(terrain: Terrain, geometry: Geometry, rng: np.random.Generator):
    """Return a random body pose among the mines with its straight-walk stance, or Nones."""
    width, height = terrain.size_m
    for _ in range(50):
        body = Pose2D(float(rng.uniform(2.0, width - 1.0)), float(rng.uniform(0.8, height - 0.8)),
                      float(rng.uniform(-math.pi, math.pi)))
        try:
            model = WalkingModel(terrain, geometry, start=body)
            return body, model.feet_points(model.initial_state())
        except TerrainError:
            continue
    return None, None


def _runs(terrain: Terrain, geometry: Geometry, body: Pose2D, target: float,
          steps: list[TurnStep]) -> bool:
    """Return whether the kinematic backend executes every step and ends in the next stance."""
    backend = KinematicBackend(WalkingModel(terrain, geometry, start=body))
    if not all(backend.execute_turn_step(step).executed for step in steps):
        return False
    following = WalkingModel(terrain, geometry, start=Pose2D(body.x, body.y, target))
    backend.set_model(following)
    return backend.model_state() == following.initial_state()


def pybullet_figures(geometry: Geometry) -> list[str]:
    """Return the lines of a quarter turn in PyBullet on flat ground."""
    terrain = generate('flat:length=3.0,width=3.0')
    model = WalkingModel(terrain, geometry, start=Pose2D(1.5, 1.5, 0.0))
    with PyBulletBackend(model) as backend:
        body = backend.body_pose
        steps = plan_turn(terrain, geometry, body, backend.feet, body.yaw + math.pi / 2)
        slips, landings, yaws, sim, wall = [], [], [], 0.0, 0.0
        for step in steps:
            before = np.array(backend.feet)
            outcome = backend.execute_turn_step(step)
            after = np.array(backend.feet)
            stance = [leg for leg in range(6) if leg not in step.lifted]
            slips.append(float(np.hypot(*(after - before)[stance, :2].T).max()))
            landings.append(max((outcome.foot_errors[leg] for leg in step.lifted), default=0.0))
            yaws.append(abs(math.remainder(outcome.body_rpy[2] - step.body_after.yaw, math.tau)))
            sim += outcome.sim_time
            wall += outcome.wall_time
        following = WalkingModel(terrain, geometry, start=Pose2D(body.x, body.y, body.yaw
                                                                 + math.pi / 2))
        backend.set_model(following)
        snapped = backend.model_state() == following.initial_state()
    return [f'  PyBullet quarter turn on flat ground: {len(steps)} steps, stance slip max '
            f'{max(slips) * 1000:.1f} mm, swing landing error max {max(landings) * 1000:.1f} mm, '
            f'heading error max {math.degrees(max(yaws)):.2f} deg',
            f'    {sim:.1f} s simulated in {wall:.1f} s wall; the final stance snaps to the next '
            f'segment\'s start: {"yes" if snapped else "no"}']


def _draw(path: str, terrain: Terrain, geometry: Geometry, body: Pose2D, target: float,
          steps: list[TurnStep]) -> None:
    """Draw one turn: forbidden cells, every step's footholds, the body before and after."""
    import matplotlib

    matplotlib.use('Agg')
    from matplotlib import pyplot

    span = 0.7
    figure, axes = pyplot.subplots(figsize=(6.4, 6.4))
    t = terrain
    extent = (t.origin.x, t.origin.x + t.cols * t.resolution,
              t.origin.y, t.origin.y + t.rows * t.resolution)
    axes.imshow(t.classes != 0, origin='lower', extent=extent, cmap='Reds', vmin=0, vmax=1.4,
                interpolation='nearest')
    colours = pyplot.cm.viridis(np.linspace(0, 1, len(steps) + 1))
    for leg in range(6):
        axes.plot(*steps[0].feet_before[leg][:2], 'o', color=colours[0], ms=6)
    for index, step in enumerate(steps, start=1):
        for leg in step.lifted:
            axes.plot(*step.feet_after[leg][:2], 'o', color=colours[index], ms=6)
            axes.annotate('', xy=step.feet_after[leg][:2], xytext=step.feet_before[leg][:2],
                          arrowprops={'arrowstyle': '->', 'color': colours[index], 'lw': 0.8})
    for pose, style in ((body, '--'), (Pose2D(body.x, body.y, target), '-')):
        half_l, half_w = geometry.body_length / 2, geometry.body_width / 2
        corners = np.array([(half_l, half_w), (-half_l, half_w), (-half_l, -half_w),
                            (half_l, -half_w), (half_l, half_w)])
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        xs = pose.x + c * corners[:, 0] - s * corners[:, 1]
        ys = pose.y + s * corners[:, 0] + c * corners[:, 1]
        axes.plot(xs, ys, style, color='k', lw=1.2)
        axes.arrow(pose.x, pose.y, 0.25 * c, 0.25 * s, width=0.005, color='k')
    axes.set_xlim(body.x - span, body.x + span)
    axes.set_ylim(body.y - span, body.y + span)
    axes.set_aspect('equal')
    axes.set_xlabel('x (m)')
    axes.set_ylabel('y (m)')
    axes.set_title(f'Turn in place among mines: {math.degrees(math.remainder(target - body.yaw, math.tau)):.0f} deg in {len(steps)} steps\n'  # noqa: E501 (a title)
                   'forbidden cells red; footholds coloured by step, dark = start')
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    pyplot.close(figure)


def main(argv: Sequence[str] | None = None) -> int:
    """Print the turning figures."""
    parser = argparse.ArgumentParser(prog='hexapod_turn_bench', description=__doc__.split('\n')[0])
    parser.add_argument('--seeds', type=int, default=20, help='minefield seeds (default 20)')
    # Seeds 100-119 tuned the search (feet-only steps in a row); 200 on are held out.
    parser.add_argument('--first-seed', type=int, default=200,
                        help='first held-out seed (default 200)')
    parser.add_argument('--poses', type=int, default=5, help='random poses per seed (default 5)')
    parser.add_argument('--no-pybullet', action='store_true', help='skip the PyBullet turn')
    parser.add_argument('--picture', default=None, help='write one minefield turn as a PNG')
    args = parser.parse_args(argv)
    if args.seeds < 1 or args.poses < 1:
        parser.error('--seeds and --poses: expected integers >= 1')
    geometry = Geometry()
    print('hexapod_turn_bench: turning in place', flush=True)
    for line in flat_figures(geometry):
        print(line, flush=True)
    seeds = list(range(args.first_seed, args.first_seed + args.seeds))
    for line in minefield_figures(geometry, seeds, args.poses, args.picture):
        print(line, flush=True)
    if not args.no_pybullet:
        for line in pybullet_figures(geometry):
            print(line, flush=True)
    if args.picture:
        print(f'  picture: {args.picture}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
