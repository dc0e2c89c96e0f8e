"""The walking model's transition, leg state, discretisation and deadlock detection."""

import math

import pytest

from hexapod_msgs_py.legs import NUM_LEGS
from hexapod_planner.actions import TRIPOD_A, TRIPOD_B
from hexapod_planner.geometry import Geometry
from hexapod_planner.model import Discretisation, InadmissibleAction, WalkingModel
from hexapod_planner.tripod import cyclic_tripod_step
from hexapod_terrain.generators import generate
from hexapod_terrain.grid import CellClass
from planner_terrains import flat, with_mines


def greedy(model, state):
    return max(model.evaluate_all(state), key=lambda t: (t.reward, t.foot_progress, -t.action))


def test_start_stance_is_centred_and_stable():
    model = WalkingModel(flat())
    state = model.initial_state()
    p, r = model.leg_state(state)
    assert r == pytest.approx((0.5,) * NUM_LEGS)
    assert p == pytest.approx((model.geometry.workspace_length,) * NUM_LEGS)
    assert model.margin(state) >= model.geometry.stability_margin


def test_tripod_walk_on_flat_ground_advances_a_full_workspace_per_step():
    model = WalkingModel(flat())
    state = model.initial_state()
    first = greedy(model, state)
    assert first.action in (TRIPOD_A, TRIPOD_B)
    assert first.advance == pytest.approx(model.geometry.workspace_length / 2)
    state = first.next_state
    for _ in range(4):
        step = greedy(model, state)
        assert step.action in (TRIPOD_A, TRIPOD_B)
        assert step.advance == pytest.approx(model.geometry.workspace_length)
        assert step.reward == pytest.approx(step.advance)
        state = step.next_state


def test_reward_exponent():
    model = WalkingModel(flat(), reward_exponent=2.0)
    step = model.step(model.initial_state(), TRIPOD_A)
    assert step.reward == pytest.approx(step.advance ** 2)


def test_swing_feet_avoid_a_mine_and_its_margin():
    model0 = WalkingModel(flat())
    state = model0.initial_state()
    x, y, _ = model0.step(state, TRIPOD_A).next_state and model0.feet_points(
        model0.step(state, TRIPOD_A).next_state)[0]
    # Put a mine where R1 would land on clear ground.
    model = WalkingModel(with_mines([(x, y, 0.03)]))
    step = model.step(model.initial_state(), TRIPOD_A)
    fx, fy, _ = model.feet_points(step.next_state)[0]
    assert model.footholds.is_foothold(fx, fy)
    assert abs(fx - x) > 0.03 + 0.02 or abs(fy - y) > 0.03 + 0.02


def test_inadmissible_actions_are_refused():
    model = WalkingModel(flat())
    state = model.initial_state()
    both_front = 0b000011
    assert not model.admissible(state, both_front)
    with pytest.raises(InadmissibleAction):
        model.step(state, both_front)


def test_deadlock_at_a_cliff_is_detected_not_looped_on():
    terrain = flat()
    terrain.classes[:, 120:] = CellClass.HOLE          # no ground beyond x = 2.4 m
    model = WalkingModel(terrain)
    state = model.initial_state()
    assert not model.is_deadlock(state)
    for steps in range(200):
        if model.is_deadlock(state):
            break
        state = greedy(model, state).next_state
    assert model.is_deadlock(state) and steps < 200
    front = max(x for x, _, _ in model.feet_points(state))
    assert front < 2.4 - model.geometry.foot_radius


def test_discretisation_key_round_trip_and_bounds():
    d = Discretisation(p_levels=3, r_levels=4)
    levels = d.levels([0.0, 0.05, 0.1, 0.2, 0.19, 0.0], [0.0, 0.3, 0.5, 1.0, 0.99, 0.25], 0.2)
    assert levels == (0, 0, 1, 2, 2, 0, 0, 1, 2, 3, 3, 1)
    assert d.unpack(d.key(levels)) == levels
    with pytest.raises(ValueError, match='p_levels'):
        Discretisation(p_levels=0)


def test_state_from_feet_snaps_measured_feet():
    model = WalkingModel(flat())
    state = model.step(model.initial_state(), TRIPOD_A).next_state
    feet = [(x + 0.004, y - 0.003, z) for x, y, z in model.feet_points(state)]
    pose = model.body_pose(state)
    assert model.state_from_feet((pose.x + 0.003, pose.y), feet) == state
    with pytest.raises(ValueError, match='feet'):
        model.state_from_feet((pose.x, pose.y), feet[:5])


def test_cyclic_tripod_fails_on_a_mine_where_the_free_gait_walks_on():
    model0 = WalkingModel(flat())
    state = model0.initial_state()
    clear = cyclic_tripod_step(model0, state, 0)
    assert clear.failure == '' and clear.transition.advance > 0
    x, y, _ = model0.feet_points(clear.transition.next_state)[0]
    model = WalkingModel(with_mines([(x, y, 0.02)]))
    blocked = cyclic_tripod_step(model, model.initial_state(), 0)
    assert blocked.transition is None and blocked.failure.startswith('forbidden foothold: R1')
    free = greedy(model, model.initial_state())
    assert free.advance > 0


def test_each_track_sample_carries_the_elevation_under_its_foothold():
    terrain = generate('mixed:length=3.5', seed=2)
    model = WalkingModel(terrain, Geometry(), start=terrain.start_pose())
    start, step = model.start, model.step_size
    for leg, track in enumerate(model.tracks):
        nominal = model.geometry.side(leg) * model.geometry.foot_y
        for k, (valid, lateral, elevation) in enumerate(
                zip(track.valid, track.lateral, track.elevation)):
            s = (k - model.origin_index) * step
            u = nominal + lateral
            x = start.x + math.cos(start.yaw) * s - math.sin(start.yaw) * u
            y = start.y + math.sin(start.yaw) * s + math.cos(start.yaw) * u
            assert elevation == (terrain.elevation_at(x, y) if valid else 0.0), (leg, k)
    assert any(e != 0.0 for track in model.tracks for e in track.elevation)
