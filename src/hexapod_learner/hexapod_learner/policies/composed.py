"""The composed controller (the source's Fig. 5): T-map on basic ground, Q-learning on complex.

Before each decision the terrain complexity of the region ahead of the body
(:func:`hexapod_terrain.complexity.terrain_complexity`, 0 = flat and free, 1 = no foothold)
is compared with ``complexity_threshold``: below it the T-map decides (a stored action on a
hit, the exact heuristic on a miss), at or above it the Q-learner does (Alg. 3 by default,
or Alg. 2).  Every decision records the method that made it: ``'tmap'`` for a T-map hit,
``'heuristic'`` for a miss, ``'qlearning'`` for the learner; ``info['complexity']`` holds the
measured value.  Only the learner that decided learns from the step.

With ``safe_switch`` (the default) a decision that leaves the exact heuristic's move is kept
only where the model shows the heuristic's walk from its stance reaching the goal in no more
steps than from the current one (:mod:`.safe`); otherwise the heuristic's move is made
(method ``'heuristic'``, ``info['overruled']`` the method overruled).  On the model the walk
then never takes more steps than the heuristic-only walk from the same start.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
import math
from typing import Any, Callable
import weakref

from hexapod_planner.model import Transition, WalkingModel, WalkState
from .qlearning import Q_INIT_MODES, QLearningPolicy
from .safe import HeuristicStepsToGo, safe_move
from .stochastic import StochasticQPolicy
from .tmap import TMapPolicy
from ..policy import Decision, prepare_for, ScheduledPolicy

ComplexityFn = Callable[[WalkingModel, WalkState], float]


@dataclass
class ComposedConfig:
    """Parameters of the composed controller."""

    #: Complexity ahead of the body at or above which the Q-learner decides, in [0, 1].
    complexity_threshold: float = 0.05
    #: The learner of complex terrain: 'stochastic' (Alg. 3) or 'qlearning' (Alg. 2).
    complex_method: str = 'stochastic'
    #: Steps of each model exploration of an Alg. 3 learner here (overrides its ``depth``).
    #: A few steps see the gap a swing foot will meet (the one-step heuristic does not);
    #: with ``exploration_epsilon0`` 0 the explorations from consecutive stances run along
    #: the same stances, so most of what they evaluate is already cached.
    exploration_depth: int = 4
    #: Explorations per stance of that learner (overrides its ``explorations``): the moves
    #: of largest ``Q`` are explored, in that order.
    explorations: int = 4
    #: Exploration rate e0 of that learner (overrides its ``epsilon0``): 0 makes every
    #: exploration greedy after its first move, so its value is that of a walk the learner
    #: would make.
    exploration_epsilon0: float = 0.0
    #: The learner here leaves the heuristic's move only for a move whose ``Q`` is larger by
    #: at least this much (overrides its ``switch_margin``): a few steps of lookahead see a
    #: ditch coming, but not always what follows it.
    switch_margin: float = 0.05
    #: How the learner here values entries never updated (overrides its ``q_init_mode``):
    #: 'heuristic' (its move's one-step reward then a steady walk), so that explorations a few
    #: steps deep compare returns on one scale; 'constant' as the source.
    learner_q_init_mode: str = 'heuristic'
    #: Initial learning rate of the learner here (overrides its ``alpha0``); 1 on this
    #: deterministic model, so that an entry updated once is not worth half an old one.
    learner_alpha0: float = 1.0
    #: Backward update passes of that learner over a stance's explorations (overrides its
    #: ``backups``): 1; a second pass gained nothing here on the validation seeds, where
    #: Alg. 3's explorations of every move 11 steps deep needed it.
    learner_backups: int = 1
    #: Score one-step explorations from the table (the successor's stored row) instead of
    #: evaluating each successor stance in full (overrides the learner's setting).
    fast_explorations: bool = True
    #: Length of the region ahead of the body the complexity is measured over, metres.
    ahead: float = 0.8
    #: Half-width of that region, metres.
    half_width: float = 0.45
    #: Leave the exact heuristic's move (a T-map hit or the learner's choice) only where the
    #: model shows the heuristic's walk from the move's stance reaching the goal in no more
    #: steps than from here (:mod:`.safe`): the walk then never takes more steps than the
    #: heuristic's on the model.  Off: the source's composition.
    safe_switch: bool = True

    def __post_init__(self) -> None:
        """Reject a threshold or learner that cannot be used."""
        if not 0.0 <= self.complexity_threshold <= 1.0:
            raise ValueError('complexity_threshold: expected a number in [0, 1], got '
                             f'{self.complexity_threshold!r}')
        if not (isinstance(self.explorations, int) and self.explorations >= 0):
            raise ValueError(f'explorations: expected an integer >= 0, got {self.explorations!r}')
        if not (isinstance(self.learner_backups, int) and self.learner_backups >= 1):
            raise ValueError('learner_backups: expected an integer >= 1, got '
                             f'{self.learner_backups!r}')
        if not 0.0 <= self.exploration_epsilon0 <= 1.0:
            raise ValueError('exploration_epsilon0: expected a number in [0, 1], got '
                             f'{self.exploration_epsilon0!r}')
        if not (math.isfinite(self.switch_margin) and self.switch_margin >= 0):
            raise ValueError(f'switch_margin: expected a number >= 0, got {self.switch_margin!r}')
        if self.learner_q_init_mode not in Q_INIT_MODES:
            raise ValueError(f'learner_q_init_mode: expected one of {", ".join(Q_INIT_MODES)}, '
                             f'got {self.learner_q_init_mode!r}')
        if self.complex_method not in ('stochastic', 'qlearning'):
            raise ValueError("complex_method: expected 'stochastic' or 'qlearning', got "
                             f'{self.complex_method!r}')


def summed_area_profile(model: WalkingModel, *, ahead: float, half_width: float,
                        margin_cells: int, foot_radius: float,
                        max_foot_roughness: float) -> dict[int, float]:
    """Return the complexity ahead of every body index of a +x walk, from summed-area tables.

    The same value as :func:`hexapod_terrain.complexity.terrain_complexity` at each body
    pose (the cells whose centres lie in the rectangle ahead), for a grid axis-aligned with
    the walk: two summed-area tables (usable cells, roughness over usable cells) give each
    rectangle's sums in four look-ups, so the whole profile costs about one pass over the
    grid instead of one per body position.
    """
    import numpy as np
    from hexapod_terrain.complexity import _Maps, ROUGHNESS_WEIGHT

    terrain = model.terrain
    maps = _Maps(terrain, margin_cells=margin_cells, foot_radius=foot_radius,
                 max_foot_roughness=max_foot_roughness)
    usable = maps.usable.astype(np.float64)
    rough = np.where(maps.usable, maps.roughness, 0.0).astype(np.float64)

    def table(values: np.ndarray) -> np.ndarray:
        out = np.zeros((values.shape[0] + 1, values.shape[1] + 1))
        out[1:, 1:] = values.cumsum(0).cumsum(1)
        return out

    sat_usable, sat_rough = table(usable), table(rough)
    res, eps = terrain.resolution, 1e-9
    # Cell centres along x and y (the grid is axis-aligned: origin yaw 0).
    col_x = terrain.origin.x + (np.arange(terrain.cols) + 0.5) * res
    row_y = terrain.origin.y + (np.arange(terrain.rows) + 0.5) * res
    y = model.start.y
    row0 = int(np.searchsorted(row_y, y - half_width - eps, side='left'))
    row1 = int(np.searchsorted(row_y, y + half_width - eps, side='left'))
    profile: dict[int, float] = {}
    last = model.origin_index + int(math.ceil((model.goal_x - model.start.x) / model.step_size))
    for body in range(model.origin_index, last + 2):
        x = model.body_pose(WalkState(body, ())).x
        col0 = int(np.searchsorted(col_x, x - eps, side='left'))
        col1 = int(np.searchsorted(col_x, x + ahead - eps, side='left'))
        cells = (row1 - row0) * (col1 - col0)
        if cells <= 0:
            profile[body] = 1.0
            continue

        def total(sat: np.ndarray) -> float:
            return float(sat[row1, col1] - sat[row0, col1] - sat[row1, col0] + sat[row0, col0])

        good = total(sat_usable)
        blocked = 1.0 - good / cells
        roughness = total(sat_rough) / good if good > 0 else 0.0
        value = blocked + (1.0 - blocked) * ROUGHNESS_WEIGHT * roughness
        profile[body] = float(min(max(value, 0.0), 1.0))
    return profile


class TerrainComplexity:
    """The complexity ahead of a stance's body pose, computed once per model and body index.

    For a model walking along +x on a grid with yaw 0 the whole profile from the start to the
    goal line is computed at once from summed-area tables (:func:`summed_area_profile`), when
    the terrain loads (:meth:`prepare`); otherwise each body pose is measured on its own.
    """

    def __init__(self, *, ahead: float = 0.8, half_width: float = 0.45) -> None:
        """Set the measured region."""
        self.ahead = ahead
        self.half_width = half_width
        self._memo: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()

    def _region(self, model: WalkingModel) -> dict[str, Any]:
        g = model.geometry
        return {'margin_cells': int(g.safety_margin_cells), 'foot_radius': g.foot_radius,
                'max_foot_roughness': g.max_foot_roughness}

    def _profile(self, model: WalkingModel) -> dict[int, float]:
        """Return complexity by body index along a +x walk (empty for another heading)."""
        if abs(model.start.yaw) > 1e-12 or abs(model.terrain.origin.yaw) > 1e-12:
            return {}
        return summed_area_profile(model, ahead=self.ahead, half_width=self.half_width,
                                   **self._region(model))

    def prepare(self, model: WalkingModel) -> None:
        """Build the profile of a model's walk now (when the terrain loads), not in a decision."""
        if self._memo.get(model) is None:
            self._memo[model] = self._profile(model)

    def __call__(self, model: WalkingModel, state: WalkState) -> float:
        """Return the complexity ahead of ``state``'s body, 0 to 1.

        On a route segment (a model with a stop and a ``continuation``) the region ahead
        follows the route: within ``ahead`` of the segment's end it is the stretch left of
        the segment plus the next segment's start, and the harder of the two counts.
        """
        memo = self._memo.get(model)
        if memo is None:
            memo = self._memo[model] = self._profile(model)
        if getattr(model, 'continuation', None) is not None and model.stop_index is not None:
            left = (model.stop_index - state.body) * model.step_size
            if left < self.ahead:
                key = ('route', state.body)
                if key not in memo:
                    memo[key] = self._along_route(model, state, left)
                return memo[key]
        value = memo.get(state.body)
        if value is None:
            from hexapod_terrain.complexity import terrain_complexity

            value = memo[state.body] = terrain_complexity(
                model.terrain, model.body_pose(state), ahead=self.ahead,
                half_width=self.half_width, **self._region(model))
        return value

    def _along_route(self, model: WalkingModel, state: WalkState, left: float) -> float:
        """Return the complexity of the rest of a segment and of the start of the next."""
        from hexapod_terrain.complexity import terrain_complexity

        region = self._region(model)
        resolution = model.step_size
        here = terrain_complexity(model.terrain, model.body_pose(state),
                                  **{**region, 'ahead': max(left, resolution)})
        there = terrain_complexity(model.terrain, model.continuation,
                                   **{**region, 'ahead': max(self.ahead - left, resolution)})
        return max(here, there)


class ComposedPolicy:
    """Heuristic with T-map below the complexity threshold, Q-learning at or above it."""

    name = 'composed'

    def __init__(self, config: ComposedConfig | None = None, *,
                 tmap: TMapPolicy | None = None,
                 learner: QLearningPolicy | StochasticQPolicy | None = None,
                 complexity: ComplexityFn | None = None) -> None:
        """Compose a T-map and a learner; ``complexity`` overrides the terrain measure."""
        self.config = config or ComposedConfig()
        self.tmap = tmap or TMapPolicy()
        if learner is None:
            learner = (StochasticQPolicy() if self.config.complex_method == 'stochastic'
                       else QLearningPolicy())
        self.learner = learner
        self.complexity = complexity or TerrainComplexity(ahead=self.config.ahead,
                                                          half_width=self.config.half_width)
        self.methods: dict[str, int] = {}
        self._last_by_learner = False
        #: The heuristic's steps to the goal of each stance met, per model (the safe switch).
        self.steps_to_go = HeuristicStepsToGo()
        #: Proposals the safe switch overruled since the last reset.
        self.overruled = 0

    @property
    def learning(self) -> bool:
        """Whether the T-map stores misses and the learner explores and updates."""
        return self.learner.learning

    @learning.setter
    def learning(self, value: bool) -> None:
        self.tmap.learning = value
        self.learner.learning = value

    def configure(self, **changes: Any) -> None:
        """Change the threshold at run time; other keys go to the learner."""
        if 'complexity_threshold' in changes:
            self.config = replace(self.config,
                                  complexity_threshold=changes.pop('complexity_threshold'))
        if changes:
            self.learner.configure(**changes)

    def prepare(self, model: WalkingModel) -> None:
        """Build the terrain's complexity profile (and the safe switch's heuristic walk) now."""
        prepare_for(self.complexity, model)
        if self.config.safe_switch:
            try:
                self.steps_to_go(model, model.initial_state())
            except ValueError:
                pass  # no stance at the start: the walk will say so

    def decide(self, model: WalkingModel, state: WalkState) -> Decision:
        """Measure the complexity ahead and let the T-map or the learner decide."""
        value = self.complexity(model, state)
        use_learner = value >= self.config.complexity_threshold
        decision = (self.learner if use_learner else self.tmap).decide(model, state)
        self._last_by_learner = use_learner
        info = dict(decision.info, complexity=value)
        if self.config.safe_switch and decision.transition is not None:
            move, overruled = safe_move(self.steps_to_go, model, state, decision.transition)
            if overruled:
                self.overruled += 1
                info['overruled'] = decision.method
                decision = Decision(move.action, 'heuristic', move, info)
        self.methods[decision.method] = self.methods.get(decision.method, 0) + 1
        return Decision(decision.action, decision.method, decision.transition, info)

    def learn(self, model: WalkingModel, transition: Transition, next_state: WalkState) -> None:
        """Let the learner learn from a step it decided."""
        if self._last_by_learner:
            self.learner.learn(model, transition, next_state)

    def reset(self) -> None:
        """Reset the parts' per-walk state and the method counts."""
        self.tmap.reset()
        self.learner.reset()
        self.methods = {}
        self._last_by_learner = False
        self.overruled = 0

    def schedule_state(self) -> dict[str, int]:
        """Return the learner's exploration clock (saved with the tables)."""
        return self.learner.schedule_state() if isinstance(self.learner, ScheduledPolicy) else {}

    def set_schedule_state(self, values: dict) -> None:
        """Restore the learner's exploration clock."""
        if isinstance(self.learner, ScheduledPolicy):
            self.learner.set_schedule_state(values)

    @property
    def tables(self) -> dict[str, Any]:
        """The tables to save, by name ('tmap' and 'q')."""
        return {**self.tmap.tables, **self.learner.tables}

    def set_tables(self, tables: dict) -> None:
        """Replace the tables with loaded ones (missing names keep the current table)."""
        self.tmap.set_tables(tables)
        self.learner.set_tables(tables)
