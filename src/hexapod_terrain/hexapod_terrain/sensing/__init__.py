"""Simulated sensors of a demining robot: a mine detector and a depth sensor (plain numpy).

They read the ground truth (a :class:`~hexapod_terrain.grid.Terrain`) and nothing else, so
only the simulator may call them; the controller sees their :class:`Scan` results.  They live
in this package, not in hexapod_sim, because the learner's tools (evaluate, the safety audit,
the Gymnasium env) walk sensed maps too and may import only the packages below them.
"""

from .depth import DepthConfig, DepthSamples, DepthSensor
from .detector import Detection, DetectorConfig, MineDetector, Scan, truth_mines
from .footprint import Footprint

__all__ = ['DepthConfig', 'DepthSamples', 'DepthSensor', 'Detection', 'DetectorConfig',
           'Footprint', 'MineDetector', 'Scan', 'truth_mines']
