"""The walking-model parameters every node that builds a model declares, and the build.

The planner, the learner and the simulator must agree on the geometry and on the table
discretisation, so they declare the same parameters from this one table.
"""

from __future__ import annotations

from typing import Any, Mapping

from hexapod_msgs_py.node_tools import Param
from hexapod_terrain.grid import Terrain
from .geometry import load_geometry
from .model import Discretisation, WalkingModel

MODEL_PARAMS = (
    Param('geometry_file', '', "robot geometry YAML; '' uses the defaults"),
    Param('p_levels', 4, 'levels of p in the table key', minimum=1, maximum=32),
    Param('r_levels', 5, 'levels of r in the table key', minimum=1, maximum=32),
    Param('reward_exponent', 1.0, 'n of the reward c = l^n', minimum=0.01, maximum=10.0),
)
MODEL_KEYS = tuple(p.name for p in MODEL_PARAMS)


def model_from_values(terrain: Terrain, values: Mapping[str, Any]) -> WalkingModel:
    """Build the walking model of ``terrain`` from the MODEL_PARAMS values."""
    return WalkingModel(
        terrain, load_geometry(values['geometry_file']),
        reward_exponent=values['reward_exponent'],
        discretisation=Discretisation(p_levels=values['p_levels'], r_levels=values['r_levels']))
