"""The sensed walk: footholds only on swept safe ground, never near a true mine."""

from __future__ import annotations

import math

from hypothesis import given, HealthCheck, settings, strategies as st
import numpy as np
import pytest

from hexapod_learner.config import LearnerConfig
from hexapod_learner.factory import make_policy
from hexapod_learner.sensed.planted import PlantedFootholds
from hexapod_learner.sensed.walk import (field_survey, run_sensed_walk, SensedWalk,
                                         SensedWalkConfig)
from hexapod_planner.footholds import FootholdMap
from hexapod_planner.geometry import Geometry
from hexapod_planner.model import WalkingModel
from hexapod_terrain.footholds import SAFETY_MARGIN
from hexapod_terrain.generators import generate
from hexapod_terrain.grid import CellClass


def walk(spec: str, **options):
    terrain = generate(spec)
    policy = make_policy('heuristic', LearnerConfig())
    return terrain, SensedWalk(terrain, policy, **options)


def test_sensed_walk_of_a_sparse_minefield_reaches_the_goal_safely():
    terrain, walker = walk('minefield:length=2.6,density=3,radius=0.03,seed=2')
    result = walker.run(300)
    assert result.reached_goal, result.end_reason
    assert result.unswept_landings == 0 and result.refused == 0
    assert result.truth['feet_within_margin'] == 0
    assert result.truth['landings'] == len(result.landings) > 6
    # A sweep at the start and after every step, turn and wait.
    assert result.sweeps >= 1 + result.steps + result.waits
    # Every body pose stays on the grid and ends past the goal line.
    assert result.path[-1][0] >= terrain.goal_line_x() - 1e-9


def test_sensed_walk_through_a_dense_minefield_decides_only_on_what_it_sensed():
    """A training field of 10 mines per m^2: the goal, safely, on models of the sensed map."""
    terrain = generate('minefield:length=2.0,width=1.0,density=10,radius=0.02,seed=5')
    truth_mines = set(terrain.mines)
    models = []

    class Recorded(WalkingModel):
        def __init__(self, sensed, *args, **kwargs):
            # The model is built on the map's terrain as it stands, nothing else.
            assert sensed is walker.map.terrain()
            models.append(sensed)
            super().__init__(sensed, *args, **kwargs)

    walker = SensedWalk(terrain, make_policy('heuristic', LearnerConfig()),
                        model_class=Recorded)
    result = walker.run(200)
    assert result.reached_goal, result.end_reason
    assert result.truth['feet_within_margin'] == 0 and result.unswept_landings == 0
    assert result.refused == 0 and result.truth['min_true_gap'] >= SAFETY_MARGIN
    # The mines lay in the walk's way: the sensors reported them and the walk kept off.
    assert result.truth['detections'] > len(truth_mines) > 5
    # Every model the policy decided on is the map's own terrain: its mines are reports
    # (with position noise, never a true mine's disc) and its unswept cells are UNKNOWN.
    assert len(models) >= result.steps
    for sensed in models:
        assert sensed.name.endswith('(sensed)') and not truth_mines & set(sensed.mines)
    final = walker.map.terrain()
    assert set(final.mines) == set(walker.map.detections)
    assert np.all(final.classes[~walker.map.swept()] == CellClass.UNKNOWN)


def _check_landings(walker: SensedWalk) -> list[tuple[float, float]]:
    """Check every landing against the map the walk decided on (swept, risk within bound)."""
    land = walker._land
    checked = []
    reach = walker.geometry.foot_radius + walker.geometry.safety_margin

    def landing(points, before):
        grid, sensed = walker.map.grid, walker.map
        risk, swept = sensed.mine_risk(), sensed.swept()
        row, col = np.mgrid[0:grid.rows, 0:grid.cols]
        x0, y0 = grid.cell_center(row - 0.5, col - 0.5)
        for leg, (x, y, _) in enumerate(points):
            if before is not None and math.hypot(x - before[leg][0], y - before[leg][1]) < 1e-9:
                continue
            # Cells whose square lies within pad + margin of the foot's centre.
            dx = np.maximum(np.maximum(x0 - x, x - (x0 + grid.resolution)), 0.0)
            dy = np.maximum(np.maximum(y0 - y, y - (y0 + grid.resolution)), 0.0)
            under = np.hypot(dx, dy) < reach - 1e-9
            assert np.all(swept[under]), (x, y)
            assert risk[under].max() <= sensed.risk.threshold, (x, y, risk[under].max())
            checked.append((x, y))
        land(points, before)
    walker._land = landing
    return checked


@settings(max_examples=2, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000), pd=st.sampled_from([0.9, 0.98]))
def test_no_foot_on_unswept_ground_nor_within_the_margin_of_a_true_mine(seed, pd):
    """Every foot lands on swept cells whose risk meets the bound, off every true mine."""
    from hexapod_terrain.sensing import DetectorConfig

    config = SensedWalkConfig(detector=DetectorConfig(detection_probability=pd), seed=seed)
    terrain, walker = walk(f'minefield:length=2.2,density=8,radius=0.02,seed={seed}',
                           config=config)
    checked = _check_landings(walker)
    result = walker.run(120)
    assert result.unswept_landings == 0 and result.refused == 0
    assert len(checked) == len(result.landings) > 6
    gaps = walker.gauge.gaps
    assert all(gap >= SAFETY_MARGIN - 1e-9 for gap in gaps), min(gaps)


def test_a_field_blocked_wall_to_wall_ends_with_no_safe_route():
    terrain = generate('flat:length=2.4,seed=1')
    terrain.classes[:, 70:74] = CellClass.MINE
    config = SensedWalkConfig(max_waits=2, max_stuck=4)
    result = run_sensed_walk(terrain, make_policy('heuristic', LearnerConfig()),
                             max_steps=200, config=config)
    assert not result.reached_goal
    assert result.end_reason.startswith('no safe route'), result.end_reason
    assert result.truth['feet_within_margin'] == 0 and result.unswept_landings == 0


def test_planted_feet_stay_representable_when_the_map_forbids_them():
    terrain = generate('flat:length=2.0,seed=1')
    geometry = Geometry()
    x, y = terrain.cell_center(30, 40)
    terrain.classes[30, 41] = CellClass.MINE
    plain = FootholdMap(terrain, geometry)
    planted = PlantedFootholds(terrain, geometry, heading=0.0, feet=[(x, y, 0.0)])
    assert not plain.is_foothold(x, y) and planted.is_foothold(x, y)
    # Other lateral offsets at the same sample are not: the track keeps the foot's point.
    assert not planted.is_foothold(x, y + 0.02)


def test_field_survey_reads_the_kind_of_field_not_its_mines():
    # A short field (12 mines to place, not 79): the survey reads the spec, not the map.
    survey = field_survey(generate('minefield:density=16,radius=0.02,seed=1,length=1.5'))
    assert survey == {'prior_density': 16.0, 'max_mine_radius': 0.02}
    assert field_survey(generate('flat:length=2.0')) == {}
    dense = generate('flat:length=2.0')
    dense.metadata = {'generator': 'dense_minefield',
                      'params': {'cover': 0.08, 'radius_min': 0.02, 'radius_max': 0.06}}
    survey = field_survey(dense)
    assert survey['max_mine_radius'] == 0.06 and 10 < survey['prior_density'] < 20


def test_evaluate_walks_the_sensed_map_and_refuses_bad_detector_arguments(capsys):
    from hexapod_learner.tools.evaluate import main

    assert main(['--map', 'sensed', '--policies', 'heuristic', '--seed', '2', '--terrain',
                 'minefield:length=2.6,density=3,radius=0.03', '--pd', '0.99']) == 0
    out = capsys.readouterr().out
    assert 'heuristic' in out and 'goal' in out
    with pytest.raises(SystemExit) as stop:
        main(['--map', 'sensed', '--pd', '1.5'])
    assert stop.value.code == 2
    assert 'probability' in capsys.readouterr().err


def test_truth_gauge_measures_pad_to_mine_gaps_by_hand():
    from hexapod_learner.sensed.metrics import TruthGauge
    from hexapod_terrain.grid import Mine

    terrain = generate('flat:length=2.0')
    gauge = TruthGauge(terrain, [Mine(1.0, 0.6, 0.03), Mine(1.5, 0.6, 0.05)], foot_radius=0.02)
    assert gauge.gap(1.1, 0.6) == pytest.approx(0.1 - 0.03 - 0.02)
    gauge.add_landing(1.0, 0.66)
    gauge.add_landing(1.3, 0.6)
    summary = gauge.summary()
    assert summary['feet_within_margin'] == 1
    assert summary['min_true_gap'] == pytest.approx(0.06 - 0.03 - 0.02)
