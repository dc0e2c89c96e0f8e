"""Mask morphology and the foothold rule shared with the walking model."""

from __future__ import annotations

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from hexapod_terrain.clearance import Clearance
from hexapod_terrain.footholds import foothold_mask, foothold_points, grid_mask, pad_cells
from hexapod_terrain.footholds import SAFETY_MARGIN, track_reports
from hexapod_terrain.generators import generate
from hexapod_terrain.grid import CellClass, Mine, Pose2D, Terrain
from hexapod_terrain.masks import dilate, window_max, window_min


def _brute_dilate(mask: np.ndarray, cells: int) -> np.ndarray:
    rows, cols = mask.shape
    out = np.zeros_like(mask)
    for r, c in zip(*np.nonzero(mask)):
        out[max(r - cells, 0):r + cells + 1, max(c - cells, 0):c + cells + 1] = True
    return out


@settings(max_examples=80, deadline=None)
@given(shape=st.tuples(st.integers(1, 9), st.integers(1, 9)), cells=st.integers(0, 4),
       data=st.data())
def test_dilate_matches_a_square_structuring_element(shape, cells, data):
    bits = data.draw(st.lists(st.booleans(), min_size=shape[0] * shape[1],
                              max_size=shape[0] * shape[1]))
    mask = np.array(bits, dtype=bool).reshape(shape)
    np.testing.assert_array_equal(dilate(mask, cells), _brute_dilate(mask, cells))
    # The same windows over heights: the largest and smallest of each cell's square window.
    heights = np.where(mask, np.arange(mask.size).reshape(shape) % 7, -3.0)
    rows, cols = shape
    window = [[heights[max(r - cells, 0):r + cells + 1, max(c - cells, 0):c + cells + 1]
               for c in range(cols)] for r in range(rows)]
    np.testing.assert_array_equal(window_max(heights, cells),
                                  [[w.max() for w in line] for line in window])
    np.testing.assert_array_equal(window_min(heights, cells),
                                  [[w.min() for w in line] for line in window])


def _flat(rows: int = 20, cols: int = 30) -> Terrain:
    return Terrain(resolution=0.02, origin=Pose2D(0, 0, 0),
                   classes=np.zeros((rows, cols), dtype=np.uint8),
                   elevation=np.zeros((rows, cols)))


def test_foothold_rule_keeps_pad_and_margin_clear_of_forbidden_cells():
    terrain = _flat()
    terrain.classes[10, 15] = CellClass.MINE
    ok = foothold_mask(terrain)
    clearance = pad_cells(0.02) + 1
    assert clearance == 2
    assert not ok[8:13, 13:18].any()
    assert ok[10, 12] and ok[7, 15]
    assert not ok[:2].any() and not ok[:, -2:].any()  # the border is unknown ground
    assert foothold_mask(terrain, border=False)[0, 0]


def test_foothold_rule_rejects_rough_ground():
    terrain = _flat()
    terrain.elevation[10, 15] = 0.05
    ok = foothold_mask(terrain)
    assert not ok[9:12, 14:17].any() and ok[10, 12]


def test_track_reports_find_a_blocked_track():
    terrain = generate('flat:length=3')
    assert max(r.longest_gap for r in track_reports(terrain)) <= 0.12 + 1e-9
    start = terrain.start_pose()
    row = terrain.cell_of(start.x, start.y - 0.30)[0]
    col = terrain.cell_of(1.5, start.y)[1]
    terrain.classes[row - 5:row + 6, col:col + 10] = CellClass.HOLE
    right, left = track_reports(terrain)
    assert right.offset == -0.30 and right.longest_gap > 0.2
    assert 1.5 - start.x - 0.1 < right.gap_start < 1.5 - start.x
    assert left.longest_gap <= 0.12 + 1e-9


@pytest.mark.parametrize('spec', ['minefield:seed=2', 'holes:seed=5', 'stones:seed=1', 'mixed'])
def test_foothold_rule_matches_the_walking_model(spec):
    # The rule is restated here because the planner depends on this package; keep them equal.
    footholds = pytest.importorskip('hexapod_planner.footholds')
    geometry = pytest.importorskip('hexapod_planner.geometry')
    terrain = generate(spec)
    model = footholds.FootholdMap(terrain, geometry.Geometry())
    np.testing.assert_array_equal(foothold_mask(terrain), model.ok)


@pytest.mark.parametrize('spec', ['minefield:seed=2,resolution=0.01', 'mixed'])
def test_foothold_points_match_the_walking_model_anywhere(spec):
    # The rule at arbitrary points (any heading): the metric test at the point itself.
    footholds = pytest.importorskip('hexapod_planner.footholds')
    geometry = pytest.importorskip('hexapod_planner.geometry')
    terrain = generate(spec)
    model = footholds.FootholdMap(terrain, geometry.Geometry())
    rng = np.random.default_rng(5)
    width, height = terrain.size_m
    x, y = rng.uniform(0, width, 20000), rng.uniform(0, height, 20000)
    metric = Clearance(terrain, foot_radius=0.02, safety_margin=SAFETY_MARGIN)
    mine = foothold_points(terrain, x, y, grid=grid_mask(terrain), clearance=metric)
    np.testing.assert_array_equal(mine, model.points_ok(x, y))
    assert 0.1 < mine.mean() < 0.99


def test_the_metric_rule_keeps_a_mine_disc_clear_at_fine_resolution():
    # At 0.01 m one cell of grid margin is 0.01 m; the metric rule keeps the whole 0.02 m.
    terrain = Terrain(resolution=0.01, origin=Pose2D(0, 0, 0),
                      classes=np.zeros((60, 60), dtype=np.uint8), elevation=np.zeros((60, 60)),
                      mines=(Mine(0.3037, 0.3012, 0.02),))
    terrain.mark_mines()
    ok = foothold_mask(terrain)
    grid_only = grid_mask(terrain)
    centres = (np.arange(60) + 0.5) * 0.01
    distance = np.hypot(centres[None, :] - 0.3037, centres[:, None] - 0.3012)
    # Pad edge to disc edge: the distance less both radii.
    assert np.all(distance[ok] - 0.04 >= SAFETY_MARGIN - 1e-9)
    assert np.any(distance[grid_only] - 0.04 < SAFETY_MARGIN - 1e-3)
