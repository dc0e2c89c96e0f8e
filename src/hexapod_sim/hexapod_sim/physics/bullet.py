"""pybullet, imported and connected without the banner its C code prints.

pybullet's C library writes ``pybullet build time: ...`` when it is imported and
``argv[0]=`` when a client connects, straight to the process's stdout/stderr file
descriptors, so that every node start would print them.  Here both happen with those file
descriptors pointed at ``/dev/null`` for the moment it takes; errors still surface as Python
exceptions.  Every sim module takes ``pybullet`` and :func:`connect` from here.
"""

from __future__ import annotations

from contextlib import contextmanager
import ctypes
import os
import sys
from typing import Iterator


@contextmanager
def c_output_silenced(fds: tuple[int, ...] = (1, 2)) -> Iterator[None]:
    """Point the C-level file descriptors ``fds`` at /dev/null for the ``with`` block."""
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (AttributeError, OSError, ValueError):
            pass
    try:
        saved = [os.dup(fd) for fd in fds]
    except OSError:
        yield  # no such descriptors (a daemon): nothing to silence
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        for fd in fds:
            os.dup2(devnull, fd)
        yield
    finally:
        try:
            ctypes.CDLL(None).fflush(None)  # C stdio buffers go to /dev/null, not later to us
        except (OSError, AttributeError):
            pass
        for fd, copy in zip(fds, saved):
            os.dup2(copy, fd)
            os.close(copy)
        os.close(devnull)


with c_output_silenced():
    import pybullet  # noqa: E402 (imported inside the silencing block on purpose)
    from pybullet_utils.bullet_client import BulletClient  # noqa: E402


def connect(*, gui: bool = False) -> BulletClient:
    """Return a new physics client, DIRECT unless ``gui``, connected without the banner."""
    with c_output_silenced():
        return BulletClient(connection_mode=pybullet.GUI if gui else pybullet.DIRECT)


__all__ = ['BulletClient', 'c_output_silenced', 'connect', 'pybullet']
