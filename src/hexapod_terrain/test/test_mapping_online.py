"""The mapping node's core: sweeps fused by stamp into a map whose hazards never clear."""

from __future__ import annotations

import numpy as np
import pytest

from hexapod_terrain.generators import generate
from hexapod_terrain.grid import CellClass, Pose2D, Terrain
from hexapod_terrain.map_guard import MapGuard
from hexapod_terrain.mapping.online import disc_cells, OnlineMap, polygon_cells, START_AREA

RES = 0.02


def _survey() -> Terrain:
    classes = np.zeros((50, 100), np.uint8)  # 2 m x 1 m; the truth's classes are never read
    classes[20:30, 60:70] = CellClass.MINE
    return Terrain(RES, Pose2D(0.0, 0.0, 0.0), classes, np.zeros(classes.shape, np.float32),
                   start=Pose2D(0.3, 0.5, 0.0), goal_x=1.8, name='field')


STRIP = [(0.0, 0.0), (1.6, 0.0), (1.6, 1.0), (0.0, 1.0)]


def _depth() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    x, y = np.meshgrid(np.arange(0.01, 1.6, RES), np.arange(0.01, 1.0, RES))
    return x.ravel(), y.ravel(), np.zeros(x.size)


def _sweep(online: OnlineMap, stamp: int, reports=(), feet=None, footprint=STRIP) -> bool:
    if feet is not None:
        online.add_feet(stamp, feet)
    online.add('detections', stamp, [(x, y, 0.0, r, 0.9) for x, y, r in reports])
    online.add('depth', stamp, _depth())
    return online.add('footprint', stamp, footprint)


def test_polygon_and_disc_cells_by_hand():
    grid = Terrain(0.1, Pose2D(0.0, 0.0, 0.0), np.zeros((4, 5), np.uint8),
                   np.zeros((4, 5), np.float32))
    mask = polygon_cells(grid, [(0.0, 0.0), (0.2, 0.0), (0.2, 0.3), (0.0, 0.3)])
    assert mask.sum() == 6 and mask[:3, :2].all()
    # Clockwise corners give the same cells.
    assert np.array_equal(mask, polygon_cells(grid, [(0.0, 0.3), (0.2, 0.3), (0.2, 0.0),
                                                     (0.0, 0.0)]))
    from hexapod_terrain.grid import Mine
    cells = disc_cells(grid, [Mine(0.25, 0.15, 0.01)])
    assert cells.sum() == 1 and cells[1, 2]
    assert disc_cells(grid, [Mine(0.2, 0.2, 0.01)]).sum() == 4  # on a corner: four squares


def test_unswept_ground_is_unknown_and_swept_ground_becomes_safe_after_enough_sweeps():
    online = OnlineMap()
    online.start_epoch(_survey(), 100)
    assert _sweep(online, 200)
    first = online.terrain()
    assert first.classes[25, 65] != CellClass.MINE  # the truth's mine cells are not read
    assert first.classes[:, 85:].min() == CellClass.UNKNOWN  # beyond the depth samples
    far = (25, 70)  # x = 1.41 m: outside the start area, swept once
    assert first.classes[far] == CellClass.UNKNOWN
    feet = [(0.3, 0.35), (0.3, 0.65)]
    for stamp in (300, 400, 500):
        assert _sweep(online, stamp, feet=feet)
    assert online.terrain().classes[far] == CellClass.SAFE
    assert online.probability_percent()[far] == 0
    assert online.probability_percent()[:, 85:].max() == -1


def test_a_report_is_a_hazard_for_the_rest_of_the_epoch_and_forged_freeing_is_refused():
    online, guard = OnlineMap(), MapGuard(sensed=True)
    online.start_epoch(_survey(), 100)
    _sweep(online, 200, reports=[(1.2, 0.5, 0.03)])
    terrain = online.terrain()
    assert guard.admit(terrain, 100).new_walk
    cell = terrain.cell_of(1.2, 0.5)
    assert terrain.classes[cell] == CellClass.MINE and len(terrain.mines) == 1
    # The report's probability sits on the cells around it (shared four ways here: it lies
    # on a cell corner), most of a mine in all.
    row, col = cell
    assert online.probability_percent()[row - 2:row + 3, col - 2:col + 3].sum() > 50
    feet = [(0.3, 0.35), (0.3, 0.65)]
    for stamp in range(300, 1200, 100):  # later sweeps never report it again
        _sweep(online, stamp, feet=feet)
        verdict = guard.admit(online.terrain(), 100)
        assert not verdict.refused
    later = online.terrain()
    # The log-odds forgot the report, the map did not.
    assert online.probability_percent()[row - 2:row + 3, col - 2:col + 3].max() < 1
    assert later.classes[cell] == CellClass.MINE and len(later.mines) == 1
    forged = Terrain(**{**later.__dict__, 'classes': np.zeros_like(later.classes)})
    verdict = guard.admit(forged, 100)
    assert 'known hazard' in verdict.refused and guard.terrain.classes[cell] == CellClass.MINE


def test_a_report_near_a_planted_foot_waits_until_the_foot_lifts():
    online = OnlineMap()
    online.start_epoch(_survey(), 100)
    _sweep(online, 200)
    for stamp in (300, 400, 500):
        _sweep(online, stamp, feet=[(1.0, 0.5)])
    assert online.terrain().classes[online.map.grid.cell_of(1.0, 0.5)] == CellClass.SAFE
    _sweep(online, 600, reports=[(1.03, 0.5, 0.01)], feet=[(1.0, 0.5)])
    standing = online.terrain()
    assert standing.mines == () and standing.classes[standing.cell_of(1.0, 0.5)] == 0
    _sweep(online, 700, feet=[(1.2, 0.5)])
    lifted = online.terrain()
    assert len(lifted.mines) == 1 and lifted.classes[lifted.cell_of(1.03, 0.5)] == 1


def test_parts_come_in_any_order_stale_ones_are_dropped_and_a_sweep_waits_for_its_feet():
    online = OnlineMap()
    assert not online.add('depth', 50, _depth())  # no epoch yet
    online.start_epoch(_survey(), 100)
    assert not online.add('footprint', 200, STRIP)
    assert not online.add('depth', 200, _depth())
    assert online.add('detections', 200, [])
    assert not _sweep(online, 150)  # older than the sweep fused
    # The previous walk's last stance, announced after this epoch began: not this walk's.
    assert not online.add_feet(190, [(0.9, 0.5)]) and online.feet() == []
    assert _sweep(online, 250)  # the robot does not stand yet: start sweeps have no feet
    assert not online.add_feet(260, [(0.3, 0.35)])  # the first stance
    assert not _sweep(online, 300)  # no feet of stance 300 yet
    assert online.add_feet(300, [(0.3, 0.35)]) and online.stamp_ns == 300


@pytest.mark.parametrize('spec, seed', [('minefield:density=16,radius=0.02', 7407),
                                        ('minefield:density=16,radius=0.02', 3),
                                        ('dense_minefield', 1), ('clusters', 2), ('mixed', 4),
                                        ('mine_band', 5), ('holes', 6)])
def test_the_cleared_start_area_is_ground_every_generator_keeps_clear(spec, seed):
    # Issue 18: the start area was 0.5 m either way, wider than the generators' clean
    # rectangle; on minefield seed 7407 a mine 0.46 m ahead of the start lay in "cleared"
    # cells that no report could raise, and a sensed walk put a foot 0.010 m from it.
    terrain = generate(spec, seed=seed)
    cleared = START_AREA.cells(terrain, terrain.start_pose())
    assert cleared.sum() > 100
    assert (terrain.classes[cleared] == CellClass.SAFE).all()
    near = [m for m in terrain.mines if m.x < terrain.start_pose().x + 1.0]
    assert not (disc_cells(terrain, near) & cleared).any(), near
