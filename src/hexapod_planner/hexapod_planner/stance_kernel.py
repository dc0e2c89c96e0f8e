"""The compiled stance evaluation: every admissible action of a stance in one numba call.

:class:`CompiledStanceEvaluator` is the twin of :class:`.stance_eval.StanceEvaluator` (the
pure-Python fast path) for :meth:`WalkingModel.evaluate_all`: the same transitions, equal to
the bit.  The kernel :func:`evaluate_stance` does, per action, what the reference path does
(:meth:`WalkingModel._compute_step`): the support polygon of the stance feet (Andrew's
monotone chain on the sorted distinct points, the same orientation test), its edges (inward
normals by :func:`py_hypot`, which reproduces CPython's ``math.hypot`` rather than the C
library's ``hypot``), the margin at the start, the stroke and stability limit of the shift,
and each swing leg's landing, in the same order on the same IEEE doubles; numba never
contracts ``a * b + c`` into a fused multiply-add unless asked to (``fastmath``), so every
operation rounds as Python's does.  It keeps no memo but the evaluated stances: what the
pure path's plans share is cheap to recompute in compiled code.  Python then builds the
answers (named tuples) from two arrays.

The kernel is compiled only where :func:`hexapod_planner.jit.enabled`; without numba it
stays plain Python (correct, slow), and the model uses :class:`.stance_eval.StanceEvaluator`
instead.
"""

from __future__ import annotations

from itertools import repeat
import math
from typing import Any, Callable

import numpy as np

from .jit import njit

_NEW = tuple.__new__


@njit
def py_hypot(x: float, y: float) -> float:
    """Return CPython's ``math.hypot(x, y)`` of finite ``x, y``, to the bit.

    CPython (3.11 here) does not call the C library: it scales both values by a power of
    two, squares and sums them exactly in double-length arithmetic, takes the square root
    and corrects it once with the exact residual (tested against ``math.hypot``).  The
    exact products come from Veltkamp's split (Dekker's product), which gives the same bits
    as a fused multiply-add.
    """
    x, y = abs(x), abs(y)
    top = x if x > y else y
    if top == 0.0:
        return top
    if top < 5.562684646268003e-309:
        # frexp's exponent below -1023 (2 ** -1024): ldexp(1, -exponent) would overflow, and
        # CPython 3.11 divides by the larger value instead (a plain compensated sum).
        total, low_sums = 1.0, 0.0
        for value in (x / top, y / top):
            square = value * value
            summed = total + square
            low_sums += (total - summed) + square
            total = summed
        return top * math.sqrt(total - 1.0 + low_sums)
    exponent = math.frexp(top)[1]
    scale = math.ldexp(1.0, -exponent)
    total, low_products, low_sums = 1.0, 0.0, 0.0
    for value in (x * scale, y * scale):
        high, low = _exact_product(value, value)
        summed = total + high
        low_sums += (total - summed) + high
        total = summed
        low_products += low
    root = math.sqrt(total - 1.0 + (low_products + low_sums))
    high, low = _exact_product(-root, root)
    summed = total + high
    low_sums += (total - summed) + high
    total = summed
    low_products += low
    residual = total - 1.0 + (low_products + low_sums)
    root += residual / (2.0 * root)
    return root / scale


@njit
def _exact_product(a: float, b: float) -> tuple[float, float]:
    """Return ``(a * b rounded, its exact error)`` by Dekker's product (|a|, |b| < 2**995)."""
    product = a * b
    split = 134217729.0 * a
    a_high = split - (split - a)
    a_low = a - a_high
    split = 134217729.0 * b
    b_high = split - (split - b)
    b_low = b - b_high
    error = ((a_high * b_high - product) + a_high * b_low + a_low * b_high) + a_low * b_low
    return product, error


@njit
def _landing(prev: np.ndarray, elev: np.ndarray, leg: int, foot: int, low: int, high: int,
             height: float) -> int:
    """Return the forward-most foothold of ``leg`` in [low, high] within step height, or -1."""
    here = elev[leg, foot]
    k = prev[leg, high] if high >= 0 else -1
    while k >= low and k >= 0:
        if abs(elev[leg, k] - here) <= height:
            return k
        k = prev[leg, k - 1] if k > 0 else -1
    return -1


@njit
def _ruled_landing(valid: np.ndarray, elev: np.ndarray, rule: int, leg: int, foot: int,
                   low: int, high: int, centre: int, last: int, height: float) -> int:
    """Return :meth:`WalkingModel._ruled_landing`'s foothold (rule 1 or 2), or -1."""
    here = elev[leg, foot]
    if high > last:
        high = last
    best = -1
    for k in range(max(low, 0), high + 1):
        if not (valid[leg, k] and abs(elev[leg, k] - here) <= height):
            continue
        if rule == 1:
            # The end of the first run of footholds: the last one before a gap.
            end = k
            while (end + 1 <= high and valid[leg, end + 1]
                   and abs(elev[leg, end + 1] - here) <= height):
                end += 1
            return end
        # Nearest the workspace centre; of two as near, the forward one.
        if best < 0 or abs(k - centre) <= abs(best - centre):
            best = k
    return best


@njit
def _cross_above(xs: np.ndarray, ys: np.ndarray, o: int, a: int, p: int) -> bool:
    """Return whether ``(a - o) x (p - o) > 1e-12`` (the reference hull's orientation test)."""
    return ((xs[a] - xs[o]) * (ys[p] - ys[o]) - (ys[a] - ys[o]) * (xs[p] - xs[o])) > 1e-12


@njit
def _hull(xs: np.ndarray, ys: np.ndarray, count: int, order: np.ndarray,
          stack: np.ndarray) -> int:
    """Write the convex hull of the first ``count`` points into ``order``; return its size.

    :func:`hexapod_planner.stability.convex_hull`: the distinct points sorted by (x, y),
    Andrew's monotone chain with the same orientation test, counter-clockwise from the
    lowest point, collinear points dropped.  ``xs``/``ys`` are sorted in place.
    """
    # Sort by (x, y) and drop duplicates (sorted(set(points))), by insertion: six points.
    size = 0
    for i in range(count):
        x, y = xs[i], ys[i]
        j = size
        while j > 0 and (xs[j - 1] > x or (xs[j - 1] == x and ys[j - 1] > y)):
            j -= 1
        if j > 0 and xs[j - 1] == x and ys[j - 1] == y:
            continue
        for m in range(size, j, -1):
            xs[m], ys[m] = xs[m - 1], ys[m - 1]
        xs[j], ys[j] = x, y
        size += 1
    if size < 3:
        for i in range(size):
            order[i] = i
        return size
    top = 0
    for p in range(size):
        while top >= 2 and not _cross_above(xs, ys, stack[top - 2], stack[top - 1], p):
            top -= 1
        stack[top] = p
        top += 1
    length = 0
    for i in range(top - 1):
        order[length] = stack[i]
        length += 1
    top = 0
    for p in range(size - 1, -1, -1):
        while top >= 2 and not _cross_above(xs, ys, stack[top - 2], stack[top - 1], p):
            top -= 1
        stack[top] = p
        top += 1
    for i in range(top - 1):
        order[length] = stack[i]
        length += 1
    return length


@njit
def evaluate_stance(body: int, feet: np.ndarray, ints: np.ndarray, floats: np.ndarray,
                    moves: np.ndarray, config: np.ndarray, settings: np.ndarray,
                    heads: np.ndarray, values: np.ndarray, scratch: np.ndarray,
                    indices: np.ndarray) -> int:
    """Evaluate every action of the stance ``(body, feet)``; return how many are admissible.

    ``ints[0]``/``ints[1]``: each leg's track of the previous foothold and of foothold
    validity; ``floats[0]``/``floats[1]``: elevation and lateral offset; ``moves``: one row
    (action, lift mask, landing rule, shorter shift) per action; ``config``: stop index, has
    a stop, last track index, the six back and the six front workspace limits (samples);
    ``settings``: step, stability margin, step height (+1e-9), the six nominal lateral foot
    offsets.  The ``n``-th admissible action (in action order) writes its action and next
    body index and its next feet into ``heads[:, n]`` and its advance,
    margin along the shift and foot progress (metres) into ``values[:, n]``.  Returns
    ``-(i + 1)`` when action ``i`` finds no landing even without a body shift.  ``scratch``
    (6 x 2 legs doubles) and ``indices`` (3 x 2 legs integers) are working space, passed in
    so that a call allocates nothing.
    """
    prev, valid = ints[0], ints[1]
    elev, lateral = floats[0], floats[1]
    step, minimum, height = settings[0], settings[1], settings[2]
    threshold = minimum - 1e-12
    stop, has_stop, last = config[0], config[1], config[2]
    legs = feet.shape[0]
    px, py, xs, ys = scratch[0], scratch[1], scratch[2], scratch[3]
    falling_nx, falling_c = scratch[4], scratch[5]
    order, stack, new_feet = indices[0], indices[1], indices[2]
    for leg in range(legs):
        # The reference's _local: (index - body) * step, side offset + lateral offset.
        px[leg] = (feet[leg] - body) * step
        py[leg] = settings[3 + leg] + lateral[leg, feet[leg]]
    count = 0
    for row in range(moves.shape[0]):
        action, mask, rule, shorter = moves[row, 0], moves[row, 1], moves[row, 2], moves[row, 3]
        points = 0
        stroke = 0
        for leg in range(legs):
            if not (mask >> leg) & 1:
                xs[points], ys[points] = px[leg], py[leg]
                points += 1
                # Stance feet stay in their workspace: the body may advance until one
                # reaches its back limit.
                slack = feet[leg] - body - config[3 + leg]
                if points == 1 or slack < stroke:
                    stroke = slack
        size = _hull(xs, ys, points, order, stack)
        if size < 3:
            continue  # no polygon: margin -inf, not admissible
        start = 0.0
        stable_shift = math.inf
        falling = 0
        for k in range(size):
            a, b = order[k], order[(k + 1) % size]
            ax, ay = xs[a], ys[a]
            dx, dy = xs[b] - ax, ys[b] - ay
            length = py_hypot(dx, dy)
            nx, ny = -dy / length, dx / length
            c = nx * ax + ny * ay
            if k == 0 or -c < start:
                start = -c
            if nx < -1e-12:
                limit_here = (-c - minimum) / -nx
                if limit_here < stable_shift:
                    stable_shift = limit_here
            if nx < 0:
                falling_nx[falling], falling_c[falling] = nx, c
                falling += 1
        if not start >= threshold:
            continue  # not admissible
        limit = stroke
        if stable_shift < math.inf:
            cells = int(math.floor(stable_shift / step + 1e-9))
            if cells < limit:
                limit = cells
        if has_stop and stop - body < limit:
            limit = stop - body
        if limit < 0:
            limit = 0
        if shorter:
            limit //= 2
        # The largest shift at which every swing leg still finds a foothold in its workspace.
        found = False
        shift = limit
        progress = 0
        while shift >= 0:
            base = body + shift
            progress = 0
            found = True
            for leg in range(legs):
                foot = feet[leg]
                new_feet[leg] = foot
                if not (mask >> leg) & 1:
                    continue
                back, front = config[3 + leg], config[3 + legs + leg]
                low = max(foot, base + back)
                if rule:
                    k = _ruled_landing(valid, elev, rule, leg, foot, low, base + front,
                                       base + (back + front) // 2, last, height)
                else:
                    k = _landing(prev, elev, leg, foot, low, min(base + front, last), height)
                if k < 0:
                    found = False
                    break
                new_feet[leg] = k
                progress += k - foot
            if found:
                break
            shift -= 1
        if not found:
            return -(row + 1)
        advance = shift * step
        margin = start
        for k in range(falling):
            value = falling_nx[k] * advance - falling_c[k]
            if value < margin:
                margin = value
        heads[0, count] = action
        heads[1, count] = body + shift
        for leg in range(legs):
            heads[2 + leg, count] = new_feet[leg]
        # The reference's shift * step and progress * step: an integer times a double.
        values[0, count] = advance
        values[1, count] = margin
        values[2, count] = progress * step
        count += 1
    return count


class CompiledStanceEvaluator:
    """Evaluates every admissible action of a stance with :func:`evaluate_stance`."""

    def __init__(self, model: Any, transition_type: type, *, max_entries: int) -> None:
        """Copy the model's tracks and per-action rules into the kernel's arrays."""
        self.model = model
        self._transition_type = transition_type
        self.max_entries = max_entries
        self._ints = np.array([model._prev, model._valid], dtype=np.int64)
        self._floats = np.array([model._elev, model._lateral], dtype=np.float64)
        rows = []
        for action in model.actions:
            mask, rule, shorter = model.move_rules(action)
            rows.append((action, mask, rule, int(bool(shorter))))
        self._moves = np.array(rows, dtype=np.int64).reshape(-1, 4)
        stop = model.stop_index
        self._config = np.array([0 if stop is None else stop, stop is not None,
                                 model.track_length - 1,
                                 *(back for back, _ in model.workspace_cells),
                                 *(front for _, front in model.workspace_cells)],
                                dtype=np.int64)
        g = model.geometry
        self._settings = np.array([model.step_size, g.stability_margin,
                                   g.max_step_height + 1e-9, *model._foot_y], dtype=np.float64)
        actions, legs = len(model.actions), len(model._foot_y)
        self._feet = np.empty(legs, dtype=np.int64)
        self._heads = np.zeros((2 + legs, actions), dtype=np.int64)
        self._values = np.zeros((3, actions), dtype=np.float64)
        self._scratch = np.zeros((6, 2 * legs), dtype=np.float64)
        self._indices = np.zeros((3, 2 * legs), dtype=np.int64)
        self._stances: dict[Any, tuple] = {}

    def clear(self) -> None:
        """Forget every evaluated stance."""
        self._stances.clear()

    def evaluate(self, state: Any, error: Callable[[str], Exception]) -> list:
        """Return the transition of every admissible action of ``state``, in action order."""
        found = self._stances.get(state)
        if found is not None:
            return list(found)
        body, feet = state
        self._feet[:] = feet
        count = evaluate_stance(body, self._feet, self._ints, self._floats, self._moves,
                                self._config, self._settings, self._heads, self._values,
                                self._scratch, self._indices)
        if count < 0:
            action = int(self._moves[-count - 1, 0])
            raise error(f'action {action}: a swing foot has no foothold in its '
                        f'workspace even without a body shift ({state})')
        # The answers from C loops (map over the kernel's columns), no bytecode per action.
        # Whole columns (no slicing): zip stops at the ``count`` of repeat(state, count).
        actions, bodies, *feet_columns = self._heads.tolist()
        advances, margins, progress = self._values.tolist()
        exponent = self.model.reward_exponent
        # x ** 1.0 is x (C's pow, which Python's float power calls, is exact there).
        rewards = advances if exponent == 1.0 else [a ** exponent for a in advances[:count]]
        next_states = map(_NEW, repeat(type(state)), zip(bodies, zip(*feet_columns)))
        result = list(map(_NEW, repeat(self._transition_type),
                          zip(actions, repeat(state, count), next_states, advances, rewards,
                              margins, progress)))
        if len(self._stances) >= self.max_entries:
            self._stances.clear()
        self._stances[state] = tuple(result)
        return result


def warm_up() -> float:
    """Compile (or load from the disk cache) the kernel now; return the seconds it took."""
    import time

    begin = time.perf_counter()
    legs = 6
    evaluate_stance(0, np.zeros(legs, dtype=np.int64), np.zeros((2, legs, 4), dtype=np.int64),
                    np.zeros((2, legs, 4)), np.zeros((1, 4), dtype=np.int64),
                    np.zeros(3 + 2 * legs, dtype=np.int64), np.zeros(3 + legs),
                    np.zeros((2 + legs, 1), dtype=np.int64), np.zeros((3, 1)),
                    np.zeros((6, 2 * legs)), np.zeros((3, 2 * legs), dtype=np.int64))
    return time.perf_counter() - begin
