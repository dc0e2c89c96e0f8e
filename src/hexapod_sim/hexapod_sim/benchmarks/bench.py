"""Console script ``hexapod_sim_bench``: speed of both backends and model-versus-physics error.

Prints, per terrain (flat, rough and minefield by default):

* PyBullet step execution in ``DIRECT`` mode: simulated seconds per wall second, counting
  only :meth:`~hexapod_sim.execution.backends.PyBulletBackend.execute` (target: at least 5);
* kinematic-backend steps per second, of ``execute`` alone and of the closed loop with the
  greedy choice and deadlock detection (target: at least 1,000);
* the error of the measured body advance against the model's prediction per executed
  PyBullet step, mean absolute and worst, and how many steps were refused or touched a
  forbidden cell.

Figures only: nothing is asserted, and the exit status is 0 unless the arguments are bad.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
import math
import sys
import time
from typing import Sequence

import numpy as np

from hexapod_planner.geometry import load_geometry
from hexapod_planner.model import WalkingModel
from hexapod_terrain.generators import generate
from ..execution.backends import KinematicBackend, PyBulletBackend
from ..execution.walk import run_walk

DEFAULT_TERRAINS = ('flat', 'rough', 'minefield')


@dataclass(frozen=True)
class PhysicsFigures:
    """PyBullet figures of one terrain."""

    steps: int
    refused: int
    forbidden: int
    sim_seconds: float
    wall_seconds: float
    mean_abs_error: float
    worst_error: float
    stopped: str

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall second."""
        return self.sim_seconds / self.wall_seconds if self.wall_seconds > 0 else math.nan


@dataclass(frozen=True)
class KinematicFigures:
    """Kinematic-backend figures of one terrain."""

    steps: int
    execute_per_second: float
    loop_per_second: float


def bench_physics(model: WalkingModel, *, steps: int,
                  step_duration: float = 1.0) -> PhysicsFigures:
    """Walk up to ``steps`` PyBullet steps greedily and time ``execute``."""
    with PyBulletBackend(model, step_duration=step_duration) as backend:
        log = run_walk(backend, steps=steps, reset=False)
    executed = [o for o in log.outcomes if o.executed]
    errors = np.array([o.advance_error for o in executed]) if executed else np.array([math.nan])
    return PhysicsFigures(
        steps=len(executed), refused=sum(not o.executed for o in log.outcomes),
        forbidden=sum(o.forbidden_contact for o in executed),
        sim_seconds=sum(o.sim_time for o in executed),
        wall_seconds=sum(o.wall_time for o in executed),
        mean_abs_error=float(np.mean(np.abs(errors))),
        worst_error=float(errors[np.argmax(np.abs(errors))]), stopped=log.stopped)


def bench_kinematic(model: WalkingModel, *, steps: int) -> KinematicFigures:
    """Walk kinematic runs to the goal (again and again) until ``steps`` steps, timing them."""
    backend = KinematicBackend(model)
    run_walk(backend, steps=50)  # warm the model's transition cache
    done, execute_seconds = 0, 0.0
    started = time.perf_counter()
    while done < steps:
        log = run_walk(backend, steps=steps - done)
        if not log.outcomes:
            break
        done += len(log.outcomes)
        execute_seconds += sum(o.wall_time for o in log.outcomes)
    loop_seconds = time.perf_counter() - started
    return KinematicFigures(steps=done,
                            execute_per_second=done / execute_seconds if execute_seconds else 0.0,
                            loop_per_second=done / loop_seconds if loop_seconds else 0.0)


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser of ``hexapod_sim_bench``."""
    parser = argparse.ArgumentParser(prog='hexapod_sim_bench', description=__doc__.split('\n')[0])
    parser.add_argument('--terrains', nargs='+', default=list(DEFAULT_TERRAINS),
                        help='generator specs (default: flat rough minefield)')
    parser.add_argument('--seed', type=int, default=None, help='terrain seed')
    parser.add_argument('--geometry', default='', help='geometry YAML (default: built-in)')
    parser.add_argument('--physics-steps', type=int, default=20,
                        help='PyBullet steps per terrain (default 20)')
    parser.add_argument('--kinematic-steps', type=int, default=3000,
                        help='kinematic steps per terrain (default 3000)')
    parser.add_argument('--step-duration', type=float, default=1.0,
                        help='simulated seconds per PyBullet step (default 1.0)')
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Print the benchmark figures."""
    args = build_parser().parse_args(argv)
    geometry = load_geometry(args.geometry or None)
    print('hexapod_sim_bench: PyBullet in DIRECT mode, one process; targets: >= 5x real time, '
          '>= 1000 kinematic steps/s')
    print(f'{"terrain":<22} {"pb steps":>8} {"sim/wall":>9} {"kin exec/s":>11} '
          f'{"kin loop/s":>11} {"adv err mean":>13} {"adv err worst":>14} {"refused":>8} '
          f'{"forbidden":>9}')
    for spec in args.terrains:
        terrain = generate(spec, seed=args.seed)
        model = WalkingModel(terrain, geometry)
        physics = bench_physics(model, steps=args.physics_steps, step_duration=args.step_duration)
        kinematic = bench_kinematic(model, steps=args.kinematic_steps)
        print(f'{terrain.name:<22} {physics.steps:>8d} {physics.real_time_factor:>8.1f}x '
              f'{kinematic.execute_per_second:>11.0f} {kinematic.loop_per_second:>11.0f} '
              f'{physics.mean_abs_error * 1000:>10.1f} mm {physics.worst_error * 1000:>+11.1f} mm '
              f'{physics.refused:>8d} {physics.forbidden:>9d}')
        sys.stdout.flush()
    print('adv err: measured minus predicted body advance per executed PyBullet step; '
          'sim/wall counts execute() only')
    return 0


if __name__ == '__main__':
    sys.exit(main())
