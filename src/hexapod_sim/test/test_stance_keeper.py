"""Which stance a rebuilt or restarted undercarriage keeps (pure, no ROS)."""

from __future__ import annotations

from hexapod_msgs_py.domain import LegState
from hexapod_planner.model import WalkingModel
from hexapod_sim.execution.stance_keeper import (changed_values, choose_stance, keep_stance,
                                                 needs_rebuild, resume_stance)
from sim_terrains import flat_terrain, mined_terrain


def _walked(model, steps=3):
    state = model.initial_state()
    for _ in range(steps):
        state = max((t for t in model.evaluate_all(state) if t.moved),
                    key=lambda t: t.advance).next_state
    return state


def test_a_reload_of_equal_values_changes_nothing_and_live_keys_need_no_rebuild():
    current = {'step_duration': 1.0, 'max_steps': 200, 'backend': 'kinematic'}
    assert changed_values(current, dict(current)) == {}
    assert changed_values(current, {'step_duration': 2.0}) == {'step_duration': 2.0}
    assert not needs_rebuild({'max_steps': 10}) and needs_rebuild({'step_duration': 2.0})


def test_the_stance_is_kept_on_a_terrain_that_still_allows_it_and_not_on_a_mine():
    model = WalkingModel(flat_terrain())
    state = _walked(model)
    feet, body = model.feet_points(state), model.body_pose(state)
    kept = keep_stance(WalkingModel(flat_terrain()), (body.x, body.y), feet)
    assert kept.state == state and not kept.reason
    x, y, _ = feet[2]
    mined = WalkingModel(mined_terrain([(x, y, 0.03)]))
    lost = keep_stance(mined, (body.x, body.y), feet)
    assert lost.state is None and 'foot 2 cannot stay' in lost.reason


def test_a_restart_resumes_only_a_stance_of_the_current_walk():
    model = WalkingModel(flat_terrain())
    state = _walked(model, 2)
    p, r = model.leg_state(state)
    pose = model.body_pose(state)
    heard = LegState(step=2, stamp_ns=5_000, p=p, r=r, feet=model.feet_points(state),
                     body=(pose.x, pose.y, pose.yaw))
    assert resume_stance(model, heard, 4_000).state == state
    assert resume_stance(model, heard, 6_000).state is None
    assert resume_stance(model, None, 4_000).state is None


def test_choose_stance_keeps_resumes_or_starts_and_a_route_walk_starts_again():
    model = WalkingModel(flat_terrain())
    state = _walked(model, 2)
    feet, pose = model.feet_points(state), model.body_pose(state)
    was = ((pose.x, pose.y, 0.2), feet)
    assert choose_stance(model, was=was, first_build=False, heard=None,
                         epoch_ns=None).state == state
    assert choose_stance(model, was=None, first_build=False, heard=None,
                         epoch_ns=None).state is None
    routed = choose_stance(model, was=was, first_build=False, heard=None, epoch_ns=None,
                           follow_route=True)
    assert routed.state is None and 'route' in routed.reason
