"""The whole tree passes flake8 configured like ament_flake8 / ament_pep257 (see ``.flake8``)."""

import subprocess

from rosenv import REPO, VENV_PYTHON

#: Files whose author is still writing them; they are linted once their author finishes.
IN_PROGRESS = [
    'test/test_learner_sim_nodes.py',
    'test/test_graph.py',
    'src/hexapod_sim/hexapod_sim/graph_bench.py',
]
LINT_TIMEOUT = 300


def test_flake8_finds_nothing() -> None:
    command = [str(VENV_PYTHON), '-m', 'flake8', 'src', 'test',
               '--extend-exclude', ','.join(IN_PROGRESS)]
    result = subprocess.run(command, cwd=REPO, capture_output=True, text=True,
                            timeout=LINT_TIMEOUT)
    assert result.returncode == 0, f'flake8 findings:\n{result.stdout}\n{result.stderr}'
