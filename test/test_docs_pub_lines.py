"""The ``ros2 topic pub`` lines of docs/graph.md and docs/wire.md: right QoS, type and content.

Each documented line is taken apart as ``ros2 topic pub`` would, after the shell variables
the docs set (``$NOW``, ``$STEP``, ``$SEC``, ``$NSEC``) are filled in: its QoS flags must
match the subscriptions' profile (``qos_for_topic``), its ``-w`` the topic's own
subscription count, its type the wire table, its stamp the nodes' 5 s rule, and its YAML
must fill the message so that the workspace's own ``from_msg`` conversion accepts it; the
by-hand terrain must be one the robot walks.  The per-node form of ``ros2 param load`` is
checked against a running node.
"""

import importlib
from pathlib import Path
import shlex
import time

from diagnostic_msgs.msg import DiagnosticArray
import pytest
from rclpy.qos import DurabilityPolicy, ReliabilityPolicy
import yaml

from hexapod_msgs_py import names
from hexapod_msgs_py.conversions import (footholds_from_msg, gait_decision_from_msg,
                                         leg_state_from_msg, step_outcome_from_msg)
from hexapod_msgs_py.qos import qos_for_topic
from hexapod_msgs_py.validation import check_stamp_not_ahead
from hexapod_terrain.messages import terrain_from_msgs

REPO = Path(__file__).resolve().parents[1]
#: Every topic a node of the workspace subscribes to.
INPUT_TOPICS = (names.GAIT_DECISION_TOPIC, names.LEG_STATE_TOPIC, names.STEP_OUTCOME_TOPIC,
                names.FOOTHOLDS_TOPIC, names.JOINT_STATES_TOPIC, names.FOOTPRINT_MAP_TOPIC,
                names.ELEVATION_TOPIC, names.MARKERS_TOPIC)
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


def shell_values(now_s):
    """Return the shell variables the docs set, as the shell would have them now."""
    stance_ns = now_s * 10**9 - 250_000_000  # the current stance: made a moment ago
    return {'NOW': str(now_s), 'STEP': '0', 'SEC': str(stance_ns // 10**9),
            'NSEC': str(stance_ns % 10**9)}


def expand(text, values):
    """Expand ``$NAME`` and ``${NAME}`` as the shell does (ValueError for an unset one)."""
    for name, value in values.items():
        text = text.replace('${' + name + '}', value).replace('$' + name, value)
    if '$' in text:
        raise ValueError(f'an unset shell variable in {text[text.index("$"):][:20]!r}')
    return text


def message_of(words, values=None):
    """Return (topic, message) of one documented line, after checking its QoS flags."""
    option = {words[i]: words[i + 1] for i in range(3, len(words) - 1)
              if words[i].startswith('-')}
    topic, type_name, text = [w for i, w in enumerate(words[3:], 3)
                              if not w.startswith('-') and not words[i - 1].startswith('-')]
    # Every subscription of the topic, not the first one to match.
    assert option.get('-w') == f'$(subs {topic})', (topic, option.get('-w'))
    text = expand(text, values or shell_values(int(time.time())))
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


# The README (the front door, being rewritten) points to docs/wire.md for these lines.
@pytest.mark.parametrize('document,topics', [('docs/wire.md', INPUT_TOPICS)])
def test_every_input_topic_has_a_pub_line_the_nodes_accept(document, topics):
    lines = pub_lines(REPO / document)
    assert set(topics) <= set(lines), sorted(set(topics) - set(lines))
    now_s = int(time.time())
    messages = dict(message_of(words, shell_values(now_s)) for words in lines.values())
    for topic, message in messages.items():
        header = getattr(message, 'header', None) or getattr(
            (getattr(message, 'markers', None) or [None])[0], 'header', None)
        if header is not None and topic != names.JOINT_STATES_TOPIC:
            stamp_ns = header.stamp.sec * 10**9 + header.stamp.nanosec
            check_stamp_not_ahead(stamp_ns, now_s * 10**9, topic)
            assert now_s * 10**9 - stamp_ns < 5 * 10**9, (topic, 'stamped long ago')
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
        # A terrain that walks: the heuristic reaches its goal line on the walking model.
        from hexapod_learner.episode import heuristic_steps
        assert heuristic_steps(terrain, max_steps=50) is not None
        grid = messages[names.FOOTPRINT_MAP_TOPIC]
        assert grid.info.map_load_time == grid.header.stamp  # one walk epoch
        # Its start stance is the one the leg-state and gait-decision lines are written for.
        from hexapod_planner.model import WalkingModel
        model = WalkingModel(terrain)
        feet = [c for foot in model.feet_points(model.initial_state()) for c in foot[:2]]
        documented = leg_state_from_msg(messages[names.LEG_STATE_TOPIC]).feet
        assert feet == pytest.approx([c for foot in documented for c in foot[:2]], abs=1e-9)
    if names.STEP_OUTCOME_TOPIC in messages:
        outcome = step_outcome_from_msg(messages[names.STEP_OUTCOME_TOPIC])
        assert int(outcome.extras['next_stamp_ns']) == outcome.stamp_ns
    assert isinstance(messages[names.GAIT_DECISION_TOPIC], DiagnosticArray)


@pytest.mark.ros
def test_ros2_param_load_takes_a_file_of_the_nodes_own_section(tmp_path, ros_domain, ros_probe):
    # ros2 param load hands the file to rclpy's parameter_dict_from_yaml_file, which merges
    # every node section of it: the graph's file gives the learner the other nodes'
    # parameters (13 "undeclared" failures).  The per-node form (the file ros2 param dump
    # writes: one section) loads whole.  This runs what ros2 param load runs.
    from rclpy.parameter_client import AsyncParameterClient
    from hexapod_learner.learner_node import LearnerNode
    graph_file = REPO / 'src' / 'hexapod_sim' / 'config' / 'hexapod.yaml'
    own = tmp_path / 'learner_node.yaml'
    own.write_text(yaml.safe_dump({'learner_node': yaml.safe_load(
        graph_file.read_text())['learner_node']}))
    learner = LearnerNode(context=ros_probe.context)
    ros_probe.executor.add_node(learner)
    try:
        client = AsyncParameterClient(ros_probe.node, 'learner_node')
        assert ros_probe.spin_until(lambda: client.services_are_ready(), 20)

        def failures(path):
            future = client.load_parameter_file(str(path))
            assert ros_probe.spin_until(future.done, 20)
            return [r.reason for r in future.result().results if not r.successful]
        assert failures(own) == []
        assert len(failures(graph_file)) > 0
    finally:
        ros_probe.executor.remove_node(learner)
        learner.destroy_node()


@pytest.mark.ros
@pytest.mark.slow
def test_the_documented_lines_drive_a_running_graph(ros_probe):
    # Published to the planner, learner and sim (the terrain node is left out: it would
    # re-assert its own terrain over a hand-made one, see docs/wire.md): the three terrain
    # lines start a walk of the by-hand terrain, and the gait-decision line, filled with the
    # stance read the way the docs read it, is executed by the sim.
    from rclpy.parameter import Parameter
    from hexapod_learner.learner_node import LearnerNode
    from hexapod_planner.planner_node import PlannerNode
    from hexapod_sim.sim_node import SimNode

    context = ros_probe.context
    nodes = [PlannerNode(context=context),
             LearnerNode(context=context,
                         parameter_overrides=[Parameter('auto_decide', value=False)]),
             SimNode(context=context,
                     parameter_overrides=[Parameter('backend', value='kinematic')])]
    outcomes = []
    ros_probe.node.create_subscription(
        DiagnosticArray, names.STEP_OUTCOME_TOPIC,
        lambda msg: outcomes.append(step_outcome_from_msg(msg)),
        qos_for_topic(names.STEP_OUTCOME_TOPIC))
    lines = pub_lines(REPO / 'docs' / 'wire.md')
    publishers = {}

    def publish(topic, values):
        # What `ros2 topic pub --once -w "$(subs TOPIC)"` does: wait for every subscription.
        _, message = message_of(lines[topic], values)
        if topic not in publishers:
            publishers[topic] = ros_probe.node.create_publisher(type(message), topic,
                                                                qos_for_topic(topic))
        publisher = publishers[topic]
        wanted = sum(1 for node in nodes for info in node.get_subscriptions_info_by_topic(topic)
                     if info.node_name == node.get_name())
        assert wanted >= 1, topic
        assert ros_probe.spin_until(lambda: publisher.get_subscription_count() >= wanted, 30)
        publisher.publish(message)

    for node in nodes:
        ros_probe.executor.add_node(node)
    try:
        now_s = int(time.time())
        for topic in (names.FOOTPRINT_MAP_TOPIC, names.ELEVATION_TOPIC, names.MARKERS_TOPIC):
            publish(topic, shell_values(now_s))

        def start_of_walk():
            return next((o for o in reversed(outcomes)
                         if o.extras.get('terrain_stamp_ns') == str(now_s * 10**9)), None)
        assert ros_probe.spin_until(lambda: start_of_walk() is not None, 30), outcomes[-3:]
        start = start_of_walk()
        assert (float(start.extras['body_x']), float(start.extras['body_y'])) == (0.45, 0.61)
        stance_ns = int(start.extras['next_stamp_ns'])
        values = {'NOW': str(now_s), 'STEP': start.extras['next_step'],
                  'SEC': str(stance_ns // 10**9), 'NSEC': str(stance_ns % 10**9)}
        publish(names.GAIT_DECISION_TOPIC, values)

        def executed():
            return next((o for o in outcomes if o.executed and o.step == int(values['STEP'])
                         and o.stamp_ns == stance_ns), None)
        assert ros_probe.spin_until(lambda: executed() is not None, 30), outcomes[-3:]
        step = executed()
        assert step.feet[0][:2] == pytest.approx((0.95, 0.31), abs=1e-6)  # R1 lifted forward
        assert float(step.body_advance) > 0
    finally:
        for node in nodes:
            ros_probe.executor.remove_node(node)
            node.destroy_node()
