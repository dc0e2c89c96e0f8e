"""Merge the figures of safety audits that walked disjoint seeds into one figures file.

A 10^6-step audit runs faster as several processes, each over its own seeds (``--seeds``)
and each with its own checkpoint file; :func:`merge_figures` adds their counts, keeps the
smallest gaps and margins with where they were met, joins the violations, and refuses parts
whose seeds overlap (the seeds a part walked are read back from its own command line), so
that no step is counted twice.  ``hexapod_safety_audit --merge A.json B.json --json out``.
"""

from __future__ import annotations

import json
import shlex
from typing import Any, Callable, Sequence

from .audit_report import measured_block

_SUMS = ('steps', 'feet_checked', 'walks', 'terrains', 'skipped', 'route_walks', 'turns',
         'turn_steps', 'seconds')
_MINIMA = (('min_gap_m', 'min_gap_at'), ('min_margin_m', 'min_margin_at'),
           ('turn_min_gap_m', None))
_UNIONS = ('resolutions', 'generators', 'policies')


def seeds_walked(data: dict[str, Any], parse: Callable[[list[str]], Any]) -> range | list[int]:
    """Return the seeds a part's whole terrains covered, from its command and ``seeds_done``.

    ``parse`` is the audit's argument parser (its ``parse_args``).
    """
    command = data['measured']['command']
    args = parse(shlex.split(command)[1:])
    done = int(data['seeds_done'])
    return range(done) if args.seeds is None else list(args.seeds)[:done]


def merge_figures(parts: Sequence[tuple[str, dict[str, Any]]], command: str,
                  parse: Callable[[list[str]], Any]) -> dict[str, Any]:
    """Return one figures file of the (name, figures) ``parts``; ValueError if they overlap."""
    if len(parts) < 2:
        raise ValueError('--merge: expected at least two figures files')
    seen: dict[int, str] = {}
    merged: dict[str, Any] = dict.fromkeys(_SUMS, 0)
    merged.update({key: None for pair in _MINIMA for key in pair if key})
    unions: dict[str, set] = {key: set() for key in _UNIONS}
    policy_steps: dict[str, int] = {}
    violations: list[Any] = []
    measured = []
    for name, data in parts:
        try:
            if data.get('renderer') != 'hexapod_learner.tools.audit_report:render':
                raise ValueError('not the figures of hexapod_safety_audit')
            for seed in seeds_walked(data, parse):
                if seed in seen:
                    raise ValueError(f'seed {seed} was walked by {seen[seed]} too')
                seen[seed] = name
            for key in _SUMS:
                merged[key] += data[key]
            for value_key, at_key in _MINIMA:
                value = data.get(value_key)
                if value is not None and (merged[value_key] is None
                                          or value < merged[value_key]):
                    merged[value_key] = value
                    if at_key:
                        merged[at_key] = data.get(at_key, '')
            for key in _UNIONS:
                unions[key].update(data.get(key, []))
            for policy, count in data.get('policy_steps', {}).items():
                policy_steps[policy] = policy_steps.get(policy, 0) + int(count)
            violations += list(data.get('violations', []))
            measured.append({'file': name, **data['measured'],
                             'seeds_done': int(data['seeds_done'])})
        except (KeyError, TypeError, ValueError, SystemExit) as error:
            reason = error if isinstance(error, ValueError) else f'missing or bad {error}'
            raise ValueError(f'--merge: {name}: {reason}') from None
    return {'measured': {**measured_block(command), 'parts': measured},
            'renderer': 'hexapod_learner.tools.audit_report:render', **merged,
            'violations': violations, **{key: sorted(values) for key, values in unions.items()},
            'policy_steps': policy_steps, 'seeds_done': len(seen),
            # Each part ends at a whole terrain (its checkpoint) unless it was interrupted.
            'finished': all(data.get('finished') or data.get('resumable', False)
                            for _, data in parts), 'resumable': False}


def read_parts(paths: Sequence[str]) -> list[tuple[str, dict[str, Any]]]:
    """Read the figures files to merge; ValueError naming the file that cannot be read."""
    parts = []
    for path in paths:
        try:
            with open(path, encoding='utf-8') as stream:
                parts.append((path, json.load(stream)))
        except (OSError, ValueError) as error:
            raise ValueError(f'--merge: cannot read {path}: {error}') from None
    return parts
