"""hexapod_terrain_gen end to end, in a subprocess."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
from PIL import Image
import pytest

from hexapod_terrain.files import load_terrain
from hexapod_terrain.generators import generate


def _run(*args: str, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, '-m', 'hexapod_terrain.tools.terrain_gen', *args],
                          capture_output=True, text=True, timeout=120, cwd=cwd)


def test_generate_then_render(tmp_path):
    out = tmp_path / 'maps' / 'mf.yaml'
    out.parent.mkdir()  # -o never creates a missing folder (issue 17 section 3)
    done = _run('minefield:density=2', '--seed', '3', '-o', str(out), '--png',
                str(tmp_path / 'mf.png'), '--start', '0.45,0.6,0', '--goal-x', '4.0')
    assert done.returncode == 0, done.stderr
    assert str(out) in done.stdout
    terrain = load_terrain(out)
    expected = generate('minefield:density=2', seed=3)
    np.testing.assert_array_equal(terrain.classes, expected.classes)
    assert terrain.goal_x == 4.0 and terrain.start.y == 0.6
    assert (tmp_path / 'mf.png').is_file() and (tmp_path / 'maps' / 'mf_map.png').is_file()
    view = tmp_path / 'view.png'
    done = _run('--render', str(out), '-o', str(view))
    assert done.returncode == 0, done.stderr
    with Image.open(view) as image:
        assert image.format == 'PNG'


def test_list_and_help():
    listed = _run('--list')
    assert listed.returncode == 0
    for name in ('flat', 'rough', 'minefield', 'holes', 'stones', 'mixed'):
        assert f'{name}: ' in listed.stdout
    assert 'density=1.5' in listed.stdout
    helped = _run('--help')
    assert helped.returncode == 0 and '--render' in helped.stdout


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
def test_bad_input_exits_2_with_a_message(tmp_path, args, problem):
    done = _run(*args, cwd=tmp_path)
    assert done.returncode == 2
    assert problem in done.stderr
    assert 'Traceback' not in done.stderr
