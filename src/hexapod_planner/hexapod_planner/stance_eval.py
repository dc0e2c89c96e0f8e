"""The fast path of the walking model's stance evaluation: every action of a stance at once.

:meth:`WalkingModel.evaluate_all` asks, for each stance, every stable action for its
support polygon, stroke, stability limit, landings and step.  Most of that depends on the
stance only through the feet *relative to the body*: the support polygon of the stance legs,
their stroke and the stability limit of the shift are the same for every stance whose feet
sit at the same offsets from the body with the same lateral offsets on their tracks.  A
:class:`StancePlan` holds those per-action figures for one such relative configuration,
computed once and shared by every stance that has it; what is left per stance is the
landing of each swing leg, looked up once per (leg, shift) along the leg's track arrays.

The arithmetic is today's (the reference path :meth:`WalkingModel.reference_evaluate_all`)
in the same order on the same values, so the fast path's transitions are equal to the
reference's bit for bit (a property test compares them on random terrains and stances).
Pure Python on purpose: a stance has at most a few dozen actions of at most six legs, where
numpy's per-call overhead costs more than the arithmetic.
"""

from __future__ import annotations

import math
from operator import itemgetter
from typing import Any, Callable

from .stability import convex_hull

#: Per-action figures of one relative configuration: (action, swing legs, landing rule,
#: shorter shift, shift limit before the stop, margin at the start, (nx, c) of the edges
#: whose normal points backwards).
PlanEntry = tuple[int, tuple[int, ...], int, bool, int, float, tuple[tuple[float, float], ...]]
#: What a support polygon gives every action with those stance feet: the margin at the start,
#: the stability limit of the shift in samples (None: no edge limits it) and the falling edges.
SupportEntry = tuple[float, int | None, tuple[tuple[float, float], ...]]
#: What one hull edge gives a support polygon: its margin at the start ``-c``, the shift at
#: which its margin reaches the minimum (inf: none) and ``(nx, c)`` if its normal points
#: backwards (else None).
EdgeEntry = tuple[float, float, tuple[float, float] | None]
_NEW = tuple.__new__
_FIRST, _SECOND, _THIRD = itemgetter(0), itemgetter(1), itemgetter(2)


class StanceEvaluator:
    """Evaluates every admissible action of a stance with shared per-configuration plans."""

    def __init__(self, model: Any, transition_type: type, *, max_entries: int) -> None:
        """Bind the evaluator to a walking model (its tracks are read, never copied)."""
        self.model = model
        self._transition_type = transition_type
        self.max_entries = max_entries
        self._moves = tuple((action, itemgetter(*model._stance[action]), model._swing[action],
                             *model.move_rules(action)[1:]) for action in model.actions)
        self._backs = tuple(back for back, _ in model.workspace_cells)
        self._fronts = tuple(front for _, front in model.workspace_cells)
        self._plans: dict[tuple, tuple[PlanEntry, ...]] = {}
        self._hulls: dict[tuple, SupportEntry] = {}
        self._edges: dict[tuple, EdgeEntry] = {}
        self._minimum = model.geometry.stability_margin
        self._step = model.step_size
        self._stances: dict[Any, tuple] = {}
        self.plan_hits = 0
        self.plan_misses = 0

    def clear(self) -> None:
        """Forget every plan, support polygon and evaluated stance."""
        self._plans.clear()
        self._hulls.clear()
        self._edges.clear()
        self._stances.clear()
        self.plan_hits = self.plan_misses = 0

    def _edge(self, a: tuple[float, float], b: tuple[float, float]) -> EdgeEntry:
        """Return what the hull edge ``a -> b`` gives a support polygon (memo, see EdgeEntry)."""
        # The reference's edge_constraints, on the same values: every subset hull of every
        # configuration that has the two feet shares the edge.
        ax, ay = a
        dx, dy = b[0] - ax, b[1] - ay
        length = math.hypot(dx, dy)
        nx, ny = -dy / length, dx / length
        c = nx * ax + ny * ay
        # The reference's stability limit: where the margin, linear along the shift, reaches
        # the minimum; edges whose normal does not point backwards never bring the margin
        # below its value at the start.
        edge = self._edges[a, b] = (-c, (-c - self._minimum) / -nx if nx < -1e-12 else math.inf,
                                    (nx, c) if nx < 0 else None)
        return edge

    def _support(self, points: tuple[tuple[float, float], ...]) -> SupportEntry:
        """Return (margin at the start, stability limit in samples, falling edges) of ``points``.

        Memoised by the points: the figures of the support polygon that do not depend on the
        rest of the stance, so that every configuration with these stance feet shares them.
        """
        found = self._hulls.get(points)
        if found is not None:
            return found
        hull = convex_hull(points)
        if len(hull) < 3:
            found = (-math.inf, None, ())
        else:
            edges = self._edges
            if len(edges) >= self.max_entries:
                edges.clear()
            get, make = edges.get, self._edge
            # The reference's edge order: hull[k] -> hull[k + 1], the last one closing it;
            # min keeps the first of equal values, as the reference's min and loop do.
            figures = [get(pair) or make(*pair) for pair in zip(hull, hull[1:] + hull[:1])]
            stable_shift = min(map(_SECOND, figures))
            found = (min(map(_FIRST, figures)),
                     int(math.floor(stable_shift / self._step + 1e-9))
                     if stable_shift < math.inf else None,
                     tuple(filter(None, map(_THIRD, figures))))
        if len(self._hulls) >= self.max_entries:
            self._hulls.clear()
        self._hulls[points] = found
        return found

    def _plan(self, relative: tuple[int, ...], lateral: tuple[float, ...]
              ) -> tuple[PlanEntry, ...]:
        """Return the per-action figures of a relative configuration of the feet."""
        model = self.model
        ds = self._step
        minimum = self._minimum - 1e-12
        foot_y = model._foot_y
        # The reference's _local: (index - body) * step, side offset + lateral offset.
        points = [(relative[leg] * ds, foot_y[leg] + lateral[leg]) for leg in range(len(relative))]
        slack = tuple(relative[leg] - back for leg, back in enumerate(self._backs))
        support = self._support
        entries = []
        for action, pick, swing, rule, shorter in self._moves:
            start_margin, stable_cells, falling = support(pick(points))
            if not start_margin >= minimum:
                continue  # not admissible (no polygon: -inf)
            # Stance feet stay in their workspace: the body may advance until one reaches its
            # back limit, and no further than the stability limit of the polygon.
            limit = min(pick(slack))
            if stable_cells is not None and stable_cells < limit:
                limit = stable_cells
            entries.append((action, swing, rule, shorter, limit, start_margin, falling))
        return tuple(entries)

    def evaluate(self, state: Any, error: Callable[[str], Exception]) -> list:
        """Return the transition of every admissible action of ``state``, in action order."""
        found = self._stances.get(state)
        if found is not None:
            return list(found)
        model = self.model
        body, feet = state.body, state.feet
        lateral_tracks = model._lateral
        # Six legs (hexapod_msgs_py.legs.NUM_LEGS), written out: this runs for every stance.
        f0, f1, f2, f3, f4, f5 = feet
        relative = (f0 - body, f1 - body, f2 - body, f3 - body, f4 - body, f5 - body)
        lateral = (lateral_tracks[0][f0], lateral_tracks[1][f1], lateral_tracks[2][f2],
                   lateral_tracks[3][f3], lateral_tracks[4][f4], lateral_tracks[5][f5])
        key = relative + lateral
        plan = self._plans.get(key)
        if plan is None:
            self.plan_misses += 1
            plan = self._plan(relative, lateral)
            if len(self._plans) >= self.max_entries:
                self._plans.clear()
            self._plans[key] = plan
        else:
            self.plan_hits += 1
        ds = model.step_size
        stop = model.stop_index
        exponent = model.reward_exponent
        backs, fronts = self._backs, self._fronts
        prevs, elevs = model._prev, model._elev
        last = model.track_length - 1
        height = model.geometry.max_step_height + 1e-9
        # The landing of each leg by body shift, looked up once per stance: the actions
        # share their swing legs' landings.
        landings: tuple[dict[int, int], ...] = ({}, {}, {}, {}, {}, {})
        state_type = type(state)
        transition_type = self._transition_type
        result = []
        append = result.append
        for action, swing, rule, shorter, limit, start_margin, falling in plan:
            if stop is not None and stop - body < limit:
                limit = stop - body
            if limit < 0:
                limit = 0
            if shorter:
                limit //= 2
            for shift in range(limit, -1, -1):
                new_feet = list(feet)
                progress = 0
                for leg in swing:
                    foot = feet[leg]
                    if rule:
                        base = body + shift
                        k = model._ruled_landing(rule, leg, foot, max(foot, base + backs[leg]),
                                                 base + fronts[leg],
                                                 base + (backs[leg] + fronts[leg]) // 2)
                    else:
                        memo = landings[leg]
                        k = memo.get(shift)
                        if k is None:
                            k = memo[shift] = self._landing(
                                prevs[leg], elevs[leg], foot,
                                max(foot, body + shift + backs[leg]),
                                min(body + shift + fronts[leg], last), height)
                    if k < 0:
                        break
                    new_feet[leg] = k
                    progress += k - foot
                else:
                    break
            else:
                raise error(f'action {action}: a swing foot has no foothold in its '
                            f'workspace even without a body shift ({state})')
            advance = shift * ds
            margin = start_margin
            for nx, c in falling:
                value = nx * advance - c
                if value < margin:
                    margin = value
            append(_NEW(transition_type, (
                action, state, _NEW(state_type, (body + shift, tuple(new_feet))), advance,
                advance ** exponent, margin, progress * ds)))
        if len(self._stances) >= self.max_entries:
            self._stances.clear()
        self._stances[state] = tuple(result)
        return result

    @staticmethod
    def _landing(prev: list[int], elev: list[float], foot: int, low: int, high: int,
                 height: float) -> int:
        """Return the reference's landing: the forward-most foothold in [low, high] within step height of ``foot``, or -1."""  # noqa: E501 (one-line summary; shortening would reword it)
        here = elev[foot]
        k = prev[high] if high >= 0 else -1
        while k >= low and k >= 0:
            if abs(elev[k] - here) <= height:
                return k
            k = prev[k - 1] if k > 0 else -1
        return -1
