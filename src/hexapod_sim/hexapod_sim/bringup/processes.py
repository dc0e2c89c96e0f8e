"""Child processes of the launcher: start a node, prefix its output, stop it without orphans.

Each node runs in its own session (so a Ctrl-C in the terminal reaches the launcher only,
which then stops the nodes in order), and on Linux asks the kernel to send it SIGTERM when
the launcher dies (``prctl(PR_SET_PDEATHSIG)``), so even a SIGKILL of the launcher leaves no
node behind: rclpy handles that SIGTERM like Ctrl-C.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import os
import signal
import subprocess
import sys
import threading
import time
from typing import Any, Callable, IO, Sequence

from hexapod_msgs_py import node_tools


def die_with_parent() -> Callable[[], None] | None:
    """Return a ``preexec_fn`` that ties the child's life to this process (None off Linux).

    The kernel signals the child when the *thread* that forked it ends, so start children
    from the main thread (the launcher does).  The node mains ask for the same themselves
    (:func:`hexapod_msgs_py.node_tools.die_with_parent`); asking here too covers the
    child's start-up, before its main runs.
    """
    if not node_tools.die_with_parent_supported():
        return None
    parent = os.getpid()
    return lambda: node_tools.die_with_parent(parent)


#: A folder: every node the launcher starts runs under cProfile and writes NAME.prof there
#: when it exits (docs/benchmarks.md: a profile of the graph's step across its nodes).
PROFILE_ENV = 'HEXAPOD_PROFILE_DIR'


def _profiler(name: str) -> list[str]:
    """Return the interpreter arguments that run a node under cProfile, if asked for."""
    folder = os.environ.get(PROFILE_ENV, '').strip()
    if not folder:
        return []
    os.makedirs(folder, exist_ok=True)
    return ['-m', 'cProfile', '-o', os.path.join(folder, f'{name}.prof')]


@dataclass
class NodeProcess:
    """One node started as ``python -m MODULE --ros-args ...`` in its own process group."""

    name: str
    module: str
    ros_args: Sequence[str] = ()
    env: dict[str, str] | None = None
    output: Callable[[str], None] = print
    process: subprocess.Popen | None = field(default=None, init=False)
    _reader: threading.Thread | None = field(default=None, init=False)

    def start(self) -> None:
        """Start the node; its output lines reach ``output`` prefixed with ``[name]``."""
        command = [sys.executable, '-u', *_profiler(self.name), '-m', self.module,
                   '--ros-args', *self.ros_args]
        self.process = subprocess.Popen(
            command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
            env=self.env, text=True, bufsize=1, start_new_session=True,
            preexec_fn=die_with_parent())
        self._reader = threading.Thread(target=self._pump, args=(self.process.stdout,),
                                        daemon=True)
        self._reader.start()

    def _pump(self, stream: IO[str]) -> None:
        for line in stream:
            self.output(f'[{self.name}] {line.rstrip()}')

    @property
    def running(self) -> bool:
        """Whether the process is alive."""
        return self.process is not None and self.process.poll() is None

    @property
    def returncode(self) -> int | None:
        """The exit code, or None while running."""
        return None if self.process is None else self.process.poll()

    def stop(self, timeout: float = 8.0) -> int | None:
        """Stop the node: SIGINT (clean rclpy shutdown), then SIGTERM, then SIGKILL the group."""
        if self.process is None:
            return None
        for sig, wait in ((signal.SIGINT, timeout), (signal.SIGTERM, 3.0), (signal.SIGKILL, 3.0)):
            if self.process.poll() is not None:
                break
            try:
                os.killpg(self.process.pid, sig)
            except ProcessLookupError:
                break
            try:
                self.process.wait(wait)
            except subprocess.TimeoutExpired:
                continue
        # The process group may hold helpers of the node; leave none behind.
        try:
            os.killpg(self.process.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
        if self._reader is not None:
            self._reader.join(timeout=2.0)
        return self.process.poll()


def stop_all(processes: Sequence[NodeProcess], timeout: float = 8.0) -> dict[str, int | None]:
    """Stop every process (all get SIGINT first, so they shut down in parallel)."""
    for proc in processes:
        if proc.running:
            try:
                os.killpg(proc.process.pid, signal.SIGINT)
            except ProcessLookupError:
                pass
    deadline = time.monotonic() + timeout
    for proc in processes:
        if proc.process is not None:
            try:
                proc.process.wait(max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                pass
    return {proc.name: proc.stop(timeout=1.0) for proc in processes}


# -- the launcher's own signals -----------------------------------------------------------------
#: Signals that stop the launcher the way Ctrl-C does.
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


class Interrupted(KeyboardInterrupt):
    """SIGINT, SIGTERM or SIGHUP arrived; ``code`` is the exit code, 128 + the signal."""

    def __init__(self, signum: int) -> None:
        """Keep the signal's name and the exit code that reports it."""
        self.signal_name = signal.Signals(signum).name
        self.code = 128 + int(signum)
        super().__init__(self.signal_name)


def _raise_interrupted(signum: int, frame: Any) -> None:
    raise Interrupted(signum)


def _already_stopping(signum: int, frame: Any) -> None:
    # No print(): the main thread may hold the printer's lock while this handler runs.
    os.write(2, f'hexapod_launch: {signal.Signals(signum).name} ignored, already '
                'stopping the nodes\n'.encode())


def catch_stop_signals() -> None:
    """Make SIGTERM and SIGHUP raise :class:`Interrupted` in the main thread, like SIGINT."""
    for sig in STOP_SIGNALS:
        signal.signal(sig, _raise_interrupted)


def hold_stop_signals() -> None:
    """From now on the stop signals only print that the launcher is already stopping.

    The shutdown (stopping the nodes, writing the report) then runs to its end instead of
    being cut off by a second Ctrl-C.
    """
    for sig in STOP_SIGNALS:
        signal.signal(sig, _already_stopping)
