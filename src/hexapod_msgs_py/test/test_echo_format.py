"""hexapod_echo without a ROS graph: YAML formatting, type import, QoS choice, arguments."""

from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import OccupancyGrid, Odometry
import numpy as np
import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from hexapod_msgs_py import echo
from hexapod_msgs_py.conversions import leg_state_to_msg, occupancy_grid_to_msg
from hexapod_msgs_py.domain import LegState
from hexapod_msgs_py.qos import latched_qos, sensor_qos, step_qos

yaml = pytest.importorskip('yaml')


def test_diagnostic_array_reads_like_ros2_topic_echo() -> None:
    msg = leg_state_to_msg(LegState(step=3, stamp_ns=5, p=(0.12,) * 6, r=(0.5,) * 6))
    text = echo.format_message(msg)
    assert text.startswith(
        'header:\n  stamp:\n    sec: 0\n    nanosec: 5\n  frame_id: map\n')
    assert '\nstatus:\n- level: 0\n  name: R1\n  message: p=0.120 m r=0.50\n' in text
    assert "  values:\n  - key: p\n    value: '0.12'\n  - key: r\n" in text
    parsed = yaml.safe_load(text)
    assert [status['name'] for status in parsed['status']] == ['R1', 'L1', 'R2', 'L2', 'R3', 'L3']
    assert parsed['status'][0]['values'][2] == {'key': 'step', 'value': '3'}


def test_long_arrays_are_cut_unless_full() -> None:
    msg = occupancy_grid_to_msg(np.full((10, 20), 100, np.int8), resolution=0.05)
    short = yaml.safe_load(echo.format_message(msg, truncate_length=8))
    assert short['data'] == [100] * 8 + ['...']
    full = yaml.safe_load(echo.format_message(msg, truncate_length=None))
    assert full['data'] == [100] * 200
    assert full['info']['width'] == 20


def test_fixed_arrays_strings_and_floats() -> None:
    odom = Odometry()
    odom.pose.covariance[0] = float('nan')
    odom.pose.covariance[1] = float('inf')
    parsed = yaml.safe_load(echo.format_message(odom, truncate_length=None))
    assert len(parsed['pose']['covariance']) == 36
    assert parsed['pose']['covariance'][1] == float('inf')
    state = JointState(name=['r1_coxa', 'a, b', 'true', ''], position=[0.5, -1.0, 2.0, 0.0])
    parsed = yaml.safe_load(echo.format_message(state))
    assert parsed['name'] == ['r1_coxa', 'a, b', 'true', '']
    assert parsed['position'] == [0.5, -1.0, 2.0, 0.0]
    assert parsed['velocity'] == []
    for text in ("it's: odd # really", 'line\nbreak', '0.5', '-', ' lead', 'x' * 300):
        parsed = yaml.safe_load(echo.format_message(String(data=text), truncate_length=None))
        assert parsed == {'data': text}
    cut = yaml.safe_load(echo.format_message(String(data='x' * 300), truncate_length=10))
    assert cut == {'data': 'x' * 10 + '...'}


def test_sequences_of_messages_are_cut_too() -> None:
    msg = DiagnosticArray(status=leg_state_to_msg(
        LegState(step=0, stamp_ns=0, p=(0.1,) * 6, r=(0.5,) * 6)).status)
    parsed = yaml.safe_load(echo.format_message(msg, truncate_length=2))
    assert [status['name'] for status in parsed['status'][:2]] == ['R1', 'L1']
    assert parsed['status'][2] == '...'


def test_import_message_type() -> None:
    assert echo.import_message_type('nav_msgs/msg/OccupancyGrid') is OccupancyGrid
    assert echo.import_message_type('std_msgs/String') is String
    with pytest.raises(ValueError, match='cannot import no_such_msgs.msg'):
        echo.import_message_type('no_such_msgs/msg/Thing')
    with pytest.raises(ValueError, match="has no message 'Nope'"):
        echo.import_message_type('std_msgs/msg/Nope')
    with pytest.raises(ValueError, match='like pkg/msg/Type'):
        echo.import_message_type('std_msgs/srv/Trigger')


def test_qos_matches_every_publisher() -> None:
    latched, notes = echo.choose_qos([latched_qos()])
    assert latched.durability == DurabilityPolicy.TRANSIENT_LOCAL
    assert latched.reliability == ReliabilityPolicy.RELIABLE and not notes
    step, _ = echo.choose_qos([step_qos()])
    assert step.durability == DurabilityPolicy.TRANSIENT_LOCAL
    volatile, _ = echo.choose_qos([sensor_qos()])
    assert volatile.durability == DurabilityPolicy.VOLATILE
    best_effort = QoSProfile(depth=50, reliability=ReliabilityPolicy.BEST_EFFORT)
    mixed, notes = echo.choose_qos([latched_qos(), best_effort])
    assert mixed.reliability == ReliabilityPolicy.BEST_EFFORT
    assert mixed.durability == DurabilityPolicy.VOLATILE
    assert mixed.depth == 50
    assert len(notes) == 2


def test_arguments() -> None:
    parser = echo.build_parser()
    options = parser.parse_args(['/t', '--count', '3', '--timeout', '2.5', '--full'])
    assert (options.topic, options.count, options.timeout, options.full) == ('/t', 3, 2.5, True)
    for bad in (['/t', '--count', '0'], ['/t', '--timeout', '-1'],
                ['/t', '--once', '--count', '2'], []):
        with pytest.raises(SystemExit) as caught:
            parser.parse_args(bad)
        assert caught.value.code == 2
