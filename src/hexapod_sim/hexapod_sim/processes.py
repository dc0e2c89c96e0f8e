"""Child processes of the launcher: start a node, prefix its output, stop it without orphans."""

from __future__ import annotations

from dataclasses import dataclass, field
import os
import signal
import subprocess
import sys
import threading
import time
from typing import Callable, IO, Sequence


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
        command = [sys.executable, '-u', '-m', self.module, '--ros-args', *self.ros_args]
        self.process = subprocess.Popen(
            command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
            env=self.env, text=True, bufsize=1, start_new_session=True)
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
