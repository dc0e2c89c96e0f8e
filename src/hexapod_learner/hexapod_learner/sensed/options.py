"""The tools' ``--map sensed|known`` choice and the detector's parameters, in one place."""

from __future__ import annotations

import argparse
from typing import Any

from hexapod_msgs_py.arguments import positive_int
from hexapod_terrain.sensing import DetectorConfig
from .walk import SensedWalkConfig

#: The map a walk decides on: the one its sensors built, or the ground truth (today's walk).
MAP_CHOICES = ('sensed', 'known')


def _probability(text: str) -> float:
    value = float(text)
    if not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError(f'expected a probability in [0, 1], got {text!r}')
    return value


def _non_negative(text: str) -> float:
    value = float(text)
    if not value >= 0.0 or value == float('inf'):
        raise argparse.ArgumentTypeError(f'expected a finite number >= 0, got {text!r}')
    return value


def add_sensing_arguments(parser: argparse.ArgumentParser, *, default: str = 'known') -> None:
    """Add ``--map`` and the detector's parameters to a tool's parser."""
    group = parser.add_argument_group('sensing (docs/sensing.md)')
    group.add_argument('--map', choices=MAP_CHOICES, default=default,
                       help=f'decide on the sensed map or the known truth (default {default})')
    defaults = DetectorConfig()
    group.add_argument('--pd', type=_probability, default=defaults.detection_probability,
                       help='detection probability per sweep')
    group.add_argument('--sigma', type=_non_negative, default=defaults.position_sigma,
                       help='position noise of a report, metres')
    group.add_argument('--far', type=_non_negative, default=defaults.false_alarm_rate,
                       help='false alarms per square metre swept')
    group.add_argument('--sensor-seed', type=int, default=0, help='seed of the sensors')
    group.add_argument('--max-waits', type=positive_int, default=SensedWalkConfig.max_waits,
                       help='sweeps in place before a replan')


def sensing_config(args: argparse.Namespace) -> SensedWalkConfig:
    """Return the sensed walk's configuration from parsed arguments."""
    detector = DetectorConfig(detection_probability=args.pd, position_sigma=args.sigma,
                              false_alarm_rate=args.far)
    return SensedWalkConfig(detector=detector, seed=args.sensor_seed, max_waits=args.max_waits)


def sensed_row(name: str, terrain: Any, label: str, *, config: Any, max_steps: int,
               learn: bool, seed: int | None, walk: SensedWalkConfig,
               model_class: type | None = None) -> dict[str, Any]:
    """Walk one policy on the sensed map and return hexapod_evaluate's result row."""
    from .walk import run_sensed_walk
    from ..factory import canonical_name, LEARNERS, make_policy

    key = canonical_name(name)
    policy = make_policy(key, config, seed=seed, learning=learn if key in LEARNERS else None)
    extra = {} if model_class is None else {'model_class': model_class}
    result = run_sensed_walk(terrain, policy, max_steps=max_steps, config=walk, learn=learn,
                             **extra)
    steps = result.steps + result.turn_steps + result.waits
    return {'policy': name, 'terrain': label, 'map': 'sensed', 'steps': steps,
            'straight_steps': result.steps, 'turn_steps': result.turn_steps,
            'waits': result.waits, 'replans': result.replans,
            'reached_goal': result.reached_goal, 'end_reason': result.end_reason,
            'steps_to_goal': steps if result.reached_goal else None,
            'forbidden_footholds': result.unswept_landings + result.refused,
            'deadlocked': not result.reached_goal,
            'min_margin': result.to_json()['min_margin'], **result.truth}


def format_sensed(rows: list[dict[str, Any]]) -> str:
    """Return a table of sensed walks."""
    head = (f'{"policy":<12} {"terrain":<44} {"goal":>5} {"steps":>6} {"waits":>6} '
            f'{"near":>5} {"gap":>7}  end')
    lines = [head]
    for r in rows:
        gap = '-' if r.get('min_true_gap') is None else f'{r["min_true_gap"]:.3f}'
        lines.append(f'{r["policy"]:<12} {r["terrain"][:44]:<44} {str(r["reached_goal"]):>5} '
                     f'{r["steps"]:>6} {r["waits"]:>6} {r["feet_within_margin"]:>5} '
                     f'{gap:>7}  {r["end_reason"]}')
    return '\n'.join(lines)
