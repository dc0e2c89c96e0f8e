"""Terrain complexity: the formula on built cases and the ordering of the generators."""

from __future__ import annotations

import numpy as np
import pytest

from hexapod_terrain.complexity import complexity_profile, course_complexity
from hexapod_terrain.complexity import ROUGHNESS_WEIGHT, terrain_complexity
from hexapod_terrain.generators import generate
from hexapod_terrain.grid import CellClass, Pose2D, Terrain


def _flat(rows: int = 60, cols: int = 100) -> Terrain:
    return Terrain(resolution=0.02, origin=Pose2D(0, 0, 0),
                   classes=np.zeros((rows, cols), dtype=np.uint8),
                   elevation=np.zeros((rows, cols)))


def test_flat_ground_is_zero():
    terrain = generate('flat')
    assert terrain_complexity(terrain, terrain.start_pose()) == 0.0
    _, values = complexity_profile(terrain)
    assert np.all(values == 0.0)


def test_ground_without_footholds_is_one():
    terrain = _flat()
    terrain.classes[:] = CellClass.HOLE
    assert terrain_complexity(terrain, Pose2D(0.5, 0.6)) == 1.0
    assert terrain_complexity(_flat(), Pose2D(50.0, 0.6)) == 1.0  # wholly off the grid


def test_blocked_fraction_counts_the_grown_forbidden_cells():
    terrain = _flat()
    # Forbid every column from x = 1.0 m on: with the 2-cell clearance, columns from
    # x = 0.96 m are lost.  The region ahead of x = 0.6 covers 0.60..1.40 m (40 columns).
    terrain.classes[:, 50:] = CellClass.OBSTACLE
    value = terrain_complexity(terrain, Pose2D(0.61, 0.6), ahead=0.8)
    assert value == pytest.approx(22 / 40)


def test_roughness_is_the_spread_under_the_pad_over_the_limit():
    terrain = _flat()
    slope = 0.25  # m per m: the 3-cell pad spans 0.04 m, a spread of 0.01 m = 1/3 of 0.03
    terrain.elevation[:] = (slope * (np.arange(100) + 0.5) * 0.02)[None, :]
    value = terrain_complexity(terrain, Pose2D(0.61, 0.6), ahead=0.5)
    assert value == pytest.approx(ROUGHNESS_WEIGHT / 3, rel=1e-3)


def test_yaw_turns_the_region():
    terrain = _flat()
    terrain.classes[:30, :] = CellClass.HOLE  # everything below y = 0.6
    facing_up = terrain_complexity(terrain, Pose2D(1.0, 0.8, np.pi / 2), ahead=0.3)
    facing_down = terrain_complexity(terrain, Pose2D(1.0, 0.5, -np.pi / 2), ahead=0.3)
    assert facing_up < 0.2 and facing_down == 1.0


@pytest.fixture(scope='module')
def means() -> dict[str, float]:
    """Return the course complexity of each generator, averaged over three seeds."""
    return {name: float(np.mean([course_complexity(generate(name, seed=seed))
                                 for seed in (1, 2, 3)]))
            for name in ('flat', 'rough', 'minefield', 'holes', 'stones', 'mixed')}


def test_complexity_orders_flat_minefield_stones(means):
    assert means['flat'] == 0.0
    assert means['minefield'] > 0.015
    assert means['stones'] > 0.8
    assert means['flat'] < means['minefield'] < means['holes'] < means['stones']
    assert all(0.0 <= value <= 1.0 for value in means.values())


def test_mixed_course_profile_rises_from_basic_to_complex():
    terrain = generate('mixed')
    xs, values = complexity_profile(terrain, step=0.1)
    assert xs[0] == pytest.approx(terrain.start_pose().x)
    assert xs[-1] == pytest.approx(terrain.goal_line_x())
    basic = values[xs < 1.2]
    complex_part = values[xs > 2.8]
    assert np.all(basic == 0.0)
    assert complex_part.mean() > 0.1
    assert values.max() == complex_part.max()


def test_bad_parameters_are_value_errors():
    terrain = _flat()
    with pytest.raises(ValueError, match='ahead'):
        terrain_complexity(terrain, Pose2D(0, 0), ahead=-1)
    with pytest.raises(ValueError, match='step'):
        complexity_profile(terrain, step=0)
