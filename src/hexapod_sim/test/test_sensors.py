"""The robot's own sensors in the sim: what they report at each stance, and when."""

from __future__ import annotations

import math

import numpy as np

from hexapod_sim.execution.sensors import SensorReport, Sensors
from hexapod_sim.execution.step_loop import StanceReport
from hexapod_terrain.generators import generate
from hexapod_terrain.grid import Pose2D
from hexapod_terrain.sensing.footprint import Footprint
from test_step_loop import Harness  # noqa: I100, I201 (the test folder's own module)


def _inside(footprint: Footprint, body: Pose2D, x: float, y: float, slack: float) -> bool:
    """Return whether a point lies in the footprint grown by ``slack`` (plain geometry)."""
    c, s = math.cos(body.yaw), math.sin(body.yaw)
    u = c * (x - body.x) + s * (y - body.y)
    v = -s * (x - body.x) + c * (y - body.y)
    return (footprint.near - slack <= u <= footprint.far + slack
            and abs(v) <= footprint.half_width + slack)


def test_a_sweep_reports_mines_ahead_and_samples_the_ground_around_the_body():
    terrain = generate('dense_minefield:seed=3')
    sensors = Sensors(terrain, seed=4)
    body = Pose2D(1.5, 1.5, 0.0)
    report = sensors.sweep(body, stamp_ns=99)
    assert report.stamp_ns == 99 and len(report.footprint) == 4
    detector = sensors.detector.config.footprint
    true_ahead = [m for m in sensors.detector.mines if _inside(detector, body, m.x, m.y, 0.0)]
    assert true_ahead, 'the seed must put mines in the swept strip'
    # Reports lie in the strip (false alarms) or near a true mine in it (position noise).
    for x, y, z, radius, confidence in report.detections:
        assert _inside(detector, body, x, y, 0.06) and radius > 0 and 0 < confidence <= 1
    near = sum(any(math.hypot(x - m.x, y - m.y) < 0.05 for x, y, *_ in report.detections)
               for m in true_ahead)
    assert near >= 0.7 * len(true_ahead)  # Pd 0.98 a mine: most are found in one sweep
    depth = report.depth
    assert depth.shape[1] == 3 and len(depth) > 100
    rows, cols = np.array([terrain.cell_of(x, y) for x, y, _ in depth]).T
    assert np.abs(depth[:, 2] - terrain.elevation[rows, cols]).max() < 0.02  # noise 2 mm


def test_sweeps_repeat_with_the_seed():
    terrain = generate('dense_minefield:seed=3')
    body = Pose2D(1.5, 1.5, 0.2)
    first, again = (Sensors(terrain, seed=4).sweep(body, 1) for _ in range(2))
    assert first.detections == again.detections
    assert np.array_equal(first.depth, again.depth)


def test_the_loop_reports_the_sensors_at_the_start_stance_and_after_every_step():
    run = Harness(sensing=True)
    start = run.start()
    assert [type(p) for p in start] == [StanceReport, SensorReport]
    assert start[1].stamp_ns == start[0].stamp_ns
    for _ in range(3):
        run.clock.now_ns += 1_000
        published = [p for p in run.loop.decide(run.best())
                     if isinstance(p, (StanceReport, SensorReport))]
        assert [type(p) for p in published] == [StanceReport, SensorReport]
        assert published[1].stamp_ns == published[0].stamp_ns
    quiet = Harness(sensing=False)
    assert [type(p) for p in quiet.start()] == [StanceReport]
