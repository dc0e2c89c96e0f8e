"""Turning in place in the sim: the 2-D workspace is reachable, turn steps are checked and run.

* The URDF's coxa, femur and tibia joints, with the limits written into the URDF, reach the
  whole 2-D turn workspace of :meth:`Geometry.turn_workspace` by the IK (the planner
  package cannot import the simulator, so the claim is tested here).
* The interlock refuses unsafe turn steps with a reason and both backends then move nothing;
  a property test perturbs planned turn steps among mines and checks, with plain geometry,
  that every step the interlock lets through is safe and stable (skipping its foothold or
  its stability check fails it).
* A 90 degree turn runs in both backends and ends in the stance the next segment's walking
  model starts from; PyBullet's feet land within :data:`FOOT_TOLERANCE` of their targets.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from xml.etree import ElementTree

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from hexapod_planner.actions import TRIPOD_A, TRIPOD_B as TRIPOD_B_ACTION
from hexapod_planner.geometry import Geometry
from hexapod_planner.model import WalkingModel
from hexapod_planner.turning import plan_turn, to_map, TurnStep
from hexapod_sim.execution.backends import KinematicBackend, make_backend
from hexapod_sim.execution.interlock import SafetyInterlock
from hexapod_sim.execution.walk import decision_from_transition
from hexapod_sim.physics.kinematics import JointLimit, LegKinematics, LegLimits
from hexapod_sim.physics.urdf import urdf_string
from hexapod_terrain.grid import Pose2D
from sim_terrains import flat_terrain, mined_terrain

#: Largest horizontal distance of a PyBullet foot from its target after a turn step, metres
#: (stance feet slip by up to about 1 cm while three of them turn the body by 25 degrees).
FOOT_TOLERANCE = 0.015
#: Largest heading error of the PyBullet body after a turn step, radians.
YAW_TOLERANCE = 0.02


# -- the 2-D workspace is reachable ---------------------------------------------------------------
def urdf_limits(geometry: Geometry) -> LegLimits:
    """Return the joint limits as the URDF of ``geometry`` states them (same for every leg)."""
    root = ElementTree.fromstring(urdf_string(geometry))
    found: dict[str, set[tuple[float, float, float, float]]] = {}
    for joint in root.iter('joint'):
        if joint.get('type') != 'revolute':
            continue
        kind = joint.get('name').split('_')[-1]
        limit = joint.find('limit')
        found.setdefault(kind, set()).add(tuple(float(limit.get(key)) for key in
                                                ('lower', 'upper', 'effort', 'velocity')))
    assert all(len(values) == 1 for values in found.values()), found
    return LegLimits(**{kind: JointLimit(*values.pop()) for kind, values in found.items()})


def unreachable(geometry: Geometry) -> list[tuple[int, float, float, float]]:
    """Return the (leg, x, y, dz) samples of the turn workspace the IK cannot reach.

    ``dz`` is the foot's height above the standing ground plane: from the step height below
    it to the step height plus the lift height above it (the top of a swing).
    """
    kinematics = LegKinematics(geometry, limits=urdf_limits(geometry))
    samples = []
    for leg in range(6):
        x_min, x_max, y_min, y_max = geometry.turn_workspace(leg)
        samples.append([(x, y, dz) for x in np.linspace(x_min, x_max, 11)
                        for y in np.linspace(y_min, y_max, 9)
                        for dz in np.linspace(-geometry.max_step_height,
                                              geometry.max_step_height + geometry.lift_height,
                                              8)])
    misses = []
    # Each leg's inverse kinematics is its own (a row of solve's answer): every leg is moved
    # to its own sample at once.
    for index in range(len(samples[0])):
        feet = kinematics.standing_feet()
        for leg in range(6):
            x, y, dz = samples[leg][index]
            feet[leg] = (x, y, feet[leg, 2] + dz)
        reached = kinematics.solve(feet)[1]
        misses += [(leg, index) for leg in range(6) if not reached[leg]]
    return [(leg, *(float(v) for v in samples[leg][index])) for leg, index in sorted(misses)]


def test_the_urdf_joints_reach_the_whole_turn_workspace():
    assert unreachable(Geometry()) == []


def test_a_wider_turn_workspace_is_not_reachable():
    # The check can fail: 4 cm further out the legs no longer reach the lowered feet.
    assert unreachable(Geometry(turn_outer_reach=0.12))


def test_the_turn_workspace_contains_the_straight_walk_workspace():
    g = Geometry()
    for leg in range(6):
        x_min, x_max, y_min, y_max = g.turn_workspace(leg)
        back, front = g.workspace(leg)
        assert (x_min, x_max) == (back, front)
        nominal = g.side(leg) * g.foot_y
        assert y_min <= nominal - g.lateral_reach and nominal + g.lateral_reach <= y_max


# -- turns in the kinematic backend and the interlock --------------------------------------------
def quarter_turn(model: WalkingModel) -> tuple[float, list[TurnStep]]:
    """Return the target yaw and the steps of a 90 degree turn from the model's start stance."""
    state = model.initial_state()
    target = model.start.yaw + math.pi / 2
    return target, plan_turn(model.terrain, model.geometry, model.body_pose(state),
                             model.feet_points(state), target)


def test_a_quarter_turn_in_the_kinematic_backend_starts_the_next_segment(flat_model):
    target, steps = quarter_turn(flat_model)
    backend = KinematicBackend(flat_model)
    for step in steps:
        outcome = backend.execute_turn_step(step)
        assert outcome.executed, outcome.reason
        assert outcome.margin >= flat_model.geometry.stability_margin
        assert outcome.extras['turn'] == 'true'
        assert not outcome.forbidden_contact
    start = flat_model.start
    following = WalkingModel(flat_model.terrain, flat_model.geometry,
                             start=Pose2D(start.x, start.y, target))
    backend.set_model(following)
    x, y, _ = backend.body_position
    assert following.state_from_feet((x, y), backend.feet) == following.initial_state()
    assert backend.model_state() == following.initial_state()
    assert backend.body_rpy[2] == pytest.approx(target)
    # The next segment walks on in the new heading, to +y.
    transition = following.step(following.initial_state(), TRIPOD_A)
    outcome = backend.execute(decision_from_transition(following, transition, step=0))
    assert outcome.executed, outcome.reason
    assert outcome.body_displacement[1] == pytest.approx(transition.advance)
    assert transition.advance > 0


def test_set_model_refuses_another_terrain(flat_model):
    backend = KinematicBackend(flat_model)
    with pytest.raises(ValueError, match='terrain'):
        backend.set_model(WalkingModel(flat_terrain(cols=120)))


def rotated_stance(model: WalkingModel, offset: float) -> np.ndarray:
    """Return the nominal feet, map frame, seen from the start pose turned by ``offset``."""
    g, start = model.geometry, model.start
    pose = Pose2D(start.x, start.y, start.yaw + offset)
    return np.array([(*to_map(g.nominal_foot(leg), pose), 0.0) for leg in range(6)])


def test_a_stance_foot_leaving_its_workspace_mid_rotation_is_refused(flat_model):
    # Every foot 6 degrees ahead of nominal, L2 far out: turning 12 degrees brings each
    # back to 6 degrees behind; L2 is inside its workspace at both ends, not in between.
    g, start = flat_model.geometry, flat_model.start
    feet = rotated_stance(flat_model, math.radians(6.0))
    feet[3, :2] = to_map((-0.04, g.foot_y + g.turn_outer_reach - 0.001), Pose2D(
        start.x, start.y, start.yaw))
    step = TurnStep(lifted=(), body_before=start,
                    body_after=Pose2D(start.x, start.y, start.yaw + math.radians(12.0)),
                    feet_before=tuple(map(tuple, feet)), feet_after=tuple(map(tuple, feet)),
                    margin=0.1)
    strict = SafetyInterlock(flat_model, workspace_tolerance=0.0)
    verdict = strict.check_turn(step, feet=feet, body_xy=(start.x, start.y), yaw=start.yaw)
    assert not verdict.ok and verdict.check == 'workspace'
    assert 'L2' in verdict.reason and 'during the rotation' in verdict.reason
    without_l2 = strict.check_turn(dataclasses.replace(step, lifted=(3,)), feet=feet,
                                   body_xy=(start.x, start.y), yaw=start.yaw)
    assert without_l2.check != 'workspace', without_l2.reason


def unsafe_turn_steps(model: WalkingModel, steps: list[TurnStep]):
    """Yield (name, step, expected check) of turn steps the interlock must refuse."""
    first = steps[0]
    start = first.body_before
    lifted = first.lifted[0]
    inward = list(first.feet_after)
    x, y, z = inward[lifted]
    inward[lifted] = (x + 0.1 * (start.x - x) / 0.42, y + 0.1 * (start.y - y) / 0.42, z)
    yield 'target outside the workspace', dataclasses.replace(
        first, feet_after=tuple(inward)), 'workspace'
    yield 'four legs lifted', dataclasses.replace(first, lifted=(0, 1, 2, 3)), 'support'
    yield 'the right legs lifted', dataclasses.replace(
        first, lifted=(0, 2, 4), body_after=start, feet_after=first.feet_before), 'stability'
    yield 'stale start heading', dataclasses.replace(
        first, body_before=Pose2D(start.x, start.y, start.yaw + 0.3)), 'stance'
    yield 'body centre moves', dataclasses.replace(
        first, body_after=Pose2D(start.x + 0.05, start.y, first.body_after.yaw)), 'malformed'
    yield 'stance feet carried out of their workspace', dataclasses.replace(
        first, lifted=(), feet_after=first.feet_before,
        body_after=Pose2D(start.x, start.y, start.yaw + math.radians(40))), 'workspace'


@pytest.mark.parametrize('name', ['target outside the workspace', 'four legs lifted',
                                  'the right legs lifted', 'stale start heading',
                                  'body centre moves',
                                  'stance feet carried out of their workspace'])
def test_unsafe_turn_steps_are_refused_and_move_nothing(flat_model, name):
    _, steps = quarter_turn(flat_model)
    cases = {case: (step, check) for case, step, check in unsafe_turn_steps(flat_model, steps)}
    step, check = cases[name]
    backend = KinematicBackend(flat_model)
    feet, body = backend.feet, backend.body_pose
    outcome = backend.execute_turn_step(step)
    assert not outcome.executed
    assert outcome.refused_by == check, outcome.reason
    assert outcome.reason.startswith('interlock: ')
    assert backend.feet == feet and backend.body_pose == body


def test_a_swing_target_near_a_mine_is_refused(flat_model):
    _, steps = quarter_turn(flat_model)
    leg = steps[0].lifted[0]
    x, y, _ = steps[0].feet_after[leg]
    mined = WalkingModel(mined_terrain([(x + 0.03, y, 0.01)]), flat_model.geometry)
    assert mined.initial_state() == flat_model.initial_state()
    backend = KinematicBackend(mined)
    outcome = backend.execute_turn_step(steps[0])
    assert not outcome.executed and outcome.refused_by == 'foothold'
    assert 'safety margin' in outcome.reason or 'forbidden' in outcome.reason


@functools.lru_cache(maxsize=1)
def mined_turn() -> tuple[WalkingModel, tuple[TurnStep, ...]]:
    """Return a model among a few mines and the steps of a quarter turn there (planned once)."""
    terrain = mined_terrain([(0.78, 0.97, 0.03), (0.28, 0.22, 0.02), (0.88, 0.38, 0.03),
                             (0.18, 0.92, 0.025), (0.60, 1.02, 0.02)])
    model = WalkingModel(terrain)
    _, steps = quarter_turn(model)
    return model, tuple(steps)


def plain_gap(terrain, x: float, y: float, foot_radius: float) -> float:
    """Return the gap from a pad at (x, y) to non-SAFE squares, mine discs and the map edge."""
    res = terrain.resolution
    u, v = x - terrain.origin.x, y - terrain.origin.y  # the sim terrains are not rotated
    nearest = min(u, v, terrain.cols * res - u, terrain.rows * res - v)
    rows, cols = np.nonzero(terrain.classes != 0)
    if rows.size:
        ex = np.maximum(np.maximum(cols * res - u, u - (cols + 1) * res), 0.0)
        ey = np.maximum(np.maximum(rows * res - v, v - (rows + 1) * res), 0.0)
        nearest = min(nearest, float(np.hypot(ex, ey).min()))
    for mine in terrain.mines:
        nearest = min(nearest, math.hypot(x - mine.x, y - mine.y) - mine.radius)
    return nearest - foot_radius


def plain_margin(points, com) -> float:
    """Return the margin of ``com`` in the convex hull of ``points``, trying every edge."""
    best, found = math.inf, False
    for i, a in enumerate(points):
        for b in points[i + 1:]:
            length = math.hypot(b[0] - a[0], b[1] - a[1])
            if length < 1e-12:
                continue
            sides = [((b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])) / length
                     for p in list(points) + [com]]
            for sign in (1.0, -1.0):
                if all(sign * d >= -1e-12 for d in sides[:-1]):
                    found = True
                    best = min(best, sign * sides[-1])
    return best if found else -math.inf


def local(point, pose: Pose2D) -> tuple[float, float]:
    """Return a map point in the body frame of ``pose``."""
    dx, dy = point[0] - pose.x, point[1] - pose.y
    return (math.cos(pose.yaw) * dx + math.sin(pose.yaw) * dy,
            -math.sin(pose.yaw) * dx + math.cos(pose.yaw) * dy)


def outside(geometry: Geometry, leg: int, point) -> float:
    """Return how far a body-frame point lies outside the leg's turn workspace."""
    x_min, x_max, y_min, y_max = geometry.turn_workspace(leg)
    return max(0.0, x_min - point[0], point[0] - x_max, y_min - point[1], point[1] - y_max)


@settings(max_examples=80, deadline=None)
@given(index=st.integers(0, 6), leg_pick=st.integers(0, 5),
       dx=st.just(0.0) | st.floats(-0.12, 0.12), dy=st.just(0.0) | st.floats(-0.12, 0.12),
       rotation=st.none() | st.just(0.0) | st.floats(-0.6, 0.6),
       other_lift=st.none() | st.sets(st.integers(0, 5), min_size=1, max_size=4))
def test_the_interlock_passes_no_unsafe_turn_step(index, leg_pick, dx, dy, rotation,
                                                  other_lift):
    # Planned steps, perturbed: a swing target moved, another rotation (None: as planned),
    # maybe other legs lifted instead (each put down where it stood, but the moved one).
    model, steps = mined_turn()
    g, terrain = model.geometry, model.terrain
    step = steps[index % len(steps)]
    lifted = sorted(other_lift) if other_lift is not None else list(step.lifted)
    leg = lifted[leg_pick % len(lifted)]
    after = list(step.feet_after if other_lift is None else step.feet_before)
    x, y = after[leg][0] + dx, after[leg][1] + dy
    after[leg] = (x, y, terrain.elevation_at(x, y))
    yaw = step.body_after.yaw if rotation is None else step.body_before.yaw + rotation
    body_after = Pose2D(step.body_after.x, step.body_after.y, yaw)
    forged = dataclasses.replace(step, lifted=tuple(lifted), feet_after=tuple(after),
                                 body_after=body_after)
    interlock = SafetyInterlock(model)
    feet = np.array(step.feet_before)
    start = step.body_before
    verdict = interlock.check_turn(forged, feet=feet, body_xy=(start.x, start.y),
                                   yaw=start.yaw)
    if not verdict.ok:
        assert verdict.reason and verdict.check
        return
    stance = [k for k in range(6) if k not in lifted]
    assert len(stance) >= 3
    for k in lifted:
        fx, fy, _ = forged.feet_after[k]
        assert plain_gap(terrain, fx, fy, g.foot_radius) >= g.safety_margin - 1e-9
        assert outside(g, k, local((fx, fy), body_after)) <= 1e-9
    rotation = math.remainder(body_after.yaw - start.yaw, math.tau)
    for j in range(201):
        pose = Pose2D(start.x, start.y, start.yaw + rotation * j / 200)
        assert plain_margin([tuple(feet[k, :2]) for k in stance],
                            (pose.x, pose.y)) >= g.stability_margin - 1e-9
        for k in stance:
            assert outside(g, k, local(feet[k], pose)) <= interlock.workspace_tolerance + 1e-9


# -- PyBullet ------------------------------------------------------------------------------------
def test_a_quarter_turn_in_pybullet_from_a_measured_stance(flat_model):
    # As a route walks: straight steps, then a turn planned from the measured stance.
    g = flat_model.geometry
    with make_backend('pybullet', flat_model) as backend:
        for step, action in enumerate((TRIPOD_A, TRIPOD_B_ACTION)):
            transition = flat_model.step(backend.model_state(), action)
            decision = decision_from_transition(flat_model, transition, step=step)
            assert backend.execute(decision).executed
        body = backend.body_pose
        target = body.yaw + math.pi / 2
        steps = plan_turn(flat_model.terrain, g, body, backend.feet, target)
        assert len(steps) <= 12
        for step in steps:
            outcome = backend.execute_turn_step(step)
            assert outcome.executed, outcome.reason
            assert not outcome.forbidden_contact and not outcome.body_contact
            assert not outcome.ik_failures, outcome.ik_failures
            assert max(outcome.foot_errors) <= FOOT_TOLERANCE, outcome.foot_errors
            assert outcome.margin >= g.stability_margin
            assert abs(math.remainder(outcome.body_rpy[2] - step.body_after.yaw,
                                      math.tau)) <= YAW_TOLERANCE
        following = WalkingModel(flat_model.terrain, g, start=Pose2D(body.x, body.y, target))
        backend.set_model(following)
        x, y, _ = backend.body_position
        assert following.state_from_feet((x, y), backend.feet) == following.initial_state()
        assert backend.model_state() == following.initial_state()
        transition = following.step(following.initial_state(), TRIPOD_A)
        outcome = backend.execute(decision_from_transition(following, transition, step=0))
        assert outcome.executed, outcome.reason
        assert outcome.body_displacement[1] == pytest.approx(transition.advance, abs=0.01)
