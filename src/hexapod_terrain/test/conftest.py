"""Shared helpers of the hexapod_terrain tests."""

from __future__ import annotations

from pathlib import Path
import textwrap

import numpy as np
from PIL import Image
import pytest


def write_map(folder: Path, pixels: np.ndarray, *, name: str = 'hand',
              pil_mode: str | None = None, yaml_text: str | None = None,
              **keys: object) -> Path:
    """Write a map image and a hand-written map_server YAML; return the YAML path."""
    image = Image.fromarray(np.asarray(pixels))
    if pil_mode is not None and image.mode != pil_mode:
        raise AssertionError(f'expected a {pil_mode} image, got {image.mode}')
    image.save(folder / f'{name}.png')
    if yaml_text is None:
        lines = {'image': f'{name}.png', 'resolution': 0.05, 'origin': '[1.0, 2.0, 0.0]',
                 'negate': 0, 'occupied_thresh': 0.65, 'free_thresh': 0.196}
        lines.update(keys)
        yaml_text = ''.join(f'{key}: {value}\n' for key, value in lines.items())
    path = folder / f'{name}.yaml'
    path.write_text(textwrap.dedent(yaml_text))
    return path


@pytest.fixture
def map_writer():
    """Return :func:`write_map` (test modules cannot import conftest in importlib mode)."""
    return write_map


@pytest.fixture
def hand_pixels() -> np.ndarray:
    """Return a 3 x 4 greyscale map: black top-left corner, a grey unknown pixel, rest white."""
    pixels = np.full((3, 4), 255, dtype=np.uint8)
    pixels[0, 0] = 0      # top-left: the highest row, col 0
    pixels[2, 3] = 205    # bottom-right: unknown
    pixels[1, 2] = 0      # middle row, col 2: an obstacle or a listed mine
    return pixels
