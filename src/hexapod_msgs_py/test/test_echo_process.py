"""``hexapod_echo`` as a user runs it: a separate process against a publisher of this test.

Each test has its own ROS domain (the ``ros_domain`` fixture of ``test/rosenv.py``) and its
publisher lives on a private rclpy Context; the echo process inherits the domain through
the environment.
"""

from __future__ import annotations

from collections.abc import Callable
import signal
import subprocess
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import OccupancyGrid
import numpy as np
import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy

from hexapod_msgs_py.conversions import leg_state_to_msg, occupancy_grid_to_msg
from hexapod_msgs_py.domain import LegState
from hexapod_msgs_py.names import FOOTPRINT_MAP_TOPIC, LEG_STATE_TOPIC
from hexapod_msgs_py.qos import latched_qos, step_qos
import rosenv  # the shared helpers of <repo>/test, put on sys.path by conftest.py

pytestmark = [pytest.mark.ros, pytest.mark.slow]

ECHO = str(rosenv.VENV_BIN / 'hexapod_echo')
#: Bound on one echo run; discovery on localhost takes well under a second.
RUN_LIMIT = 60.0


def _start(domain_id: int, *args: str) -> subprocess.Popen:
    return subprocess.Popen([ECHO, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=rosenv.ros_environment(domain_id))


def _finish(process: subprocess.Popen, probe: rosenv.RosProbe,
            tick: Callable[[], None] | None = None) -> tuple[int, str, str]:
    """Spin the probe (calling ``tick`` each round) until the echo exits; return its result."""
    end = time.monotonic() + RUN_LIMIT
    while process.poll() is None:
        if time.monotonic() > end:
            process.kill()
            stdout, stderr = process.communicate()
            pytest.fail(f'hexapod_echo did not finish in {RUN_LIMIT} s:\n{stdout}\n{stderr}')
        if tick is not None:
            tick()
        probe.spin_for(0.1)
    stdout, stderr = process.communicate()
    return process.returncode, stdout, stderr


def _leg_state(step: int) -> DiagnosticArray:
    return leg_state_to_msg(LegState(step=step, stamp_ns=step, p=(0.12,) * 6, r=(0.5,) * 6))


def test_echo_once_prints_a_step_loop_message(
        ros_domain: int, ros_probe: rosenv.RosProbe) -> None:
    publisher = ros_probe.node.create_publisher(DiagnosticArray, LEG_STATE_TOPIC, step_qos())
    steps = iter(range(10 ** 6))
    process = _start(ros_domain, LEG_STATE_TOPIC, '--once', '--timeout', '30')
    code, stdout, stderr = _finish(process, ros_probe,
                                   lambda: publisher.publish(_leg_state(next(steps))))
    assert code == 0, stderr
    assert stdout.count('\n---\n') == 1 and stdout.endswith('---\n')
    assert '  name: R1\n' in stdout and '  name: L3\n' in stdout
    assert '  - key: p\n' in stdout and '  message: p=0.120 m r=0.50\n' in stdout
    assert '  frame_id: map\n' in stdout


def test_echo_count_prints_that_many_messages(
        ros_domain: int, ros_probe: rosenv.RosProbe) -> None:
    publisher = ros_probe.node.create_publisher(DiagnosticArray, LEG_STATE_TOPIC, step_qos())
    steps = iter(range(10 ** 6))
    process = _start(ros_domain, 'hexapod/leg_state', '--count', '3', '--timeout', '30')
    code, stdout, stderr = _finish(process, ros_probe,
                                   lambda: publisher.publish(_leg_state(next(steps))))
    assert code == 0, stderr
    assert stdout.count('---\n') == 3


def test_late_echo_receives_the_latched_map(
        ros_domain: int, ros_probe: rosenv.RosProbe) -> None:
    publisher = ros_probe.node.create_publisher(OccupancyGrid, FOOTPRINT_MAP_TOPIC,
                                                latched_qos())
    cells = np.zeros((10, 20), np.int8)
    cells[0, 1] = 100
    cells[0, 2] = -1
    publisher.publish(occupancy_grid_to_msg(cells, resolution=0.05, origin=(-1.0, 0.5, 0.0)))
    ros_probe.spin_for(1.0)  # published once, well before anyone subscribes

    latecomer = _start(ros_domain, FOOTPRINT_MAP_TOPIC, '--once', '--timeout', '30', '--verbose')
    code, stdout, stderr = _finish(latecomer, ros_probe)
    assert code == 0, stderr
    assert 'transient_local' in stderr
    assert '  width: 20\n  height: 10\n' in stdout
    assert 'data: [0, 100, -1, 0, ' in stdout
    assert "'...']  # 200 items" in stdout

    full = _start(ros_domain, FOOTPRINT_MAP_TOPIC, '--once', '--timeout', '30', '--full')
    code, stdout, stderr = _finish(full, ros_probe)
    assert code == 0, stderr
    assert '...' not in stdout
    data = stdout.split('\ndata: [', 1)[1].split(']', 1)[0]
    assert len(data.split(', ')) == 200


def test_echo_follows_a_best_effort_publisher(
        ros_domain: int, ros_probe: rosenv.RosProbe) -> None:
    best_effort = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
    publisher = ros_probe.node.create_publisher(DiagnosticArray, LEG_STATE_TOPIC, best_effort)
    steps = iter(range(10 ** 6))
    code, stdout, stderr = _finish(
        _start(ros_domain, LEG_STATE_TOPIC, '--once', '--timeout', '30', '-v'), ros_probe,
        lambda: publisher.publish(_leg_state(next(steps))))
    assert code == 0, stderr
    assert 'best_effort' in stderr
    assert '  name: R1\n' in stdout


def test_echo_times_out_with_a_clear_message(ros_domain: int) -> None:
    started = time.monotonic()
    result = subprocess.run([ECHO, '/hexapod/nobody', '--timeout', '1'], capture_output=True,
                            text=True, timeout=RUN_LIMIT, env=rosenv.ros_environment(ros_domain))
    assert result.returncode == 1
    assert 'timed out after 1 s: no publisher on /hexapod/nobody' in result.stderr
    assert result.stdout == ''
    assert time.monotonic() - started < RUN_LIMIT


def test_echo_times_out_when_too_few_messages_arrive(
        ros_domain: int, ros_probe: rosenv.RosProbe) -> None:
    publisher = ros_probe.node.create_publisher(OccupancyGrid, FOOTPRINT_MAP_TOPIC,
                                                latched_qos())
    publisher.publish(occupancy_grid_to_msg(np.zeros((2, 2), np.int8), resolution=1.0))
    code, stdout, stderr = _finish(
        _start(ros_domain, FOOTPRINT_MAP_TOPIC, '--count', '2', '--timeout', '12'), ros_probe)
    assert code == 1
    assert stdout.count('---\n') == 1
    assert 'received 1 of 2 messages' in stderr


def test_ctrl_c_exits_cleanly(ros_domain: int) -> None:
    process = subprocess.Popen([ECHO, '/hexapod/nobody'], stdout=subprocess.DEVNULL,
                               stderr=subprocess.PIPE, text=True,
                               env=rosenv.ros_environment(ros_domain))
    lines: list[str] = []
    reader = threading.Thread(target=lambda: [lines.append(line) for line in process.stderr],
                              daemon=True)
    reader.start()
    # Once it says it waits, it spins (a Ctrl-C during the imports of a loaded machine
    # would test Python's start-up instead); whatever else it logs before that is kept.
    end = time.monotonic() + RUN_LIMIT
    while not any('waiting for a publisher of /hexapod/nobody' in line for line in lines):
        if time.monotonic() > end or process.poll() is not None:
            process.kill()
            pytest.fail(f'hexapod_echo never said that it waits: {"".join(lines)}')
        time.sleep(0.05)
    assert process.poll() is None
    process.send_signal(signal.SIGINT)
    process.wait(timeout=RUN_LIMIT)
    reader.join(timeout=RUN_LIMIT)
    stderr = ''.join(lines)
    assert process.returncode == 0, stderr
    assert 'Traceback' not in stderr
