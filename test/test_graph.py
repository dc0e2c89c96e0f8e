"""The whole graph as processes: the launcher's walks and recording, a learner restart, echo.

A test node in the same private ROS domain listens to the step loop while the graph runs, so
the launcher's step log can be checked against the messages that actually went over the wire.
Starting a graph is most of a test's cost, so each graph is started once per module and the
tests check different things about the same run: the launcher's kinematic walk to the goal
(its report, the wire, the recording in report/walk.mcap, read back with the MCAP reader, and
a SIGTERM during its ``--hold``), and a graph of node processes waiting at its stance for a
learner (hexapod_echo of every topic, then a learner stopped and restarted mid-walk).
"""

import importlib.util
import io
import json
import os
from pathlib import Path
import signal
import subprocess
import time
from types import SimpleNamespace

from diagnostic_msgs.msg import DiagnosticArray
import numpy as np
import pytest
from rclpy.serialization import deserialize_message
from std_srvs.srv import Trigger

from hexapod_msgs_py import names
from hexapod_msgs_py.bag import bag_topics, read_bag
from hexapod_msgs_py.conversions import (gait_decision_from_msg, leg_state_from_msg,
                                         step_outcome_from_msg)
from hexapod_msgs_py.echo import EchoNode, format_message
from hexapod_msgs_py.legs import LEG_NAMES
from hexapod_msgs_py.qos import publisher_qos, qos_for_topic
from hexapod_planner.geometry import Geometry
from hexapod_planner.model import WalkingModel
from hexapod_sim.bringup.walk_log import read_log
from hexapod_sim.execution.landing import BACKEND_PLACEMENT_TOLERANCE
from hexapod_sim.physics.frames import chain_to_root
from hexapod_sim.recording.render import frame_transforms
from hexapod_terrain.clearance import Clearance
from hexapod_terrain.generators import generate
from hexapod_terrain.grid import CellClass
from rosenv import child_pids, claim_domain_id, node_process, private_node, process_alive, REPO
from rosenv import ros_environment, VENV_BIN, wait_for

pytestmark = [pytest.mark.ros, pytest.mark.slow]

SPEC = 'minefield:length=2.5,density=4'
SEED = 7
PARAMS_FILE = REPO / 'src' / 'hexapod_sim' / 'config' / 'hexapod.yaml'


class StepLoopListener:
    """Keeps every leg state, decision and outcome the test node receives, in arrival order."""

    def __init__(self, probe):
        """Subscribe the probe to the three step-loop topics."""
        self.states, self.decisions, self.outcomes = [], [], []
        #: The outcome messages as they arrived, unconverted.
        self.raw_outcomes = []
        for topic, store, convert in ((names.LEG_STATE_TOPIC, self.states, leg_state_from_msg),
                                      (names.GAIT_DECISION_TOPIC, self.decisions,
                                       gait_decision_from_msg),
                                      (names.STEP_OUTCOME_TOPIC, self.outcomes,
                                       step_outcome_from_msg)):
            qos = qos_for_topic(topic)
            qos.depth = max(qos.depth, 100)  # keep every stance, not only the latest
            probe.node.create_subscription(
                DiagnosticArray, topic, lambda msg, s=store, c=convert: self._keep(msg, s, c),
                qos)

    def _keep(self, msg, store, convert):
        store.append(convert(msg))
        if store is self.outcomes:
            self.raw_outcomes.append(msg)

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


def _launcher_command(tmp_path, *args, picture=False):
    """Return the ``hexapod_launch`` command line of the module's walks (on SPEC, SEED)."""
    return [str(VENV_BIN / 'hexapod_launch'), '--terrain', SPEC, '--seed', str(SEED),
            '--report', str(tmp_path / 'report'), '--pretrain-passes', '0',
            *([] if picture else ['--no-picture']), *args]


def _run_launcher(probe, tmp_path, *args, timeout=150.0, compiled=False, picture=False):
    """Run ``hexapod_launch`` while the probe spins; return (code, output, children pids).

    ``compiled``: the launcher and the learner use numba's kernels (the planner and the sim
    never do, see hexapod_planner.jit.prefer).  ``picture``: draw the report's walk.png
    (a few seconds of CPU; one test checks it).
    """
    log = tmp_path / 'launcher.log'
    # Held up after the walk, so the test's listener hears the latched history even when
    # discovery is slower than a short walk.
    command = _launcher_command(tmp_path, '--hold', '3', *args, picture=picture)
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


def _check_no_orphans(children, domain_id=None):
    domain_id = _domain() if domain_id is None else domain_id
    deadline = time.monotonic() + 10.0
    while time.monotonic() < deadline:
        left = [pid for pid in children if process_alive(pid)] + _processes_in_domain(domain_id)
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


#: Bound on each wait for the launcher of the kinematic walk (a loaded machine is slow).
LIMIT = 180.0


def _wait_for_line(proc, log, text, probe, children):
    """Spin ``probe`` until the launcher printed ``text``; collect its children meanwhile."""
    end = time.monotonic() + LIMIT
    while text not in log.read_text():
        children |= child_pids(proc.pid)
        if proc.poll() is not None or time.monotonic() > end:
            pytest.fail(f'no {text!r} from the launcher: {log.read_text()}')
        probe.spin_for(0.1)
    children |= child_pids(proc.pid)


@pytest.fixture(scope='module')
def kinematic_walk(tmp_path_factory):
    """Walk the kinematic graph to the goal once with hexapod_launch; SIGTERM it in the hold.

    The one graph walk of the suite with numba's kernels, as `make run` walks; it draws its
    picture and records the graph.  A test node listens to the step loop all along; once it
    has heard the goal, the launcher gets a SIGTERM during its ``--hold`` (and a SIGINT on
    top, as a Ctrl-C after the kill).  The tests below check the report, the wire, the
    recording and the signal handling of this one run.
    """
    tmp = tmp_path_factory.mktemp('kinematic_walk')
    log = tmp / 'launcher.log'
    lease = claim_domain_id()
    children, held = set(), set()
    try:
        with private_node('kinematic_walk_probe', domain_id=lease.domain_id) as probe:
            listener = StepLoopListener(probe)
            command = _launcher_command(tmp, '--backend', 'kinematic', '--max-steps', '60',
                                        '--hold', '60', picture=True)
            with open(log, 'w') as out:
                proc = subprocess.Popen(command, stdout=out, stderr=subprocess.STDOUT,
                                        stdin=subprocess.DEVNULL,
                                        env=ros_environment(lease.domain_id, compiled=True))
            try:
                _wait_for_line(proc, log, 'holding the graph up', probe, children)
                held = set(children)
                # The listener hears the latched history even when discovery is slower than
                # the walk: give it the goal's outcome before the hold is cut short.
                probe.spin_until(lambda: listener.executed()
                                 and listener.executed()[-1].reached_goal, 30)
                probe.spin_for(0.3)
                proc.send_signal(signal.SIGTERM)
                _wait_for_line(proc, log, 'SIGTERM during --hold, stopping the nodes', probe,
                               children)
                # A second signal (a Ctrl-C after the kill) must not cut the shutdown short.
                proc.send_signal(signal.SIGINT)
                end = time.monotonic() + LIMIT
                while proc.poll() is None and time.monotonic() < end:
                    probe.spin_for(0.1)
            finally:
                if proc.poll() is None:
                    proc.kill()
                    proc.wait(20)
        # The domain stays leased until the module's tests are done (they look for orphans).
        yield SimpleNamespace(code=proc.returncode, output=log.read_text(),
                              report=tmp / 'report', listener=listener, children=children,
                              held=held, domain_id=lease.domain_id)
    finally:
        lease.release()


def test_launcher_walks_the_kinematic_graph_to_the_goal(kinematic_walk):
    walk = kinematic_walk
    code, output, listener = walk.code, walk.output, walk.listener
    assert code == 0, output
    assert 'goal reached' in output
    report = walk.report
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
    _check_no_orphans(walk.children, walk.domain_id)


def test_sigterm_during_the_hold_stops_the_nodes_and_keeps_the_goal(kinematic_walk):
    # The kinematic walk above, cut short in its --hold by SIGTERM, then SIGINT on top.
    walk = kinematic_walk
    assert len(walk.held) == 4, walk.output  # the four nodes were up during the hold
    assert walk.code == 0, walk.output
    assert 'SIGINT ignored, already stopping the nodes' in walk.output
    assert 'Traceback' not in walk.output and 'interrupted' not in walk.output
    summary = json.loads((walk.report / 'summary.json').read_text())
    # The goal was reached before: only the --hold is cut short, the goal stays the result.
    assert summary['exit_code'] == 0 and summary['reached_goal']
    # Each node was stopped with SIGINT, shut down cleanly and exited 0.
    assert set(summary['node_exit_codes'].values()) == {0}
    end = time.monotonic() + 30
    while time.monotonic() < end and any(process_alive(pid) for pid in walk.held):
        time.sleep(0.2)
    assert not [pid for pid in walk.held if process_alive(pid)], 'node processes left running'


# -- the recording of the kinematic walk: report/walk.mcap ------------------------------------

def _walked_steps(walk):
    """Return the number of steps of the kinematic walk, by its summary."""
    return json.loads((walk.report / 'summary.json').read_text())['steps']


def test_every_topic_of_the_graph_is_recorded(kinematic_walk):
    walk = kinematic_walk
    path = walk.report / 'walk.mcap'
    assert path.exists(), walk.output
    topics = bag_topics(path)
    # A known-map walk: the sensed walk's own topics are not on its wire.
    wanted = {spec.name: spec.type_name for spec in names.TOPICS
              if spec.name not in names.SENSED_WALK_TOPICS}
    for topic, type_name in wanted.items():
        assert topic in topics, (topic, sorted(topics))
        assert topics[topic][0] == type_name
        assert topics[topic][1] > 0, (topic, topics[topic])
    assert '/rosout' in topics and 'recorded' in walk.output


def test_message_counts_match_the_step_log(kinematic_walk):
    walk = kinematic_walk
    log = (walk.report / 'steps.jsonl').read_text()
    steps = [json.loads(line) for line in log.splitlines()]
    walked = _walked_steps(walk)
    assert len(steps) == walked > 0, walk.output
    counts = {topic: count for topic, (_, count) in bag_topics(
        walk.report / 'walk.mcap').items()}
    outcomes = [step_outcome_from_msg(r.message) for r in read_bag(
        walk.report / 'walk.mcap', [names.STEP_OUTCOME_TOPIC])]
    executed = [o for o in outcomes if o.executed]
    assert [o.step for o in executed] == [record['step'] for record in steps]
    # One stance before the walk and one after every step; one trajectory per step.
    assert counts[names.FOOTHOLDS_TOPIC] == counts[names.LEG_STATE_TOPIC] == walked + 1
    assert counts[names.JOINT_TRAJECTORY_TOPIC] == walked
    assert counts[names.GAIT_DECISION_TOPIC] >= walked
    assert counts[names.TF_STATIC_TOPIC] == 1
    # Odometry and joint states are volatile: the first stance's may precede the recorder.
    assert walked <= counts[names.TF_TOPIC] <= walked + 1


def test_a_decoded_message_equals_what_was_published(kinematic_walk):
    walk = kinematic_walk
    path = walk.report / 'walk.mcap'
    recorded = list(read_bag(path, [names.STEP_OUTCOME_TOPIC]))
    heard = walk.listener.raw_outcomes
    assert heard, walk.output
    decoded = [deserialize_message(record.data, DiagnosticArray) for record in recorded]
    # The step topics keep only their latest message, so a probe that joined late heard the
    # walk's last outcomes only: what it heard is the recording's tail, message for message.
    assert len(heard) <= len(decoded)
    assert decoded[len(decoded) - len(heard):] == heard
    for record, message in zip(recorded, decoded):
        # The schema decoding (what Foxglove does) gives the same fields.
        assert [s.name for s in record.message.status] == [s.name for s in message.status]
        assert [(v.key, v.value) for v in record.message.status[0].values] == [
            (v.key, v.value) for v in message.status[0].values]
    echo = subprocess.run([str(VENV_BIN / 'hexapod_echo'), '--bag', str(path),
                           names.STEP_OUTCOME_TOPIC, '--full'], capture_output=True, text=True,
                          timeout=60, env=dict(os.environ))
    assert echo.returncode == 0, echo.stderr
    assert echo.stdout == ''.join(format_message(m, truncate_length=None) + '\n---\n'
                                  for m in decoded)


def test_recorded_tf_puts_every_foot_on_its_foothold(kinematic_walk):
    path = kinematic_walk.report / 'walk.mcap'
    static = frame_transforms(next(read_bag(path, [names.TF_STATIC_TOPIC])).message)
    footholds = {}
    for record in read_bag(path, [names.FOOTHOLDS_TOPIC]):
        stamp = record.message.header.stamp
        footholds[stamp.sec * 10**9 + stamp.nanosec] = [
            (p.position.x, p.position.y, p.position.z) for p in record.message.poses]
    radius = Geometry().foot_radius
    checked = 0
    for record in read_bag(path, [names.TF_TOPIC]):
        stamp = record.message.transforms[0].header.stamp
        feet = footholds[stamp.sec * 10**9 + stamp.nanosec]
        transforms = static + frame_transforms(record.message)
        for leg, foot in enumerate(feet):
            link = f'{LEG_NAMES[leg]}_foot_link'
            position, _ = chain_to_root(transforms, link)
            np.testing.assert_allclose(position, np.array(foot) + [0, 0, radius], atol=1e-3)
        checked += 1
    assert checked >= _walked_steps(kinematic_walk)


def test_the_picture_of_the_recording_is_drawn_from_the_bag_alone(kinematic_walk, tmp_path):
    from hexapod_sim.recording.render import read_walk, render_walk
    path = kinematic_walk.report / 'walk.mcap'
    recorded = read_walk(path)
    counts = bag_topics(path)
    assert len(recorded.bodies) == len(recorded.feet) == counts[names.TF_TOPIC][1]
    assert [s[0] for s in recorded.steps] == list(range(_walked_steps(kinematic_walk)))
    assert recorded.grid is not None and recorded.grid.shape == recorded.elevation.shape
    assert len(recorded.mines) > 0
    # The body trail moves forward along the walk.
    xs = [body[0] for body in recorded.bodies]
    assert xs == sorted(xs) and xs[-1] > xs[0]
    out = render_walk(recorded, tmp_path / 'walk.png')
    assert out.stat().st_size > 10_000


def test_the_recording_carries_rosbag2s_own_metadata(kinematic_walk):
    import yaml
    from mcap.reader import make_reader
    path = kinematic_walk.report / 'walk.mcap'
    with open(path, 'rb') as stream:
        reader = make_reader(stream)
        [record] = [m for m in reader.iter_metadata() if m.name == 'rosbag2']
        channels = reader.get_summary().channels.values()
    assert record.metadata['ROS_DISTRO'] == 'jazzy'
    metadata = yaml.safe_load(record.metadata['serialized_metadata'])
    assert (metadata['version'], metadata['storage_identifier'], metadata['ros_distro']) == (
        9, 'mcap', 'jazzy')
    counts = {topic: count for topic, (_, count) in bag_topics(path).items()}
    listed = {t['topic_metadata']['name']: t['message_count']
              for t in metadata['topics_with_message_count']}
    assert listed == counts and metadata['message_count'] == sum(counts.values())
    # The type hash the publishers advertised, on each channel, as rosbag2 writes it.
    hashes = {c.topic: c.metadata['topic_type_hash'] for c in channels}
    assert hashes[names.STEP_OUTCOME_TOPIC].startswith('RIHS01_'), hashes
    assert all(c.metadata['offered_qos_profiles'].startswith('- history') for c in channels)


def test_rosbags_reads_the_recording(kinematic_walk):
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import get_typestore, Stores
    path = kinematic_walk.report / 'walk.mcap'
    with AnyReader([path], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        connections = {c.topic: c for c in reader.connections}
        assert set(connections) == set(bag_topics(path))
        outcomes = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages(
            connections=[connections[names.STEP_OUTCOME_TOPIC]])]
        tf = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages(
            connections=[connections[names.TF_TOPIC]])]
    expected = [r.message for r in read_bag(path, [names.STEP_OUTCOME_TOPIC])]
    assert [[(v.key, v.value) for v in o.status[0].values] for o in outcomes] == [
        [(v.key, v.value) for v in m.status[0].values] for m in expected]
    assert tf and tf[0].transforms[0].child_frame_id


def test_launcher_walks_a_few_pybullet_steps(ros_probe, ros_domain, tmp_path):
    listener = StepLoopListener(ros_probe)
    # Not recorded: the recording is checked on the kinematic walk.
    code, output, children = _run_launcher(ros_probe, tmp_path, '--backend', 'pybullet',
                                           '--max-steps', '4', '--no-gif', '--no-record')
    assert code == 1, output  # the step budget was used up before the goal
    assert 'step budget of 4' in output
    # The sim names its terrain by its spec, and pybullet's C-level banner (``argv[0]=``,
    # ``pybullet build time``) stays out of the output.
    ready = [line for line in output.splitlines()
             if line.startswith('[sim] ') and 'pybullet undercarriage ready' in line]
    assert ready, output
    terrain = generate(SPEC, seed=SEED)
    assert repr(terrain.name) in ready[0] and 'from-topics' not in ready[0]
    assert not any('argv[0]' in line or 'pybullet build time' in line
                   for line in output.splitlines()), output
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
    planning = Clearance(terrain, foot_radius=geometry.foot_radius,
                         safety_margin=geometry.safety_margin + tolerance - 1e-9)
    assert summary['forbidden_footholds'] == 0 and summary['refused'] == 0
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


#: The course of the graph below: long enough (14 steps) for both of its tests' steps.
WAITING_SPEC = 'minefield:length=3.5,density=4'


@pytest.fixture(scope='module')
def waiting_graph(tmp_path_factory):
    """The four nodes as processes, the learner deciding only when asked (auto_decide false).

    The walk waits at its stance until a test makes the learner decide, so each test finds
    the walk where the one before left it; the learner-restart test, the last, stops the
    learner (it saves its tables to ``table``).  A test node listens to the step loop from
    the start.
    """
    lease = claim_domain_id()
    domain_id = lease.domain_id
    table = tmp_path_factory.mktemp('waiting_graph') / 'tables.hexq'
    try:
        with private_node('waiting_graph_probe', domain_id=domain_id) as probe:
            listener = StepLoopListener(probe)
            with node_process('hexapod_terrain.terrain_node',
                              *_graph_args(f'terrain:={WAITING_SPEC}', f'seed:={SEED}'),
                              domain_id=domain_id), \
                    node_process('hexapod_planner.planner_node', *_graph_args(),
                                 domain_id=domain_id), \
                    node_process('hexapod_sim.sim_node',
                                 *_graph_args('backend:=kinematic', 'max_steps:=60'),
                                 domain_id=domain_id) as sim, \
                    node_process('hexapod_learner.learner_node',
                                 *_graph_args(f'table:={table}', 'auto_decide:=false'),
                                 domain_id=domain_id) as learner:
                yield SimpleNamespace(probe=probe, listener=listener, sim=sim, learner=learner,
                                      table=table, domain_id=domain_id)
    finally:
        lease.release()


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


#: Bound on each echo of the graph (a loaded machine starts and matches them slowly).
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
#: Topics also echoed by hexapod_echo processes, one of each durability and history kind: the
#: latched map, a step-loop state topic (only the current stance kept) and volatile odometry.
ECHO_PROCESS_TOPICS = (names.FOOTPRINT_MAP_TOPIC, names.LEG_STATE_TOPIC, names.ODOM_TOPIC)


class _ProcessEcho:
    """A ``hexapod_echo --once -v`` process, with its output in files."""

    def __init__(self, topic, folder, domain_id):
        """Start the echo of ``topic``."""
        stem = topic.strip('/').replace('/', '_')
        self.out, self.err = folder / f'{stem}.out', folder / f'{stem}.err'
        with open(self.out, 'w') as stdout, open(self.err, 'w') as stderr:
            self.proc = subprocess.Popen(
                [str(VENV_BIN / 'hexapod_echo'), topic, '--once', '--timeout',
                 str(ECHO_LIMIT), '-v'], stdout=stdout, stderr=stderr,
                stdin=subprocess.DEVNULL, env=ros_environment(domain_id))

    def subscribed(self):
        """Return whether it has subscribed, or stopped."""
        return self.proc.poll() is not None or 'subscribing to' in self.err.read_text()

    def done(self):
        """Return whether it has stopped."""
        return self.proc.poll() is not None

    def text(self):
        """Return what it printed."""
        return self.out.read_text()

    def failure(self):
        """Return why it failed, or ''."""
        if self.proc.returncode == 0:
            return ''
        return f'exit {self.proc.returncode}: {self.err.read_text()}'


class _NodeEcho:
    """hexapod_echo's own node (discovery, QoS choice, formatting) in the test process."""

    def __init__(self, topic, probe):
        """Add an echo node of ``topic`` to the probe's executor."""
        self.out = io.StringIO()
        self.probe = probe
        self.node = EchoNode(topic, count=1, out=self.out, formatter=format_message,
                             name='echo_' + topic.strip('/').replace('/', '_'),
                             context=probe.context)
        probe.executor.add_node(self.node)

    def subscribed(self):
        """Return whether it has subscribed, or cannot go on."""
        return self.node.subscribed or self.node.error is not None

    def done(self):
        """Return whether it printed its message (or cannot go on)."""
        return self.node.done or self.node.error is not None

    def text(self):
        """Return what it printed."""
        return self.out.getvalue()

    def failure(self):
        """Return why it failed, or ''."""
        return self.node.error or ('' if self.node.done else 'no message')

    def close(self):
        """Take the node out of the probe's executor."""
        self.probe.executor.remove_node(self.node)
        self.node.destroy_node()


def test_hexapod_echo_shows_every_topic_readably(waiting_graph, tmp_path):
    # The sensed walk's own topics: test_walk_epochs.py::test_a_sensed_walk_of_the_graph_*.
    assert set(ECHO_EXPECTATIONS) == {
        spec.name for spec in names.TOPICS
        if importlib.util.find_spec(spec.type_name.split('/')[0]) is not None
        and spec.name not in names.SENSED_WALK_TOPICS}
    probe, listener, sim = waiting_graph.probe, waiting_graph.listener, waiting_graph.sim
    # Every topic through the echo's node in this process (a process per topic would cost
    # a Python start-up each), a few also through hexapod_echo processes, as a user runs it.
    echoes = {topic: _NodeEcho(topic, probe) for topic in ECHO_EXPECTATIONS}
    processes = {topic: _ProcessEcho(topic, tmp_path, waiting_graph.domain_id)
                 for topic in ECHO_PROCESS_TOPICS}
    everything = [*echoes.values(), *processes.values()]
    learner = waiting_graph.learner
    try:
        # The graph is up and waiting at its stance (the learner does not decide yet).
        assert wait_for(lambda: listener.states, probe, 120), learner.lines + sim.lines
        # Odometry and joint states are volatile: an echo gets them only from a step made
        # after its subscription matched the sim's publisher, so step on until all have.
        assert wait_for(lambda: all(e.subscribed() for e in everything), probe,
                        ECHO_LIMIT), {t: e.err.read_text() for t, e in processes.items()}

        def waiting():
            return [topic for topic, e in [*echoes.items(), *processes.items()]
                    if not e.done()]
        # A loaded machine matches the echoes slowly: step on, one step at a time, until
        # every echo has printed its message (each process stops by itself at ECHO_LIMIT).
        while waiting():
            probe.spin_for(0.5)
            ended = listener.executed() and listener.executed()[-1].extras.get('walk_ended')
            if waiting() and not ended:
                _decide_steps(probe, listener, learner, 1)
            elif waiting():
                assert wait_for(lambda: not waiting(), probe, ECHO_LIMIT), (
                    'the walk ended before every echo had its message', waiting())
    finally:
        for echo in processes.values():
            if echo.proc.poll() is None:
                echo.proc.kill()
                echo.proc.wait(5)
        for echo in echoes.values():
            echo.close()
    for topic, echo in [*echoes.items(), *processes.items()]:
        text = echo.text()
        assert not echo.failure(), (topic, text, echo.failure())
        assert text.rstrip().endswith('---'), (topic, text)
        for expected in ECHO_EXPECTATIONS[topic]:
            assert expected in text, (topic, expected, text)
    decision_text = echoes[names.GAIT_DECISION_TOPIC].text()
    method = decision_text.split('key: method', 1)[1].split('value: ', 1)[1].split()[0]
    assert method in ('heuristic', 'tmap', 'qlearning', 'stochastic', 'composed')
    assert listener.executed(), sim.lines


def test_learner_killed_and_restarted_mid_walk_resumes_the_walk(waiting_graph):
    probe, listener, sim = waiting_graph.probe, waiting_graph.listener, waiting_graph.sim
    domain_id, table = waiting_graph.domain_id, waiting_graph.table
    # The walk waits where the test before left it (at its first stance when run alone).
    assert wait_for(lambda: listener.states, probe, 120), sim.lines
    start = listener.last_step()
    # The first learner steps only when asked, so that it can be stopped mid-walk.
    first = waiting_graph.learner
    _decide_steps(probe, listener, first, 3)
    first.stop()
    # It was stopped with SIGINT (as a Ctrl-C would): it saved its table on the way out.
    assert first.returncode == 0, '\n'.join(first.lines)
    assert table.exists() and table.stat().st_size > 0, first.lines
    stopped_at = listener.last_step()
    assert stopped_at == start + 3
    waiting = listener.executed()[-1]
    assert waiting.extras['walk_ended'] == ''
    # Without a learner the walk waits at its stance.
    probe.spin_for(1.0)
    assert listener.last_step() == stopped_at

    # A new learner with the default auto_decide picks the walk up by itself.
    with node_process('hexapod_learner.learner_node', *_graph_args(f'table:={table}'),
                      domain_id=domain_id) as second:
        assert wait_for(lambda: listener.last_step() >= stopped_at + 2, probe, 40), (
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
