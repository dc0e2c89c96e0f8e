"""Smoke test of hexapod_model_bench on a tiny budget: figures, the figure file, no mismatch."""

import json
import subprocess
import sys

import pytest

from hexapod_planner import jit
from hexapod_planner.bench import main, render_markdown


@pytest.mark.slow
def test_model_bench_writes_its_figure_file(tmp_path, capsys):
    # In process (main(argv)): the tool as a process is test_model_bench_refuses_a_bad_budget's.
    figures = tmp_path / 'model_bench.json'
    assert main(['--states', '15', '--repeats', '1', '--figures', str(figures)]) == 0
    stdout = capsys.readouterr().out
    data = json.loads(figures.read_text())
    assert data['mismatches'] == 0 and data['stances'] == 15
    if jit.enabled():
        assert data['compiled_mismatches'] == 0 and data['compiled_new_stance_ms'] > 0
        assert 'compiled kernel' in stdout
    assert set(data['measured']) == {'date', 'machine', 'command'}
    assert data['renderer'] == 'hexapod_planner.bench:render_markdown'
    assert render_markdown(data) in stdout


def test_model_bench_refuses_a_bad_budget():
    result = subprocess.run([sys.executable, '-m', 'hexapod_planner.bench', '--states', '0'],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2 and 'must be >= 1' in result.stderr.splitlines()[-1]
