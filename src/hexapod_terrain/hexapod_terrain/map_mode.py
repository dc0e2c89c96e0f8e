"""Which map the controller walks on: the full-knowledge truth, or the robot's own sensed map.

``map:=known`` (the default): the terrain node publishes the truth on ``/terrain/*`` and every
node walks on it.  ``map:=sensed``: the terrain node publishes the truth only on
``/sim/truth/*``, which only the simulator reads (its physics and sensors), and the mapping
node publishes the map it fuses from the simulator's sensors on ``/terrain/*``; the planner,
the learner and the simulator's interlock walk on that map, guarded by the sensed-walk rule
of :mod:`hexapod_terrain.map_guard`.  Every node of the graph must agree, so the parameter is
read once, at start (docs/wire.md).
"""

from __future__ import annotations

from hexapod_msgs_py.node_tools import Param

#: The map modes.
MAP_MODES: tuple[str, ...] = ('known', 'sensed')

#: The parameter every node that reads or writes the terrain topics declares.
MAP_PARAM = Param('map', 'known', "which map the controller walks on: 'known' (the truth, full "
                  "knowledge) or 'sensed' (the mapping node's map built from the robot's own "
                  'sensors); read once, at start', choices=MAP_MODES)


def is_sensed(values: dict) -> bool:
    """Return whether the parameter values say the walk is sensed."""
    return values.get('map', 'known') == 'sensed'
