"""The learner's whole configuration, and reading it from a ROS 2 parameter file.

One :class:`LearnerConfig` holds the configuration dataclass of every method, each in its
own section named after the method; ROS parameters flatten the sections with dots
(``qlearning.alpha0``), which is also what :meth:`LearnerConfig.from_mapping` accepts next to
nested mappings.  ``config/hexapod_learner.yaml`` is the file the learner node reads::

    learner_node:
      ros__parameters:
        method: composed
        qlearning: {alpha0: 0.5, ...}
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, is_dataclass, replace
from pathlib import Path
from typing import Any, Mapping

from .policies.baselines import RandomConfig, TripodConfig
from .policies.composed import ComposedConfig
from .policies.heuristic import HeuristicConfig
from .policies.oracle import OracleConfig
from .policies.qlearning import QLearningConfig
from .policies.stochastic import StochasticConfig
from .policies.tmap import TMapConfig

#: Sections of :class:`LearnerConfig`, by name.
SECTIONS = ('heuristic', 'tmap', 'qlearning', 'stochastic', 'composed', 'oracle', 'tripod',
            'random')


@dataclass
class LearnerConfig:
    """Configuration of every decision method, and which one the learner node uses."""

    #: The method the node decides with (see :data:`hexapod_learner.factory.POLICY_NAMES`).
    method: str = 'composed'
    #: Path of the table file to load at start and save to ('' = none).
    table: str = ''
    #: Learn online from the steps made.
    learning: bool = True
    #: Exact heuristic (no parameters).
    heuristic: HeuristicConfig = field(default_factory=HeuristicConfig)
    #: T-map (Alg. 1).
    tmap: TMapConfig = field(default_factory=TMapConfig)
    #: Online Q-learning with Boltzmann exploration (Alg. 2).
    qlearning: QLearningConfig = field(default_factory=QLearningConfig)
    #: Q-learning with stochastic model explorations (Alg. 3).
    stochastic: StochasticConfig = field(default_factory=StochasticConfig)
    #: The composed controller.
    composed: ComposedConfig = field(default_factory=ComposedConfig)
    #: The oracle search.
    oracle: OracleConfig = field(default_factory=OracleConfig)
    #: The cyclic tripod baseline.
    tripod: TripodConfig = field(default_factory=TripodConfig)
    #: The random baseline.
    random: RandomConfig = field(default_factory=RandomConfig)

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any]) -> 'LearnerConfig':
        """Build from nested sections or dotted keys; unknown keys are an error."""
        return cls().updated(values)

    def updated(self, values: Mapping[str, Any]) -> 'LearnerConfig':
        """Return a copy with some values replaced (nested or dotted keys, validated)."""
        nested: dict[str, dict[str, Any]] = {}
        top: dict[str, Any] = {}
        for key, value in values.items():
            section, dot, name = str(key).partition('.')
            if dot:
                nested.setdefault(section, {})[name] = value
            elif section in SECTIONS:
                if not isinstance(value, Mapping):
                    raise ValueError(f'{section}: expected a mapping of parameters')
                nested.setdefault(section, {}).update(value)
            else:
                top[section] = value
        known_top = {f.name for f in fields(self)} - set(SECTIONS)
        unknown = sorted(set(top) - known_top) + sorted(set(nested) - set(SECTIONS))
        if unknown:
            raise ValueError(f'unknown learner parameter(s) {", ".join(unknown)}; known: '
                             f'{", ".join(sorted(known_top | set(SECTIONS)))}')
        changes: dict[str, Any] = dict(top)
        for section, items in nested.items():
            current = getattr(self, section)
            names = {f.name: f for f in fields(current)}
            bad = sorted(set(items) - set(names))
            if bad:
                raise ValueError(f'{section}: unknown parameter(s) {", ".join(bad)}; known: '
                                 f'{", ".join(names) or "none"}')
            typed = {k: _typed(v, getattr(current, k), f'{section}.{k}') for k, v in items.items()}
            changes[section] = replace(current, **typed)
        return replace(self, **changes)

    def to_parameters(self) -> dict[str, Any]:
        """Return every parameter as a flat, dotted mapping (the ROS parameter names)."""
        flat: dict[str, Any] = {}
        for item in fields(self):
            value = getattr(self, item.name)
            if is_dataclass(value):
                for sub in fields(value):
                    entry = getattr(value, sub.name)
                    # ROS parameters cannot be None: an unset seed is -1.
                    flat[f'{item.name}.{sub.name}'] = -1 if entry is None else entry
            else:
                flat[item.name] = value
        return flat


def _typed(value: Any, default: Any, where: str) -> Any:
    """Coerce a parameter to the type of its default (ints to floats; -1 or '' seeds to None)."""
    if where.endswith('.seed'):
        if value is None or value == '' or (isinstance(value, int) and value < 0):
            return None
        if not isinstance(value, int) or isinstance(value, bool):
            raise ValueError(f'{where}: expected an integer seed, got {value!r}')
        return value
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ValueError(f'{where}: expected true or false, got {value!r}')
        return value
    if isinstance(default, int):
        if not isinstance(value, int) or isinstance(value, bool):
            raise ValueError(f'{where}: expected an integer, got {value!r}')
        return value
    if isinstance(default, float):
        if not isinstance(value, (int, float)) or isinstance(value, bool):
            raise ValueError(f'{where}: expected a number, got {value!r}')
        return float(value)
    if isinstance(default, str) and not isinstance(value, str):
        raise ValueError(f'{where}: expected a string, got {value!r}')
    return value


def load_learner_config(path: str | Path, *, node: str = 'learner_node') -> LearnerConfig:
    """Read a ROS 2 parameter file (``node: ros__parameters: ...``) or a plain mapping."""
    import yaml

    from hexapod_terrain.files import yaml_error_place

    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text()) or {}
    except (OSError, UnicodeDecodeError) as error:
        raise ValueError(f'{path}: cannot read learner parameters: {error}') from None
    except yaml.YAMLError as error:
        raise ValueError(f'{path}: not valid YAML{yaml_error_place(error)}') from None
    if not isinstance(data, dict):
        raise ValueError(f'{path}: expected a mapping')
    for name in (node, '/**'):
        section = data.get(name)
        if isinstance(section, dict) and 'ros__parameters' in section:
            data = section['ros__parameters']
            break
    try:
        return LearnerConfig.from_mapping(data)
    except (TypeError, ValueError, AttributeError) as error:
        raise ValueError(f'{path}: {error}') from None
