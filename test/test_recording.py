"""The launcher records the graph into report/walk.mcap: topics, counts, content and TF.

One short kinematic walk while a test node listens to the wire; the recording is then read
back with the MCAP reader (``mcap_ros2``'s decoder) and checked against the step log the
launcher wrote and against the messages the test node received.
"""

import json
import os
import signal
import subprocess
import time

from diagnostic_msgs.msg import DiagnosticArray
import numpy as np
import pytest
from rclpy.serialization import deserialize_message

from hexapod_msgs_py import names
from hexapod_msgs_py.bag import bag_topics, read_bag
from hexapod_msgs_py.conversions import step_outcome_from_msg
from hexapod_msgs_py.domain import FrameTransform
from hexapod_msgs_py.echo import format_message
from hexapod_msgs_py.legs import LEG_NAMES
from hexapod_msgs_py.qos import qos_for_topic
from hexapod_planner.geometry import Geometry
from hexapod_sim.physics.frames import chain_to_root
from rosenv import ros_environment, VENV_BIN

pytestmark = [pytest.mark.ros, pytest.mark.slow]

SPEC = 'minefield:length=2.5,density=4'
STEPS = 6


def _frame_transforms(msg):
    return [FrameTransform(t.header.frame_id, t.child_frame_id,
                           (t.transform.translation.x, t.transform.translation.y,
                            t.transform.translation.z),
                           (t.transform.rotation.x, t.transform.rotation.y,
                            t.transform.rotation.z, t.transform.rotation.w))
            for t in msg.transforms]


@pytest.fixture(scope='module')
def walk(tmp_path_factory):
    """Run one short recorded walk while a test node listens; return what both saw."""
    from rosenv import claim_domain_id, private_node
    tmp = tmp_path_factory.mktemp('recorded_walk')
    lease = claim_domain_id()
    heard = []
    try:
        with private_node('recording_probe', domain_id=lease.domain_id) as probe:
            probe.node.create_subscription(
                DiagnosticArray, names.STEP_OUTCOME_TOPIC, heard.append,
                qos_for_topic(names.STEP_OUTCOME_TOPIC))
            command = [str(VENV_BIN / 'hexapod_launch'), '--terrain', SPEC, '--seed', '7',
                       '--backend', 'kinematic', '--max-steps', str(STEPS),
                       '--pretrain-passes', '0', '--report', str(tmp / 'report'), '--hold', '3',
                       '--no-picture']
            with open(tmp / 'launcher.log', 'w') as out:
                proc = subprocess.Popen(command, stdout=out, stderr=subprocess.STDOUT,
                                        stdin=subprocess.DEVNULL,
                                        env=ros_environment(lease.domain_id))
                end = time.monotonic() + 150
                while proc.poll() is None and time.monotonic() < end:
                    probe.spin_for(0.1)
                if proc.poll() is None:
                    proc.send_signal(signal.SIGINT)
                    proc.wait(20)
            probe.spin_for(0.3)
    finally:
        lease.release()
    log = (tmp / 'launcher.log').read_text()
    return {'report': tmp / 'report', 'heard': heard, 'log': log, 'code': proc.returncode}


def test_every_topic_of_the_graph_is_recorded(walk):
    path = walk['report'] / 'walk.mcap'
    assert path.exists(), walk['log']
    topics = bag_topics(path)
    # A known-map walk: the sensed walk's own topics are not on its wire.
    wanted = {spec.name: spec.type_name for spec in names.TOPICS
              if spec.name not in names.SENSED_WALK_TOPICS}
    for topic, type_name in wanted.items():
        assert topic in topics, (topic, sorted(topics))
        assert topics[topic][0] == type_name
        assert topics[topic][1] > 0, (topic, topics[topic])
    assert '/rosout' in topics and 'recorded' in walk['log']


def test_message_counts_match_the_step_log(walk):
    log = (walk['report'] / 'steps.jsonl').read_text()
    steps = [json.loads(line) for line in log.splitlines()]
    assert len(steps) == STEPS, walk['log']
    counts = {topic: count for topic, (_, count) in bag_topics(
        walk['report'] / 'walk.mcap').items()}
    outcomes = [step_outcome_from_msg(r.message) for r in read_bag(
        walk['report'] / 'walk.mcap', [names.STEP_OUTCOME_TOPIC])]
    executed = [o for o in outcomes if o.executed]
    assert [o.step for o in executed] == [record['step'] for record in steps]
    # One stance before the walk and one after every step; one trajectory per step.
    assert counts[names.FOOTHOLDS_TOPIC] == counts[names.LEG_STATE_TOPIC] == STEPS + 1
    assert counts[names.JOINT_TRAJECTORY_TOPIC] == STEPS
    assert counts[names.GAIT_DECISION_TOPIC] >= STEPS
    assert counts[names.TF_STATIC_TOPIC] == 1
    # Odometry and joint states are volatile: the first stance's may precede the recorder.
    assert STEPS <= counts[names.TF_TOPIC] <= STEPS + 1


def test_a_decoded_message_equals_what_was_published(walk):
    path = walk['report'] / 'walk.mcap'
    recorded = list(read_bag(path, [names.STEP_OUTCOME_TOPIC]))
    heard = walk['heard']
    assert heard, walk['log']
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


def test_recorded_tf_puts_every_foot_on_its_foothold(walk):
    path = walk['report'] / 'walk.mcap'
    static = _frame_transforms(next(read_bag(path, [names.TF_STATIC_TOPIC])).message)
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
        transforms = static + _frame_transforms(record.message)
        for leg, foot in enumerate(feet):
            link = f'{LEG_NAMES[leg]}_foot_link'
            position, _ = chain_to_root(transforms, link)
            np.testing.assert_allclose(position, np.array(foot) + [0, 0, radius], atol=1e-3)
        checked += 1
    assert checked >= STEPS


def test_the_picture_of_the_recording_is_drawn_from_the_bag_alone(walk, tmp_path):
    from hexapod_sim.recording.render import read_walk, render_walk
    path = walk['report'] / 'walk.mcap'
    recorded = read_walk(path)
    counts = bag_topics(path)
    assert len(recorded.bodies) == len(recorded.feet) == counts[names.TF_TOPIC][1]
    assert [s[0] for s in recorded.steps] == list(range(STEPS))
    assert recorded.grid is not None and recorded.grid.shape == recorded.elevation.shape
    assert len(recorded.mines) > 0
    # The body trail moves forward along the walk.
    xs = [body[0] for body in recorded.bodies]
    assert xs == sorted(xs) and xs[-1] > xs[0]
    out = render_walk(recorded, tmp_path / 'walk.png')
    assert out.stat().st_size > 10_000


def test_the_recording_carries_rosbag2s_own_metadata(walk):
    import yaml
    from mcap.reader import make_reader
    path = walk['report'] / 'walk.mcap'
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


def test_rosbags_reads_the_recording(walk):
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import get_typestore, Stores
    path = walk['report'] / 'walk.mcap'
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
