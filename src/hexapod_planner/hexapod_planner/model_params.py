"""The walking-model parameters every node that builds a model declares, and the build.

The planner, the learner and the simulator must agree on the geometry and on the table
discretisation, so they declare the same parameters from this one table.
"""

from __future__ import annotations

from typing import Any, Mapping

from hexapod_msgs_py.node_tools import Param
from hexapod_terrain.grid import Terrain
from hexapod_terrain.map_mode import MAP_PARAM
from .geometry import Geometry, load_geometry
from .model import Discretisation, WalkingModel

#: How far a foot may land or slip from where it was placed (metres): the backend's measured
#: figure, set by the launchers for all three nodes; negative keeps the geometry file's.
PLACEMENT_TOLERANCE_PARAM = Param(
    'placement_tolerance', -1.0, "metres kept beyond the safety margin for the backend's "
    "landing error (negative: the geometry file's)", minimum=-1.0, maximum=0.05)
MODEL_PARAMS = (
    Param('geometry_file', '', "robot geometry YAML; '' uses the defaults"),
    PLACEMENT_TOLERANCE_PARAM,
    Param('p_levels', 4, 'levels of p in the table key', minimum=1, maximum=32),
    Param('r_levels', 5, 'levels of r in the table key', minimum=1, maximum=32),
    Param('reward_exponent', 1.0, 'n of the reward c = l^n', minimum=0.01, maximum=10.0),
    # Which map the model is built on: every node must build it on the same one.
    MAP_PARAM,
)
MODEL_KEYS = tuple(p.name for p in MODEL_PARAMS)


def model_geometry(values: Mapping[str, Any]) -> Geometry:
    """Return the geometry of the values: the geometry file, with their placement tolerance."""
    geometry = load_geometry(values.get('geometry_file', ''))
    tolerance = float(values.get('placement_tolerance', -1.0))
    if tolerance < 0:
        return geometry
    return geometry.with_values(placement_tolerance=tolerance)


def model_from_values(terrain: Terrain, values: Mapping[str, Any]) -> WalkingModel:
    """Build the walking model of ``terrain`` from the MODEL_PARAMS values."""
    return WalkingModel(
        terrain, model_geometry(values),
        reward_exponent=values['reward_exponent'],
        discretisation=Discretisation(p_levels=values['p_levels'], r_levels=values['r_levels']))


def shared_change_refusal(current: Mapping[str, Any], changes: Mapping[str, Any]) -> str:
    """Return why a run-time change of a model parameter is refused, or '' (none changes).

    The walking model's geometry and discretisation must be the same in the planner, the
    learner and the sim, or a stance of one does not fit the model of another and the walk
    stalls: they are read once, at start, from the shared parameter file.  Setting a value
    equal to the current one (``ros2 param load`` of a node's own dump) is no change.
    """
    changed = [k for k in MODEL_KEYS if k in changes and changes[k] != current.get(k)]
    if not changed:
        return ''
    return (f'{", ".join(changed)}: the walking model must be the same in planner_node, '
            'learner_node and sim_node, so it is not changed at run time on one node; set it '
            'in the shared parameter file (every node reads it there) and restart the graph')
