"""The map a demining robot builds from its own sensors (plain numpy, no ROS).

:mod:`.occupancy` fuses detector sweeps into a per-cell mine probability in log-odds,
:mod:`.elevation` fuses depth samples into an elevation map with a count and variance,
:mod:`.risk` turns the risk bound per foothold into the probability threshold,
:mod:`.radius` bounds a reported mine's radius from the detector's estimates, and
:mod:`.sensed_map` derives the footprint map (a :class:`~hexapod_terrain.grid.Terrain`) the
walking model and the planner read.
"""

from .elevation import ElevationMap
from .occupancy import DetectorModel, MineMap
from .risk import RiskBound
from .sensed_map import SensedMap, SensedMapConfig

__all__ = ['DetectorModel', 'ElevationMap', 'MineMap', 'RiskBound', 'SensedMap',
           'SensedMapConfig']
