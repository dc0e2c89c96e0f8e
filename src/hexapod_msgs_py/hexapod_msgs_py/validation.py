"""Validation of the values that cross the wire; standard library and numpy only, no rclpy.

Every check raises ``ValueError`` whose text starts with the field and ends with the
offending value, and returns the value in its canonical type (tuples of ``float`` and
``bool``), so a converter can accept lists, numpy arrays or numpy scalars:

>>> check_unit_interval('r[2] (R2)', 1.5)
Traceback (most recent call last):
...
ValueError: r[2] (R2): expected a number in [0, 1], got 1.5
>>> validate_leg_state(LegState(step=3, stamp_ns=0, p=[0.1] * 6, r=[0.5] * 6)).p
(0.1, 0.1, 0.1, 0.1, 0.1, 0.1)

The ``parse_*`` and ``format_*`` helpers turn the strings of ``diagnostic_msgs/KeyValue``
into values and back; :func:`format_float` uses ``repr`` so that a float survives the trip.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
import dataclasses
import math
import numbers
from typing import Any

import numpy as np

from hexapod_msgs_py.domain import (
    AdmissibleActions, GaitDecision, LegState, METHODS, Point3, StepOutcome)
from hexapod_msgs_py.legs import LEG_NAMES, NUM_ACTION_INDICES, NUM_LEGS

#: Largest stamp that fits ``builtin_interfaces/Time`` (``sec`` is an int32).
MAX_STAMP_NS: int = (2 ** 31) * 10 ** 9 - 1

#: Values an ``OccupancyGrid`` cell may hold: -1 unknown, 0 free .. 100 occupied.
UNKNOWN_CELL: int = -1
FREE_CELL: int = 0
FORBIDDEN_CELL: int = 100


def _fail(field: str, expected: str, value: object) -> ValueError:
    return ValueError(f'{field}: expected {expected}, got {value!r}')


def _leg_field(name: str, leg: int) -> str:
    return f'{name}[{leg}] ({LEG_NAMES[leg]})'


def check_finite(field: str, value: object) -> float:
    """Return ``value`` as a finite float; ValueError for NaN, inf or a non-number."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise _fail(field, 'a finite number', value)
    result = float(value)
    if not math.isfinite(result):
        raise _fail(field, 'a finite number', value)
    return result


def check_range(field: str, value: object, *, low: float | None = None,
                high: float | None = None) -> float:
    """Return ``value`` as a finite float within ``[low, high]`` (either bound optional)."""
    result = check_finite(field, value)
    if (low is not None and result < low) or (high is not None and result > high):
        low_text = '-inf' if low is None else f'{low:g}'
        high_text = 'inf' if high is None else f'{high:g}'
        raise _fail(field, f'a number in [{low_text}, {high_text}]', value)
    return result


def check_nonnegative(field: str, value: object) -> float:
    """Return ``value`` as a finite float >= 0."""
    result = check_finite(field, value)
    if result < 0.0:
        raise _fail(field, 'a number >= 0', value)
    return result


def check_positive(field: str, value: object) -> float:
    """Return ``value`` as a finite float > 0."""
    result = check_finite(field, value)
    if result <= 0.0:
        raise _fail(field, 'a number > 0', value)
    return result


def check_unit_interval(field: str, value: object) -> float:
    """Return ``value`` as a float in [0, 1]."""
    result = check_finite(field, value)
    if not 0.0 <= result <= 1.0:
        raise _fail(field, 'a number in [0, 1]', value)
    return result


def check_int(field: str, value: object, *, minimum: int | None = None,
              maximum: int | None = None) -> int:
    """Return ``value`` as an int within ``[minimum, maximum]``; bools are refused."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise _fail(field, 'an integer', value)
    result = int(value)
    if (minimum is not None and result < minimum) or (maximum is not None and result > maximum):
        low = '' if minimum is None else str(minimum)
        high = '' if maximum is None else str(maximum)
        raise _fail(field, f'an integer in {low}..{high}', value)
    return result


def check_bool(field: str, value: object) -> bool:
    """Return ``value`` as a bool; accepts bool, numpy bool and the integers 0 and 1."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, numbers.Integral) and int(value) in (0, 1):
        return bool(value)
    raise _fail(field, 'a boolean', value)


def check_str(field: str, value: object) -> str:
    """Return ``value`` if it is a str."""
    if not isinstance(value, str):
        raise _fail(field, 'a string', value)
    return value


def check_length(field: str, values: object, length: int) -> tuple[Any, ...]:
    """Return ``values`` as a tuple of exactly ``length`` items."""
    if isinstance(values, (str, bytes)) or not isinstance(values, Iterable):
        raise _fail(field, f'a sequence of {length} items', values)
    result = tuple(values)
    if len(result) != length:
        raise ValueError(f'{field}: expected {length} items, got {len(result)}: {values!r}')
    return result


def check_step(value: object, field: str = 'step') -> int:
    """Return a stance index, an int >= 0."""
    return check_int(field, value, minimum=0)


def check_stamp_ns(value: object, field: str = 'stamp_ns') -> int:
    """Return a stamp in nanoseconds that fits ``builtin_interfaces/Time``."""
    return check_int(field, value, minimum=0, maximum=MAX_STAMP_NS)


#: How far a received stamp may lie ahead of the receiver's clock (clock skew between hosts).
MAX_STAMP_AHEAD_NS: int = 5 * 10 ** 9


def check_stamp_not_ahead(stamp_ns: int, now_ns: int, field: str = 'stamp', *,
                          max_ahead_ns: int = MAX_STAMP_AHEAD_NS) -> int:
    """Return ``stamp_ns`` unless it lies more than ``max_ahead_ns`` after ``now_ns``.

    A stamp from the future would make every later real message look stale to a consumer
    that drops older stamps, so it is refused; any accepted stamp is overtaken by the real
    publisher's clock within ``max_ahead_ns``.

    >>> check_stamp_not_ahead(2 * 10 ** 9, 10 ** 9)
    2000000000
    """
    if stamp_ns - now_ns > max_ahead_ns:
        raise ValueError(f'{field}: {stamp_ns / 1e9:.3f} s lies {(stamp_ns - now_ns) / 1e9:.3f} s '
                         f"ahead of this node's clock (at most {max_ahead_ns / 1e9:g} s allowed)")
    return stamp_ns


def check_method(value: object, field: str = 'method') -> str:
    """Return ``value`` if it is one of :data:`hexapod_msgs_py.domain.METHODS`."""
    if not isinstance(value, str) or value not in METHODS:
        raise _fail(field, f'one of {", ".join(METHODS)}', value)
    return value


def check_leg_name(value: object, field: str = 'leg') -> int:
    """Return the leg position of leg name ``value``."""
    if not isinstance(value, str) or value not in LEG_NAMES:
        raise _fail(field, f'a leg name, one of {", ".join(LEG_NAMES)}', value)
    return LEG_NAMES.index(value)


def check_action_index(value: object, field: str = 'action_index') -> int:
    """Return an action index 0..63."""
    return check_int(field, value, minimum=0, maximum=NUM_ACTION_INDICES - 1)


def check_point(field: str, point: object) -> Point3:
    """Return ``point`` as three finite floats."""
    x, y, z = check_length(field, point, 3)
    return (check_finite(f'{field}.x', x), check_finite(f'{field}.y', y),
            check_finite(f'{field}.z', z))


def check_leg_points(field: str, points: object) -> tuple[Point3, ...]:
    """Return six points in leg order as a tuple of float triples."""
    items = check_length(field, points, NUM_LEGS)
    return tuple(check_point(_leg_field(field, leg), item) for leg, item in enumerate(items))


def check_extras(field: str, extras: object) -> dict[str, str]:
    """Return ``extras`` as a dict of non-empty str keys to str values."""
    if not isinstance(extras, Mapping):
        raise _fail(field, 'a mapping of str to str', extras)
    result: dict[str, str] = {}
    for key, value in extras.items():
        if not isinstance(key, str) or not key:
            raise _fail(f'{field} key', 'a non-empty string', key)
        result[key] = check_str(f'{field}[{key!r}]', value)
    return result


def validate_leg_state(state: LegState) -> LegState:
    """Return ``state`` with canonical types; ValueError naming the first bad field.

    The optional stance fields, ``feet`` (six map-frame points or empty) and ``body``
    (``(x, y, yaw)`` or None), are checked when the dataclass has them.
    """
    p = check_length('p', state.p, NUM_LEGS)
    r = check_length('r', state.r, NUM_LEGS)
    changes: dict[str, Any] = {}
    if hasattr(state, 'feet'):
        feet = state.feet
        changes['feet'] = () if feet is None or len(feet) == 0 else check_leg_points('feet', feet)
    if hasattr(state, 'body'):
        changes['body'] = None if state.body is None else check_pose2d('body', state.body)
    return dataclasses.replace(
        state,
        step=check_step(state.step),
        stamp_ns=check_stamp_ns(state.stamp_ns),
        p=tuple(check_nonnegative(_leg_field('p', leg), value) for leg, value in enumerate(p)),
        r=tuple(check_unit_interval(_leg_field('r', leg), value) for leg, value in enumerate(r)),
        **changes)


def validate_gait_decision(decision: GaitDecision) -> GaitDecision:
    """Return ``decision`` with canonical types; ValueError naming the first bad field."""
    lift = check_length('lift', decision.lift, NUM_LEGS)
    return dataclasses.replace(
        decision,
        step=check_step(decision.step),
        stamp_ns=check_stamp_ns(decision.stamp_ns),
        lift=tuple(check_bool(_leg_field('lift', leg), value) for leg, value in enumerate(lift)),
        targets=check_leg_points('targets', decision.targets),
        body_advance=check_finite('body_advance', decision.body_advance),
        method=check_method(decision.method),
        margin=check_finite('margin', decision.margin))


def validate_step_outcome(outcome: StepOutcome) -> StepOutcome:
    """Return ``outcome`` with canonical types; ValueError naming the first bad field."""
    return dataclasses.replace(
        outcome,
        step=check_step(outcome.step),
        stamp_ns=check_stamp_ns(outcome.stamp_ns),
        executed=check_bool('executed', outcome.executed),
        reason=check_str('reason', outcome.reason),
        body_advance=check_finite('body_advance', outcome.body_advance),
        predicted_advance=check_finite('predicted_advance', outcome.predicted_advance),
        margin=check_finite('margin', outcome.margin),
        feet=check_leg_points('feet', outcome.feet),
        forbidden_contact=check_bool('forbidden_contact', outcome.forbidden_contact),
        reached_goal=check_bool('reached_goal', outcome.reached_goal),
        deadlock=check_bool('deadlock', outcome.deadlock),
        extras=check_extras('extras', outcome.extras))


def validate_admissible_actions(value: AdmissibleActions) -> AdmissibleActions:
    """Return ``value`` with canonical types; duplicate action indices are refused."""
    if isinstance(value.actions, (str, bytes)) or not isinstance(value.actions, Iterable):
        raise _fail('actions', 'a sequence of (action_index, predicted_advance)', value.actions)
    actions: list[tuple[int, float]] = []
    seen: set[int] = set()
    for position, pair in enumerate(value.actions):
        index, advance = check_length(f'actions[{position}]', pair, 2)
        index = check_action_index(index, f'actions[{position}].action_index')
        if index in seen:
            raise _fail(f'actions[{position}].action_index', 'an index not listed before', index)
        seen.add(index)
        actions.append((index, check_finite(f'actions[{position}].predicted_advance', advance)))
    return dataclasses.replace(
        value, step=check_step(value.step), stamp_ns=check_stamp_ns(value.stamp_ns),
        actions=tuple(actions))


def check_mines(mines: object, field: str = 'mines') -> tuple[Point3, ...]:
    """Return mines as ``(x, y, radius)`` float triples, radius > 0."""
    if isinstance(mines, (str, bytes)) or not isinstance(mines, Iterable):
        raise _fail(field, 'a sequence of (x, y, radius)', mines)
    result = []
    for position, mine in enumerate(mines):
        x, y, radius = check_length(f'{field}[{position}]', mine, 3)
        result.append((check_finite(f'{field}[{position}].x', x),
                       check_finite(f'{field}[{position}].y', y),
                       check_positive(f'{field}[{position}].radius', radius)))
    return tuple(result)


def check_pose2d(field: str, pose: object) -> tuple[float, float, float]:
    """Return ``(x, y, yaw)`` as three finite floats."""
    x, y, yaw = check_length(field, pose, 3)
    return (check_finite(f'{field}.x', x), check_finite(f'{field}.y', y),
            check_finite(f'{field}.yaw', yaw))


def check_occupancy(field: str, cells: object) -> np.ndarray:
    """Return a non-empty 2-D integer array of -1, 0..100 as a C-ordered int8 copy."""
    array = np.asarray(cells)
    if array.ndim != 2 or array.size == 0:
        raise _fail(field, 'a non-empty 2-D array (rows = y, columns = x)',
                    f'array of shape {array.shape}')
    if not (np.issubdtype(array.dtype, np.integer) or array.dtype == np.bool_):
        raise _fail(field, 'an integer array', f'array of dtype {array.dtype}')
    wide = array.astype(np.int64)
    bad = (wide < UNKNOWN_CELL) | (wide > FORBIDDEN_CELL)
    if bad.any():
        row, column = (int(i) for i in np.argwhere(bad)[0])
        raise _fail(f'{field}[{row}, {column}]', 'a cell value -1 or 0..100',
                    int(wide[row, column]))
    return np.ascontiguousarray(wide.astype(np.int8))


def check_elevation(field: str, heights: object) -> np.ndarray:
    """Return a non-empty 2-D array of finite heights as a C-ordered float32 copy."""
    array = np.asarray(heights)
    if array.ndim != 2 or array.size == 0:
        raise _fail(field, 'a non-empty 2-D array (rows = y, columns = x)',
                    f'array of shape {array.shape}')
    if not (np.issubdtype(array.dtype, np.floating) or np.issubdtype(array.dtype, np.integer)):
        raise _fail(field, 'a real array', f'array of dtype {array.dtype}')
    with np.errstate(over='ignore'):
        result = np.ascontiguousarray(array.astype(np.float32))
    bad = ~np.isfinite(result)
    if bad.any():
        row, column = (int(i) for i in np.argwhere(bad)[0])
        raise _fail(f'{field}[{row}, {column}]', 'a finite height in float32',
                    float(array[row, column]))
    return result


def format_float(value: float) -> str:
    """Return the shortest text that parses back to exactly ``value``."""
    return repr(float(value))


def format_bool(value: bool) -> str:
    """Return ``'true'`` or ``'false'``."""
    return 'true' if value else 'false'


def parse_float(field: str, text: str) -> float:
    """Parse a finite float written by :func:`format_float`."""
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise _fail(field, 'a number', text) from None
    if not math.isfinite(value):
        raise _fail(field, 'a finite number', text)
    return value


def parse_int(field: str, text: str) -> int:
    """Parse a decimal integer."""
    try:
        return int(text)
    except (TypeError, ValueError):
        raise _fail(field, 'an integer', text) from None


def parse_bool(field: str, text: str) -> bool:
    """Parse ``'true'`` or ``'false'`` (any case)."""
    lowered = text.strip().lower() if isinstance(text, str) else text
    if lowered == 'true':
        return True
    if lowered == 'false':
        return False
    raise _fail(field, "'true' or 'false'", text)


def require_keys(field: str, values: Mapping[str, str], keys: Sequence[str]) -> None:
    """Raise ValueError naming the first of ``keys`` missing from ``values``."""
    for key in keys:
        if key not in values:
            raise ValueError(f'{field}: missing value {key!r}; has {sorted(values)!r}')
