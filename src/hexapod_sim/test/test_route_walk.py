"""Walking a route on the kinematic backend: a blocked straight line crossed end to end."""

import pytest

from hexapod_planner.footholds import FootholdMap
from hexapod_planner.geometry import Geometry
from hexapod_planner.model import WalkingModel
from hexapod_planner.route import plan_route
from hexapod_sim.backends import KinematicBackend
from hexapod_sim.walk import run_route, run_walk
from hexapod_terrain.generators import generate


@pytest.fixture(scope='module')
def field():
    """Return a blocked dense minefield, its foothold map and its planned route."""
    terrain = generate('dense_minefield:seed=5')
    geometry = Geometry()
    footholds = FootholdMap(terrain, geometry)
    return terrain, geometry, footholds, plan_route(terrain, geometry, footholds=footholds)


def test_the_straight_walk_deadlocks_before_the_goal(field):
    terrain, geometry, footholds, _ = field
    with KinematicBackend(WalkingModel(terrain, geometry, footholds=footholds)) as backend:
        log = run_walk(backend, steps=2000)
        assert log.stopped == 'deadlock'
        assert backend.body_position[0] < terrain.goal_line_x()


def test_the_route_crosses_the_blocked_field_safely(field):
    terrain, geometry, footholds, route = field
    assert route.turns
    with KinematicBackend(WalkingModel(terrain, geometry, footholds=footholds)) as backend:
        log = run_route(backend, route, steps=2000)
        assert log.stopped == 'goal', log.detail
        assert backend.body_position[0] >= terrain.goal_line_x() - 1e-9
        # Every segment was walked and every turn executed, in order.
        assert sorted(set(log.segments)) == list(range(len(route.segments)))
        assert log.segments == sorted(log.segments)
        assert [index for index, _, _ in log.turns] == [
            k + 1 for k, turn in enumerate(route.turns) if abs(turn) > 1e-6]
        outcomes = log.outcomes + [o for _, _, turn in log.turns for o in turn]
        assert all(o.executed and not o.forbidden_contact for o in outcomes)
        # Every foot of every stance is on a foothold: off the margin of any forbidden cell.
        for outcome in outcomes:
            for x, y, _ in outcome.feet:
                assert footholds.is_foothold(x, y), footholds.why_not(x, y)
        for _, steps, turn in log.turns:
            assert steps and len(turn) == len(steps)
            assert min(o.margin for o in turn) >= geometry.stability_margin - 1e-9
