"""The sim's parameters as one dataclass, read from the ROS 2 param file without ROS.

``config/hexapod_sim.yaml`` documents every parameter; :func:`load_sim_config` reads it
(or any file of the same form) and :meth:`SimConfig.backend_options` turns it into the
keyword arguments of :func:`hexapod_sim.execution.backends.make_backend`.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Mapping

from hexapod_planner.geometry import Geometry, geometry_from_mapping
from .execution.backends import BACKENDS
from .physics.robot import DriveConfig
from .physics.world import WorldConfig

#: Node name whose ``ros__parameters`` section holds the sim parameters.
NODE_NAME = 'sim_node'


@dataclass(frozen=True)
class SimConfig:
    """The sim node's parameters (see ``config/hexapod_sim.yaml`` for each one's meaning)."""

    backend: str = 'pybullet'
    gui: bool = False
    step_duration: float = 1.0
    settle_duration: float = 0.25
    #: Negative: the geometry's lift height.
    lift_height: float = -1.0
    lift_fraction: float = 0.2
    time_step: float = 1.0 / 240.0
    control_every: int = 2
    sense_every: int = 4
    position_gain: float = 0.1
    friction: float = 1.0
    hole_depth: float = 0.0
    obstacle_height: float = 0.0
    detect_deadlock: bool = True
    stance_tolerance: float = 0.03

    def __post_init__(self) -> None:
        """Reject an unknown backend and non-physical durations."""
        if self.backend not in BACKENDS:
            raise ValueError(f'backend: expected one of {", ".join(BACKENDS)}, '
                             f'got {self.backend!r}')
        if self.step_duration <= 0 or self.settle_duration < 0:
            raise ValueError('step_duration must be > 0 and settle_duration >= 0')

    def backend_options(self) -> dict[str, Any]:
        """Return the keyword arguments of ``make_backend(self.backend, model, **options)``."""
        if self.backend == 'kinematic':
            return {'detect_deadlock': self.detect_deadlock}
        return {
            'gui': self.gui, 'step_duration': self.step_duration,
            'settle_duration': self.settle_duration,
            'lift_height': None if self.lift_height < 0 else self.lift_height,
            'lift_fraction': self.lift_fraction, 'control_every': self.control_every,
            'sense_every': self.sense_every, 'detect_deadlock': self.detect_deadlock,
            'world_config': WorldConfig(time_step=self.time_step, ground_friction=self.friction,
                                        hole_depth=self.hole_depth,
                                        obstacle_height=self.obstacle_height),
            'drive': DriveConfig(position_gain=self.position_gain, foot_friction=self.friction),
        }


#: The SimConfig fields by name (each one is a sim parameter).
SIM_KEYS: tuple[str, ...] = tuple(f.name for f in fields(SimConfig))


def sim_config_from_mapping(values: Mapping[str, Any]) -> tuple[SimConfig, Geometry]:
    """Build the config and the geometry from a ``ros__parameters`` mapping."""
    values = dict(values)
    geometry = geometry_from_mapping(values.pop('geometry', None) or {})
    known = {item.name for item in fields(SimConfig)}
    unknown = sorted(set(values) - known)
    if unknown:
        raise ValueError(f'sim parameters: unknown key(s) {", ".join(unknown)}')
    return SimConfig(**values), geometry


def load_sim_config(path: str | Path, *, node: str = NODE_NAME) -> tuple[SimConfig, Geometry]:
    """Read a ROS 2 param file (``node: ros__parameters: ...``) into config and geometry."""
    import yaml

    data = yaml.safe_load(Path(path).read_text()) or {}
    section = data.get(node, {}).get('ros__parameters', data)
    return sim_config_from_mapping(section)


def default_config_path() -> Path:
    """Return the param file in the source tree (installed: share/hexapod_sim/config)."""
    return Path(__file__).resolve().parent.parent / 'config' / 'hexapod_sim.yaml'
