"""The stable action set: which leg subsets may lift, computed from the geometry.

An action (six lift booleans, encoded as a bit mask, see :mod:`hexapod_msgs_py.legs`) is in
the stable set if at least three legs stay on the ground and, with every foot at the centre
of its workspace on its nominal track, the centre of mass lies inside the support polygon
of the stance feet with at least the geometry's stability margin.  Whether an action is
admissible in a particular stance is decided by the walking model on the actual feet.
"""

from __future__ import annotations

from hexapod_msgs_py.legs import (action_to_index, LEG_NAMES, NUM_ACTION_INDICES, NUM_LEGS,
                                  swing_legs)
from .geometry import Geometry
from .stability import stability_margin


def nominal_margin(geometry: Geometry, action: int) -> float:
    """Return the stability margin of ``action``'s stance with all feet at their workspace centres."""  # noqa: E501 (one-line summary; shortening would reword it)
    lifted = set(swing_legs(action))
    feet = [geometry.nominal_foot(leg) for leg in range(NUM_LEGS) if leg not in lifted]
    return stability_margin(feet, (0.0, 0.0))


def stable_actions(geometry: Geometry) -> tuple[int, ...]:
    """Return the indices of every action that keeps the nominal stance statically stable."""
    result = []
    for action in range(1, NUM_ACTION_INDICES):
        if NUM_LEGS - bin(action).count('1') < 3:
            continue
        if nominal_margin(geometry, action) >= geometry.stability_margin:
            result.append(action)
    return tuple(result)


#: The two alternating tripods of the cyclic gait: (R1, L2, R3) and (L1, R2, L3).
TRIPOD_A = action_to_index([name in ('R1', 'L2', 'R3') for name in LEG_NAMES])
TRIPOD_B = action_to_index([name in ('L1', 'R2', 'L3') for name in LEG_NAMES])
