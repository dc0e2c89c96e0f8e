"""Every console script of every package starts and answers ``--help``.

The scripts are read from the ``setup.py`` files (``test/test_workspace.py``, which also
builds the workspace with colcon), so an entry point added later is covered without editing
this test.  A module of its own so that pytest-xdist can run it beside the colcon builds.

One Python process runs every installed script file as ``__main__`` in turn (the file pip
wrote, through its shebang's interpreter): starting 29 interpreters for this cost some 25
CPU-s of imports, a tenth of the suite's budget.  Each script still runs its own file, its
own import of its target and its own ``main()`` with ``--help``, under its own alarm;
``test/test_tool_arguments.py`` and the node tests start the scripts as processes of their
own.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from rosenv import claim_domain_id, REPO, ros_environment, VENV_BIN, VENV_PYTHON
from workspace_packages import SCRIPTS  # noqa: I100, I201 (the test folder's own module)

HELP_TIMEOUT = 60

#: Runs each script file given on the command line with ``--help``; prints a JSON result.
DRIVER = r"""
import contextlib, io, json, runpy, signal, sys

class Timeout(Exception):
    pass

def alarm(signum, frame):
    raise Timeout()

signal.signal(signal.SIGALRM, alarm)
limit, results = int(sys.argv[1]), {}
for path in sys.argv[2:]:
    out, err, code = io.StringIO(), io.StringIO(), None
    sys.argv = [path, '--help']
    signal.alarm(limit)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            runpy.run_path(path, run_name='__main__')
    except SystemExit as stop:
        code = stop.code if isinstance(stop.code, int) else (0 if stop.code is None else 1)
    except Timeout:
        code = 'timeout'
    except BaseException as error:
        code = f'{type(error).__name__}: {error}'
    finally:
        signal.alarm(0)
    results[path] = {'code': code, 'stdout': out.getvalue(), 'stderr': err.getvalue()}
print(json.dumps(results))
"""


@pytest.fixture(scope='module')
def help_runs() -> dict[str, dict]:
    """Run every script's ``--help`` in one interpreter; return its result per script path."""
    paths = [str(VENV_BIN / script) for _, script, _ in SCRIPTS
             if (VENV_BIN / script).exists()]
    # In a private domain: a script that ignored --help and started a node stays harmless.
    lease = claim_domain_id()
    try:
        done = subprocess.run([str(VENV_PYTHON), '-c', DRIVER, str(HELP_TIMEOUT), *paths],
                              cwd=REPO, capture_output=True, text=True,
                              timeout=HELP_TIMEOUT * len(paths) + 60,
                              env=ros_environment(lease.domain_id))
    finally:
        lease.release()
    assert done.returncode == 0, done.stderr[-4000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize('package, script, target', SCRIPTS,
                         ids=[script for _, script, _ in SCRIPTS])
def test_console_script_help(help_runs: dict, package: str, script: str, target: str) -> None:
    path = VENV_BIN / script
    assert path.exists(), f'{path} missing: run `make venv` to install {package}'
    lines = path.read_text().splitlines()
    # The file pip wrote: the venv's interpreter, and an import of the setup.py's target.
    assert lines[0] == f'#!{VENV_PYTHON}', (script, lines[0], sys.executable)
    module, function = target.split(':')
    assert f'from {module} import {function}' in lines, (script, lines)
    result = help_runs[str(path)]
    assert result['code'] != 'timeout', (
        f'{script} ({target}) --help did not exit within {HELP_TIMEOUT} s; '
        'main() should parse its arguments before spinning')
    assert result['code'] == 0, f'{script} ({target}) --help failed: {result}'
    assert result['stdout'].strip(), f'{script} --help printed nothing'
