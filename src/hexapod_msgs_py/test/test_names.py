"""The wire table: names, frames, QoS profiles and the installed config file agree."""

from pathlib import Path

import pytest

from hexapod_msgs_py import names, qos
from hexapod_msgs_py.legs import LEG_NAMES

CONFIG = Path(__file__).resolve().parents[1] / 'config' / 'hexapod_msgs_py.yaml'


def _constants(suffix: str) -> dict[str, str]:
    return {key: value for key, value in vars(names).items() if key.endswith(suffix)}


def test_every_topic_constant_is_in_the_table_once() -> None:
    table = [spec.name for spec in names.TOPICS]
    assert len(table) == len(set(table))
    assert set(_constants('_TOPIC').values()) == set(table)
    assert all(name.startswith('/') for name in table)


def test_every_service_constant_is_in_the_table_once() -> None:
    table = [spec.name for spec in names.SERVICES]
    assert len(table) == len(set(table))
    assert set(_constants('_SERVICE').values()) == set(table)


def test_types_and_frames_of_the_brief() -> None:
    spec = names.topic_spec
    assert spec(names.FOOTPRINT_MAP_TOPIC).type_name == 'nav_msgs/msg/OccupancyGrid'
    assert spec(names.ELEVATION_TOPIC).type_name == 'sensor_msgs/msg/Image'
    assert spec(names.FOOTHOLDS_TOPIC).frame_id == names.MAP_FRAME
    assert spec(names.ODOM_TOPIC).frame_id == names.ODOM_FRAME
    assert spec(names.LEG_STATE_TOPIC).frame_id == names.MAP_FRAME  # feet in map coordinates
    assert {s.type_name for s in names.TOPICS if s.name.startswith('/hexapod/')
            and s.name not in (names.FOOTHOLDS_TOPIC, names.ODOM_TOPIC,
                               names.JOINT_STATES_TOPIC, names.JOINT_TRAJECTORY_TOPIC,
                               names.ROUTE_TOPIC, names.DETECTIONS_TOPIC,
                               names.SCAN_FOOTPRINT_TOPIC, names.DEPTH_POINTS_TOPIC)} == {
        'diagnostic_msgs/msg/DiagnosticArray'}
    assert {s.qos for s in names.TOPICS} == {'latched', 'state', 'step', 'sensor', 'tf'}


def test_foot_frames_follow_leg_order() -> None:
    assert names.FOOT_FRAMES == tuple(f'{leg}_foot_link' for leg in LEG_NAMES)
    assert names.foot_frame('R3') == 'R3_foot_link'
    with pytest.raises(ValueError, match='R7'):
        names.foot_frame('R7')


def test_unknown_topic_is_refused_by_name() -> None:
    with pytest.raises(ValueError, match='/no/such'):
        names.topic_spec('/no/such')


def test_interface_types_exist() -> None:
    import importlib.util
    for spec in (*names.TOPICS, *names.SERVICES):
        package, kind, type_name = spec.type_name.split('/')
        if package in names.OPTIONAL_INTERFACE_PACKAGES \
                and importlib.util.find_spec(package) is None:
            continue
        assert hasattr(importlib.import_module(f'{package}.{kind}'), type_name), spec


def test_config_file_lists_the_same_wire_table() -> None:
    yaml = pytest.importorskip('yaml')
    config = yaml.safe_load(CONFIG.read_text())
    assert config['topics'] == {
        spec.name: {'type': spec.type_name, 'qos': spec.qos, 'frame': spec.frame_id}
        for spec in names.TOPICS}
    assert config['services'] == {spec.name: spec.type_name for spec in names.SERVICES}
    assert config['frames']['feet'] == list(names.FOOT_FRAMES)
    assert config['frames']['map'] == names.MAP_FRAME
    assert config['frames']['odom'] == names.ODOM_FRAME
    assert config['frames']['base'] == names.BASE_FRAME


def test_qos_profiles() -> None:
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, ReliabilityPolicy
    latched = qos.latched_qos()
    assert (latched.reliability, latched.durability, latched.history, latched.depth) == (
        ReliabilityPolicy.RELIABLE, DurabilityPolicy.TRANSIENT_LOCAL, HistoryPolicy.KEEP_LAST, 1)
    step, sensor = qos.step_qos(), qos.sensor_qos()
    assert (step.reliability, step.durability, step.depth) == (
        ReliabilityPolicy.RELIABLE, DurabilityPolicy.TRANSIENT_LOCAL, 10)
    assert (sensor.reliability, sensor.durability, sensor.depth) == (
        ReliabilityPolicy.RELIABLE, DurabilityPolicy.VOLATILE, 10)
    assert qos.qos_for_topic(names.FOOTPRINT_MAP_TOPIC) == latched
    assert qos.qos_for_topic(names.ROBOT_DESCRIPTION_TOPIC) == latched
    assert qos.qos_for_topic(names.MARKERS_TOPIC) == latched
    assert qos.qos_for_topic(names.GAIT_DECISION_TOPIC) == qos.step_qos()
    assert qos.qos_for_topic(names.ODOM_TOPIC) == qos.sensor_qos()


def test_state_topics_replay_only_the_current_stance() -> None:
    from rclpy.qos import DurabilityPolicy
    for topic in (names.LEG_STATE_TOPIC, names.FOOTHOLDS_TOPIC, names.ADMISSIBLE_ACTIONS_TOPIC,
                  names.GAIT_DECISION_TOPIC, names.STEP_OUTCOME_TOPIC):
        profile = qos.publisher_qos(topic)
        assert (profile.durability, profile.depth) == (DurabilityPolicy.TRANSIENT_LOCAL, 1), topic
        # Subscribers queue a burst of stances; the replay is bounded by the publisher's 1.
        subscription = qos.qos_for_topic(topic)
        assert (subscription.durability, subscription.depth) == (
            DurabilityPolicy.TRANSIENT_LOCAL, 10), topic
    for topic in (names.ODOM_TOPIC, names.FOOTPRINT_MAP_TOPIC):
        assert qos.publisher_qos(topic) == qos.qos_for_topic(topic)
    for topic in (names.GAIT_DECISION_TOPIC, names.STEP_OUTCOME_TOPIC):
        assert qos.qos_for_topic(topic).depth == 10, topic
    assert qos.qos_for_topic(names.TF_TOPIC).depth == 100
    assert qos.qos_for_topic(names.TF_STATIC_TOPIC) == qos.latched_qos()
