"""Leg order and the action encoding shared by every package.

The legs are always listed in the order of the source: R1, L1, R2, L2, R3, L3
(R = right, L = left; 1 = front, 2 = middle, 3 = rear).

An action ``t`` is six lift booleans in leg order.  Tables index it by a bit mask,
bit ``i`` set when leg ``i`` lifts and swings:

>>> action_to_index((True, False, False, True, True, False))
25
>>> index_to_action(25)
(True, False, False, True, True, False)
>>> action_names(25)
'R1+L2+R3'
"""

from __future__ import annotations

from typing import Sequence

LEG_NAMES: tuple[str, ...] = ('R1', 'L1', 'R2', 'L2', 'R3', 'L3')
NUM_LEGS: int = len(LEG_NAMES)
NUM_ACTION_INDICES: int = 1 << NUM_LEGS


def leg_index(name: str) -> int:
    """Return the position of a leg name in the leg order; ValueError for an unknown name."""
    try:
        return LEG_NAMES.index(name)
    except ValueError:
        raise ValueError(f'unknown leg name {name!r}; '
                         f'expected one of {", ".join(LEG_NAMES)}') from None


def action_to_index(lift: Sequence[bool]) -> int:
    """Encode six lift booleans (leg order) as the table index 0..63."""
    if len(lift) != NUM_LEGS:
        raise ValueError(f'lift: expected {NUM_LEGS} booleans, got {len(lift)}')
    index = 0
    for leg, value in enumerate(lift):
        if not isinstance(value, (bool, int)) or value not in (0, 1):
            raise ValueError(f'lift[{leg}]: expected a boolean, got {value!r}')
        if value:
            index |= 1 << leg
    return index


def index_to_action(index: int) -> tuple[bool, ...]:
    """Decode a table index 0..63 into six lift booleans (leg order)."""
    if (not isinstance(index, int) or isinstance(index, bool)
            or not 0 <= index < NUM_ACTION_INDICES):
        raise ValueError(f'action index: expected an integer in 0..{NUM_ACTION_INDICES - 1}, '
                         f'got {index!r}')
    return tuple(bool(index >> leg & 1) for leg in range(NUM_LEGS))


def swing_legs(index: int) -> tuple[int, ...]:
    """Return the leg positions that lift in action ``index``."""
    return tuple(leg for leg, lifted in enumerate(index_to_action(index)) if lifted)


def action_names(index: int) -> str:
    """Return a readable name of an action such as ``'R1+L2+R3'`` (``'none'`` for no swing)."""
    legs = swing_legs(index)
    return '+'.join(LEG_NAMES[leg] for leg in legs) if legs else 'none'
