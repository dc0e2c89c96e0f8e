"""The whole graph as processes: the launcher's walks, a learner restart mid-walk, hexapod_echo.

A test node in the same private ROS domain listens to the step loop while the graph runs, so
the launcher's step log can be checked against the messages that actually went over the wire.
"""

import importlib.util
import json
import os
from pathlib import Path
import signal
import subprocess
import time

from diagnostic_msgs.msg import DiagnosticArray
import pytest
from std_srvs.srv import Trigger

from hexapod_msgs_py import names
from hexapod_msgs_py.conversions import (gait_decision_from_msg, leg_state_from_msg,
                                         step_outcome_from_msg)
from hexapod_msgs_py.legs import LEG_NAMES
from hexapod_msgs_py.qos import publisher_qos, qos_for_topic
from hexapod_planner.geometry import Geometry
from hexapod_planner.model import WalkingModel
from hexapod_sim.bringup.walk_log import read_log
from hexapod_sim.execution.landing import BACKEND_PLACEMENT_TOLERANCE
from hexapod_terrain.clearance import Clearance
from hexapod_terrain.generators import generate
from hexapod_terrain.grid import CellClass
from rosenv import child_pids, node_process, process_alive, REPO, ros_environment, VENV_BIN
from rosenv import wait_for

pytestmark = [pytest.mark.ros, pytest.mark.slow]

SPEC = 'minefield:length=2.5,density=4'
SEED = 7
PARAMS_FILE = REPO / 'src' / 'hexapod_sim' / 'config' / 'hexapod.yaml'


class StepLoopListener:
    """Keeps every leg state, decision and outcome the test node receives, in arrival order."""

    def __init__(self, probe):
        """Subscribe the probe to the three step-loop topics."""
        self.states, self.decisions, self.outcomes = [], [], []
        for topic, store, convert in ((names.LEG_STATE_TOPIC, self.states, leg_state_from_msg),
                                      (names.GAIT_DECISION_TOPIC, self.decisions,
                                       gait_decision_from_msg),
                                      (names.STEP_OUTCOME_TOPIC, self.outcomes,
                                       step_outcome_from_msg)):
            qos = qos_for_topic(topic)
            qos.depth = max(qos.depth, 100)  # keep every stance, not only the latest
            probe.node.create_subscription(
                DiagnosticArray, topic, lambda msg, s=store, c=convert: s.append(c(msg)), qos)

    def executed(self):
        """Return the executed outcomes, each once (a restarted node may replay history)."""
        unique = {}
        for outcome in self.outcomes:
            if outcome.executed:
                unique.setdefault(outcome.step, outcome)
        return [unique[step] for step in sorted(unique)]

    def last_step(self):
        """Return the step of the last executed outcome, or -1."""
        executed = self.executed()
        return executed[-1].step if executed else -1


def _run_launcher(probe, tmp_path, *args, timeout=150.0, compiled=False, picture=False):
    """Run ``hexapod_launch`` while the probe spins; return (code, output, children pids).

    ``compiled``: the launcher and the learner use numba's kernels (the planner and the sim
    never do, see hexapod_planner.jit.prefer).  ``picture``: draw the report's walk.png
    (a few seconds of CPU; one test checks it).
    """
    log = tmp_path / 'launcher.log'
    command = [str(VENV_BIN / 'hexapod_launch'), '--terrain', SPEC, '--seed', str(SEED),
               '--report', str(tmp_path / 'report'), '--pretrain-passes', '0',
               # Held up after the walk, so the test's listener hears the latched history
               # even when discovery is slower than a short walk.
               '--hold', '3', *([] if picture else ['--no-picture']), *args]
    children = set()
    with open(log, 'w') as out:
        proc = subprocess.Popen(command, stdout=out, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL,
                                env=ros_environment(_domain(), compiled=compiled))
        try:
            end = time.monotonic() + timeout
            while proc.poll() is None and time.monotonic() < end:
                children |= child_pids(proc.pid)
                probe.spin_for(0.1)
        finally:
            if proc.poll() is None:
                proc.send_signal(signal.SIGINT)
                proc.wait(20)
    probe.spin_for(0.3)
    return proc.returncode, log.read_text(), children


def _domain():
    return int(os.environ['ROS_DOMAIN_ID'])


def _processes_in_domain(domain_id):
    """Return pids (other than ours) whose environment puts them in ``domain_id``."""
    marker = f'ROS_DOMAIN_ID={domain_id}'.encode()
    found = []
    for entry in Path('/proc').iterdir():
        if not entry.name.isdigit() or int(entry.name) == os.getpid():
            continue
        try:
            environ = (entry / 'environ').read_bytes().split(b'\0')
        except OSError:
            continue
        if marker in environ and process_alive(int(entry.name)):
            found.append(int(entry.name))
    return found


def _check_no_orphans(children):
    deadline = time.monotonic() + 10.0
    while time.monotonic() < deadline:
        left = [pid for pid in children if process_alive(pid)] + _processes_in_domain(_domain())
        if not left:
            return
        time.sleep(0.2)
    details = {pid: Path(f'/proc/{pid}/cmdline').read_bytes().replace(b'\0', b' ')
               for pid in left if Path(f'/proc/{pid}').exists()}
    pytest.fail(f'processes left behind: {details}')


def _check_log_against_messages(records, listener):
    """Every executed step: its decision and leg state answered the stance that was current."""
    executed = listener.executed()
    logged = [r['step'] for r in records if r['outcome']['executed']]
    heard = [o.step for o in executed]
    # A listener that matched late (a loaded machine, a fast walk) hears the step topics' kept
    # history (their QoS depth: the current message only) and all that follows: a contiguous
    # tail of the log.
    kept = publisher_qos(names.STEP_OUTCOME_TOPIC).depth
    assert heard and heard == logged[len(logged) - len(heard):], (heard, logged)
    assert len(heard) >= min(len(logged), kept)
    resets = [o for o in listener.outcomes if o.reason.startswith('reset')]
    if heard[0] == logged[0]:
        assert resets, 'the reset outcome (the initial stance) never arrived'
        stance = (int(resets[0].extras['next_step']), int(resets[0].extras['next_stamp_ns']))
    else:
        stance = (executed[0].step, executed[0].stamp_ns)
    by_step = {r['step']: r for r in records}
    # The leg state keeps only the current stance for a late subscriber: the listener hears
    # every stance from the one that was current when it matched the planner.
    assert listener.states, 'no leg state heard'
    first_state = min(s.step for s in listener.states)
    assert listener.decisions, 'no gait decision heard'
    first_decision = min(d.step for d in listener.decisions)
    for outcome in executed:
        # The decision executed answered the current stance, never an older one.
        assert (outcome.step, outcome.stamp_ns) == stance
        # The decision topic also keeps only the latest for a late subscriber.
        assert outcome.step < first_decision or any(
            (d.step, d.stamp_ns) == stance for d in listener.decisions)
        assert outcome.step < first_state or any(
            (s.step, s.stamp_ns) == stance for s in listener.states)
        assert by_step[outcome.step]['stamp_ns'] == outcome.stamp_ns
        stance = (int(outcome.extras['next_step']), int(outcome.extras['next_stamp_ns']))
        assert stance[0] == outcome.step + 1
    for record in records:
        if record['step'] < max(heard[0], first_decision):
            continue  # before the listener matched
        # The log joins a decision to the outcome of the same stance.
        assert record['decision']['method']
        decision = [d for d in listener.decisions
                    if (d.step, d.stamp_ns) == (record['step'], record['stamp_ns'])]
        assert decision, f'step {record["step"]}: no decision on the wire answers it'
        assert tuple(record['decision']['lift'].values()) == decision[-1].lift


def test_launcher_walks_the_kinematic_graph_to_the_goal(ros_probe, ros_domain, tmp_path):
    listener = StepLoopListener(ros_probe)
    # The one graph walk of the suite with numba's kernels, as `make run` walks.
    code, output, children = _run_launcher(ros_probe, tmp_path, '--backend', 'kinematic',
                                           '--max-steps', '60', compiled=True, picture=True)
    assert code == 0, output
    assert 'goal reached' in output
    report = tmp_path / 'report'
    assert (report / 'walk.png').read_bytes().startswith(b'\x89PNG')
    assert 'could not draw the walk' not in output
    summary = json.loads((report / 'summary.json').read_text())
    assert summary['placement_tolerance'] == 0.0  # the kinematic backend lands exactly
    records = read_log(report / 'steps.jsonl')
    executed = [r for r in records if r['outcome']['executed']]

    assert summary['reached_goal'] and summary['exit_code'] == 0
    assert set(summary['node_exit_codes'].values()) == {0}, summary['node_exit_codes']
    assert summary['steps'] == len(executed) > 0
    assert [r['step'] for r in records] == list(range(len(records)))
    assert summary['distance'] == pytest.approx(sum(r['outcome']['body_advance']
                                                    for r in executed))
    assert summary['distance'] == pytest.approx(summary['body_x'] - summary['start_x'])
    assert executed[-1]['outcome']['reached_goal']
    assert summary['body_x'] >= summary['goal_x']
    assert sum(summary['methods'].values()) == len(executed)
    assert summary['heuristic_only_steps'] is not None

    # Zero forbidden footholds, by the sim's account and checked against the terrain here.
    assert summary['forbidden_footholds'] == 0
    model = WalkingModel(generate(SPEC, seed=SEED))
    for record in executed:
        assert not record['outcome']['forbidden_contact']
        for leg, (x, y, _) in record['outcome']['actual_footholds'].items():
            assert model.footholds.is_foothold(x, y), (record['step'], leg, x, y)

    _check_log_against_messages(records, listener)
    assert listener.executed()[-1].reached_goal
    _check_no_orphans(children)


def test_launcher_walks_a_few_pybullet_steps(ros_probe, ros_domain, tmp_path):
    listener = StepLoopListener(ros_probe)
    code, output, children = _run_launcher(ros_probe, tmp_path, '--backend', 'pybullet',
                                           '--max-steps', '4', '--no-gif')
    assert code == 1, output  # the step budget was used up before the goal
    assert 'step budget of 4' in output
    report = tmp_path / 'report'
    summary = json.loads((report / 'summary.json').read_text())
    records = read_log(report / 'steps.jsonl')
    executed = [r for r in records if r['outcome']['executed']]
    assert summary['steps'] == len(executed) == 4
    assert summary['backend'] == 'pybullet' and not summary['reached_goal']
    # Planner, learner and sim all plan with the PyBullet backend's measured tolerance.
    tolerance = summary['placement_tolerance']
    assert tolerance == BACKEND_PLACEMENT_TOLERANCE['pybullet'] > 0
    geometry = Geometry()
    planning = Clearance(generate(SPEC, seed=SEED), foot_radius=geometry.foot_radius,
                         safety_margin=geometry.safety_margin + tolerance - 1e-9)
    assert summary['forbidden_footholds'] == 0 and summary['refused'] == 0
    terrain = generate(SPEC, seed=SEED)
    assert sum(r['outcome']['body_advance'] for r in executed) > 0.3
    for record in executed:
        assert not record['outcome']['forbidden_contact']
        # Physics moves the body as the model predicted (a learner may pick a step that only
        # moves feet; its advance is then about zero in both).
        outcome = record['outcome']
        predicted = record['decision']['predicted_advance']
        assert outcome['body_advance'] == pytest.approx(predicted, abs=0.01)
        for leg, (x, y, _) in record['outcome']['actual_footholds'].items():
            assert terrain.class_at(x, y) == CellClass.SAFE, (record['step'], leg, x, y)
        lifted = [leg for leg, up in record['decision']['lift'].items() if up]
        for leg in lifted:  # the learner chose every target with the planning margin
            x, y, _ = record['decision']['target_footholds'][leg]
            assert planning.landed_ok(x, y), (record['step'], leg, x, y)
    _check_log_against_messages(records, listener)
    assert all(o.extras['backend'] == 'pybullet' for o in listener.executed())
    _check_no_orphans(children)


def _graph_args(*overrides):
    return ('--params-file', str(PARAMS_FILE), *sum((('-p', o) for o in overrides), ()))


def _decide_steps(probe, listener, learner, count):
    """Make the learner decide ``count`` steps through decide-now, one stance at a time."""
    client = probe.node.create_client(Trigger, names.DECIDE_NOW_SERVICE)
    assert client.wait_for_service(timeout_sec=20), learner.lines
    for _ in range(count):
        target = listener.last_step() + 1
        assert wait_for(lambda: any(s.step == target for s in listener.states), probe), (
            learner.lines)
        deadline = time.monotonic() + 20
        while listener.last_step() < target:
            # Ask only once the learner holds the new stance (it may lag behind the test node).
            future = client.call_async(Trigger.Request())
            assert wait_for(future.done, probe), learner.lines
            answer = future.result()
            if answer.success and answer.message.endswith(f'stance {target}'):
                assert wait_for(lambda: listener.last_step() >= target, probe), learner.lines
            else:
                assert time.monotonic() < deadline, (answer.message, learner.lines)
                probe.spin_for(0.1)


def test_learner_killed_and_restarted_mid_walk_resumes_the_walk(ros_probe, ros_domain,
                                                                tmp_path):
    table = tmp_path / 'tables.hexq'
    listener = StepLoopListener(ros_probe)
    with node_process('hexapod_terrain.terrain_node',
                      *_graph_args(f'terrain:={SPEC}', f'seed:={SEED}'),
                      domain_id=ros_domain), \
            node_process('hexapod_planner.planner_node', *_graph_args(),
                         domain_id=ros_domain), \
            node_process('hexapod_sim.sim_node',
                         *_graph_args('backend:=kinematic', 'max_steps:=60'),
                         domain_id=ros_domain) as sim:
        # The first learner steps only when asked, so that it can be stopped mid-walk.
        with node_process('hexapod_learner.learner_node',
                          *_graph_args(f'table:={table}', 'auto_decide:=false'),
                          domain_id=ros_domain) as first:
            _decide_steps(ros_probe, listener, first, 3)
        # It was stopped with SIGINT (as a Ctrl-C would): it saved its table on the way out.
        assert first.returncode == 0, '\n'.join(first.lines)
        assert table.exists() and table.stat().st_size > 0, first.lines
        stopped_at = listener.last_step()
        assert stopped_at == 2
        waiting = listener.executed()[-1]
        assert waiting.extras['walk_ended'] == ''
        # Without a learner the walk waits at its stance.
        ros_probe.spin_for(1.0)
        assert listener.last_step() == stopped_at

        # A new learner with the default auto_decide picks the walk up by itself.
        with node_process('hexapod_learner.learner_node', *_graph_args(f'table:={table}'),
                          domain_id=ros_domain) as second:
            assert wait_for(lambda: listener.last_step() >= stopped_at + 2, ros_probe, 40), (
                second.lines + sim.lines)
            loaded = [line for line in second.lines
                      if 'loaded' in line and 'table entries' in line]
            assert loaded, second.lines
            entries = int(loaded[0].split('loaded ', 1)[1].split()[0])
            assert entries > 0, loaded
        # The walk resumed from the stance it was waiting at, not from an older one.
        resumed = [o for o in listener.executed() if o.step > stopped_at][0]
        assert resumed.step == int(waiting.extras['next_step']) == stopped_at + 1
        assert resumed.stamp_ns == int(waiting.extras['next_stamp_ns'])
        steps = [o.step for o in listener.executed()]
        assert steps == list(range(len(steps)))
        assert not any(o.forbidden_contact for o in listener.executed())
        assert sim.running


#: Bound on each echo process of the graph (17 start at once; a loaded machine is slow).
ECHO_LIMIT = 180
# Each topic, and what its echo must show for a reader to follow the walk.
ECHO_EXPECTATIONS = {
    names.FOOTPRINT_MAP_TOPIC: ('frame_id: map', 'resolution:', 'data: ['),
    names.ELEVATION_TOPIC: ("encoding: '32FC1'", 'data: ['),
    names.MARKERS_TOPIC: ('markers:', 'ns: mines'),
    names.FOOTHOLDS_TOPIC: ('poses:', 'position:'),
    names.LEG_STATE_TOPIC: (*(f'name: {leg}' for leg in LEG_NAMES), 'key: p', 'key: r',
                            'name: body'),
    names.ADMISSIBLE_ACTIONS_TOPIC: ('name: admissible', 'key: predicted_advance'),
    names.GAIT_DECISION_TOPIC: ('name: decision', 'key: method', 'key: action', 'key: lift'),
    names.STEP_OUTCOME_TOPIC: ('name: outcome', 'key: executed', 'key: reason'),
    names.ODOM_TOPIC: ('frame_id: odom', 'child_frame_id: base_link', 'position:'),
    names.JOINT_STATES_TOPIC: ('name: [', 'position: ['),
    names.ROBOT_DESCRIPTION_TOPIC: ('data:', 'xml'),
    names.JOINT_TRAJECTORY_TOPIC: ('joint_names: [', 'points:', 'time_from_start:'),
    names.ROUTE_TOPIC: ('frame_id: map', 'poses:'),
    names.DETECTIONS_TOPIC: ('frame_id: map', '- name: radius', '- name: confidence'),
    names.SCAN_FOOTPRINT_TOPIC: ('frame_id: map', 'polygon:', 'points:'),
    names.DEPTH_POINTS_TOPIC: ('frame_id: map', "- name: 'y'", 'point_step: 12'),
}
# TF goes on the wire only where tf2_msgs is installed (it is always in the recording).
if importlib.util.find_spec('tf2_msgs') is not None:
    ECHO_EXPECTATIONS.update({names.TF_TOPIC: ('transforms:', 'child_frame_id: base_link'),
                              names.TF_STATIC_TOPIC: ('child_frame_id: odom',)})


def test_hexapod_echo_shows_every_topic_readably(ros_probe, ros_domain, tmp_path):
    # The sensed walk's own topics: test_walk_epochs.py::test_a_sensed_walk_of_the_graph_*.
    assert set(ECHO_EXPECTATIONS) == {
        spec.name for spec in names.TOPICS
        if importlib.util.find_spec(spec.type_name.split('/')[0]) is not None
        and spec.name not in names.SENSED_WALK_TOPICS}
    listener = StepLoopListener(ros_probe)
    with node_process('hexapod_terrain.terrain_node',
                      *_graph_args(f'terrain:={SPEC}', f'seed:={SEED}'), domain_id=ros_domain), \
            node_process('hexapod_planner.planner_node', *_graph_args(), domain_id=ros_domain), \
            node_process('hexapod_sim.sim_node', *_graph_args('backend:=kinematic'),
                         domain_id=ros_domain) as sim, \
            node_process('hexapod_learner.learner_node', *_graph_args('auto_decide:=false'),
                         domain_id=ros_domain) as learner:
        # The graph is up and waiting at its first stance (the learner does not decide yet).
        assert wait_for(lambda: listener.states, ros_probe, 120), learner.lines + sim.lines
        echoes = {}
        for topic in ECHO_EXPECTATIONS:
            stem = topic.strip('/').replace('/', '_')
            out, err = tmp_path / f'{stem}.out', tmp_path / f'{stem}.err'
            with open(out, 'w') as stdout, open(err, 'w') as stderr:
                echoes[topic] = (subprocess.Popen(
                    [str(VENV_BIN / 'hexapod_echo'), topic, '--once', '--timeout',
                     str(ECHO_LIMIT), '-v'],
                    stdout=stdout, stderr=stderr, stdin=subprocess.DEVNULL,
                    env=ros_environment(ros_domain)), out, err)
        try:
            # Odometry and joint states are volatile: an echo gets them only from a step made
            # after its subscription matched the sim's publisher, so step on until all have.
            def listening():
                return all(proc.poll() is not None or 'subscribing to' in err.read_text()
                           for proc, _, err in echoes.values())
            # 17 echo processes start at once: on a loaded machine that takes a while.
            assert wait_for(listening, ros_probe, ECHO_LIMIT), {
                t: e.read_text() for t, (_, _, e) in echoes.items()}

            def waiting():
                return {t: e.read_text() for t, (p, _, e) in echoes.items() if p.poll() is None}
            # A loaded machine matches 17 echo processes slowly: step on, one step at a time,
            # until every echo has printed its message (each stops by itself at ECHO_LIMIT).
            while waiting():
                ros_probe.spin_for(0.5)
                ended = listener.executed() and listener.executed()[-1].extras.get('walk_ended')
                if waiting() and not ended:
                    _decide_steps(ros_probe, listener, learner, 1)
                elif waiting():
                    assert wait_for(lambda: not waiting(), ros_probe, ECHO_LIMIT), (
                        'the walk ended before every echo had its message', waiting())
        finally:
            for proc, _, _ in echoes.values():
                if proc.poll() is None:
                    proc.kill()
                    proc.wait(5)
        for topic, (proc, out, err) in echoes.items():
            text = out.read_text()
            assert proc.returncode == 0, (topic, text, err.read_text())
            assert text.rstrip().endswith('---'), (topic, text)
            for expected in ECHO_EXPECTATIONS[topic]:
                assert expected in text, (topic, expected, text)
        decision_text = echoes[names.GAIT_DECISION_TOPIC][1].read_text()
        method = decision_text.split('key: method', 1)[1].split('value: ', 1)[1].split()[0]
        assert method in ('heuristic', 'tmap', 'qlearning', 'stochastic', 'composed')
        assert listener.executed(), sim.lines
