"""Every console script of every package starts and answers ``--help``.

The scripts are read from the ``setup.py`` files (``test/test_workspace.py``, which also
builds the workspace with colcon), so an entry point added later is covered without editing
this test.  A module of its own so that pytest-xdist can run it beside the colcon builds.
"""

from __future__ import annotations

import subprocess

import pytest

from rosenv import REPO, ros_environment, VENV_BIN
from workspace_packages import SCRIPTS  # noqa: I100, I201 (the test folder's own module)

HELP_TIMEOUT = 60


@pytest.mark.parametrize('package, script, target', SCRIPTS,
                         ids=[script for _, script, _ in SCRIPTS])
def test_console_script_help(ros_domain: int, package: str, script: str, target: str) -> None:
    path = VENV_BIN / script
    assert path.exists(), f'{path} missing: run `make venv` to install {package}'
    # In a private domain: a script that ignored --help and started a node stays harmless.
    try:
        result = subprocess.run([str(path), '--help'], cwd=REPO, capture_output=True,
                                text=True, timeout=HELP_TIMEOUT,
                                env=ros_environment(ros_domain))
    except subprocess.TimeoutExpired:
        pytest.fail(f'{script} ({target}) --help did not exit within {HELP_TIMEOUT} s; '
                    'main() should parse its arguments before spinning')
    assert result.returncode == 0, f'{script} ({target}) --help failed:\n{result.stderr}'
    assert result.stdout.strip(), f'{script} --help printed nothing'
