"""Decision formulations: the source's, a richer state key, and richer moves with it.

The source's formulation (the default, kept to reproduce the source) keys the T-map and the
Q-tables on 12 coarse levels: ``p`` (largest next step) and ``r`` (position in the leg
workspace) of the six legs, 4 and 5 levels each.  Stances that need different moves share a
key, so a learnt value meant for one is applied to the other.

The ``rich`` formulation (:class:`RichKeyModel`) keys a stance on what a planner looking a
stride or two ahead uses, per leg:

* the foot's exact position in its workspace, in cells (``r`` at full resolution);
* the distance from the foot to the next cell of its track without a foothold, in cells,
  looking ``lookahead`` metres ahead (two strides by default; "none" beyond);
* the length of that gap, in cells (capped at ``max_gap``).

The moves themselves are the source's (lift sets, forward-most landing, longest stable
shift), so the T-map's and the heuristic's decisions do not change: only what the learners
remember per key does.  The key is an exact mixed-radix integer (no hashing), so tables stay
plain integer-keyed dictionaries and files; a table file records its formulation in its
metadata (``formulation``) and the tools refuse to mix them.

The ``free`` formulation (:class:`FreeGaitModel`) keeps the rich key and adds moves: an
action is a lift mask (bits 0-5, the source's action) plus a move variant ``v`` in bits 6-8,
``action = mask + 64 * v``.  ``v = landing + 3 * shorter``: every swing foot lands by one of
the rules of :data:`hexapod_planner.model.LANDING_RULES` (the forward-most foothold, the
last foothold before the first gap, the one nearest the workspace centre), and the body
shifts as far as it can (``shorter`` 0) or at most half as far (1).  Variant 0 is the
source's move, so the exact heuristic chooses as it does in the source's formulation (its
tie-breaks prefer the further foot progress, then the lower action number).  Moves that
reach the same stance as a lower-numbered one are dropped.  Every variant is checked like
the source's moves: footholds from the same foothold map, the same stability limit on the
shift.  The free formulation is for the offline tools (``hexapod_eval_suite``); the ROS
graph and the wire keep the source's lift masks.
"""

from __future__ import annotations

from typing import Any

from hexapod_msgs_py.legs import NUM_LEGS
from hexapod_planner.model import Transition, WalkingModel, WalkState
from hexapod_terrain.grid import Terrain

#: Formulation names: the source's key, the richer one of :class:`RichKeyModel`, and the
#: richer moves of :class:`FreeGaitModel`.
FORMULATIONS = ('source', 'rich', 'free')
#: Move variants of the free formulation: (landing rule, shorter shift), variant 0 first.
MOVE_VARIANTS = tuple((landing, shorter) for shorter in (False, True) for landing in range(3))


class RichKeyModel(WalkingModel):
    """A walking model whose table key carries each leg's exact position and next gap."""

    formulation = 'rich'

    def __init__(self, terrain: Terrain, geometry: Any = None, *, lookahead: float = 0.40,
                 max_gap: float = 0.30, **kwargs: Any) -> None:
        """Build the source's model and the sizes of the richer key (metres)."""
        super().__init__(terrain, geometry, **kwargs)
        for name, value in (('lookahead', lookahead), ('max_gap', max_gap)):
            if not (isinstance(value, (int, float)) and value > 0):
                raise ValueError(f'{name}: expected a number > 0, got {value!r}')
        self.lookahead_cells = max(1, round(lookahead / self.step_size))
        self.max_gap_cells = max(1, round(max_gap / self.step_size))
        self._rich_keys: dict[WalkState, int] = {}

    def next_gap(self, leg: int, foot: int) -> tuple[int, int]:
        """Return (cells to the next track cell without a foothold, its length); (L+1, 0) if none."""  # noqa: E501 (one-line summary; shortening would reword it)
        valid = self._valid[leg]
        end = min(foot + self.lookahead_cells, self.track_length - 1)
        for k in range(foot + 1, end + 1):
            if not valid[k]:
                length = 1
                limit = min(k + self.max_gap_cells, self.track_length)
                while k + length < limit and not valid[k + length]:
                    length += 1
                return k - foot, length
        return self.lookahead_cells + 1, 0

    def key(self, state: WalkState) -> int:
        """Return the rich table key of a stance (see the module docstring)."""
        found = self._rich_keys.get(state)
        if found is not None:
            return found
        key = 0
        gap_base = self.lookahead_cells + 2
        length_base = self.max_gap_cells + 1
        for leg in range(NUM_LEGS):
            back, front = self.workspace_cells[leg]
            width = front - back + 1
            position = min(max(state.feet[leg] - (state.body + back), 0), width - 1)
            distance, length = self.next_gap(leg, state.feet[leg])
            key = ((key * width + position) * gap_base + distance) * length_base + length
        if len(self._rich_keys) >= 200_000:
            self._rich_keys.clear()
        self._rich_keys[state] = key
        return key


class FreeGaitModel(RichKeyModel):
    """The rich key with richer moves: landing rules and a shorter shift (module docstring)."""

    formulation = 'free'

    def action_set(self, masks: tuple[int, ...]) -> tuple[int, ...]:
        """Return every stable lift mask combined with every move variant, variant 0 first."""
        return tuple(mask + 64 * variant for variant in range(len(MOVE_VARIANTS))
                     for mask in masks)

    def move_rules(self, action: int) -> tuple[int, int, bool]:
        """Return (lift mask, landing rule, shorter shift) of an action."""
        landing, shorter = MOVE_VARIANTS[action >> 6]
        return action & 63, landing, shorter

    def evaluate_all(self, state: WalkState) -> list[Transition]:
        """Return the admissible transitions, without those reaching an earlier one's stance."""
        seen: set[WalkState] = set()
        found = []
        for transition in super().evaluate_all(state):
            if transition.next_state not in seen:
                seen.add(transition.next_state)
                found.append(transition)
        return found


def make_model(terrain: Terrain, formulation: str = 'source', **kwargs: Any) -> WalkingModel:
    """Return the walking model of a formulation ('source', 'rich' or 'free')."""
    if formulation == 'source':
        return WalkingModel(terrain, **kwargs)
    if formulation == 'rich':
        return RichKeyModel(terrain, **kwargs)
    if formulation == 'free':
        return FreeGaitModel(terrain, **kwargs)
    raise ValueError(f'formulation: expected one of {", ".join(FORMULATIONS)}, '
                     f'got {formulation!r}')


def formulation_of(model: WalkingModel) -> str:
    """Return the formulation of a model."""
    return getattr(model, 'formulation', 'source')
