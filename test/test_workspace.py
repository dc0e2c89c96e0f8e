"""The workspace as a whole: colcon builds and installs every package and console script.

The packages and their console scripts are read from the ``setup.py`` files
(``test/workspace_packages.py``), so a package or an entry point added later is covered
without editing this test; ``test/test_console_scripts.py`` starts every script.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
import subprocess
import textwrap

import pytest

from rosenv import REPO, VENV_BIN, VENV_PYTHON
from workspace_packages import PACKAGES, SCRIPTS, SRC  # noqa: I100, I201 (this folder's module)

#: Bound on one colcon build of the whole workspace (about half a minute on two cores).
BUILD_TIMEOUT = 900
HELP_TIMEOUT = 60


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env['PATH'] = os.pathsep.join([str(VENV_BIN), env.get('PATH', '')])
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    # The install under test must be the only source of the packages' ament resources.
    for key in ('AMENT_PREFIX_PATH', 'COLCON_PREFIX_PATH', 'CMAKE_PREFIX_PATH'):
        env.pop(key, None)
    return env


def test_the_workspace_has_its_five_packages() -> None:
    assert set(PACKAGES) == {'hexapod_msgs_py', 'hexapod_terrain', 'hexapod_planner',
                             'hexapod_learner', 'hexapod_sim'}
    assert ('hexapod_msgs_py', 'hexapod_echo', 'hexapod_msgs_py.echo:main') in SCRIPTS


@pytest.mark.slow
@pytest.mark.parametrize('symlink', [False, True], ids=['copy', 'symlink-install'])
def test_colcon_build_installs_every_package_and_script(tmp_path: Path, symlink: bool) -> None:
    install = tmp_path / 'install'
    command = [str(VENV_BIN / 'colcon'), '--log-base', str(tmp_path / 'log'), 'build',
               '--base-paths', str(SRC), '--build-base', str(tmp_path / 'build'),
               '--install-base', str(install), '--event-handlers', 'console_cohesion+']
    if symlink:
        command.append('--symlink-install')
    result = subprocess.run(command, cwd=REPO, env=_env(), capture_output=True, text=True,
                            timeout=BUILD_TIMEOUT)
    assert result.returncode == 0, f'{result.stdout[-6000:]}\n{result.stderr[-6000:]}'

    # Every package is found through ament_index after sourcing the install.
    probe = textwrap.dedent(f"""
        import json
        from ament_index_python.packages import get_package_prefix, get_package_share_directory
        print(json.dumps({{name: [get_package_prefix(name), get_package_share_directory(name)]
                          for name in {sorted(PACKAGES)!r}}}))
        """)
    found = subprocess.run(
        ['bash', '-c', f'source "{install}/setup.bash" && exec "{VENV_PYTHON}" -c "$0"', probe],
        cwd=tmp_path, env=_env(), capture_output=True, text=True, timeout=HELP_TIMEOUT)
    assert found.returncode == 0, found.stderr
    prefixes = json.loads(found.stdout.strip().splitlines()[-1])
    for name in PACKAGES:
        prefix, share = (Path(path) for path in prefixes[name])
        assert prefix == install / name
        assert (share / 'package.xml').exists()

    # Every console script of every setup.py is installed where `ros2 run` looks.
    for name, script, _ in SCRIPTS:
        path = install / name / 'lib' / name / script
        assert path.exists() and os.access(path, os.X_OK), f'{name}: {path} missing'

    # The installed contract carries its wire table.
    assert (install / 'hexapod_msgs_py' / 'share' / 'hexapod_msgs_py' / 'config'
            / 'hexapod_msgs_py.yaml').exists()
