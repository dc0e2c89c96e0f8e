"""The whole tree passes flake8 configured like ament_flake8 / ament_pep257 (see ``.flake8``)."""

import subprocess

from rosenv import REPO, VENV_PYTHON

LINT_TIMEOUT = 300


def test_flake8_finds_nothing() -> None:
    command = [str(VENV_PYTHON), '-m', 'flake8', 'src', 'test']
    result = subprocess.run(command, cwd=REPO, capture_output=True, text=True,
                            timeout=LINT_TIMEOUT)
    assert result.returncode == 0, f'flake8 findings:\n{result.stdout}\n{result.stderr}'
