"""Turning in place: the turn steps are stable and safe, and end where the next segment starts.

The invariants are checked by :func:`turn_violations` with plain geometry, independently of
the planner's own machinery: the metric gap from each swing foot's pad to the forbidden
cells' squares, the mines' discs and the map edge (:mod:`metric_geometry`), a brute-force
support polygon, the feet's body-frame coordinates at densely sampled intermediate poses.
``test_a_seeded_bug_fails_the_property`` shows that the check catches a planner that skips
one of its tests.
"""

from __future__ import annotations

import math

from hypothesis import assume, given, HealthCheck, settings, strategies as st
import numpy as np
import pytest

from hexapod_planner import turning
from hexapod_planner.footholds import FootholdMap
from hexapod_planner.geometry import Geometry
from hexapod_planner.model import WalkingModel
from hexapod_planner.turning import plan_turn, TurnError, TurnStep
from hexapod_terrain.grid import CellClass, mark_disc, Mine, Pose2D, Terrain, TerrainError
from metric_geometry import foot_gaps
from planner_terrains import flat

EPS = 1e-9
#: Rotation between the poses at which the test samples a turn step, radians.
SAMPLE = math.radians(0.05)


# -- the independent check ------------------------------------------------------------------------
def brute_margin(points: list[tuple[float, float]], com: tuple[float, float]) -> float:
    """Return the margin of ``com`` in the convex hull of ``points`` by trying every edge."""
    points = list(dict.fromkeys(points))
    best = math.inf
    found = False
    for i, a in enumerate(points):
        for b in points[i + 1:]:
            length = math.hypot(b[0] - a[0], b[1] - a[1])
            if length < 1e-12:
                continue

            def side(p, a=a, b=b, length=length):
                return ((b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])) / length

            sides = [side(p) for p in points]
            for sign in (1.0, -1.0):
                one_side = all(sign * s >= -1e-12 for s in sides)
                if one_side and any(sign * s > 1e-9 for s in sides):
                    found = True
                    best = min(best, sign * side(com))
    return best if found else -math.inf


def body_frame(point, pose: Pose2D) -> tuple[float, float]:
    """Return a map point in the body frame of ``pose``."""
    dx, dy = point[0] - pose.x, point[1] - pose.y
    return (math.cos(pose.yaw) * dx + math.sin(pose.yaw) * dy,
            -math.sin(pose.yaw) * dx + math.cos(pose.yaw) * dy)


def outside(geometry: Geometry, leg: int, local) -> float:
    """Return how far a body-frame point lies outside the leg's turn workspace."""
    x_min, x_max, y_min, y_max = geometry.turn_workspace(leg)
    return max(0.0, x_min - local[0], local[0] - x_max, y_min - local[1], local[1] - y_max)


def stance_excess(geometry: Geometry, stance: list[int], feet, body: Pose2D,
                  yaws: np.ndarray) -> np.ndarray:
    """Return the stance feet's largest :func:`outside` excess at each yaw of the body."""
    cos, sin = np.cos(yaws), np.sin(yaws)
    excess = np.zeros(yaws.shape)
    for leg in stance:
        dx, dy = feet[leg][0] - body.x, feet[leg][1] - body.y
        local_x, local_y = cos * dx + sin * dy, -sin * dx + cos * dy
        x_min, x_max, y_min, y_max = geometry.turn_workspace(leg)
        excess = np.maximum.reduce([excess, x_min - local_x, local_x - x_max,
                                    y_min - local_y, local_y - y_max])
    return excess


def turn_violations(terrain: Terrain, geometry: Geometry, body: Pose2D, feet, target_yaw: float,
                    steps: list[TurnStep]) -> list[str]:
    """Return every broken invariant of a planned turn (empty when it is stable and safe)."""
    problems = []
    current = tuple(tuple(p) for p in feet)
    pose = body
    for index, step in enumerate(steps):
        where = f'step {index}'
        if step.feet_before != current:
            problems.append(f'{where}: feet_before is not the stance the previous step left')
        if (step.body_before != pose or step.body_after.x != body.x
                or step.body_after.y != body.y):
            problems.append(f'{where}: the body does not rotate about its centre')
        stance = [leg for leg in range(6) if leg not in step.lifted]
        if len(stance) < 3:
            problems.append(f'{where}: {len(stance)} stance legs')
        for leg in stance:
            if step.feet_after[leg] != step.feet_before[leg]:
                problems.append(f'{where}: stance leg {leg} moved')
        for leg in step.lifted:
            x, y, z = step.feet_after[leg]
            gap = float(foot_gaps(terrain, [(x, y)], geometry.foot_radius)[0])
            if gap < geometry.safety_margin - EPS:
                problems.append(f'{where}: leg {leg} lands with its pad {gap:.4f} m from '
                                f'forbidden ground (needs {geometry.safety_margin:.4f} m)')
            if abs(z - step.feet_before[leg][2]) > geometry.max_step_height + EPS:
                problems.append(f'{where}: leg {leg} steps too high')
            if outside(geometry, leg, body_frame((x, y), step.body_after)) > EPS:
                problems.append(f'{where}: leg {leg} lands outside its turn workspace')
        turn = math.remainder(step.body_after.yaw - step.body_before.yaw, math.tau)
        count = max(1, math.ceil(abs(turn) / SAMPLE))
        support = [tuple(step.feet_before[leg][:2]) for leg in stance]
        # The body turns about its centre over fixed stance feet: one support margin for the
        # whole rotation.
        margin = brute_margin(support, (body.x, body.y))
        if margin < geometry.stability_margin - EPS:
            problems.append(f'{where}: margin {margin:.4f} m at yaw {step.body_before.yaw:.4f}')
        else:
            yaws = step.body_before.yaw + turn * np.arange(count + 1) / count
            excess = stance_excess(geometry, stance, step.feet_before, body, yaws)
            worst = int(np.argmax(excess > EPS))
            if excess[worst] > EPS:
                problems.append(f'{where}: a stance foot leaves its workspace by '
                                f'{excess[worst]:.4f} m at yaw {yaws[worst]:.4f}')
        if step.margin < geometry.stability_margin - EPS:
            problems.append(f'{where}: reported margin {step.margin:.4f} m')
        current, pose = step.feet_after, step.body_after
    final_model = WalkingModel(terrain, geometry, start=Pose2D(body.x, body.y, target_yaw))
    if current != final_model.feet_points(final_model.initial_state()):
        problems.append("the turn does not end in the next segment's start stance")
    if abs(math.remainder(pose.yaw - target_yaw, math.tau)) > EPS:
        problems.append(f'the turn ends at yaw {pose.yaw:.4f}, not {target_yaw:.4f}')
    return problems


# -- cases ----------------------------------------------------------------------------------------
def minefield(seed: int, count: int, size: int = 150) -> Terrain:
    """Return a square flat terrain with ``count`` random mines around its centre."""
    rng = np.random.default_rng(seed)
    terrain = flat(size, size)
    centre = size * terrain.resolution / 2
    mines = []
    for _ in range(count):
        x, y = (float(v) for v in centre + rng.uniform(-0.6, 0.6, 2))
        radius = float(rng.uniform(0.0, 0.05))
        mines.append(Mine(x, y, radius))
        mark_disc(terrain, x, y, radius, CellClass.MINE)
    terrain.mines = tuple(mines)
    return terrain


def start_of(terrain: Terrain, geometry: Geometry, pose: Pose2D,
             footholds: FootholdMap | None = None):
    """Return the straight-walk start stance at ``pose`` (feet, map points)."""
    model = WalkingModel(terrain, geometry, start=pose, footholds=footholds)
    return model.feet_points(model.initial_state())


cases = st.fixed_dictionaries({
    'seed': st.integers(0, 2 ** 31 - 1),
    'mines': st.integers(0, 30),
    'margin': st.sampled_from([0.03, 0.06, 0.10]),
    'dx': st.floats(-0.1, 0.1), 'dy': st.floats(-0.1, 0.1),
    'yaw': st.floats(-math.pi, math.pi), 'target': st.floats(-math.pi, math.pi),
})


def planned(case: dict):
    """Return (terrain, geometry, body, feet, target, steps or the TurnError) of a case."""
    terrain = minefield(case['seed'], case['mines'])
    geometry = Geometry(stability_margin=case['margin'])
    body = Pose2D(1.5 + case['dx'], 1.5 + case['dy'], case['yaw'])
    try:
        footholds = FootholdMap(terrain, geometry)
        feet = start_of(terrain, geometry, body, footholds)
    except TerrainError:
        return None
    try:
        steps = plan_turn(terrain, geometry, body, feet, case['target'], footholds=footholds)
    except TurnError as error:
        steps = error
    return terrain, geometry, body, feet, case['target'], steps


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(case=cases)
def test_turn_steps_are_stable_and_safe(case):
    result = planned(case)
    assume(result is not None)
    terrain, geometry, body, feet, target, steps = result
    if isinstance(steps, TurnError):
        assert str(steps)
        return
    assert turn_violations(terrain, geometry, body, feet, target, steps) == []


def random_cases(count: int, seed: int) -> list[dict]:
    """Return ``count`` reproducible turn cases on minefields of 5 to 30 mines."""
    rng = np.random.default_rng(seed)
    return [{'seed': int(rng.integers(2 ** 31)), 'mines': int(rng.integers(5, 30)),
             'margin': float(rng.choice([0.03, 0.06, 0.10])), 'dx': 0.0, 'dy': 0.0,
             'yaw': float(rng.uniform(-math.pi, math.pi)),
             'target': float(rng.uniform(-math.pi, math.pi))} for _ in range(count)]


def sweep_violation(x: float, y: float, yaw: float, turn: float, leg: int) -> str:
    """Return how :func:`sweep_excess` misstates the workspace excess of a rotation, or ''."""
    geometry = Geometry()
    body = Pose2D(0.2, -0.1, yaw)
    point = (body.x + x, body.y + y)
    # The body turns the short way round; at half a turn, rounding in yaw + turn decides
    # which way that is, so sample the rotation the function makes.
    yaw_end = yaw + turn
    turn = math.remainder(yaw_end - yaw, math.tau)
    poses = [Pose2D(body.x, body.y, yaw + turn * k / 1000) for k in range(1001)]
    sampled = max(outside(geometry, leg, body_frame(point, pose)) for pose in poses)
    exact = turning.sweep_excess(geometry, leg, point, body, yaw_end)
    # Between samples the excess can exceed the sampled one by at most the arc's sagitta.
    if not sampled - 1e-12 <= exact <= sampled + math.hypot(x, y) * (turn / 1000) ** 2 + 1e-9:
        return f'sweep_excess {exact:.6f} m, sampled {sampled:.6f} m'
    return ''


@settings(max_examples=100, deadline=None)
@given(x=st.floats(-0.5, 0.5), y=st.floats(-0.5, 0.5), yaw=st.floats(-math.pi, math.pi),
       turn=st.floats(-math.pi, math.pi), leg=st.integers(0, 5))
def test_sweep_excess_is_the_maximum_over_the_rotation(x, y, yaw, turn, leg):
    assert sweep_violation(x, y, yaw, turn, leg) == ''


@pytest.mark.parametrize('name', ['intermediate poses', 'margin', 'footholds'])
def test_a_seeded_bug_fails_the_property(monkeypatch, name):
    caught = False
    if name == 'intermediate poses':
        # The seeded bug: the stance feet are checked at the two ends of the rotation only.
        def ends_only(geometry, leg, point, body, yaw_end):
            return max(turning.workspace_excess(geometry, leg, turning.to_body(point, pose))
                       for pose in (body, Pose2D(body.x, body.y, yaw_end)))
        monkeypatch.setattr(turning, 'sweep_excess', ends_only)
        rng = np.random.default_rng(3)
        for _ in range(200):
            caught = bool(sweep_violation(*rng.uniform(-0.5, 0.5, 2),
                                          *rng.uniform(-math.pi, math.pi, 2),
                                          int(rng.integers(6))))
            if caught:
                break
    else:
        if name == 'margin':
            # Where the search looks it up: turning.search holds the planner.
            monkeypatch.setattr(turning.search, 'turn_margin', lambda *args: math.inf)
        else:
            monkeypatch.setattr(FootholdMap, 'points_ok',
                                lambda self, x, y: np.ones(np.shape(x), dtype=bool))
        for case in random_cases(30, seed=11):
            result = planned(case)
            if result is None or isinstance(result[-1], TurnError):
                continue
            caught = bool(turn_violations(*result))
            if caught:
                break
    assert caught, f'the property check misses the seeded bug ({name})'


def test_turns_succeed_on_sparse_minefields():
    rng = np.random.default_rng(5)
    done = 0
    for _ in range(10):
        case = {'seed': int(rng.integers(2 ** 31)), 'mines': 10, 'margin': 0.03,
                'dx': 0.0, 'dy': 0.0, 'yaw': float(rng.uniform(-math.pi, math.pi)),
                'target': float(rng.uniform(-math.pi, math.pi))}
        result = planned(case)
        assert result is not None
        assert not isinstance(result[-1], TurnError), result[-1]
        assert turn_violations(*result) == []
        done += 1
    assert done == 10


# -- flat ground and the interface ---------------------------------------------------------------
@pytest.mark.parametrize('degrees', [45, 90, 180, -90])
def test_a_turn_on_flat_ground_ends_in_the_next_segment_start(degrees):
    terrain, geometry = flat(150, 150), Geometry()
    body = Pose2D(1.5, 1.5, 0.3)
    feet = start_of(terrain, geometry, body)
    target = body.yaw + math.radians(degrees)
    steps = plan_turn(terrain, geometry, body, feet, target)
    assert turn_violations(terrain, geometry, body, feet, target, steps) == []
    assert steps[-1].body_after == Pose2D(body.x, body.y, target)
    model = WalkingModel(terrain, geometry, start=Pose2D(body.x, body.y, target))
    state = model.initial_state()
    assert model.state_from_feet((body.x, body.y), steps[-1].feet_after) == state
    if abs(degrees) == 90:
        assert len(steps) <= 12


def test_no_turn_needed_gives_no_steps():
    terrain, geometry = flat(150, 150), Geometry()
    body = Pose2D(1.5, 1.5, 0.0)
    assert plan_turn(terrain, geometry, body, start_of(terrain, geometry, body), 0.0) == []


def test_bad_start_stances_are_refused_with_a_reason():
    terrain, geometry = flat(150, 150), Geometry()
    body = Pose2D(1.5, 1.5, 0.0)
    feet = list(start_of(terrain, geometry, body))
    far = list(feet)
    far[0] = (feet[0][0] + 0.3, feet[0][1], feet[0][2])
    with pytest.raises(TurnError, match=r'feet\[0\].*outside the turn workspace'):
        plan_turn(terrain, geometry, body, far, 1.0)
    with pytest.raises(TurnError, match='expected 6 points'):
        plan_turn(terrain, geometry, body, feet[:5], 1.0)


def test_no_stance_at_the_new_heading_is_a_turn_error():
    terrain, geometry = flat(150, 150), Geometry()
    body = Pose2D(1.5, 1.5, 0.0)
    feet = start_of(terrain, geometry, body)
    # After a quarter turn to the left the right feet stand at x = 1.8 m: mine R2's place.
    for y in np.arange(1.45, 2.0, 0.02):
        mark_disc(terrain, 1.8, float(y), 0.1, CellClass.MINE)
    with pytest.raises(TurnError, match='no straight-walk stance at the new heading'):
        plan_turn(terrain, geometry, body, feet, math.pi / 2)
