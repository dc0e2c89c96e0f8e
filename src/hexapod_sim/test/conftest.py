"""Make the sim's test helpers importable under pytest's importlib mode."""

import os
import sys

sys.path.insert(0, os.path.dirname(__file__))

import pytest  # noqa: E402

from hexapod_planner.model import WalkingModel  # noqa: E402
from sim_terrains import flat_terrain  # noqa: E402


@pytest.fixture
def flat_model() -> WalkingModel:
    """Return a walking model on flat ground."""
    return WalkingModel(flat_terrain())
