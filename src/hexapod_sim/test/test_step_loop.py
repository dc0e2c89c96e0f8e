"""The sim's step loop without ROS: which decisions it executes, when it stops, what it reports."""

from __future__ import annotations

from dataclasses import dataclass, replace
import math

import numpy as np
import pytest

from hexapod_msgs_py.domain import GaitDecision, LegState
from hexapod_sim.execution.joint_trajectory import JointTrajectoryPlan
from hexapod_sim.execution.outcome import SimOutcome
from hexapod_sim.execution.sensors import SensorReport
from hexapod_sim.execution.step_loop import StanceReport, START_SWEEPS, StepLoop
from hexapod_sim.execution.walk import decision_from_transition, greedy_choice
from hexapod_sim.node_params import default_values, PARAMS
from hexapod_terrain.grid import Terrain
from hexapod_terrain.mapping.online import OnlineMap
from sim_terrains import flat_terrain, mined_terrain


@dataclass
class FakeTerrain:
    """The terrain as the node's assembler would hold it."""

    terrain: Terrain | None = None
    stamp_ns: int | None = None
    epoch_ns: int | None = None
    new_walk: bool = False


class Clock:
    """A nanosecond clock the test moves by hand."""

    def __init__(self, now_ns: int = 10_000) -> None:
        """Start at ``now_ns``."""
        self.now_ns = now_ns

    def __call__(self) -> int:
        """Return the current time."""
        return self.now_ns


class Harness:
    """A step loop on a kinematic undercarriage, with its log lines and a hand clock."""

    def __init__(self, terrain: Terrain | None = None, **values) -> None:
        """Build the loop with the default parameters overridden by ``values``."""
        self.lines: list[tuple[str, str]] = []
        self.clock = Clock()
        self.source = FakeTerrain(terrain or flat_terrain(), stamp_ns=1_000, epoch_ns=1_000,
                                  new_walk=True)
        # The sensors' reports are tested apart (test_sensors.py): off unless asked for.
        self.loop = StepLoop({**default_values(), 'backend': 'kinematic', 'sensing': False,
                              **values},
                             self.source, clock_ns=self.clock,
                             log=lambda level, text: self.lines.append((level, text)))

    def logged(self, level: str, text: str) -> bool:
        """Return whether a line at ``level`` containing ``text`` was logged."""
        return any(lv == level and text in line for lv, line in self.lines)

    def start(self) -> list:
        """Take the terrain with no planner up; return the publications."""
        return self.loop.on_terrain(planner_up=False)

    def best(self, step: int | None = None, stamp_ns: int | None = None) -> GaitDecision:
        """Return the greedy decision for the current stance (or one naming another stance)."""
        backend = self.loop.backend
        model = backend.model
        state = backend.model_state()
        transition = greedy_choice(model, state, model.evaluate_all(state))
        return decision_from_transition(
            model, transition, step=self.loop.step if step is None else step,
            stamp_ns=self.loop.stamp_ns if stamp_ns is None else stamp_ns)

    def walk(self, steps: int) -> list[StanceReport]:
        """Decide greedily ``steps`` times; return the stance reports."""
        reports = []
        for _ in range(steps):
            self.clock.now_ns += 1_000
            reports += [p for p in self.loop.decide(self.best()) if isinstance(p, StanceReport)]
        return reports


def _reports(publications: list) -> list[StanceReport]:
    return [p for p in publications if isinstance(p, StanceReport)]


def test_default_values_are_the_declared_parameters_and_pass_their_own_checks():
    values = default_values()
    assert list(values) == [p.name for p in PARAMS]
    assert all(not p.check(values[p.name]) for p in PARAMS)
    assert StepLoop(values, FakeTerrain(), clock_ns=Clock()).check_params({}) == ''


def test_nothing_is_built_before_the_terrain_and_the_initial_stance_is_reported():
    run = Harness()
    assert run.loop.backend is None
    early = GaitDecision(step=0, stamp_ns=1, lift=(True,) + (False,) * 5,
                         targets=((0.0, 0.0, 0.0),) * 6, body_advance=0.0, method='test')
    assert run.loop.decide(early) == []
    assert run.logged('debug', 'kept a gait decision until the terrain is in')
    [report] = run.start()
    outcome = report.outcome
    assert outcome.reason == 'reset: initial stance' and not outcome.executed
    assert report.new_stance and report.own_joints
    assert run.logged('info', "kinematic undercarriage ready on terrain 'flat'")
    # The stance is stamped with the clock and named in the extras for the next decision.
    assert run.loop.stamp_ns == report.stamp_ns == outcome.stamp_ns == run.clock.now_ns
    assert outcome.extras['next_step'] == '0'
    assert outcome.extras['next_stamp_ns'] == str(run.clock.now_ns)
    assert outcome.extras['walk_epoch_ns'] == '1000' and outcome.extras['walk_ended'] == ''
    assert len(report.joint_names) == len(report.joint_positions) == 18
    # The early decision answered no stance of this walk: it was dropped, not executed.
    assert run.loop.step == 0 and run.loop.early is None


def test_an_early_decision_that_answers_the_first_stance_is_executed_once_it_is_up():
    run = Harness()
    probe = Harness()
    probe.start()
    run.loop.decide(probe.best())  # stamped as the first stance will be: same clock
    publications = run.start()
    assert [type(p) for p in publications] == [StanceReport, JointTrajectoryPlan, StanceReport]
    assert publications[-1].outcome.executed and run.loop.step == 1


def test_a_decision_executes_only_if_it_answers_the_current_stance():
    run = Harness()
    run.start()
    stale = run.best(stamp_ns=run.loop.stamp_ns - 1)
    assert run.loop.decide(stale) == []
    assert run.logged('warning', 'dropped a stale gait decision: it answers step 0')
    # A decision from before the walk began is expected after a reset: info, not a warning.
    run.loop.decide(run.best(stamp_ns=500))
    assert run.logged('info', 'dropped a stale gait decision: it answers step 0 (stamp 500)')
    assert run.loop.step == 0
    run.clock.now_ns += 5
    trajectory, report = run.loop.decide(run.best())
    assert isinstance(trajectory, JointTrajectoryPlan)  # the planned motion goes out first
    assert report.outcome.executed and report.new_stance and run.loop.step == 1
    assert report.outcome.extras['next_step'] == '1'
    assert run.loop.stamp_ns == report.stamp_ns == run.clock.now_ns
    assert report.speed == pytest.approx(report.outcome.body_advance / 1.0)
    assert float(report.outcome.extras['reward']) >= 0.0
    # The same decision again answers a stance that is gone.
    assert run.loop.decide(run.best(step=0, stamp_ns=report.stamp_ns - 5)) == []


def test_without_a_listener_no_joint_trajectory_is_sampled():
    run = Harness()
    run.start()
    run.loop.wants_trajectory = lambda: False
    run.clock.now_ns += 5
    [report] = run.loop.decide(run.best())
    assert isinstance(report, StanceReport) and report.outcome.executed


def test_a_refused_decision_moves_nothing_and_keeps_the_stance_and_its_stamp():
    run = Harness(mined_terrain([(0.9, 0.6, 0.05)]))
    run.start()
    stamp = run.loop.stamp_ns
    good = run.best()
    lifted = good.lift.index(True)
    targets = list(good.targets)
    targets[lifted] = (0.9, 0.6, 0.0)  # on the mine
    run.clock.now_ns += 1_000
    [report] = run.loop.decide(replace(good, targets=tuple(targets)))
    assert not report.outcome.executed and not report.new_stance
    assert report.outcome.reason.startswith('interlock:')
    assert run.logged('warning', 'decision for step 0 refused: interlock:')
    assert run.loop.step == 0 and run.loop.stamp_ns == stamp
    assert report.outcome.stamp_ns == stamp  # it answers the decision's stance
    assert run.loop.decide(good)[-1].outcome.executed


def test_the_walk_stops_at_the_step_budget_and_ignores_later_decisions():
    run = Harness(max_steps=3)
    run.start()
    reports = run.walk(3)
    assert [r.outcome.executed for r in reports] == [True] * 3
    assert run.loop.finished == 'step budget of 3 used up'
    assert reports[-1].outcome.extras['walk_ended'] == 'step budget of 3 used up'
    assert run.logged('info', 'walk ended after 3 steps: step budget of 3 used up')
    assert run.loop.decide(run.best()) == []
    assert run.logged('info', 'ignored a gait decision: the walk has ended')
    assert run.loop.step == 3


def test_the_walk_stops_at_the_goal():
    run = Harness(flat_terrain(cols=70), max_steps=200)
    run.start()
    for _ in range(100):
        if run.loop.finished:
            break
        run.walk(1)
    assert run.loop.finished == 'goal reached', run.lines[-3:]
    assert run.loop.step < 100


def test_equal_or_live_parameters_rebuild_nothing_and_others_keep_the_stance():
    run = Harness()
    run.start()
    run.walk(2)
    backend, feet = run.loop.backend, run.loop.backend.feet
    assert run.loop.set_params(dict(run.loop.values)) == []
    assert run.loop.set_params({'max_steps': 50}) == []
    assert run.loop.backend is backend and run.loop.values['max_steps'] == 50
    assert run.loop.set_params({'detect_deadlock': False}) == []  # kept: nothing to announce
    assert run.loop.backend is not backend and run.loop.step == 2
    assert np.allclose(run.loop.backend.feet, feet)
    assert run.logged('info', 'parameters detect_deadlock changed: rebuilt in the current '
                              'stance 2')
    assert 'backend' in run.loop.check_params({'backend': 'warp'})
    assert run.loop.check_params({'geometry_file': '/no/such/geometry.yaml'})


def test_more_forbidden_cells_keep_the_stance_and_a_new_walk_starts_again():
    run = Harness()
    run.start()
    run.walk(2)
    run.source.terrain = mined_terrain([(2.6, 0.2, 0.03)])
    run.source.new_walk = False
    [report] = run.loop.on_terrain(planner_up=True)
    assert report.outcome.reason == 'reset: stance 2 kept on the updated terrain'
    assert run.loop.step == 2 and run.loop.model.terrain.name == 'mined'
    run.source.new_walk = True
    [report] = run.loop.on_terrain(planner_up=True)
    assert report.outcome.reason == 'reset: initial stance' and run.loop.step == 0


def test_a_restarted_sim_waits_for_the_planner_and_resumes_its_stance():
    walked = Harness()
    walked.start()
    walked.walk(2)
    model, state = walked.loop.model, walked.loop.backend.model_state()
    p, r = model.leg_state(state)
    pose = model.body_pose(state)
    heard = LegState(step=2, stamp_ns=5_000, p=p, r=r, feet=model.feet_points(state),
                     body=(pose.x, pose.y, pose.yaw))
    run = Harness()
    assert run.loop.on_terrain(planner_up=True) == [] and run.loop.awaiting_resume
    assert run.loop.backend is None
    run.loop.hear(heard)
    run.loop.hear(replace(heard, step=1, stamp_ns=4_000))  # older: replayed history
    [report] = run.loop.end_resume_wait()
    assert report.outcome.reason == 'reset: resumed stance 2'
    assert (run.loop.step, run.loop.stamp_ns) == (2, 5_000)  # the planner's stance stamp
    assert report.outcome.extras['next_stamp_ns'] == '5000'
    assert not run.loop.awaiting_resume and run.loop.end_resume_wait() == []


def test_a_leg_state_stamped_ahead_of_the_clock_is_never_resumed_from():
    # Issue 17: the planner's leg states carry the simulator's own stance stamps; one stamped
    # ahead of the simulator's clock was forged, and a restart must not resume from it.
    run = Harness()
    heard = LegState(step=0, stamp_ns=1_000, p=(0.0,) * 6, r=(0.5,) * 6,
                     feet=((0.0, 0.0, 0.0),) * 6, body=(0.0, 0.0, 0.0))
    assert run.loop.hear(heard, now_ns=2_000)
    assert not run.loop.hear(replace(heard, step=999, stamp_ns=6_000), now_ns=2_000)
    assert run.loop.heard.step == 0


def test_a_route_walk_waits_for_its_route_and_an_empty_route_ends_it():
    run = Harness(follow_route=True)
    assert run.start() == []
    assert run.logged('info', 'waiting for the route on /hexapod/route')
    assert run.loop.decide(run.best()) == []
    assert run.logged('info', 'dropped a gait decision: waiting for the route')
    [report] = run.loop.set_route([])
    assert report.outcome.reason == 'reset: no route' and run.loop.finished == 'no route'
    assert run.logged('error', 'no route to the goal line: the walk does not start')


def test_a_route_walk_starts_on_segment_0_when_the_route_starts_at_the_start_pose():
    run = Harness(follow_route=True)
    run.start()
    start = run.loop.model.start
    assert run.loop.set_route([(start.x + 0.5, start.y, 0.0, 1.0)]) == []  # another terrain's
    [report] = run.loop.set_route([(start.x, start.y, 0.0, 2.0)])
    assert report.outcome.reason == 'reset: route segment 0'
    assert report.outcome.extras['segment'] == '0'
    assert run.loop.decide(run.best())[-1].outcome.executed


def test_the_trajectory_backend_takes_a_step_only_once_the_controller_reached_its_end():
    run = Harness(backend='trajectory', feedback_timeout=2.0)
    [report] = run.start()
    assert not report.own_joints  # the controller reports the joints
    [trajectory] = run.loop.decide(run.best())
    assert run.loop.step == 0 and run.loop.pending is not None
    assert run.loop.decide(run.best()) == []
    assert run.logged('warning', 'the previous step is still being executed')
    assert run.loop.joint_states(trajectory.joint_names, [0.0] * 18) == []
    [report] = run.loop.joint_states(trajectory.joint_names, trajectory.positions[-1])
    assert report.outcome.executed and run.loop.step == 1 and run.loop.pending is None
    # Without feedback, the step is refused once the timeout has run out; nothing moved.
    feet = run.loop.backend.feet
    run.loop.decide(run.best())
    assert run.loop.check_feedback() == []
    run.clock.now_ns += 3 * 10 ** 9
    [report] = run.loop.check_feedback()
    assert not report.outcome.executed and run.loop.step == 1
    assert 'no joint states on /hexapod/joint_states within 2 s' in report.outcome.reason
    assert run.logged('error', 'step 1 not executed: trajectory: no joint states')
    assert run.loop.backend.feet == feet


def test_a_margin_physics_could_not_measure_goes_out_finite_with_a_note():
    run = Harness()
    run.start()
    backend = run.loop.backend
    execute = backend.execute

    def no_support(decision: GaitDecision) -> SimOutcome:
        return replace(execute(decision), margin=-math.inf)

    backend.execute = no_support
    report = run.loop.decide(run.best())[-1]
    assert math.isfinite(report.outcome.margin) and report.outcome.margin <= 0.0
    assert report.outcome.extras['margin_note'] == 'fewer than three feet in contact'


def test_the_sim_plans_with_the_given_tolerance_and_warns_below_its_backends():
    exact = Harness()
    exact.start()
    assert exact.loop.model.geometry.placement_tolerance == 0.0
    assert not any(level == 'warning' for level, _ in exact.lines)
    given = Harness(placement_tolerance=0.01)
    given.start()
    assert given.loop.model.geometry.placement_tolerance == 0.01
    assert given.logged('info', 'placement tolerance 10 mm')
    assert given.loop.check_params({'placement_tolerance': 0.0}).startswith(
        'placement_tolerance: the walking model must be the same')
    low = Harness(backend='pybullet', placement_tolerance=0.0)
    try:
        low.start()
        assert low.logged('warning', 'below the pybullet backend measured 0.01 m')
    finally:
        low.loop.backend.close()


def test_a_sensed_walk_sweeps_the_truth_and_holds_a_decision_until_the_map_has_its_sweep():
    truth = FakeTerrain(flat_terrain(), stamp_ns=1_000, epoch_ns=1_000, new_walk=True)
    sensed, clock, lines = FakeTerrain(), Clock(), []
    loop = StepLoop({**default_values(), 'backend': 'kinematic', 'map': 'sensed'}, sensed,
                    clock_ns=clock, log=lambda level, text: lines.append(text), truth=truth)
    online = OnlineMap()
    online.start_epoch(truth.terrain, 1_000)  # the mapping node's core

    def fuse(publications) -> bool:
        fused = False
        for item in publications:
            if isinstance(item, SensorReport):
                online.add('detections', item.stamp_ns, item.detections)
                online.add('depth', item.stamp_ns, tuple(item.depth.T))
                fused |= online.add('footprint', item.stamp_ns, item.footprint)
            elif isinstance(item, StanceReport) and item.new_stance:
                fused |= online.add_feet(item.stamp_ns, item.feet)
        return fused

    def deliver(*, new_walk: bool = False) -> list:
        sensed.terrain, sensed.stamp_ns = online.terrain(), online.stamp_ns
        sensed.epoch_ns, sensed.new_walk = 1_000, new_walk
        return loop.on_terrain(planner_up=False)

    swept = loop.on_truth()
    assert [type(p) for p in swept] == [SensorReport] * START_SWEEPS and loop.backend is None
    assert fuse(swept)
    start = deliver(new_walk=True)
    assert [p.outcome.reason for p in start if isinstance(p, StanceReport)] == [
        'reset: initial stance']
    assert not [p for p in start if isinstance(p, SensorReport)]  # a reset sweeps nothing new
    fuse(start)
    clock.now_ns += 1_000

    def best() -> GaitDecision:
        model, state = loop.backend.model, loop.backend.model_state()
        transition = greedy_choice(model, state, model.evaluate_all(state))
        return decision_from_transition(model, transition, step=loop.step,
                                        stamp_ns=loop.stamp_ns)

    first = loop.decide(best())
    assert [p.outcome.executed for p in first if isinstance(p, StanceReport)] == [True]
    assert len([p for p in first if isinstance(p, SensorReport)]) == 1
    assert loop.map_behind()
    # The next decision answers the new stance, but the map lacks that stance's sweep: held.
    clock.now_ns += 1_000
    second = best()
    assert loop.decide(second) == [] and loop.held is second
    assert loop.release_held() == []
    assert fuse(first)
    sensed.stamp_ns = online.stamp_ns  # the map of the sweep is in (its content unchanged)
    released = loop.release_held()
    assert [p.outcome.executed for p in released if isinstance(p, StanceReport)] == [True]
    assert loop.held is None and loop.step == 2
    # The sim kept its own evidence: the ground its detector swept, nothing beyond it.
    assert loop.hazards.sensing and loop.hazards.why_not(4.0, 0.6)
