"""The walking model: stance state, the (p, r) leg state, and the step transition.

Positions along the walking direction are integer sample indices (one sample = one terrain
cell by default), so states are exact, hashable and cheap to compare, and transitions can be
cached.  A :class:`WalkState` holds the body's index and each foot's index along its track.

The source's quantities, per leg ``i`` in the order R1, L1, R2, L2, R3, L3:

* ``r_i`` in [0, 1]: where the foot sits in its leg workspace (0 = front limit, 1 = back).
* ``p_i``: the largest forward step, at most the workspace length dkSmax, that the leg can
  make onto a foothold (0 when none).
* an action ``t``: the set of legs that lift and swing; reward ``c = l ** n`` where ``l``
  is the forward body distance gained by the step.

A step: the stance legs stay put while the body shifts forward by ``l``; the swing legs
lift and land on the forward-most foothold their workspace reaches after the shift.  ``l``
is the largest shift that keeps every stance foot in its workspace, the stability margin at
or above the minimum during the whole shift, and a foothold for every swing leg.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Iterable, NamedTuple

from hexapod_msgs_py.legs import action_names, NUM_LEGS, swing_legs
from hexapod_terrain.grid import Pose2D, Terrain, TerrainError
from . import jit
from .actions import stable_actions
from .footholds import build_tracks, FootholdMap
from .geometry import Geometry
from .stability import convex_hull, edge_constraints
from .stance_eval import StanceEvaluator


#: Where a swing foot lands in its workspace after the body shift: the source's forward-most
#: foothold, the last foothold before the first gap, or the one nearest the workspace centre.
LANDING_RULES = ('forward_most', 'before_gap', 'mid_workspace')


class InadmissibleAction(ValueError):
    """An action that is not statically stable (or not in the stable set) in this stance."""


class WalkState(NamedTuple):
    """A stance: body index and foot indices along the tracks (see module docstring).

    A named tuple rather than a frozen dataclass: stances key every cache of the model and
    the learners, and a tuple's construction, hash and equality run in C.
    """

    body: int
    feet: tuple[int, ...]


class Transition(NamedTuple):
    """The model's prediction of one step (a named tuple, for the speed of :class:`WalkState`)."""

    action: int
    state: WalkState
    next_state: WalkState
    #: Forward body distance ``l`` gained, metres.
    advance: float
    #: Reward ``c = l ** n``.
    reward: float
    #: Smallest stability margin during the body shift, metres.
    margin: float
    #: Total forward foot motion of the swing legs, metres (tie-breaker of the heuristic).
    foot_progress: float

    @property
    def moved(self) -> bool:
        """Whether the step changed the stance at all."""
        return self.next_state != self.state


@dataclass(frozen=True)
class Discretisation:
    """How ``p`` and ``r`` are cut into table levels (the 12-D key of the T-map and Q-table)."""

    p_levels: int = 4
    r_levels: int = 5

    def __post_init__(self) -> None:
        """Reject level counts that cannot index anything."""
        for name in ('p_levels', 'r_levels'):
            value = getattr(self, name)
            if not isinstance(value, int) or not 1 <= value <= 32:
                raise ValueError(f'{name}: expected an integer in 1..32, got {value!r}')

    @property
    def nvec(self) -> tuple[int, ...]:
        """Number of levels of each of the 12 dimensions (p of six legs, then r of six legs)."""
        return (self.p_levels,) * NUM_LEGS + (self.r_levels,) * NUM_LEGS

    def levels(self, p: Iterable[float], r: Iterable[float], dks_max: float) -> tuple[int, ...]:
        """Return the 12 level indices of a leg state (p normalised by dkSmax)."""
        pl, rl = self.p_levels, self.r_levels
        pk = tuple(min(int(value / dks_max * pl + 1e-9), pl - 1) for value in p)
        rk = tuple(min(int(value * rl + 1e-9), rl - 1) for value in r)
        return pk + rk

    def key(self, levels: Iterable[int]) -> int:
        """Pack 12 level indices into one integer (mixed radix, p first)."""
        key = 0
        for level, base in zip(levels, self.nvec):
            key = key * base + level
        return key

    def unpack(self, key: int) -> tuple[int, ...]:
        """Invert :meth:`key`."""
        digits = []
        for base in reversed(self.nvec):
            key, digit = divmod(key, base)
            digits.append(digit)
        return tuple(reversed(digits))


class WalkingModel:
    """The walking model of one terrain, geometry and start pose."""

    def __init__(self, terrain: Terrain, geometry: Geometry | None = None, *,
                 reward_exponent: float = 1.0, discretisation: Discretisation | None = None,
                 start: Pose2D | None = None, goal_x: float | None = None,
                 cache_size: int = 500_000, stop_distance: float | None = None,
                 footholds: FootholdMap | None = None,
                 continuation: Pose2D | None = None, fast_evaluation: bool = True,
                 compiled: bool | None = None) -> None:
        """Sample every leg's footholds along its track from the start pose.

        ``stop_distance`` (m along the heading, default None: walk to the goal line) makes the
        model end at that distance from the start pose: the goal is the body reaching it and
        no step shifts the body past it (one straight segment of a route).  ``footholds``
        shares a foothold map of the same terrain and geometry between models.
        ``continuation`` is where a route goes on after the stop (the next segment's start
        pose), for measures that look ahead along the route; the model itself ignores it.
        ``compiled`` (default: :func:`hexapod_planner.jit.enabled`) makes the fast path
        evaluate stances with the numba kernel of :mod:`.stance_kernel`.
        """
        self.terrain = terrain
        self.geometry = geometry or Geometry()
        if not (isinstance(reward_exponent, (int, float)) and reward_exponent > 0):
            raise ValueError(f'reward_exponent: expected a number > 0, got {reward_exponent!r}')
        self.reward_exponent = float(reward_exponent)
        self.discretisation = discretisation or Discretisation()
        self.start = start or terrain.start_pose()
        self.goal_x = float(goal_x if goal_x is not None else terrain.goal_line_x())
        #: Evaluate stances with :class:`~.stance_eval.StanceEvaluator` (False: the reference
        #: path, :meth:`reference_evaluate_all`; both give equal transitions).
        self.fast_evaluation = bool(fast_evaluation)
        #: The fast path evaluates stances with the compiled kernel (equal transitions).
        self.compiled = self.fast_evaluation and (jit.enabled() if compiled is None
                                                  else bool(compiled) and jit.enabled())
        pose = (self.start.x, self.start.y, self.start.yaw)
        if not all(math.isfinite(v) for v in (*pose, self.goal_x)):
            raise TerrainError(f'terrain {terrain.name!r}: start {self.start} and goal x '
                               f'{self.goal_x!r} must be finite')
        self.step_size = terrain.resolution
        if stop_distance is not None and not (isinstance(stop_distance, (int, float))
                                              and math.isfinite(stop_distance)
                                              and stop_distance >= 0):
            raise ValueError(f'stop_distance: expected a number >= 0 or None, '
                             f'got {stop_distance!r}')
        self.stop_distance = None if stop_distance is None else float(stop_distance)
        if footholds is not None and (footholds.terrain is not terrain
                                      or footholds.geometry != self.geometry):
            raise ValueError('footholds: built for another terrain or geometry')
        self.footholds = footholds or FootholdMap(terrain, self.geometry)
        self.continuation = continuation
        g, ds = self.geometry, self.step_size
        self.actions: tuple[int, ...] = self.action_set(stable_actions(self.geometry))
        self._swing = {a: swing_legs(self.move_rules(a)[0]) for a in self.actions}
        self._stance = {a: tuple(leg for leg in range(NUM_LEGS) if leg not in self._swing[a])
                        for a in self.actions}
        self.workspace_cells = [(round(back / ds), round(front / ds))
                                for back, front in (g.workspace(leg) for leg in range(NUM_LEGS))]
        self.dks_cells = max(1, round(g.workspace_length / ds))
        # Tracks start far enough behind the start pose for the rear feet and run past the
        # far end of the grid, whatever the heading.
        behind = max(-back for back, _ in self.workspace_cells) + self.dks_cells + 2
        self.origin_index = behind
        self.track_length = behind + self._cells_ahead() + self.dks_cells + 2
        self.tracks = build_tracks(self.footholds, self.start, ds, self.origin_index,
                                   self.track_length)
        self._valid = [t.valid for t in self.tracks]
        self._prev = [t.prev_valid for t in self.tracks]
        self._elev = [t.elevation for t in self.tracks]
        self._lateral = [t.lateral for t in self.tracks]
        self._cos, self._sin = math.cos(self.start.yaw), math.sin(self.start.yaw)
        #: Body sample index the body never passes (None: no stop), see ``stop_distance``.
        self.stop_index = (None if self.stop_distance is None
                           else self.origin_index + int(round(self.stop_distance / ds)))
        self._cache: dict[tuple[WalkState, int], Transition] = {}
        self._cache_size = cache_size
        # Support polygons (edge constraints, margin) by body index and stance feet: the
        # admissibility test and the step share one, and so do stances that differ only in a
        # swing foot.
        self._supports: dict[tuple, tuple[tuple[tuple[float, float, float], ...], float]] = {}
        self._foot_y = [g.side(leg) * g.foot_y for leg in range(NUM_LEGS)]
        self.cache_hits = 0
        self.cache_misses = 0
        if self.compiled:
            # Imported here: numba loads with the first model that uses it.
            from .stance_kernel import CompiledStanceEvaluator

            self._evaluator: StanceEvaluator | CompiledStanceEvaluator = CompiledStanceEvaluator(
                self, Transition, max_entries=cache_size)
        else:
            self._evaluator = StanceEvaluator(self, Transition, max_entries=cache_size)
        # Per-leg memos of the key's shares (see _fast_key), where the key is this class's.
        plain = all(getattr(type(self), name) is getattr(WalkingModel, name)
                    for name in ('key', 'levels', 'leg_state', '_landing'))
        self._key_parts = ([({}, {}) for _ in range(NUM_LEGS)]
                           if self.fast_evaluation and plain
                           and type(self.discretisation) is Discretisation else None)

    # -- layout ---------------------------------------------------------------------------------
    def _cells_ahead(self) -> int:
        """Return how many samples ahead of the start the farthest grid corner lies."""
        t = self.terrain
        width, height = t.size_m
        best = 0.0
        for gx, gy in ((0, 0), (width, 0), (0, height), (width, height)):
            cos, sin = math.cos(t.origin.yaw), math.sin(t.origin.yaw)
            x = t.origin.x + cos * gx - sin * gy
            y = t.origin.y + sin * gx + cos * gy
            best = max(best, (x - self.start.x) * math.cos(self.start.yaw)
                       + (y - self.start.y) * math.sin(self.start.yaw))
        return int(math.ceil(best / self.step_size))

    def distance(self, index: int) -> float:
        """Return the distance along the walking direction of a sample index, metres."""
        return (index - self.origin_index) * self.step_size

    def foot_point(self, leg: int, index: int) -> tuple[float, float, float]:
        """Return the map point (x, y, z) of leg ``leg``'s foot at track sample ``index``."""
        s = self.distance(index)
        u = self.geometry.side(leg) * self.geometry.foot_y + self._lateral[leg][index]
        x = self.start.x + self._cos * s - self._sin * u
        y = self.start.y + self._sin * s + self._cos * u
        return x, y, self._elev[leg][index]

    def feet_points(self, state: WalkState) -> tuple[tuple[float, float, float], ...]:
        """Return every foot of a stance as map points, leg order."""
        return tuple(self.foot_point(leg, k) for leg, k in enumerate(state.feet))

    def body_pose(self, state: WalkState) -> Pose2D:
        """Return the body's pose in the map frame."""
        s = self.distance(state.body)
        return Pose2D(self.start.x + self._cos * s, self.start.y + self._sin * s, self.start.yaw)

    def body_distance(self, state: WalkState) -> float:
        """Return how far the body has walked from the start pose, metres."""
        return self.distance(state.body)

    def _local(self, leg: int, index: int, body: int) -> tuple[float, float]:
        """Return a foot in track coordinates relative to the body: (along, lateral)."""
        return (index - body) * self.step_size, self._foot_y[leg] + self._lateral[leg][index]

    def _support(self, body: int, feet: tuple[int, ...],
                 legs: tuple[int, ...]) -> tuple[tuple[tuple[float, float, float], ...], float]:
        """Return the support polygon of ``legs`` as (edge constraints, margin); ((), -inf): none."""  # noqa: E501 (one-line summary; shortening would reword it)
        key = (body, legs, tuple(feet[leg] for leg in legs))
        found = self._supports.get(key)
        if found is None:
            hull = convex_hull([self._local(leg, feet[leg], body) for leg in legs])
            edges = tuple(edge_constraints(hull)) if len(hull) >= 3 else ()
            found = (edges, min(-c for _, _, c in edges) if edges else -math.inf)
            if len(self._supports) >= self._cache_size:
                self._supports.clear()
            self._supports[key] = found
        return found

    # -- states ---------------------------------------------------------------------------------
    def index_of(self, x: float, y: float) -> int:
        """Return the track sample index nearest a map point's distance along the walking direction."""  # noqa: E501 (one-line summary; shortening would reword it)
        s = (x - self.start.x) * self._cos + (y - self.start.y) * self._sin
        return int(round(s / self.step_size)) + self.origin_index

    def state_from_feet(self, body_xy: tuple[float, float],
                        feet: Iterable[tuple[float, ...]]) -> WalkState:
        """Snap a measured body position and six feet (map frame) to the nearest model stance.

        Raises ValueError when a foot is not within one sample of a foothold of its track,
        so that a stance the model cannot represent is never silently acted on.
        """
        feet = [tuple(point) for point in feet]
        if len(feet) != NUM_LEGS:
            raise ValueError(f'feet: expected {NUM_LEGS} points, got {len(feet)}')
        body = self.index_of(body_xy[0], body_xy[1])
        indices = []
        for leg, point in enumerate(feet):
            k = self.index_of(point[0], point[1])
            if not 0 <= k < self.track_length:
                raise ValueError(f'feet[{leg}]: ({point[0]:.3f}, {point[1]:.3f}) '
                                 'is off the terrain')
            if not self._valid[leg][k]:
                near = [j for j in (k - 1, k + 1)
                        if 0 <= j < self.track_length and self._valid[leg][j]]
                if not near:
                    raise ValueError(f'feet[{leg}]: ({point[0]:.3f}, {point[1]:.3f}) '
                                     'is not on a foothold of its track '
                                     f'({self.footholds.why_not(point[0], point[1])})')
                k = min(near, key=lambda j: abs(self.foot_point(leg, j)[0] - point[0])
                        + abs(self.foot_point(leg, j)[1] - point[1]))
            back, front = self.workspace_cells[leg]
            if not body + back <= k <= body + front:
                raise ValueError(f'feet[{leg}]: ({point[0]:.3f}, {point[1]:.3f}) lies outside the '
                                 'leg workspace of the body at '
                                 f'({body_xy[0]:.3f}, {body_xy[1]:.3f})')
            indices.append(k)
        return WalkState(body, tuple(indices))

    def initial_state(self) -> WalkState:
        """Return the start stance: each foot on the foothold nearest its workspace centre."""
        body = self.origin_index
        feet = []
        for leg, (back, front) in enumerate(self.workspace_cells):
            centre = (back + front) / 2
            # A map smaller than the robot ends the track inside the workspace.
            candidates = [body + k for k in range(back, front + 1)
                          if 0 <= body + k < self.track_length and self._valid[leg][body + k]]
            if not candidates:
                raise TerrainError(f'terrain {self.terrain.name!r}: '
                                   'no foothold for the feet of leg '
                                   f'{leg} at the start pose {self.start}')
            feet.append(min(candidates, key=lambda k: (abs(k - body - centre), -k)))
        state = WalkState(body, tuple(feet))
        if self.margin(state) < self.geometry.stability_margin:
            raise TerrainError(f'terrain {self.terrain.name!r}: '
                               'the start stance is not statically stable')
        return state

    def margin(self, state: WalkState, legs: Iterable[int] | None = None) -> float:
        """Return the stability margin of the body over the given (default: all) feet."""
        legs = tuple(range(NUM_LEGS) if legs is None else legs)
        return self._support(state.body, state.feet, legs)[1]

    def leg_state(self, state: WalkState) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """Return ``(p, r)``: largest next step (m) and workspace position of each leg."""
        p, r = [], []
        for leg in range(NUM_LEGS):
            back, front = self.workspace_cells[leg]
            foot = state.feet[leg]
            r.append(min(1.0, max(0.0, (state.body + front - foot) / (front - back))))
            target = self._landing(leg, foot, foot + 1, foot + self.dks_cells)
            p.append(0.0 if target < 0 else (target - foot) * self.step_size)
        return tuple(p), tuple(r)

    def levels(self, state: WalkState) -> tuple[int, ...]:
        """Return the 12 discrete levels of a stance (the observation of the gym environment)."""
        p, r = self.leg_state(state)
        return self.discretisation.levels(p, r, self.geometry.workspace_length)

    def key(self, state: WalkState) -> int:
        """Return the table key of a stance (T-map and Q-table)."""
        if self._key_parts is not None:
            return self._fast_key(state)
        return self.discretisation.key(self.levels(state))

    def _fast_key(self, state: WalkState) -> int:
        """Return :meth:`key` from per-leg memos of each level's share of the mixed radix.

        ``p`` of a leg depends only on its foot index, ``r`` only on the foot's offset from
        the body; each share is computed once by the reference's expressions
        (:meth:`leg_state`, :meth:`Discretisation.levels`) and weighted by its place in
        :meth:`Discretisation.key`, so the sum is the reference's key, integer for integer.
        """
        body = state.body
        key = 0
        for leg, foot in enumerate(state.feet):
            p_parts, r_parts = self._key_parts[leg]
            share = p_parts.get(foot)
            if share is None:
                share = p_parts[foot] = self._p_share(leg, foot)
            key += share
            share = r_parts.get(foot - body)
            if share is None:
                share = r_parts[foot - body] = self._r_share(leg, body, foot)
            key += share
        return key

    def _p_share(self, leg: int, foot: int) -> int:
        """Return leg ``leg``'s ``p`` level times its weight in the key (reference arithmetic)."""
        levels = self.discretisation.p_levels
        target = self._landing(leg, foot, foot + 1, foot + self.dks_cells)
        value = 0.0 if target < 0 else (target - foot) * self.step_size
        level = min(int(value / self.geometry.workspace_length * levels + 1e-9), levels - 1)
        return level * levels ** (NUM_LEGS - 1 - leg) * self.discretisation.r_levels ** NUM_LEGS

    def _r_share(self, leg: int, body: int, foot: int) -> int:
        """Return leg ``leg``'s ``r`` level times its weight in the key (reference arithmetic)."""
        levels = self.discretisation.r_levels
        back, front = self.workspace_cells[leg]
        r = min(1.0, max(0.0, (body + front - foot) / (front - back)))
        level = min(int(r * levels + 1e-9), levels - 1)
        return level * levels ** (NUM_LEGS - 1 - leg)

    def is_goal(self, state: WalkState) -> bool:
        """Return whether the body has reached the goal line (or the stop distance)."""
        if self.stop_index is not None:
            return state.body >= self.stop_index
        pose = self.body_pose(state)
        if abs(self._cos) < 1e-9:
            return False
        return (pose.x - self.goal_x) * math.copysign(1.0, self._cos) >= -1e-9

    # -- the transition -------------------------------------------------------------------------
    def _landing(self, leg: int, foot: int, low: int, high: int) -> int:
        """Return the forward-most foothold in ``[low, high]`` within step height of ``foot``, or -1."""  # noqa: E501 (one-line summary; shortening would reword it)
        prev = self._prev[leg]
        elev = self._elev[leg]
        limit = self.geometry.max_step_height + 1e-9
        here = elev[foot]
        k = prev[min(high, self.track_length - 1)] if high >= 0 else -1
        while k >= low and k >= 0:
            if abs(elev[k] - here) <= limit:
                return k
            k = prev[k - 1] if k > 0 else -1
        return -1

    def admissible(self, state: WalkState, action: int) -> bool:
        """Return whether ``action`` keeps this stance statically stable (before any shift)."""
        if action not in self._stance:
            return False
        return self.margin(state, self._stance[action]) >= self.geometry.stability_margin - 1e-12

    def admissible_actions(self, state: WalkState) -> tuple[int, ...]:
        """Return the stable-set actions that are admissible in this stance."""
        return tuple(a for a in self.actions if self.admissible(state, a))

    def step(self, state: WalkState, action: int) -> Transition:
        """Predict the step ``action`` makes from ``state``; InadmissibleAction if it is unstable."""  # noqa: E501 (one-line summary; shortening would reword it)
        cached = self._cache.get((state, action))
        if cached is not None:
            self.cache_hits += 1
            return cached
        self.cache_misses += 1
        result = self._compute_step(state, action)
        if len(self._cache) >= self._cache_size:
            self._cache.clear()
        self._cache[(state, action)] = result
        return result

    def action_set(self, masks: tuple[int, ...]) -> tuple[int, ...]:
        """Return the actions of the model from the statically stable lift masks (the source: those)."""  # noqa: E501 (one-line summary; shortening would reword it)
        return masks

    def move_rules(self, action: int) -> tuple[int, int, bool]:
        """Return how ``action`` moves: (lift mask, landing rule, shorter shift).

        The source's moves: the action is the lift mask, every swing foot lands on the
        forward-most foothold (rule 0 of :data:`LANDING_RULES`) and the body shifts as far as
        it can.  A richer formulation decodes more moves from larger action numbers.
        """
        return action, 0, False

    def move_name(self, action: int) -> str:
        """Return a readable name of an action, e.g. ``'R1+L2+R3'``."""
        mask, landing, shorter = self.move_rules(action)
        parts = [action_names(mask)]
        if landing:
            parts.append(LANDING_RULES[landing])
        if shorter:
            parts.append('half_shift')
        return '/'.join(parts)

    def _ruled_landing(self, rule: int, leg: int, foot: int, low: int, high: int,
                       centre: int) -> int:
        """Return the foothold of landing rule ``rule`` in ``[low, high]`` (see :data:`LANDING_RULES`), or -1."""  # noqa: E501 (one-line summary; shortening would reword it)
        valid, elev = self._valid[leg], self._elev[leg]
        limit = self.geometry.max_step_height + 1e-9
        here = elev[foot]
        high = min(high, self.track_length - 1)
        found = [k for k in range(max(low, 0), high + 1)
                 if valid[k] and abs(elev[k] - here) <= limit]
        if not found:
            return -1
        if rule == 1:
            # The end of the first run of footholds: the last one before a gap.
            end = found[0]
            while end + 1 <= high and valid[end + 1] and abs(elev[end + 1] - here) <= limit:
                end += 1
            return end
        return min(found, key=lambda k: (abs(k - centre), -k))

    def _compute_step(self, state: WalkState, action: int) -> Transition:
        if action not in self._stance:
            raise InadmissibleAction(f'action {action} is not in the stable action set')
        _, landing_rule, shorter = self.move_rules(action)
        g, ds = self.geometry, self.step_size
        body, feet = state.body, state.feet
        stance = self._stance[action]
        swing = self._swing[action]
        # Stance feet stay in their workspace: the body may advance until one reaches its back
        # limit.
        stroke = min(feet[j] - (body + self.workspace_cells[j][0]) for j in stance)
        # Stability: the margin along the shift is linear per edge; find where it hits the minimum.
        edges, start_margin = self._support(body, feet, stance)
        if not edges:
            raise InadmissibleAction(f'action {action}: the stance feet do not span a polygon')
        if start_margin < g.stability_margin - 1e-12:
            raise InadmissibleAction(f'action {action}: '
                                     f'stability margin {start_margin:.4f} m below '
                                     f'the minimum {g.stability_margin:.4f} m')
        stable_shift = math.inf
        for nx, _, c in edges:
            if nx < -1e-12:
                stable_shift = min(stable_shift, (-c - g.stability_margin) / -nx)
        limit = stroke
        if stable_shift < math.inf:
            limit = min(limit, int(math.floor(stable_shift / ds + 1e-9)))
        if self.stop_index is not None:
            limit = min(limit, self.stop_index - body)
        limit = max(limit, 0)
        if shorter:
            limit //= 2
        # The largest shift at which every swing leg still finds a foothold in its workspace.
        for shift in range(limit, -1, -1):
            landings = []
            for leg in swing:
                back, front = self.workspace_cells[leg]
                low = max(feet[leg], body + shift + back)
                if landing_rule:
                    centre = body + shift + (back + front) // 2
                    k = self._ruled_landing(landing_rule, leg, feet[leg], low,
                                            body + shift + front, centre)
                else:
                    k = self._landing(leg, feet[leg], low, body + shift + front)
                if k < 0:
                    break
                landings.append(k)
            else:
                break
        else:
            # Only a stance the model never produces gets here (a foot off its workspace or
            # off a foothold): each foot of a model stance can be put back where it is.
            raise InadmissibleAction(f'action {action}: a swing foot has no foothold in its '
                                     f'workspace even without a body shift ({state})')
        new_feet = list(feet)
        for leg, k in zip(swing, landings):
            new_feet[leg] = k
        advance = shift * ds
        margin = min(start_margin, min(nx * advance - c for nx, _, c in edges))
        progress = sum(k - feet[leg] for leg, k in zip(swing, landings)) * ds
        return Transition(action=action, state=state,
                          next_state=WalkState(body + shift, tuple(new_feet)),
                          advance=advance, reward=advance ** self.reward_exponent,
                          margin=margin, foot_progress=progress)

    def clear_cache(self) -> None:
        """Forget every cached step (so that a timed walk starts from a cold model)."""
        self._cache.clear()
        self._supports.clear()
        self._evaluator.clear()
        for parts in self._key_parts or ():
            for memo in parts:
                memo.clear()
        self.cache_hits = self.cache_misses = 0

    def evaluate_all(self, state: WalkState) -> list[Transition]:
        """Return the transition of every admissible action from ``state``, in action order."""
        if self.fast_evaluation:
            return self._evaluator.evaluate(state, InadmissibleAction)
        return self.reference_evaluate_all(state)

    def reference_evaluate_all(self, state: WalkState) -> list[Transition]:
        """Return :meth:`evaluate_all` by the reference path: :meth:`step` action by action."""
        return [self.step(state, a) for a in self.actions if self.admissible(state, a)]

    def is_deadlock(self, state: WalkState) -> bool:
        """Return whether no admissible action changes the stance (the walk cannot go on)."""
        return not any(t.moved for t in self.evaluate_all(state))
