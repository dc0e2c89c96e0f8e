"""The environment of the learner's tool tests' subprocesses.

The tools run the pure-Python walking model there (``HEXAPOD_JIT=0`` unless the user set it,
as ``test/rosenv.py`` does for node processes): numba's load costs seconds of CPU per process
(and per Ray worker), and the property tests and the decision benchmark's test check the
compiled path.
"""

from __future__ import annotations

import os


def pure_env(**extra: str) -> dict[str, str]:
    """Return this process's environment with the pure-Python model, updated with ``extra``."""
    return {**os.environ, 'HEXAPOD_JIT': os.environ.get('HEXAPOD_JIT') or '0', **extra}
