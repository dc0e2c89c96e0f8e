"""Signals and processes: the launcher and the nodes stop cleanly and leave nothing behind.

Process-level tests, each a short kinematic walk on a tiny terrain (or no walk at all):
SIGKILL of ``hexapod_launch`` leaves no node running (they die with their parent), SIGINT or
SIGTERM during the pretraining stops without a traceback, a second signal during a node's
shutdown does not cut it short, and a node with a bad start-up parameter logs one FATAL line
and exits nonzero.  SIGTERM of ``hexapod_launch`` during ``--hold`` after the goal (nodes
stopped, report written, the goal stays the result, exit 0) is checked on the kinematic walk
of test_graph.py, which is cut short in its hold that way.
"""

import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from rosenv import child_pids, process_alive, ros_environment, VENV_BIN, VENV_PYTHON

pytestmark = [pytest.mark.ros, pytest.mark.slow]

TERRAIN = 'flat:length=2'
#: Bound on every wait for a process (generous: a loaded machine starts nodes slowly).
LIMIT = 180.0


def _start_launcher(tmp_path, domain, *args):
    log = open(tmp_path / 'launcher.log', 'w')
    command = [str(VENV_BIN / 'hexapod_launch'), '--backend', 'kinematic', '--terrain', TERRAIN,
               '--report', str(tmp_path / 'report'), '--no-record', '--no-picture', *args]
    proc = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT,
                            stdin=subprocess.DEVNULL, env=ros_environment(domain))
    log.close()
    return proc


def _wait_for_line(proc, tmp_path, text, timeout=LIMIT):
    """Wait until the launcher printed ``text``; return its children seen by then."""
    end = time.monotonic() + timeout
    children = set()
    while time.monotonic() < end:
        children |= child_pids(proc.pid)
        if text in (tmp_path / 'launcher.log').read_text():
            return children | child_pids(proc.pid)
        assert proc.poll() is None, (tmp_path / 'launcher.log').read_text()
        time.sleep(0.1)
    proc.kill()
    pytest.fail(f'no {text!r} within {timeout} s: {(tmp_path / "launcher.log").read_text()}')


def _assert_gone(pids, timeout=30.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end and any(process_alive(pid) for pid in pids):
        time.sleep(0.2)
    left = [pid for pid in pids if process_alive(pid)]
    for pid in left:
        os.kill(pid, signal.SIGKILL)
    assert not left, f'node processes left running: {left}'


def test_sigkill_of_the_launcher_takes_the_nodes_with_it(tmp_path, ros_domain):
    proc = _start_launcher(tmp_path, ros_domain, '--pretrain-passes', '0', '--hold', '60')
    # The four nodes are up once the walk starts; the walk need not end first.
    children = _wait_for_line(proc, tmp_path, 'graph up, walking')
    assert len(children) == 4
    proc.kill()
    proc.wait(LIMIT)
    _assert_gone(children)


@pytest.mark.parametrize('sig,code', [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_during_the_pretraining_stops_cleanly(tmp_path, ros_domain, sig, code):
    proc = _start_launcher(tmp_path, ros_domain, '--method', 'q', '--pretrain-passes', '100000')
    _wait_for_line(proc, tmp_path, 'pass ')
    proc.send_signal(sig)
    assert proc.wait(LIMIT) == code
    output = (tmp_path / 'launcher.log').read_text()
    assert 'Traceback' not in output and 'KeyboardInterrupt' not in output
    assert f'interrupted ({signal.Signals(sig).name}) before the walk started' in output


SLOW_SHUTDOWN = textwrap.dedent("""
    import os, signal, sys, time
    from pathlib import Path
    from rclpy.node import Node
    from hexapod_msgs_py.node_tools import run_node

    out, first = Path(sys.argv[1]), getattr(signal, sys.argv[2])

    class SlowShutdown(Node):
        def __init__(self):
            super().__init__('slow_shutdown')
            self.create_timer(0.2, lambda: os.kill(os.getpid(), first))

        def close(self):
            # Signals in the middle of the save, as double Ctrl-C or ros2 launch send them.
            with open(out, 'w') as stream:
                for i, sig in enumerate((signal.SIGINT, signal.SIGTERM, signal.SIGINT)):
                    os.kill(os.getpid(), sig)
                    time.sleep(0.05)
                    stream.write(f'{i}\\n')
            out.with_suffix('.closed').touch()

        def destroy_node(self):
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)
            super().destroy_node()
            out.with_suffix('.destroyed').touch()

    raise SystemExit(run_node(SlowShutdown, []))
""")


@pytest.mark.parametrize('first', ['SIGINT', 'SIGTERM'])
def test_a_second_signal_does_not_cut_a_nodes_shutdown_short(tmp_path, ros_domain, first):
    script = tmp_path / 'slow.py'
    script.write_text(SLOW_SHUTDOWN)
    out = tmp_path / 'table.txt'
    done = subprocess.run([str(VENV_PYTHON), str(script), str(out), first], capture_output=True,
                          text=True, timeout=LIMIT, env=ros_environment(ros_domain))
    assert done.returncode == 0, done.stderr
    assert 'Traceback' not in done.stderr
    assert out.read_text() == '0\n1\n2\n'
    assert out.with_suffix('.closed').exists() and out.with_suffix('.destroyed').exists()


def test_a_bad_start_up_parameter_is_one_fatal_line_and_a_nonzero_exit(ros_domain):
    cases = [('hexapod_learner.learner_node', 'method:=bogus', 'parameter method'),
             ('hexapod_terrain.terrain_node', 'terrain:=/missing.yaml', 'parameter terrain'),
             ('hexapod_terrain.terrain_node', 'goal_x:=nan', 'goal_x'),
             ('hexapod_sim.sim_node', 'max_steps:=many', 'max_steps'),
             ('hexapod_sim.sim_node', 'backend:=warp', 'parameter backend')]
    # All at once: each is a Python start-up that mostly waits for its imports.
    started = [subprocess.Popen([str(VENV_PYTHON), '-m', module, '--ros-args', '-p', value],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                env=ros_environment(ros_domain)) for module, value, _ in cases]
    for process, (module, value, named) in zip(started, cases):
        try:
            stdout, stderr = process.communicate(timeout=LIMIT)
        finally:
            if process.poll() is None:
                process.kill()
        output = stdout + stderr
        fatal = [line for line in output.splitlines() if '[FATAL]' in line]
        assert process.returncode == 1, (value, output)
        assert len(fatal) == 1 and named in fatal[0], (value, output)
        assert 'Traceback' not in output, (value, output)


def test_the_launcher_children_get_the_parent_death_signal():
    # The preexec_fn asks the kernel for SIGTERM on the parent's death; read it back.
    probe = ('import ctypes, signal; v = ctypes.c_int(); '
             'ctypes.CDLL(None).prctl(2, ctypes.byref(v), 0, 0, 0); print(v.value)')
    from hexapod_sim.bringup.processes import die_with_parent
    done = subprocess.run([sys.executable, '-c', probe], capture_output=True, text=True,
                          timeout=30, preexec_fn=die_with_parent())
    assert int(done.stdout) == signal.SIGTERM


PARENT = textwrap.dedent("""
    import subprocess, sys, time
    table = sys.argv[1]
    nodes = [('hexapod_terrain.terrain_node', ['-p', 'terrain:=flat:length=2']),
             ('hexapod_learner.learner_node', ['-p', 'method:=q', '-p', f'table:={table}'])]
    children = [subprocess.Popen([sys.executable, '-u', '-m', module, '--ros-args', *args])
                for module, args in nodes]
    print('children', *[child.pid for child in children], flush=True)
    time.sleep(600)
""")


@pytest.mark.parametrize('sig', [signal.SIGTERM, signal.SIGKILL])
def test_nodes_never_outlive_the_process_that_started_them(tmp_path, ros_domain, sig):
    # As ros2 launch started them: plain children, no preexec_fn.  A SIGTERM of ros2 launch
    # cancels it without stopping them (launch's own "orphaned processes" warning); the
    # node mains asked the kernel for SIGTERM on their parent's death, and save the table.
    table = tmp_path / 'q.table'
    log_path = tmp_path / 'nodes.log'
    with open(log_path, 'w') as log:
        parent = subprocess.Popen([str(VENV_PYTHON), '-c', PARENT, str(table)], stdout=log,
                                  stderr=subprocess.STDOUT, env=ros_environment(ros_domain))

    def up(text):
        # Both nodes spinning (each logs its transient-local inputs just before it spins) and
        # the learner holding the terrain's model: tables are saved with the model they were
        # learnt on, so a learner stopped before the map came in has nothing to save.
        return all(f'[{node}]: subscribes transient local' in text
                   for node in ('terrain_node', 'learner_node')) \
            and '[learner_node]: terrain model ready' in text
    end = time.monotonic() + LIMIT
    while time.monotonic() < end and not up(log_path.read_text()):
        assert parent.poll() is None, log_path.read_text()
        time.sleep(0.2)
    output = log_path.read_text()
    assert up(output), output
    children = [int(pid) for pid in output.split('children', 1)[1].split('\n')[0].split()]
    parent.send_signal(sig)
    parent.wait(LIMIT)
    _assert_gone(children, timeout=30)
    output = log_path.read_text()
    assert 'saved' in output and 'on shutdown' in output and table.exists(), output
    assert 'Traceback' not in output, output


def test_the_transient_local_inputs_line_says_what_a_publisher_must_offer():
    from rclpy.qos import DurabilityPolicy, QoSProfile
    from hexapod_msgs_py.node_tools import latched_inputs_line
    from hexapod_msgs_py.qos import latched_qos, sensor_qos, step_qos
    line = latched_inputs_line([('/hexapod/leg_state', step_qos()),
                                ('/terrain/footprint_map', latched_qos()),
                                ('/hexapod/joint_states', sensor_qos())])
    assert line == ('subscribes transient local, reliable to /hexapod/leg_state, '
                    '/terrain/footprint_map: a publisher must offer that (ros2 topic pub '
                    '--qos-durability transient_local --qos-reliability reliable)')
    assert latched_inputs_line([('/hexapod/odom', sensor_qos())]) == ''
    best_effort = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    best_effort.reliability = 2  # BEST_EFFORT
    assert '--qos-reliability' not in latched_inputs_line([('/x', best_effort)])
