"""The simulated detector and depth sensor."""

from __future__ import annotations

import numpy as np
import pytest

from hexapod_terrain.grid import CellClass, Mine, Pose2D, Terrain
from hexapod_terrain.sensing import (DepthConfig, DepthSensor, DetectorConfig, Footprint,
                                     MineDetector, truth_mines)


def field(mines=(), rows=50, cols=100, resolution=0.02) -> Terrain:
    terrain = Terrain(resolution=resolution, origin=Pose2D(0.0, 0.0),
                      classes=np.zeros((rows, cols), dtype=np.uint8),
                      elevation=np.zeros((rows, cols), dtype=np.float32), mines=tuple(mines))
    terrain.mark_mines()
    return terrain


def test_footprint_cells_are_the_centres_inside_the_rectangle():
    terrain = field()
    mask = Footprint(near=0.2, far=0.4, half_width=0.1).cells(terrain, Pose2D(0.5, 0.5))
    # x from 0.7 to 0.9 (centres 0.71..0.89: 10 columns), y from 0.4 to 0.6 (10 rows).
    assert mask.sum() == 100
    rows, cols = np.nonzero(mask)
    assert cols.min() == 35 and cols.max() == 44 and rows.min() == 20 and rows.max() == 29


def test_footprint_turns_with_the_body():
    footprint = Footprint(near=0.2, far=0.4, half_width=0.1)
    x, y = footprint.polygon(Pose2D(0.5, 0.5, np.pi / 2))[0]
    assert (x, y) == pytest.approx((0.6, 0.7))


def test_perfect_detector_reports_exactly_the_mines_inside():
    terrain = field([Mine(0.9, 0.5, 0.03), Mine(1.6, 0.5, 0.03)])
    config = DetectorConfig(detection_probability=1.0, position_sigma=0.0,
                            false_alarm_rate=0.0, radius_sigma=0.0)
    scan = MineDetector(terrain, config).scan(Pose2D(0.3, 0.5))
    assert [(d.x, d.y, d.radius, d.false_alarm) for d in scan.detections] == [
        (0.9, 0.5, 0.03, False)]
    assert scan.scanned.sum() == Footprint(0.35, 0.9, 0.5).cells(terrain, Pose2D(0.3, 0.5)).sum()


def test_blind_detector_reports_nothing_and_false_alarms_follow_the_rate():
    terrain = field([Mine(0.9, 0.5, 0.03)])
    blind = MineDetector(terrain, DetectorConfig(detection_probability=0.0,
                                                 false_alarm_rate=0.0))
    assert blind.scan(Pose2D(0.3, 0.5)).detections == []
    noisy = MineDetector(terrain, DetectorConfig(detection_probability=0.0,
                                                 false_alarm_rate=4.0), seed=3)
    counts = [len(noisy.scan(Pose2D(0.3, 0.5)).detections) for _ in range(400)]
    expected = 4.0 * DetectorConfig().footprint.area
    assert np.mean(counts) == pytest.approx(expected, rel=0.1)
    assert all(d.false_alarm for d in noisy.scan(Pose2D(0.3, 0.5)).detections)


def test_detection_rate_and_noise_follow_pd_and_sigma():
    terrain = field([Mine(0.9, 0.5, 0.03)])
    config = DetectorConfig(detection_probability=0.7, position_sigma=0.01,
                            false_alarm_rate=0.0)
    detector = MineDetector(terrain, config, seed=5)
    reports = [d for _ in range(2000) for d in detector.scan(Pose2D(0.3, 0.5)).detections]
    assert len(reports) / 2000 == pytest.approx(0.7, abs=0.03)
    assert np.std([d.x for d in reports]) == pytest.approx(0.01, rel=0.1)


def test_small_mines_use_their_own_detection_probability():
    config = DetectorConfig(small_radius=0.025, small_detection_probability=0.5)
    assert config.pd_of(0.02) == 0.5 and config.pd_of(0.03) == 0.98


def test_same_seed_same_sweeps():
    terrain = field([Mine(0.9, 0.5, 0.03)])
    a, b = MineDetector(terrain, seed=9), MineDetector(terrain, seed=9)
    assert a.scan(Pose2D(0.3, 0.5)).detections == b.scan(Pose2D(0.3, 0.5)).detections


@pytest.mark.parametrize('bad', [{'detection_probability': 1.5}, {'position_sigma': -1},
                                 {'false_alarm_rate': float('nan')},
                                 {'false_alarm_radius': (0.0, 0.1)}])
def test_bad_detector_parameters_are_refused(bad):
    with pytest.raises(ValueError):
        DetectorConfig(**bad)


def test_truth_mines_include_the_cells_of_a_solid_patch():
    terrain = field([Mine(0.9, 0.5, 0.03)])
    terrain.classes[10:12, 80:82] = CellClass.MINE
    mines = truth_mines(terrain)
    assert len(mines) == 5 and mines[0] == Mine(0.9, 0.5, 0.03)


def test_depth_sensor_without_noise_reads_the_true_elevation():
    terrain = field()
    terrain.elevation[:, 50:] = 0.05
    samples = DepthSensor(terrain, DepthConfig(noise_sigma=0.0)).scan(Pose2D(0.5, 0.5))
    assert samples.x.size == DepthConfig().footprint.cells(terrain, Pose2D(0.5, 0.5)).sum()
    assert np.allclose(samples.z, np.where(samples.x > 1.0, 0.05, 0.0))
