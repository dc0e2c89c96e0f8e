"""Property tests of the metric demining promise: every foothold keeps the margin in metres.

Over random headings, map resolutions (0.01 to 0.05 m) and map rotations, random mines (radii,
positions near the foot tracks, so that near misses are common) and random forbidden cells,
every point the walking model may ever put a foot on (every valid track sample, at exactly
the point the model uses) must keep its pad's edge at least the safety margin, in metres,
from every forbidden geometry, measured by the plain float geometry of ``metric_geometry``.
A seeded defect (the margin one cell short, a centre-only rasterisation that forgets the
discs, or an EDT bound that forgets the cell's extent) must fail the same check.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from hypothesis import given, HealthCheck, settings, strategies as st
import numpy as np
import pytest

from hexapod_planner import footholds
from hexapod_planner.geometry import Geometry
from hexapod_planner.model import WalkingModel
from hexapod_terrain import clearance, grid
from hexapod_terrain.grid import CellClass, Mine, Pose2D, Terrain
from metric_geometry import foot_gaps, model_footholds

#: Side of the square map, metres; the robot stands at its centre.
SIDE = 2.0
EPS = 1e-9


@dataclass(frozen=True)
class Scenario:
    """One random case: map, robot heading, geometry and features near the foot tracks."""

    resolution: float
    heading: float
    map_yaw: float
    #: Mines as (distance along the walk, side -1/+1, lateral offset, radius), metres.
    mines: tuple[tuple[float, float, float, float], ...]
    #: Forbidden single cells, placed like the mines (without a radius).
    holes: tuple[tuple[float, float, float], ...]
    foot_radius: float
    safety_margin: float
    margin_cells: int


def _along_track(start: Pose2D, s: float, side: float, lateral: float) -> tuple[float, float]:
    u = side * 0.30 + lateral
    return (start.x + math.cos(start.yaw) * s - math.sin(start.yaw) * u,
            start.y + math.sin(start.yaw) * s + math.cos(start.yaw) * u)


def build(scenario: Scenario) -> tuple[Terrain, Geometry, Pose2D]:
    """Return the terrain (mines marked by the code's rasterisation), geometry and start."""
    cells = int(round(SIDE / scenario.resolution))
    side = cells * scenario.resolution
    cos, sin = math.cos(scenario.map_yaw), math.sin(scenario.map_yaw)
    centre = (1.0, 1.0)
    origin = Pose2D(centre[0] - cos * side / 2 + sin * side / 2,
                    centre[1] - sin * side / 2 - cos * side / 2, scenario.map_yaw)
    terrain = Terrain(scenario.resolution, origin, np.zeros((cells, cells), np.uint8),
                      np.zeros((cells, cells), np.float32), name='metric-scenario')
    start = Pose2D(centre[0], centre[1], scenario.heading)
    terrain.mines = tuple(Mine(*_along_track(start, s, sd, lat), radius)
                          for s, sd, lat, radius in scenario.mines)
    terrain.mark_mines()
    for s, sd, lat in scenario.holes:
        cell = terrain.cell_of(*_along_track(start, s, sd, lat))
        if cell is not None:
            terrain.classes[cell] = CellClass.HOLE
    geometry = Geometry(foot_radius=scenario.foot_radius, safety_margin=scenario.safety_margin,
                        safety_margin_cells=scenario.margin_cells)
    return terrain, geometry, start


def violations(scenario: Scenario, *, model_geometry: Geometry | None = None) -> list[float]:
    """Return the gaps (m) of the model's footholds that fall short of the true margin."""
    terrain, geometry, start = build(scenario)
    model = WalkingModel(terrain, model_geometry or geometry, start=start)
    points = model_footholds(model)
    gaps = foot_gaps(terrain, points, geometry.foot_radius)
    return [float(g) for g in gaps if g < geometry.safety_margin - EPS]


features = st.tuples(st.floats(-0.45, 0.9), st.sampled_from([-1.0, 1.0]),
                     st.floats(-0.08, 0.08))
scenarios = st.builds(
    Scenario,
    resolution=st.floats(0.01, 0.05),
    heading=st.sampled_from([0.0, 0.3, -0.3, 2.0, math.pi / 4]) | st.floats(-math.pi, math.pi),
    map_yaw=st.sampled_from([0.0]) | st.floats(-0.6, 0.6),
    mines=st.lists(st.tuples(st.floats(-0.45, 0.9), st.sampled_from([-1.0, 1.0]),
                             st.floats(-0.1, 0.1), st.floats(0.005, 0.06)),
                   min_size=1, max_size=12).map(tuple),
    holes=st.lists(features, max_size=4).map(tuple),
    foot_radius=st.floats(0.01, 0.03),
    safety_margin=st.floats(0.0, 0.04),
    margin_cells=st.integers(0, 1))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenario=scenarios)
def test_every_model_foothold_keeps_the_metric_margin(scenario):
    assert not violations(scenario)


def _seeded_scenarios(count: int, *, resolution: tuple[float, float] = (0.01, 0.05),
                      margin_cells: int = 1) -> list[Scenario]:
    """Return reproducible scenarios with many mines near the tracks (for the seeded defects).

    The defects are looked for at fine resolutions: at coarse ones the cell pre-filter alone
    (pad plus one cell) keeps far more than the metric margin, and hides a weak metric test.
    """
    rng = np.random.default_rng(20261215)
    cases = []
    for _ in range(count):
        mines = tuple((float(rng.uniform(-0.45, 0.9)), float(rng.choice([-1.0, 1.0])),
                       float(rng.uniform(-0.1, 0.1)), float(rng.uniform(0.005, 0.06)))
                      for _ in range(12))
        cases.append(Scenario(resolution=float(rng.uniform(*resolution)),
                              heading=float(rng.uniform(-math.pi, math.pi)),
                              map_yaw=float(rng.uniform(-0.6, 0.6)), mines=mines, holes=(),
                              foot_radius=0.02, safety_margin=0.02, margin_cells=margin_cells))
    return cases


def test_the_seeded_scenarios_pass_the_check():
    assert not any(violations(case) for case in _seeded_scenarios(6))


def test_a_margin_one_cell_short_fails_the_check(monkeypatch):
    def short(terrain, *, foot_radius, safety_margin, **kwargs):
        return clearance.Clearance(terrain, foot_radius=foot_radius,
                                   safety_margin=max(0.0, safety_margin - terrain.resolution),
                                   **kwargs)

    monkeypatch.setattr(footholds, 'Clearance', short)
    cases = _seeded_scenarios(6, resolution=(0.01, 0.02))
    found = [violations(case, model_geometry=build(case)[1].with_values(safety_margin_cells=0))
             for case in cases]
    assert any(found)


def test_a_centre_only_rasterisation_that_forgets_the_discs_fails_the_check(monkeypatch):
    def centre_only(terrain, x, y, radius):
        rows, cols = np.mgrid[0:terrain.rows, 0:terrain.cols]
        gc, gr = terrain.world_to_grid(x, y)
        inside = np.hypot(cols + 0.5 - gc, rows + 0.5 - gr) * terrain.resolution <= radius
        cell = terrain.cell_of(x, y)
        if cell is not None:
            inside[cell] = True
        return inside

    monkeypatch.setattr(grid, 'disc_mask', centre_only)
    monkeypatch.setattr(clearance.Clearance, 'mine_distance',
                        lambda self, x, y: np.full(np.shape(x), self.horizon))
    assert any(violations(case) for case in _seeded_scenarios(10, resolution=(0.01, 0.02)))


def test_an_edt_bound_that_forgets_the_cells_extent_fails_the_check(monkeypatch):
    # Taking the transform's centre-to-centre distance for the distance to the square.
    monkeypatch.setattr(clearance, 'HALF_DIAGONAL', 0.0)
    monkeypatch.setattr(clearance.Clearance, 'mine_distance',
                        lambda self, x, y: np.full(np.shape(x), self.horizon))
    assert any(violations(case)
               for case in _seeded_scenarios(6, resolution=(0.01, 0.02), margin_cells=0))


@pytest.mark.parametrize('heading', [0.0, 0.3, -0.3, 2.0])
def test_the_clearance_matches_the_plain_geometry_below_the_margin(heading):
    # Where the gap decides (below the margin) the code's value is the exact one.
    case = _seeded_scenarios(1)[0]
    terrain, geometry, start = build(Scenario(**{**case.__dict__, 'heading': heading}))
    metric = clearance.Clearance(terrain, foot_radius=geometry.foot_radius,
                                 safety_margin=geometry.safety_margin)
    rng = np.random.default_rng(3)
    x = rng.uniform(0.3, 1.7, 3000)
    y = rng.uniform(0.3, 1.7, 3000)
    code = metric.gap(x, y)
    plain = foot_gaps(terrain, list(zip(x, y)), geometry.foot_radius)
    below = plain < geometry.safety_margin
    assert below.sum() > 100
    np.testing.assert_allclose(code[below], plain[below], atol=1e-12)
    # Above the margin the code may report a lower bound, never more than the truth.
    assert np.all(code <= plain + 1e-12)
    assert np.all(code[~below] >= geometry.safety_margin - 1e-12)
