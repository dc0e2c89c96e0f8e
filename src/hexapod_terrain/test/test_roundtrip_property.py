"""Property test: any small terrain survives save then load (classes exact, elevation close)."""

from __future__ import annotations

import math
from pathlib import Path
import tempfile

from hypothesis import given, settings, strategies as st
import numpy as np

from hexapod_terrain.files import load_terrain, save_terrain
from hexapod_terrain.grid import CellClass, Mine, Pose2D, Terrain

finite = st.floats(min_value=-10, max_value=10, allow_nan=False, allow_infinity=False)
poses = st.builds(Pose2D, finite, finite, st.floats(min_value=-math.pi, max_value=math.pi))


@st.composite
def terrains(draw) -> Terrain:
    """Draw a terrain of up to 12 x 12 cells with random classes, elevation and extras."""
    rows, cols = draw(st.integers(1, 12)), draw(st.integers(1, 12))
    classes = np.array(draw(st.lists(st.sampled_from([int(c) for c in CellClass]),
                                     min_size=rows * cols, max_size=rows * cols)),
                       dtype=np.uint8).reshape(rows, cols)
    low = draw(st.floats(min_value=-1, max_value=1))
    span = draw(st.sampled_from([0.0, 1e-4, 0.05, 0.5, 2.0]))
    fractions = draw(st.lists(st.floats(0, 1), min_size=rows * cols, max_size=rows * cols))
    elevation = (low + span * np.array(fractions)).reshape(rows, cols)
    mines = tuple(draw(st.lists(st.builds(Mine, finite, finite, st.floats(0, 1)), max_size=3)))
    name = draw(st.text('abcdefghij-_:=,. 0123456789', min_size=1, max_size=20))
    return Terrain(resolution=draw(st.floats(min_value=0.001, max_value=1.0)),
                   origin=draw(poses), classes=classes, elevation=elevation, mines=mines,
                   start=draw(st.none() | poses), goal_x=draw(st.none() | finite),
                   name=name, metadata=draw(st.dictionaries(
                       st.text('xyz', min_size=1, max_size=3),
                       st.integers(-5, 5) | st.lists(st.floats(-1, 1), max_size=2),
                       max_size=2)))


@settings(max_examples=60, deadline=None)
@given(terrain=terrains())
def test_save_then_load_gives_the_same_terrain(terrain: Terrain):
    with tempfile.TemporaryDirectory() as folder:
        loaded = load_terrain(save_terrain(terrain, Path(folder) / 'prop.yaml'))
    np.testing.assert_array_equal(loaded.classes, terrain.classes)
    span = float(terrain.elevation.max()) - float(terrain.elevation.min())
    # Half a 16-bit step, plus float32 rounding of the reconstructed value.
    tolerance = span / 65535 / 2 + 2 * np.finfo(np.float32).eps * (1 + np.abs(terrain.elevation))
    assert np.all(np.abs(loaded.elevation - terrain.elevation) <= tolerance)
    if span == 0:
        np.testing.assert_array_equal(loaded.elevation, terrain.elevation)
    assert loaded.resolution == terrain.resolution and loaded.origin == terrain.origin
    assert loaded.mines == terrain.mines
    assert loaded.start == terrain.start and loaded.goal_x == terrain.goal_x
    assert loaded.name == terrain.name and loaded.metadata == terrain.metadata
