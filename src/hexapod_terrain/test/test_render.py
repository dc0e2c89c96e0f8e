"""Top-down rendering writes real PNGs, headless."""

from __future__ import annotations

import numpy as np
from PIL import Image
import pytest

from hexapod_terrain.generators import generate
from hexapod_terrain.grid import Pose2D
from hexapod_terrain.render import render_topdown, shaded_classes


def _stance(pose: Pose2D) -> list[tuple[float, float]]:
    x, y = pose.x, pose.y
    return [(x + 0.2, y - 0.3), (x + 0.2, y + 0.3), (x, y - 0.3), (x, y + 0.3),
            (x - 0.2, y - 0.3), (x - 0.2, y + 0.3)]


def test_render_writes_a_png(tmp_path):
    terrain = generate('minefield:length=3', seed=2)
    path = render_topdown(terrain, tmp_path / 'deep' / 'mf.png')
    assert path == tmp_path / 'deep' / 'mf.png'
    with Image.open(path) as image:
        assert image.format == 'PNG' and image.size[0] > 800


def test_render_draws_stance_footholds_trail_and_profile(tmp_path):
    terrain = generate('mixed')
    start = terrain.start_pose()
    stance = _stance(start)
    footholds = [(x + 0.1 * k, y) for k in range(4) for x, y in stance]
    footholds.append((1.0, 0.3, 2))
    trail = [(start.x + 0.05 * k, start.y) for k in range(10)]
    path = render_topdown(terrain, tmp_path / 'all.png', stance=stance, footholds=footholds,
                          trail=trail, title='everything', body=start, show_complexity=True)
    with Image.open(path) as image:
        plain = render_topdown(terrain, tmp_path / 'plain.png')
        with Image.open(plain) as other:
            assert image.size[1] > other.size[1]  # the profile panel adds height


def test_render_handles_a_rotated_single_cell_terrain(tmp_path):
    terrain = generate('flat:length=2')
    terrain.origin = Pose2D(1.0, -2.0, 0.4)
    assert render_topdown(terrain, tmp_path / 'rot.png').is_file()


def test_a_stance_needs_six_feet(tmp_path):
    terrain = generate('flat:length=2')
    with pytest.raises(ValueError, match='stance'):
        render_topdown(terrain, tmp_path / 'x.png', stance=[(0.0, 0.0)] * 5)
    with pytest.raises(ValueError, match='footholds'):
        render_topdown(terrain, tmp_path / 'x.png', footholds=[(0.0,)])


def test_shading_keeps_level_ground_at_its_class_colour():
    terrain = generate('stones:length=2')
    rgb = shaded_classes(terrain)
    start = terrain.cell_of(0.45, 0.6)
    assert np.allclose(rgb[start], [0xef / 255, 0xe9 / 255, 0xd8 / 255])
    assert rgb.shape == terrain.classes.shape + (3,)
