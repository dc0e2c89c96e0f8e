"""Property tests of the demining safety guarantees of the walking model.

Over random terrains, random geometries within sane bounds and random sequences of
admissible actions, checked independently of the model's own bookkeeping (map-frame
distances to every forbidden cell and mine disc, stability recomputed from the map-frame feet):

* no foot's pad ever comes closer than the safety margin, in metres, to a forbidden cell (as a
  square), a mine (as a disc) or the grid's edge;
* the stability margin never drops below the minimum during any body shift;
* every foot stays in its leg workspace;
* the body never moves backwards, and stance feet never move during a step.
"""

import math

from hypothesis import given, HealthCheck, settings, strategies as st
import numpy as np

from hexapod_planner.geometry import Geometry
from hexapod_planner.model import WalkingModel
from hexapod_planner.stability import stability_margin
from hexapod_terrain.grid import TerrainError
from metric_geometry import foot_gaps
from planner_terrains import random_minefield

EPS = 1e-9

geometries = st.builds(
    lambda front, ws, foot_y, margin, cells, metres, radius, reach: Geometry(
        mount_x=(front, 0.0, -front), workspace_length=ws, foot_y=foot_y, stability_margin=margin,
        safety_margin_cells=cells, safety_margin=metres, foot_radius=radius, lateral_reach=reach),
    front=st.floats(0.22, 0.34), ws=st.floats(0.10, 0.28), foot_y=st.floats(0.22, 0.34),
    margin=st.floats(0.0, 0.06), cells=st.integers(0, 2), metres=st.floats(0.0, 0.04),
    radius=st.floats(0.008, 0.04), reach=st.floats(0.0, 0.06))


def clearance_violations(terrain, geometry, points):
    """Return the feet whose pad edge is closer than the metric margin to a forbidden geometry.

    Forbidden cells as squares, mines as discs, the grid's edge (plain float geometry).
    """
    gaps = foot_gaps(terrain, points, geometry.foot_radius)
    return [(leg, float(gap)) for leg, gap in enumerate(gaps)
            if gap < geometry.safety_margin - EPS]


def along(model, x, y):
    return ((x - model.start.x) * math.cos(model.start.yaw)
            + (y - model.start.y) * math.sin(model.start.yaw))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), mines=st.integers(0, 40), geometry=geometries,
       data=st.data())
def test_random_walks_keep_every_safety_invariant(seed, mines, geometry, data):
    terrain = random_minefield(np.random.default_rng(seed), mines, cols=160, rows=56)
    model = WalkingModel(terrain, geometry)
    try:
        state = model.initial_state()
    except TerrainError:
        return  # a geometry whose start stance is unstable is refused up front
    assert not clearance_violations(terrain, geometry, model.feet_points(state))
    for _ in range(data.draw(st.integers(1, 30), label='steps')):
        actions = model.admissible_actions(state)
        if not actions:
            break
        action = actions[data.draw(st.integers(0, len(actions) - 1), label='choice')]
        step = model.step(state, action)
        before, after = model.feet_points(state), model.feet_points(step.next_state)
        body0, body1 = model.body_pose(state), model.body_pose(step.next_state)
        # The body never moves backwards.
        assert along(model, body1.x, body1.y) >= along(model, body0.x, body0.y) - EPS
        assert step.advance >= 0
        # Stance feet stay where they are; the stance keeps the margin over the whole shift.
        stance = [leg for leg in range(6) if not action >> leg & 1]
        assert all(before[leg] == after[leg] for leg in stance)
        support = [before[leg][:2] for leg in stance]
        for com in ((body0.x, body0.y), (body1.x, body1.y)):
            assert stability_margin(support, com) >= geometry.stability_margin - 1e-7
        # Every foot is on a foothold with the safety margin, and inside its workspace.
        assert not clearance_violations(terrain, geometry, after)
        s_body = along(model, body1.x, body1.y)
        for leg, (x, y, _) in enumerate(after):
            back, front = geometry.workspace(leg)
            offset = along(model, x, y) - s_body
            assert back - model.step_size / 2 - EPS <= offset <= front + model.step_size / 2 + EPS
        state = step.next_state
