"""The cyclic tripod gait over the walking model: the baseline that acyclic walking beats.

A cyclic gait lifts the two tripods (R1, L2, R3) and (L1, R2, L3) in turn and puts each swing
foot at a fixed place, the front limit of its workspace after the body shift, whatever lies
there.  On clear ground this is the fastest gait; on a minefield it either needs a forbidden
foothold or, where it must stop short, deadlocks.  Both failures are reported, never stepped.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from hexapod_msgs_py.legs import LEG_NAMES
from .actions import TRIPOD_A, TRIPOD_B
from .model import InadmissibleAction, Transition, WalkingModel, WalkState
from .stability import convex_hull, edge_constraints


@dataclass(frozen=True)
class CyclicStep:
    """One step of the cyclic gait: the transition, or why the gait cannot make it."""

    transition: Transition | None
    #: '' when the step is possible; otherwise 'forbidden foothold: ...', 'unstable: ...' or
    #: 'deadlock'.
    failure: str = ''


def tripod_phase_action(phase: int) -> int:
    """Return the tripod lifted at step ``phase`` (A on even steps, B on odd)."""
    return TRIPOD_A if phase % 2 == 0 else TRIPOD_B


def cyclic_tripod_step(model: WalkingModel, state: WalkState, phase: int) -> CyclicStep:
    """Predict the cyclic gait's step ``phase`` from ``state``, with fixed swing footholds."""
    action = tripod_phase_action(phase)
    if not model.admissible(state, action):
        return CyclicStep(None, f'unstable: lifting {"+".join(_names(action))} '
                                'loses static stability')
    g, ds = model.geometry, model.step_size
    stance = [leg for leg in range(6) if not action >> leg & 1]
    swing = [leg for leg in range(6) if action >> leg & 1]
    stroke = min(state.feet[j] - (state.body + model.workspace_cells[j][0]) for j in stance)
    edges = edge_constraints(convex_hull([model._local(j, state.feet[j], state.body)
                                          for j in stance]))
    stable = min([(-c - g.stability_margin) / -nx for nx, _, c in edges if nx < -1e-12]
                 or [math.inf])
    shift = max(0, min(stroke, int(math.floor(stable / ds + 1e-9))))
    feet = list(state.feet)
    for leg in swing:
        target = state.body + shift + model.workspace_cells[leg][1]
        x, y, _ = model.foot_point(leg, min(target, model.track_length - 1))
        if target >= model.track_length or not model._valid[leg][target]:
            reason = model.footholds.why_not(x, y) or 'no foothold on the nominal track'
            return CyclicStep(None, f'forbidden foothold: {LEG_NAMES[leg]} would need {reason}')
        feet[leg] = target
    next_state = WalkState(state.body + shift, tuple(feet))
    if next_state == state:
        return CyclicStep(None, 'deadlock')
    advance = shift * ds
    margin = min(min(-c for _, _, c in edges), min(nx * advance - c for nx, _, c in edges))
    return CyclicStep(Transition(action=action, state=state, next_state=next_state,
                                 advance=advance,
                                 reward=advance ** model.reward_exponent, margin=margin,
                                 foot_progress=sum(feet[leg] - state.feet[leg]
                                                   for leg in swing) * ds))


def _names(action: int) -> list[str]:
    return [LEG_NAMES[leg] for leg in range(6) if action >> leg & 1]


__all__ = ['CyclicStep', 'InadmissibleAction', 'cyclic_tripod_step', 'tripod_phase_action']
