"""The route planner: routes that are valid against the map, blocked lines, no route."""

from __future__ import annotations

import math

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from hexapod_planner.footholds import FootholdMap
from hexapod_planner.geometry import Geometry
from hexapod_planner.model import WalkingModel
from hexapod_planner.route import greedy_walk, NoRouteError, plan_route, Route, RouteConfig
from hexapod_planner.route import Segment, segment_model
from hexapod_terrain.generators import generate
from hexapod_terrain.grid import CellClass, Pose2D, Terrain

GEOMETRY = Geometry()


def accept_turn(terrain, geometry, body, feet, target_yaw, *, footholds=None, **options):
    """Stand in for plan_turn: every turn is possible (the turn planner is tested apart)."""
    return []


def refuse_turn(terrain, geometry, body, feet, target_yaw, *, footholds=None, **options):
    """Stand in for plan_turn: no turn is possible."""
    raise ValueError('test double: no turn')


def _foothold(terrain: Terrain, x: float, y: float, geometry: Geometry) -> bool:
    """Plain geometry: no forbidden cell within the foot pad plus the safety margin."""
    res = terrain.resolution
    col, row = math.floor(x / res + 1e-6), math.floor(y / res + 1e-6)
    grow = math.ceil(geometry.foot_radius / res - 1e-9) + geometry.safety_margin_cells
    if not (grow <= row < terrain.rows - grow and grow <= col < terrain.cols - grow):
        return False
    window = terrain.classes[row - grow:row + grow + 1, col - grow:col + grow + 1]
    return bool(np.all(window == CellClass.SAFE))


def _track_gaps(terrain: Terrain, segment: Segment, geometry: Geometry) -> list[float]:
    """Return the longest foothold gap of each foot track of a segment, metres."""
    res = terrain.resolution
    reach = 0.40
    c, s = math.cos(segment.heading), math.sin(segment.heading)
    lateral = [k * res for k in range(-2, 3)]
    gaps = []
    for side in (-1.0, 1.0):
        longest = run = 0
        for k in range(int(round((segment.length + 2 * reach) / res)) + 1):
            along = -reach + k * res
            # Some lateral offset carries a foot (the first that does answers).
            ok = any(_foothold(terrain, segment.start.x + c * along - s * u,
                               segment.start.y + s * along + c * u, geometry)
                     for u in (side * geometry.foot_y + offset for offset in lateral))
            run = 0 if ok else run + 1
            longest = max(longest, run)
        gaps.append((longest + 1) * res)
    return gaps


def assert_valid_route(terrain: Terrain, route: Route, start: Pose2D) -> None:
    """Check a route against the map with plain geometry, independently of the planner."""
    first = route.segments[0].start
    assert math.hypot(first.x - start.x, first.y - start.y) < 1e-9
    for a, b in zip(route.segments, route.segments[1:]):
        end = a.end
        assert math.hypot(end.x - b.start.x, end.y - b.start.y) <= terrain.resolution
    assert route.segments[-1].end.x == pytest.approx(terrain.goal_line_x(),
                                                     abs=terrain.resolution)
    for segment in route.segments:
        assert segment.length >= 0
        # This test samples each track from the segment's start, the planner from each lattice
        # node: the two samplings may be a part of a cell apart along the track, so a gap may
        # measure one sample longer here.
        for gap in _track_gaps(terrain, segment, GEOMETRY):
            assert gap <= RouteConfig().max_gap + terrain.resolution + 1e-9, (segment, gap)


@pytest.fixture(scope='module')
def blocked() -> Terrain:
    """Return a dense minefield whose straight line is blocked by a patch of mines."""
    return generate('dense_minefield:seed=5')


def test_a_diagonal_track_gap_is_measured_where_the_track_is():
    # dense_minefield:seed=463 once had a 0.34 m gap on a diagonal segment's right track:
    # rounding the lattice nodes to a common resampled grid moved that track by half a cell.
    terrain = generate('dense_minefield:seed=463')
    route = plan_route(terrain, GEOMETRY, turn_planner=accept_turn)
    for segment in route.segments:
        assert max(_track_gaps(terrain, segment, GEOMETRY)) <= RouteConfig().max_gap + 1e-9


def test_the_straight_walk_deadlocks_on_the_blocked_field(blocked):
    model = WalkingModel(blocked, GEOMETRY)
    _, reached = greedy_walk(model)
    assert not reached


def test_route_crosses_the_blocked_field_and_is_valid_against_the_map(blocked):
    route = plan_route(blocked, GEOMETRY, turn_planner=accept_turn)
    assert len(route.segments) >= 2 and route.turns
    assert_valid_route(blocked, route, blocked.start_pose())
    straight = blocked.goal_line_x() - blocked.start_pose().x
    assert route.length >= straight - 1e-9


def test_every_segment_model_walks_to_its_end(blocked):
    route = plan_route(blocked, GEOMETRY, turn_planner=accept_turn)
    footholds = FootholdMap(blocked, GEOMETRY)
    for index, segment in enumerate(route.segments):
        model = segment_model(blocked, GEOMETRY, route, index, footholds=footholds)
        state, reached = greedy_walk(model)
        assert reached, index
        if not route.is_last(index):
            assert model.body_distance(state) == pytest.approx(segment.length, abs=1e-9)


def test_a_solid_band_of_mines_has_no_route():
    terrain = generate('mine_band')
    with pytest.raises(NoRouteError, match='no route: no corridor.*farthest reachable'):
        plan_route(terrain, GEOMETRY, turn_planner=accept_turn)


def test_no_route_when_no_turn_is_possible(blocked):
    with pytest.raises(NoRouteError, match='no route'):
        plan_route(blocked, GEOMETRY, turn_planner=refuse_turn,
                   config=RouteConfig(max_candidates=5))


def test_open_ground_gives_one_straight_segment():
    terrain = generate('flat:length=4,width=1.2')
    route = plan_route(terrain, GEOMETRY, turn_planner=refuse_turn)
    assert len(route.segments) == 1 and route.turns == ()
    assert route.length == pytest.approx(terrain.goal_line_x() - terrain.start_pose().x,
                                         abs=terrain.resolution)


def test_route_families_are_seeded_and_block_the_start_line():
    a, b = generate('dense_minefield:seed=2'), generate('dense_minefield:seed=2')
    assert np.array_equal(a.classes, b.classes)
    assert not np.array_equal(a.classes, generate('dense_minefield:seed=3').classes)
    x0, y0, length, width = a.metadata['blocked_patch']
    start = a.start_pose()
    assert y0 < start.y < y0 + width and start.x < x0 < a.goal_line_x()


def test_stop_distance_ends_the_walk_exactly_there_and_default_is_unchanged():
    terrain = generate('flat:length=4,width=1.2')
    plain = WalkingModel(terrain, GEOMETRY)
    stopped = WalkingModel(terrain, GEOMETRY, stop_distance=0.5)
    state = plain.initial_state()
    assert plain.evaluate_all(state) == WalkingModel(terrain, GEOMETRY).evaluate_all(state)
    end, reached = greedy_walk(stopped)
    assert reached and stopped.body_distance(end) == pytest.approx(0.5)
    end, reached = greedy_walk(plain)
    assert reached and plain.body_pose(end).x >= terrain.goal_line_x() - 1e-9
    with pytest.raises(ValueError, match='stop_distance'):
        WalkingModel(terrain, GEOMETRY, stop_distance=-1.0)


def test_segment_geometry():
    segment = Segment(Pose2D(1.0, 2.0, math.pi / 2), 0.5)
    assert segment.end.x == pytest.approx(1.0) and segment.end.y == pytest.approx(2.5)
    route = Route((Segment(Pose2D(0, 0, 0), 1.0), segment))
    assert route.turns == pytest.approx((math.pi / 2,))
    assert route.segment_of(1.0, 2.4) == 1 and route.segment_of(0.3, 0.0) == 0
    with pytest.raises(ValueError, match='at least one segment'):
        Route(())


def test_the_default_course_needs_a_turn():
    from hexapod_terrain.files import default_terrain_path, load_terrain
    terrain = load_terrain(default_terrain_path())
    _, reached = greedy_walk(WalkingModel(terrain, GEOMETRY))
    assert not reached  # the blocked stretch stops the straight walk
    route = plan_route(terrain, GEOMETRY, turn_planner=accept_turn)
    assert route.turns
    assert_valid_route(terrain, route, terrain.start_pose())


@pytest.mark.slow
@settings(max_examples=6, deadline=None)
@given(seed=st.integers(min_value=0, max_value=10_000))
def test_any_planned_route_is_valid_against_the_map(seed):
    terrain = generate(f'dense_minefield:seed={seed}')
    try:
        route = plan_route(terrain, GEOMETRY, turn_planner=accept_turn)
    except NoRouteError as error:
        assert str(error).startswith('no route')
        return
    assert_valid_route(terrain, route, terrain.start_pose())
