"""Shared helpers of the ROS tests: a private ROS domain per test, a private Context and node.

Every test that touches ROS runs in its own ``ROS_DOMAIN_ID`` with
``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``, so tests of several engineers and CI on one
machine never see each other's graph.  The id is derived from the process id and a counter
(or from ``HEXAPOD_TEST_DOMAIN_BASE`` and the counter when that is set), kept within
1..101, and held with a lock file under the temp directory while the test runs, so two
concurrent pytest processes never share one.

Use the fixtures ``ros_domain`` (the id, with the environment set for the test and its
subprocesses) and ``ros_probe`` (a node on a private ``Context``); both are registered by
``test/conftest.py`` and ``src/<pkg>/test/conftest.py``.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
import contextlib
from dataclasses import dataclass
import itertools
import os
from pathlib import Path
import time
from typing import Any

import pytest

from hexapod_msgs_py.node_tools import claim_domain_id as claim_free_domain, DomainLease

#: Root of the repository (this file is ``<repo>/test/rosenv.py``).
REPO: Path = Path(__file__).resolve().parents[1]
#: The virtual environment's ``bin`` directory: console scripts and the one Python to use.
VENV_BIN: Path = REPO / '.venv' / 'bin'
VENV_PYTHON: Path = VENV_BIN / 'python'

#: Environment variable that, when set, fixes the first domain id tried (plus a counter).
DOMAIN_BASE_ENV: str = 'HEXAPOD_TEST_DOMAIN_BASE'

_counter = itertools.count()


def claim_domain_id() -> DomainLease:
    """Return a free domain id in 1..101, locked against other processes of this machine."""
    base = os.environ.get(DOMAIN_BASE_ENV)
    offset = int(base) if base else os.getpid() * 7
    return claim_free_domain(offset + next(_counter))


#: The walking model's numba switch (hexapod_planner.jit).  Node and tool processes of the
#: tests run the pure-Python path unless a test asks for the compiled one or the user set it
#: (``HEXAPOD_JIT=1 make test``): loading the kernels costs seconds of CPU per process, and the
#: property tests prove both paths equal in-process.
JIT_ENV = 'HEXAPOD_JIT'


def ros_environment(domain_id: int, base: dict[str, str] | None = None, *,
                    compiled: bool = False) -> dict[str, str]:
    """Return an environment for a subprocess in ``domain_id``, with .venv/bin first on PATH.

    ``compiled`` lets its walking models use numba's kernels (see :data:`JIT_ENV`).
    """
    env = dict(os.environ if base is None else base)
    if not env.get(JIT_ENV, '').strip():
        env[JIT_ENV] = '1' if compiled else '0'
    env['ROS_DOMAIN_ID'] = str(domain_id)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env.pop('ROS_STATIC_PEERS', None)
    env.pop('ROS_LOCALHOST_ONLY', None)
    env['PATH'] = os.pathsep.join([str(VENV_BIN), env.get('PATH', '')])
    env['PYTHONUNBUFFERED'] = '1'
    return env


@pytest.fixture
def ros_domain(monkeypatch: pytest.MonkeyPatch) -> Iterator[int]:
    """Give the test a private ROS domain id; its environment and subprocesses use it."""
    lease = claim_domain_id()
    for key, value in ros_environment(lease.domain_id).items():
        # The numba switch stays out of this process: its models keep one path per worker.
        if key != JIT_ENV and os.environ.get(key) != value:
            monkeypatch.setenv(key, value)
    for key in ('ROS_STATIC_PEERS', 'ROS_LOCALHOST_ONLY'):
        monkeypatch.delenv(key, raising=False)
    try:
        yield lease.domain_id
    finally:
        lease.release()


@dataclass
class RosProbe:
    """A node on a private Context with its own executor, for in-process rclpy tests."""

    context: Any
    node: Any
    executor: Any

    def spin_for(self, seconds: float) -> None:
        """Spin the executor for ``seconds``."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=min(0.05, max(0.0, end - time.monotonic())))

    def spin_until(self, predicate: Callable[[], bool], timeout: float) -> bool:
        """Spin until ``predicate()`` holds or ``timeout`` seconds pass; return the predicate."""
        end = time.monotonic() + timeout
        while not predicate():
            if time.monotonic() > end:
                return False
            self.executor.spin_once(timeout_sec=0.05)
        return True


@contextlib.contextmanager
def private_node(name: str, *, domain_id: int | None = None) -> Iterator[RosProbe]:
    """Yield a :class:`RosProbe` whose node lives on its own ``rclpy`` Context."""
    import rclpy
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    if domain_id is None and os.environ.get('ROS_DOMAIN_ID'):
        domain_id = int(os.environ['ROS_DOMAIN_ID'])
    context = Context()
    # No signal handlers: pytest keeps its own Ctrl-C handling.
    rclpy.init(context=context, domain_id=domain_id,
               signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node(name, context=context, start_parameter_services=False)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        yield RosProbe(context=context, node=node, executor=executor)
    finally:
        executor.shutdown()
        node.destroy_node()
        context.try_shutdown()


@pytest.fixture
def ros_probe(ros_domain: int) -> Iterator[RosProbe]:
    """Give the test a node named ``probe`` on a private Context in its private domain."""
    with private_node('probe', domain_id=ros_domain) as probe:
        yield probe


@contextlib.contextmanager
def node_process(module: str, *ros_args: str, domain_id: int) -> Iterator[Any]:
    """Run ``python -m module --ros-args ...`` in ``domain_id``; yield it; stop it cleanly.

    The yielded :class:`hexapod_sim.bringup.processes.NodeProcess` collects its output lines in
    ``.lines`` for the test to inspect.
    """
    from hexapod_sim.bringup.processes import NodeProcess

    lines: list[str] = []
    proc = NodeProcess(module.rsplit('.', 1)[-1], module, ros_args=list(ros_args),
                       env=ros_environment(domain_id), output=lines.append)
    proc.lines = lines
    proc.start()
    try:
        yield proc
    finally:
        proc.stop()


def wait_for(predicate: Callable[[], bool], probe: RosProbe, timeout: float = 20.0) -> bool:
    """Spin ``probe`` until ``predicate()`` holds; return whether it did."""
    return probe.spin_until(predicate, timeout)


def child_pids(pid: int) -> set[int]:
    """Return the pids of the direct children of ``pid`` (empty once it is gone)."""
    found: set[int] = set()
    for task in Path(f'/proc/{pid}/task').glob('*'):
        try:
            found |= {int(c) for c in (task / 'children').read_text().split()}
        except OSError:
            pass
    return found


def process_alive(pid: int) -> bool:
    """Return whether ``pid`` runs (a zombie counts as gone)."""
    try:
        state = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()[0]
    except OSError:
        return False
    return state != 'Z'
