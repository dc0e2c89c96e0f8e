"""The ``ros2 topic pub`` lines of docs/graph.md and docs/wire.md: right QoS, type and content.

Each documented line is taken apart as ``ros2 topic pub`` would: its QoS flags must match
the subscriptions' profile (``qos_for_topic``), its type the wire table, and its YAML must
fill the message so that the workspace's own ``from_msg`` conversion accepts it.
"""

import importlib
from pathlib import Path
import shlex

from diagnostic_msgs.msg import DiagnosticArray
import pytest
from rclpy.qos import DurabilityPolicy, ReliabilityPolicy
import yaml

from hexapod_msgs_py import names
from hexapod_msgs_py.conversions import (footholds_from_msg, gait_decision_from_msg,
                                         leg_state_from_msg, step_outcome_from_msg)
from hexapod_msgs_py.qos import qos_for_topic
from hexapod_terrain.messages import terrain_from_msgs

REPO = Path(__file__).resolve().parents[1]
#: Every topic a node of the workspace subscribes to.
INPUT_TOPICS = (names.GAIT_DECISION_TOPIC, names.LEG_STATE_TOPIC, names.STEP_OUTCOME_TOPIC,
                names.FOOTHOLDS_TOPIC, names.JOINT_STATES_TOPIC, names.FOOTPRINT_MAP_TOPIC,
                names.ELEVATION_TOPIC, names.MARKERS_TOPIC)
STEP_LOOP_INPUTS = INPUT_TOPICS[:5]
CONVERSIONS = {names.GAIT_DECISION_TOPIC: gait_decision_from_msg,
               names.LEG_STATE_TOPIC: leg_state_from_msg,
               names.STEP_OUTCOME_TOPIC: step_outcome_from_msg,
               names.FOOTHOLDS_TOPIC: footholds_from_msg}


def pub_lines(path: Path) -> dict[str, list[str]]:
    """Return the arguments of every ``ros2 topic pub`` line of a Markdown file, by topic."""
    found: dict[str, list[str]] = {}
    for line in path.read_text().splitlines():
        if line.startswith('ros2 topic pub '):
            words = shlex.split(line)
            positional = [w for i, w in enumerate(words[3:], 3)
                          if not w.startswith('-') and not words[i - 1].startswith('-')]
            found[positional[0]] = words
    return found


def fill(msg, data):
    """Set the fields of ``msg`` from nested dicts, as ``ros2 topic pub`` does."""
    types = msg.get_fields_and_field_types()
    for key, value in data.items():
        assert key in types, f'{type(msg).__name__} has no field {key!r}'
        if isinstance(value, dict):
            fill(getattr(msg, key), value)
        elif isinstance(value, list) and value and isinstance(value[0], dict):
            package, name = types[key][len('sequence<'):-1].split('/')
            element = getattr(importlib.import_module(f'{package}.msg'), name)
            setattr(msg, key, [fill(element(), item) for item in value])
        else:
            setattr(msg, key, value)
    return msg


def message_of(words):
    """Return (topic, message) of one documented line, after checking its QoS flags."""
    option = {words[i]: words[i + 1] for i in range(3, len(words) - 1)
              if words[i].startswith('--qos')}
    topic, type_name, text = [w for i, w in enumerate(words[3:], 3)
                              if not w.startswith('-') and not words[i - 1].startswith('-')]
    assert type_name == names.topic_spec(topic).type_name
    profile = qos_for_topic(topic)
    durability = ('transient_local' if profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
                  else 'volatile')
    assert option.get('--qos-durability') == durability, (topic, option)
    assert profile.reliability == ReliabilityPolicy.RELIABLE
    assert option.get('--qos-reliability') == 'reliable', (topic, option)
    package, _, name = type_name.split('/')
    message_class = getattr(importlib.import_module(f'{package}.msg'), name)
    return topic, fill(message_class(), yaml.safe_load(text))


@pytest.mark.parametrize('document,topics', [('docs/wire.md', INPUT_TOPICS),
                                             ('docs/graph.md', STEP_LOOP_INPUTS)])
def test_every_input_topic_has_a_pub_line_the_nodes_accept(document, topics):
    lines = pub_lines(REPO / document)
    assert set(topics) <= set(lines), sorted(set(topics) - set(lines))
    messages = dict(message_of(words) for words in lines.values())
    for topic, convert in CONVERSIONS.items():
        if topic in messages:
            convert(messages[topic])
    if names.JOINT_STATES_TOPIC in messages:
        joints = messages[names.JOINT_STATES_TOPIC]
        assert len(joints.name) == len(joints.position) == 18
    if names.FOOTPRINT_MAP_TOPIC in messages:
        terrain = terrain_from_msgs(messages[names.FOOTPRINT_MAP_TOPIC],
                                    messages[names.ELEVATION_TOPIC],
                                    messages[names.MARKERS_TOPIC])
        assert terrain.name == 'by-hand'
    assert isinstance(messages[names.GAIT_DECISION_TOPIC], DiagnosticArray)
