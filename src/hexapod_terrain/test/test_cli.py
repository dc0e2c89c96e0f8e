"""hexapod_terrain_gen: in process through main(argv), --list and --help as a process."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
from PIL import Image
import pytest

from hexapod_terrain.files import load_terrain
from hexapod_terrain.generators import generate
from hexapod_terrain.tools import terrain_gen


def _run(*args: str, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, '-m', 'hexapod_terrain.tools.terrain_gen', *args],
                          capture_output=True, text=True, timeout=120, cwd=cwd)


def _main(capsys, *args: str) -> tuple[int, str, str]:
    """Run the tool's main in this process; return its exit status, stdout and stderr."""
    try:
        status = terrain_gen.main(list(args))
    except SystemExit as exit_:
        status = exit_.code
    out, err = capsys.readouterr()
    return status, out, err


def test_generate_then_render(tmp_path, capsys):
    out = tmp_path / 'maps' / 'mf.yaml'
    out.parent.mkdir()  # -o never creates a missing folder (issue 17 section 3)
    status, stdout, stderr = _main(capsys, 'minefield:density=2', '--seed', '3', '-o', str(out),
                                   '--png', str(tmp_path / 'mf.png'), '--start', '0.45,0.6,0',
                                   '--goal-x', '4.0')
    assert status == 0, stderr
    assert str(out) in stdout
    terrain = load_terrain(out)
    expected = generate('minefield:density=2', seed=3)
    np.testing.assert_array_equal(terrain.classes, expected.classes)
    assert terrain.goal_x == 4.0 and terrain.start.y == 0.6
    assert (tmp_path / 'mf.png').is_file() and (tmp_path / 'maps' / 'mf_map.png').is_file()
    view = tmp_path / 'view.png'
    status, _, stderr = _main(capsys, '--render', str(out), '-o', str(view))
    assert status == 0, stderr
    with Image.open(view) as image:
        assert image.format == 'PNG'


def test_list_and_help(capsys):
    # The one test of the tool as a process (--list): its exit status and output stream.
    listed = _run('--list')
    assert listed.returncode == 0
    for name in ('flat', 'rough', 'minefield', 'holes', 'stones', 'mixed'):
        assert f'{name}: ' in listed.stdout
    assert 'density=1.5' in listed.stdout
    status, stdout, _ = _main(capsys, '--help')
    assert status == 0 and '--render' in stdout


@pytest.mark.parametrize('args,problem', [
    (['lava', '-o', 'x.yaml'], "unknown terrain generator 'lava'"),
    (['minefield:density=x', '-o', 'x.yaml'], "density: expected a number, got 'x'"),
    (['flat'], '-o/--output is required'),
    (['flat', '-o', 'x.png'], 'must end in .yaml'),
    ([], 'nothing to do'),
    (['--render', 'missing.yaml', '-o', 'v.png'], 'missing.yaml: no such terrain file'),
    (['--render', 'flat', '-o', 'v.yaml'], 'writes a PNG'),
    (['flat', '--start', 'a,b', '-o', 'x.yaml'], 'argument --start'),
    (['flat', '-o', 'x.yaml', '--png', 'x_map.png'], 'is a file of the terrain'),
])
def test_bad_input_exits_2_with_a_message(tmp_path, monkeypatch, capsys, args, problem):
    monkeypatch.chdir(tmp_path)
    # Any exception other than argparse's exit would escape _main and fail the test.
    status, _, stderr = _main(capsys, *args)
    assert status == 2
    assert problem in stderr
    assert 'Traceback' not in stderr
