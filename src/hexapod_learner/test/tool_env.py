"""The environment of the learner's tool tests, in their subprocesses and in-process.

The tools run the pure-Python walking model there (``HEXAPOD_JIT=0`` unless the user set it,
as ``test/rosenv.py`` does for node processes): numba's load costs seconds of CPU per process
(and per Ray worker), and the property tests and the decision benchmark's test check the
compiled path.
"""

from __future__ import annotations

import contextlib
import os
from typing import Iterator


def pure_env(**extra: str) -> dict[str, str]:
    """Return this process's environment with the pure-Python model, updated with ``extra``."""
    return {**os.environ, 'HEXAPOD_JIT': os.environ.get('HEXAPOD_JIT') or '0', **extra}


@contextlib.contextmanager
def pure_model() -> Iterator[None]:
    """Select the pure-Python model in this process (as :func:`pure_env`), then restore it."""
    from hexapod_planner import jit

    saved = os.environ.get(jit.ENV)
    os.environ[jit.ENV] = saved or '0'
    jit.enabled.cache_clear()
    try:
        yield
    finally:
        if saved is None:
            del os.environ[jit.ENV]
        else:
            os.environ[jit.ENV] = saved
        jit.enabled.cache_clear()
