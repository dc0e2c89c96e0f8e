"""A late subscriber to a stance topic gets the current stance only, not a history of them.

The issue this pins down: ``ros2 topic echo --once /hexapod/leg_state`` printed the oldest
of ten kept leg states (a stance from many steps ago), not the one the robot stands in.
"""

from __future__ import annotations

import subprocess

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray
import pytest

from hexapod_msgs_py import names
from hexapod_msgs_py.conversions import (footholds_to_msg, leg_state_from_msg,
                                         leg_state_to_msg)
from hexapod_msgs_py.domain import LegState
from hexapod_msgs_py.qos import publisher_qos, qos_for_topic
import rosenv

pytestmark = [pytest.mark.ros, pytest.mark.slow]


def _leg_state(step: int) -> DiagnosticArray:
    return leg_state_to_msg(LegState(step=step, stamp_ns=1000 + step, p=(0.12,) * 6,
                                     r=(0.5,) * 6))


def test_late_subscribers_get_only_the_latest_stance(ros_domain, ros_probe):
    node = ros_probe.node
    states = node.create_publisher(DiagnosticArray, names.LEG_STATE_TOPIC,
                                   publisher_qos(names.LEG_STATE_TOPIC))
    feet = node.create_publisher(PoseArray, names.FOOTHOLDS_TOPIC,
                                 publisher_qos(names.FOOTHOLDS_TOPIC))
    for step in range(12):
        states.publish(_leg_state(step))
        feet.publish(footholds_to_msg(((0.1 * step, 0.0, 0.0),) * 6, stamp_ns=1000 + step))
    # An in-process subscriber that comes late, with the wire table's QoS.
    late_states, late_feet = [], []
    node.create_subscription(DiagnosticArray, names.LEG_STATE_TOPIC, late_states.append,
                             qos_for_topic(names.LEG_STATE_TOPIC))
    node.create_subscription(PoseArray, names.FOOTHOLDS_TOPIC, late_feet.append,
                             qos_for_topic(names.FOOTHOLDS_TOPIC))
    assert rosenv.wait_for(lambda: late_states and late_feet, ros_probe)
    ros_probe.spin_for(0.5)
    assert [leg_state_from_msg(m).step for m in late_states] == [11]
    assert [m.header.stamp.nanosec for m in late_feet] == [1011]
    # And the echo a user runs (it subscribes like ros2 topic echo, matching the publisher).
    echo = subprocess.Popen([str(rosenv.VENV_BIN / 'hexapod_echo'), names.LEG_STATE_TOPIC,
                             '--once', '--timeout', '30'], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True,
                            env=rosenv.ros_environment(ros_domain))
    while echo.poll() is None:
        ros_probe.spin_for(0.1)
    out, err = echo.communicate()
    assert echo.returncode == 0, err
    step_values = [line for line in out.splitlines() if "value: '" in line]
    assert 'key: step' in out and "value: '11'" in out, out
    assert "value: '0'" not in '\n'.join(step_values)


@pytest.mark.parametrize('topic', [names.STEP_OUTCOME_TOPIC, names.GAIT_DECISION_TOPIC])
def test_echo_once_of_a_step_topic_prints_the_current_step(ros_domain, ros_probe, topic):
    # Issue 19: `ros2 topic echo --once /hexapod/step_outcome` printed step 28 when the last
    # was 37, so a decision built from its next_step / next_stamp_ns was dropped.
    publisher = ros_probe.node.create_publisher(DiagnosticArray, topic, publisher_qos(topic))
    for step in range(12):
        publisher.publish(_leg_state(step))  # any DiagnosticArray: only the replay counts
    late = []
    ros_probe.node.create_subscription(DiagnosticArray, topic, late.append,
                                       qos_for_topic(topic))
    assert rosenv.wait_for(lambda: late, ros_probe)
    ros_probe.spin_for(0.5)
    assert [leg_state_from_msg(m).step for m in late] == [11]
