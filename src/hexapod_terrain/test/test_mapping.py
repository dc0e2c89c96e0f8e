"""The mapping core: log-odds against hand-computed values on tiny grids, the risk bound."""

from __future__ import annotations

import math

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from hexapod_terrain.grid import CellClass, Pose2D, Terrain
from hexapod_terrain.mapping import DetectorModel, MineMap, RiskBound, SensedMap
from hexapod_terrain.mapping.risk import neighbourhood, touched_cells


def grid(rows=3, cols=3, resolution=0.1) -> Terrain:
    return Terrain(resolution=resolution, origin=Pose2D(0.0, 0.0),
                   classes=np.zeros((rows, cols), dtype=np.uint8),
                   elevation=np.zeros((rows, cols), dtype=np.float32))


def logit(p):
    return math.log(p / (1 - p))


def test_a_sweep_without_report_multiplies_the_odds_by_the_miss_probability():
    model = DetectorModel(detection_probability=0.9, position_sigma=0.0, false_alarm_rate=0.5)
    mines = MineMap(grid(), model, prior=0.1)
    scanned = np.zeros((3, 3), dtype=bool)
    scanned[:, :2] = True
    mines.update(scanned, [])
    assert mines.log_odds[0, 0] == pytest.approx(logit(0.1) + math.log(0.1))
    assert mines.log_odds[0, 2] == pytest.approx(logit(0.1))
    assert list(mines.scans[0]) == [1, 1, 0]


def test_a_report_without_position_noise_raises_only_its_cell():
    model = DetectorModel(detection_probability=0.9, position_sigma=0.0, false_alarm_rate=0.5)
    mines = MineMap(grid(), model, prior=0.1)
    mines.update(np.ones((3, 3), dtype=bool), [(0.15, 0.15)])
    # LR = (1 - Pd) + Pd * (1 / A) / far = 0.1 + 0.9 * 100 / 0.5.
    assert mines.log_odds[1, 1] == pytest.approx(logit(0.1) + math.log(0.1 + 180.0))
    assert mines.log_odds[0, 0] == pytest.approx(logit(0.1) + math.log(0.1))


def phi(z):
    return 0.5 * (1 + math.erf(z / math.sqrt(2)))


#: Shares of a report at the middle of a 3 x 3 grid of 0.1 m cells, sigma 0.05 m: the
#: middle cell spans +-1 sigma, a neighbour 1..3 sigma.
INNER, OUTER = phi(1) - phi(-1), phi(3) - phi(1)
SHARES = {(1, 1): INNER * INNER, (0, 1): OUTER * INNER, (0, 0): OUTER * OUTER}


def test_position_noise_spreads_a_report_over_the_cells_its_error_covers():
    model = DetectorModel(detection_probability=0.9, position_sigma=0.05, false_alarm_rate=0.5)
    mines = MineMap(grid(), model, prior=0.1, shared=False)
    mines.update(np.ones((3, 3), dtype=bool), [(0.15, 0.15)])
    for (row, col), share in SHARES.items():
        ratio = 0.1 + 0.9 * share / 0.01 / 0.5
        assert mines.log_odds[row, col] == pytest.approx(logit(0.1) + math.log(ratio))


def test_a_report_is_shared_with_the_mines_of_the_other_cells():
    model = DetectorModel(detection_probability=0.9, position_sigma=0.05, false_alarm_rate=0.5)
    mines = MineMap(grid(), model, prior=0.1)
    mines.update(np.ones((3, 3), dtype=bool), [(0.15, 0.15)])
    # kappa_c = far + Pd * sum over the other cells of g_c' * p_c', g = share / A.
    every = SHARES[1, 1] + 4 * SHARES[0, 1] + 4 * SHARES[0, 0]
    for (row, col), share in SHARES.items():
        kappa = 0.5 + 0.9 * (every - share) / 0.01 * 0.1
        ratio = 0.1 + 0.9 * share / 0.01 / kappa
        assert mines.log_odds[row, col] == pytest.approx(logit(0.1) + math.log(ratio))


def test_repeated_reports_of_one_mine_concentrate_it_and_clear_the_cells_around():
    model = DetectorModel(detection_probability=0.98, position_sigma=0.01, false_alarm_rate=0.5)
    terrain = grid(rows=11, cols=11, resolution=0.02)
    shared = MineMap(terrain, model, prior=0.0064)
    alone = MineMap(terrain, model, prior=0.0064, shared=False)
    rng = np.random.default_rng(3)
    for _ in range(6):
        report = [tuple(0.11 + rng.normal(0.0, 0.01, 2))]
        for mines in (shared, alone):
            mines.update(np.ones((11, 11), dtype=bool), report)
    # About one mine in all, in the middle; two cells (4 sigma) away nearly nothing.
    assert shared.probability().sum() == pytest.approx(1.0, abs=0.05)
    assert shared.probability()[5, 5] > 0.3
    assert shared.probability()[5, 7] < 1e-4 < alone.probability()[5, 7]


def test_repeated_empty_sweeps_clear_ground_and_a_report_keeps_it():
    model = DetectorModel(detection_probability=0.98, position_sigma=0.0, false_alarm_rate=0.5)
    mines = MineMap(grid(), model, prior=0.0064)
    for _ in range(3):
        mines.update(np.ones((3, 3), dtype=bool), [])
    odds = 0.0064 / (1 - 0.0064) * 0.02 ** 3
    assert mines.probability()[0, 0] == pytest.approx(odds / (1 + odds))


def test_touched_cells_and_neighbourhood_by_hand():
    # A tiny disc at a cell corner touches four cells.
    assert touched_cells(0.02, 1e-6) == 4
    # Disc of radius one cell: at a corner it touches a 4 x 4 block minus its corners (12),
    # and never more.
    assert touched_cells(1.0, 1.0) == 12
    # Cells within one cell of a cell: 3 x 3, plus two more either side of each edge.
    assert int(neighbourhood(0.02, 0.02).sum()) == 21
    assert int(neighbourhood(0.02, 0.0).sum()) == 9


def test_threshold_and_scans_needed_by_hand():
    bound = RiskBound(0.02, 1e-4, foot_radius=0.02, safety_margin=0.02, max_mine_radius=0.02)
    assert bound.threshold == pytest.approx(1e-4 / touched_cells(0.02, 0.04))
    target = bound.threshold / 21
    needed = bound.scans_needed(0.0064, 0.98)
    odds = 0.0064 / (1 - 0.0064)
    assert odds * 0.02 ** needed / (1 + odds * 0.02 ** needed) <= target
    assert odds * 0.02 ** (needed - 1) / (1 + odds * 0.02 ** (needed - 1)) > target
    assert bound.scans_needed(0.0064, 0.0) is None
    assert bound.explain(0.0064, 0.98, needed) == ''
    assert 'needs' in bound.explain(0.0064, 0.98, needed - 1)
    assert bound.scans_needed(0.0064, 0.9) > needed


def flat_map(rows=40, cols=40) -> SensedMap:
    return SensedMap(grid(rows, cols, 0.02))


def sweep_all(sensed: SensedMap, times: int, reports=()) -> None:
    everything = np.ones(sensed.grid.classes.shape, dtype=bool)
    row, col = np.nonzero(everything)
    x, y = sensed.grid.cell_center(row + 0.0, col + 0.0)
    for _ in range(times):
        sensed.add_sweep(everything, reports)
        sensed.add_depth(x, y, np.zeros(x.shape))


def test_unswept_ground_is_unknown_and_enough_sweeps_make_it_safe():
    sensed = flat_map()
    assert np.all(sensed.terrain().classes == CellClass.UNKNOWN)
    needed = sensed.risk.scans_needed(sensed.prior, 0.98)
    sweep_all(sensed, needed - 1)
    assert sensed.terrain().classes[20, 20] == CellClass.MINE
    sweep_all(sensed, 1)
    assert sensed.terrain().classes[20, 20] == CellClass.SAFE


def test_a_report_forbids_the_ground_around_it_and_stays_a_mine_disc():
    sensed = flat_map()
    sweep_all(sensed, 3, reports=[(0.41, 0.41, 0.03)])
    classes = sensed.terrain().classes
    assert classes[20, 20] == CellClass.MINE and classes[5, 5] == CellClass.SAFE
    sweep_all(sensed, 6)
    # Later sweeps lower the probability, but the report stays as a disc the model avoids.
    assert [(m.x, m.y, m.radius) for m in sensed.terrain().mines] == [(0.41, 0.41, 0.03)]
    assert sensed.optimistic().classes[5, 5] == CellClass.SAFE


def test_holes_come_from_the_elevation():
    sensed = flat_map()
    everything = np.ones(sensed.grid.classes.shape, dtype=bool)
    row, col = np.nonzero(everything)
    x, y = sensed.grid.cell_center(row + 0.0, col + 0.0)
    z = np.where((row >= 18) & (row < 22) & (col >= 18) & (col < 22), -0.1, 0.0)
    for _ in range(3):
        sensed.add_sweep(everything, [])
    sensed.add_depth(x, y, z)
    assert sensed.terrain().classes[20, 20] == CellClass.HOLE


def test_bad_reports_are_refused():
    sensed = flat_map()
    with pytest.raises(ValueError):
        sensed.add_sweep(np.ones((40, 40), dtype=bool), [(float('nan'), 0.1, 0.02)])
    with pytest.raises(ValueError):
        sensed.add_sweep(np.ones((3, 3), dtype=bool), [])


def test_radius_bound_by_hand():
    from hexapod_terrain.mapping.radius import fused_bound, normal_quantile, RadiusModel

    assert 0.5 * math.erfc(normal_quantile(1e-3) / math.sqrt(2)) == pytest.approx(1e-3)
    # One estimate: itself plus k sigma; two: the larger alone or their mean + k sigma/sqrt 2.
    assert fused_bound(np.array([0.03]), 2.0, 0.005) == pytest.approx(0.04)
    assert fused_bound(np.array([0.02, 0.03]), 2.0, 0.005) == pytest.approx(
        max(0.04, 0.025 + 2 * 0.005 / math.sqrt(2)))
    model = RadiusModel(radius_sigma=0.005, position_sigma=0.01, tail=3e-7)
    assert 0.5 * math.erfc(model.k / math.sqrt(2)) == pytest.approx(1e-7)
    assert math.exp(-model.gate ** 2 / (2 * 0.01 ** 2)) == pytest.approx(1e-7)
    # At least `least` of the largest: a lone large estimate no longer decides alone.
    assert fused_bound(np.array([0.05, 0.02, 0.02]), 2.0, 0.005, least=2) == pytest.approx(
        max(0.035 + 2 * 0.005 / math.sqrt(2), 0.03 + 2 * 0.005 / math.sqrt(3)))
    assert fused_bound(np.array([0.05]), 2.0, 0.005, least=2) == pytest.approx(0.06)


def test_least_reports_by_hand():
    from hexapod_terrain.mapping.radius import least_reports

    # 7 sweeps, one counted off: Binomial(6, 0.9) < m.
    def below(m):
        return sum(math.comb(6, j) * 0.9 ** j * 0.1 ** (6 - j) for j in range(m))
    m0 = least_reports(7, 0.9, 1e-3)
    assert below(m0) <= 1e-3 < below(m0 + 1)
    assert least_reports(1, 0.98, 1e-7) == least_reports(2, 0.98, 1e-7) == 1


@settings(max_examples=200, deadline=None, derandomize=True)
@given(radius=st.floats(0.005, 0.06), radius_sigma=st.floats(0.0, 0.02),
       noise=st.lists(st.floats(-4.0, 4.0), min_size=1, max_size=8),
       others=st.lists(st.floats(0.005, 0.08), max_size=6), k=st.floats(0.5, 6.0))
def test_fused_bound_covers_the_mine_whenever_its_own_noise_is_within_k(
        radius, radius_sigma, noise, others, k):
    """Whatever other reports share the gate, the bound fails only on the mine's own tail."""
    from hexapod_terrain.mapping.radius import fused_bound

    own = [max(0.005, radius + radius_sigma * n) for n in noise]
    bound = fused_bound(np.array(own + others), k, radius_sigma)
    if sum(noise) / len(noise) >= -k / math.sqrt(len(noise)):
        assert bound >= radius - 1e-12


def test_a_small_reported_mine_forbids_less_ground_than_the_largest_radius():
    """The split risk is at most the largest radius' (times 1 + tail) and shrinks near a small mine."""  # noqa: E501
    sensed = flat_map()
    sweep_all(sensed, 6, reports=[(0.41, 0.41, 0.02)])
    split = sensed.mine_risk()
    old = sensed.risk.cell_risk(sensed.probability())
    assert np.all(split <= old * (1 + sensed.config.radius_tail) * (1 + 1e-9) + 1e-15)
    forbidden = split > sensed.risk.threshold
    assert forbidden[20, 20] and forbidden.sum() < (old > sensed.risk.threshold).sum()
    # A report of the largest radius forbids as much as before.
    large = flat_map()
    sweep_all(large, 6, reports=[(0.41, 0.41, 0.06)])
    assert np.array_equal(large.mine_risk() > large.risk.threshold,
                          large.risk.cell_risk(large.probability()) > large.risk.threshold)
