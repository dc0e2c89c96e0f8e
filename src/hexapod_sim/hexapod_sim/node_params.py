"""The sim node's parameters: every SimConfig field and the node's own, with ranges.

Every numeric parameter has a declared range and every word parameter its choices or a
description of what it takes, so ``ros2 param set`` refuses a value the sim cannot work with
and says why.  No rclpy here: :class:`hexapod_msgs_py.node_tools.Param` is plain data, and
:func:`default_values` gives the plain-Python step loop the values a node starts with.
"""

from __future__ import annotations

from typing import Any

from hexapod_msgs_py.node_tools import Param
from hexapod_planner.model_params import PLACEMENT_TOLERANCE_PARAM
from hexapod_terrain.map_mode import MAP_PARAM
from .config import SIM_KEYS, SimConfig

#: Limits of the sim parameters that have them (the rest take any value of their type).
_SIM_LIMITS: dict[str, dict[str, Any]] = {
    'backend': {'choices': ('pybullet', 'kinematic', 'trajectory')},
    'step_duration': {'minimum': 0.05, 'maximum': 30.0},
    'settle_duration': {'minimum': 0.0, 'maximum': 10.0},
    'lift_height': {'minimum': -1.0, 'maximum': 0.5},
    'lift_fraction': {'minimum': 0.01, 'maximum': 0.49},
    'time_step': {'minimum': 1e-4, 'maximum': 0.05},
    'control_every': {'minimum': 1, 'maximum': 1000},
    'sense_every': {'minimum': 1, 'maximum': 1000},
    'position_gain': {'minimum': 0.0, 'maximum': 10.0},
    'friction': {'minimum': 0.0, 'maximum': 10.0},
    'hole_depth': {'minimum': 0.0, 'maximum': 2.0},
    'obstacle_height': {'minimum': 0.0, 'maximum': 2.0},
    # A stance foot that may move more than this is no stance foot (10 cm at most).
    'stance_tolerance': {'minimum': 0.0, 'maximum': 0.1},
}
#: Every SimConfig field is a parameter (see config/hexapod_sim.yaml for each one's meaning),
#: then the node's own.
PARAMS = (
    *(Param(name, getattr(SimConfig(), name), f'undercarriage setting {name} '
            '(see config/hexapod_sim.yaml)', **_SIM_LIMITS.get(name, {})) for name in SIM_KEYS),
    Param('max_steps', 200, 'steps executed before the node stops executing', minimum=1,
          maximum=1_000_000),
    Param('geometry_file', '', "robot geometry YAML; '' uses the defaults"),
    PLACEMENT_TOLERANCE_PARAM,
    Param('frames_dir', '', "write camera frames (PNG) here during a PyBullet walk; '' = none"),
    Param('frame_interval', 0.5, 'simulated seconds between camera frames', minimum=0.02,
          maximum=60.0),
    Param('feedback_timeout', 5.0, 'trajectory backend: seconds to wait for the joint states '
          'to reach the end of a step', minimum=0.1, maximum=600.0),
    Param('follow_route', False, 'walk the route latched on /hexapod/route, turning between '
          'its segments (false: one straight line from the start pose)'),
    Param('sensing', True, 'sweep the mine detector and the depth sensor at every stance and '
          'publish what they report on /hexapod/detections, /hexapod/scan_footprint and '
          '/hexapod/depth_points'),
    Param('sensor_seed', 0, 'seed of the simulated sensors (each walk starts from it)',
          minimum=0, maximum=2**31 - 1),
    MAP_PARAM,
    Param('stall_timeout', 60.0, 'seconds a stance may wait for a gait decision (or the walk '
          "for its route) before the walk ends with end_reason 'stall: ...'", minimum=1.0,
          maximum=86400.0),
)


def default_values() -> dict[str, Any]:
    """Return every sim parameter's default value by name."""
    return {p.name: p.default for p in PARAMS}
