"""Resume, don't restart: which stance the undercarriage keeps when it is rebuilt.

The sim node rebuilds its backend when a parameter that shapes it changes, when the terrain
gains forbidden cells during a walk, and when the node itself is restarted.  None of these
is a reason to put the robot back at the start: only a new walk epoch is (LoadMap or
``/hexapod/reset_episode`` on the terrain node).  This module says which model stance of the
new model the robot can keep.  No rclpy.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Sequence

from hexapod_msgs_py.domain import LegState
from hexapod_planner.model import WalkingModel, WalkState

#: Parameters that take effect without rebuilding the undercarriage.
LIVE_KEYS: frozenset[str] = frozenset({'max_steps', 'frame_interval', 'stall_timeout'})


@dataclass(frozen=True)
class KeptStance:
    """The stance a rebuilt undercarriage stands in, or why it starts again."""

    #: The stance in the new model, or None: start again from the initial stance.
    state: WalkState | None
    #: Why the stance could not be kept ('' when it is).
    reason: str = ''


def changed_values(current: Mapping[str, Any], changes: Mapping[str, Any]) -> dict[str, Any]:
    """Return the changes whose value differs from the current one (a reload of a dump is none)."""  # noqa: E501 (one-line summary; shortening would reword it)
    return {k: v for k, v in changes.items() if k not in current or current[k] != v}


def needs_rebuild(changes: Mapping[str, Any]) -> bool:
    """Return whether the changed parameters need a new backend."""
    return any(k not in LIVE_KEYS for k in changes)


def keep_stance(model: WalkingModel, body_xy: Sequence[float],
                feet: Sequence[Sequence[float]]) -> KeptStance:
    """Return the stance of ``model`` the robot keeps from ``feet`` and ``body_xy`` (map frame).

    Every foot must stand on a foothold of the new model exactly (not one sample away): a
    foot on a cell that became forbidden cannot stay, and the walk starts again.
    """
    feet = [tuple(float(v) for v in foot) for foot in feet]
    for leg, (x, y, *_) in enumerate(feet):
        why = model.footholds.why_not(x, y)
        if why:
            return KeptStance(None, f'foot {leg} cannot stay: {why}')
    try:
        state = model.state_from_feet((float(body_xy[0]), float(body_xy[1])), feet)
    except ValueError as error:
        return KeptStance(None, str(error))
    if model.margin(state) < model.geometry.stability_margin:
        return KeptStance(None, 'the stance is not statically stable on the new terrain')
    return KeptStance(state)


def resume_stance(model: WalkingModel, leg_state: LegState | None,
                  epoch_ns: int | None) -> KeptStance:
    """Return the stance a restarted sim resumes from the planner's latest leg state.

    Only a leg state of the current walk (stamped after its epoch began) that carries its
    feet and body counts.
    """
    if leg_state is None or leg_state.body is None or len(leg_state.feet) != 6:
        return KeptStance(None, 'no stance of this walk was heard')
    if epoch_ns is not None and leg_state.stamp_ns < epoch_ns:
        return KeptStance(None, 'the last stance heard belongs to an earlier walk')
    return keep_stance(model, leg_state.body[:2], leg_state.feet)


def choose_stance(model: WalkingModel, *, was: tuple[Sequence[float], Sequence[Sequence[float]]]
                  | None, first_build: bool, heard: LegState | None, epoch_ns: int | None,
                  follow_route: bool = False) -> KeptStance:
    """Return the stance a (re)built undercarriage starts in.

    ``was``: the body position and feet of the backend being replaced when its stance is to be
    kept (a parameter change, a map with more forbidden cells), else None.  ``first_build``:
    the node has had no backend yet (it may be a restart: resume from ``heard``).  A walk
    along a route always starts its route again (its segment models belong to the old
    backend).
    """
    if was is not None:
        kept = keep_stance(model, was[0][:2], was[1])
    elif first_build:
        kept = resume_stance(model, heard, epoch_ns)
    else:
        kept = KeptStance(None)
    if follow_route and kept.state is not None:
        return KeptStance(None, 'a walk along a route starts its route again')
    return kept
