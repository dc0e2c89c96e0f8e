"""Policies along a route: per-segment models, tables carried over, turns checked."""

import json

import pytest

from hexapod_learner.config import LearnerConfig
from hexapod_learner.factory import make_policy
from hexapod_learner.route_episode import run_route_episode
from hexapod_planner.geometry import Geometry
from hexapod_planner.route import plan_route
from hexapod_terrain.generators import generate


@pytest.fixture(scope='module')
def field():
    """Return a blocked dense minefield and its route (4 m long: one turn, two segments)."""
    terrain = generate('dense_minefield:length=4,seed=5')
    return terrain, plan_route(terrain, Geometry())


@pytest.mark.parametrize('name', ['heuristic', 'q'])
def test_policy_walks_the_route_to_the_goal_safely(field, name):
    terrain, route = field
    result = run_route_episode(route, make_policy(name, LearnerConfig(), seed=0), terrain=terrain,
                               learn=True)
    assert result.reached_goal and result.end_reason == 'goal'
    assert len(result.segments) == len(route.segments)
    assert result.forbidden_footholds == 0
    assert result.final_position[0] >= terrain.goal_line_x() - 1e-9
    assert len(result.turn_steps) == sum(abs(t) > 1e-6 for t in route.turns)
    assert result.turn_min_margin >= Geometry().stability_margin - 1e-9


def test_the_q_table_carries_over_between_segments(field):
    terrain, route = field
    policy = make_policy('q', LearnerConfig(), seed=0, learning=True)
    sizes = []
    run_route_episode(route, policy, terrain=terrain, learn=True,
                      on_step=lambda index, record: sizes.append((index, len(policy.table))))
    first = max(size for index, size in sizes if index == 0)
    later = [size for index, size in sizes if index > 0]
    assert later and min(later) >= first  # never reset to an empty table between segments


@pytest.mark.slow
def test_evaluate_reports_no_route_and_routes(pure, capsys):
    from hexapod_learner.tools.evaluate import main

    # A 4 m dense minefield (a third of the default's walk): its route still turns.
    assert main(['--policies', 'heuristic', '--terrain', 'mine_band', '--terrain',
                 'dense_minefield:length=4', '--seed', '5', '--max-steps', '400', '--json',
                 '-', '--workers', '1']) == 0
    result = capsys.readouterr()
    assert 'no route' in result.err
    rows = json.loads(result.out[result.out.index('{'):])['results']
    band, field = rows
    assert not band['reached_goal'] and band['end_reason'].startswith('no route')
    assert field['reached_goal'] and field['route_turns'] >= 1 and field['route_ratio'] > 1


def test_complexity_looks_ahead_along_the_route():
    import math

    from hexapod_learner.policies.composed import TerrainComplexity
    from hexapod_planner.route import Route, segment_model, Segment
    from hexapod_terrain.grid import CellClass, mark_disc, Pose2D

    terrain = generate('flat:length=4,width=3')
    start = terrain.start_pose()
    end_x = start.x + 1.0
    # Rubble only where the route turns to: ahead-left of the first segment's end.
    for k in range(1, 8):
        mark_disc(terrain, end_x + 0.08 * k, start.y + 0.08 * k + 0.3, 0.05, CellClass.OBSTACLE)
    route = Route((Segment(start, 1.0), Segment(Pose2D(end_x, start.y, math.pi / 4), 1.0)),
                  goal_x=terrain.goal_line_x())
    on_route = segment_model(terrain, Geometry(), route, 0)
    straight = segment_model(terrain, Geometry(), Route((Segment(start, 1.0),)), 0)
    near_end = on_route.initial_state()
    near_end = type(near_end)(on_route.stop_index - 10, near_end.feet)
    measure = TerrainComplexity()
    assert measure(on_route, near_end) > measure(straight, near_end)
    far = type(near_end)(on_route.origin_index, near_end.feet)
    assert measure(on_route, far) == measure(straight, far)
