"""The PyBullet world: heightfield aligned with the cells, mines as bodies, own clients."""

from __future__ import annotations

import numpy as np
import pytest

from hexapod_sim.physics.bullet import pybullet
from hexapod_sim.physics.world import ground_texture, SimWorld, WorldConfig
from hexapod_terrain.grid import CellClass, Mine, Pose2D, Terrain


def bumpy_terrain() -> Terrain:
    rng = np.random.default_rng(2)
    rows, cols = 30, 40
    elevation = rng.uniform(-0.03, 0.05, size=(rows, cols)).astype(np.float32)
    classes = np.zeros((rows, cols), np.uint8)
    classes[3, 3] = CellClass.MINE
    classes[20, 30] = CellClass.HOLE
    return Terrain(0.02, Pose2D(1.0, -0.5, 0.0), classes, elevation,
                   mines=(Mine(1.25, -0.29, 0.03),), name='bumpy')


def test_ground_height_at_every_cell_centre_is_the_elevation():
    terrain = bumpy_terrain()
    with SimWorld(terrain) as world:
        assert not world.gui
        rows, cols = np.mgrid[1:terrain.rows - 1:3, 1:terrain.cols - 1:3]
        for row, col in zip(rows.ravel(), cols.ravel()):
            if terrain.classes[row, col] != CellClass.SAFE:
                continue
            x, y = terrain.cell_center(int(row), int(col))
            expected = terrain.elevation[row, col]
            assert world.ground_height(x, y) == pytest.approx(expected, abs=1e-5)


def test_a_turned_grid_is_aligned_too():
    terrain = bumpy_terrain()
    terrain.origin = Pose2D(0.5, 0.2, 0.6)
    with SimWorld(terrain, texture=False) as world:
        for row, col in ((3, 4), (15, 20), (25, 33)):
            x, y = terrain.cell_center(row, col)
            expected = terrain.elevation[row, col]
            assert world.ground_height(x, y) == pytest.approx(expected, abs=1e-5)


def test_holes_and_obstacles_can_be_lowered_and_raised():
    terrain = bumpy_terrain()
    terrain.classes[5, 5] = CellClass.OBSTACLE
    config = WorldConfig(hole_depth=0.1, obstacle_height=0.08)
    with SimWorld(terrain, config=config) as world:
        hole = terrain.cell_center(20, 30)
        block = terrain.cell_center(5, 5)
        low, high = terrain.elevation[20, 30] - 0.1, terrain.elevation[5, 5] + 0.08
        assert world.ground_height(*hole) == pytest.approx(low, abs=1e-5)
        assert world.ground_height(*block) == pytest.approx(high, abs=1e-5)


def test_mines_are_bodies_and_worlds_are_independent():
    terrain = bumpy_terrain()
    first, second = SimWorld(terrain), SimWorld(terrain)
    try:
        assert first.client._client != second.client._client
        # One listed mine, and the MINE cell (3, 3) that it does not cover gets a block.
        assert len(first.mine_bodies) == 2
        assert all(first.is_mine(body) for body in first.mine_bodies)
        first.step(10)
        assert first.sim_time == pytest.approx(10 / 240) and second.sim_time == 0.0
    finally:
        first.close()
        second.close()
    assert first.closed
    first.close()  # idempotent


def test_ground_texture_paints_the_classes():
    terrain = bumpy_terrain()
    image = ground_texture(terrain, pixels_per_cell=2)
    assert image.shape == (terrain.rows * 2, terrain.cols * 2, 3)
    assert image.dtype == np.uint8
    red = (image[..., 0] > 150) & (image[..., 1] < 60)
    assert red.any()


def test_mines_filtered_from_the_ground_still_stop_a_falling_ball():
    terrain = bumpy_terrain()
    with SimWorld(terrain, texture=False) as world:
        c = world.client
        mine = terrain.mines[0]
        ball = c.createMultiBody(0.1, c.createCollisionShape(pybullet.GEOM_SPHERE, radius=0.01),
                                 basePosition=[mine.x, mine.y, 0.2])
        world.step(240)
        # Mine and ground are filtered apart (both static, overlapping): none between them.
        for body in world.mine_bodies:
            assert not c.getContactPoints(bodyA=body, bodyB=world.ground)
        touching = {point[2] for point in c.getContactPoints(bodyA=ball)}
        assert touching & set(world.mine_bodies)
