"""Walking a route on the kinematic backend: a blocked straight line crossed end to end."""

import pytest

from hexapod_planner.footholds import FootholdMap
from hexapod_planner.geometry import Geometry
from hexapod_planner.model import WalkingModel
from hexapod_planner.route import plan_route
from hexapod_sim.execution.backends import KinematicBackend
from hexapod_sim.execution.walk import run_route, run_walk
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


def test_step_log_gives_each_step_its_segment_and_turn():
    from hexapod_msgs_py.domain import GaitDecision, StepOutcome
    from hexapod_sim.bringup.walk_log import StepLog

    feet = tuple((0.1 * leg, 0.0, 0.0) for leg in range(6))
    log = StepLog()
    records = []
    for step, extras in enumerate(({'segment': '0'},
                                   {'segment': '1', 'turn_steps': '4',
                                    'turn_min_margin': '0.041'},
                                   {'segment': '1', 'turn_steps': 'garbage'})):
        log.add_decision(GaitDecision(step=step, stamp_ns=step, lift=(True, False) * 3,
                                      targets=feet, body_advance=0.1, method='heuristic',
                                      margin=0.04))
        records += log.add_outcome(StepOutcome(
            step=step, stamp_ns=step, executed=True, reason='', body_advance=0.1,
            predicted_advance=0.1, margin=0.04, feet=feet, extras=extras))
    records += log.close()
    assert [r['segment'] for r in records] == [0, 0, 1]
    assert 'turn' not in records[0] and 'turn' not in records[2]
    assert records[1]['turn'] == {'into_segment': 1, 'steps': 4, 'min_margin': 0.041}
    summary = log.summary.as_dict()
    assert (summary['turns'], summary['turn_steps'], summary['segment']) == (1, 4, 1)
    assert summary['turn_min_margin'] == pytest.approx(0.041)
