"""The oracle: the largest body distance the model can reach in K steps from a stance.

Breadth-first search over the exact stances of the walking model, one level per step, with
exact de-duplication (a stance reached by several action sequences is expanded once, as its
future does not depend on how it was reached).  The search keeps every distinct stance, so
with no cap hit the result is the exact optimum over all sequences of moves, and
``exact`` is True.  Stances on the goal line are not expanded (the walk ends there); a
stance without moves keeps the distance it reached.

Two optional reductions make the result a lower bound (``exact`` False):

* ``prune_dominated``: drop a stance when another of the same level has its body and every
  foot at least as far forward and the same admissible actions.  This is a heuristic, not a
  proven reduction: a foot further forward can give a smaller support polygon behind the
  body and so a shorter stable shift later, so a dominated stance may still be better.
* ``max_states``: when a level holds more stances, only the ``max_states`` furthest (body,
  then total foot position) are kept (a beam).

Distances are capped at the goal line: a walk cannot earn distance past it, and among walks
that reach it the one with the fewest steps is best (the K-step score of the source counted
the overshoot, which rewarded slower walks).  Among walks of equal capped distance that do
not reach the goal the one whose feet end furthest forward is kept, which is what makes the
first move of a plan a good one to take.

The *receding-horizon* oracle (``OracleConfig(replan=True)``, policy ``horizon_oracle``)
plans K steps, takes the first move and plans again from the stance reached: the limit the
whole-walk measure (steps to the goal) is scored against.

K = 11 is the source's step cycle; on the default geometry a level holds a few hundred to a
few thousand stances, so the exact search takes well under a second.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math

from hexapod_planner.model import Transition, WalkingModel, WalkState
from ..episode import distance_to_goal
from ..policy import cache_for, deadlock_decision, Decision


@dataclass
class OracleConfig:
    """Parameters of the oracle search."""

    #: Steps K looked ahead (the source's step cycle is 11).
    horizon: int = 11
    #: Largest number of stances kept per level; beyond it a beam keeps the furthest and the
    #: result is only a lower bound.
    max_states: int = 200_000
    #: Drop dominated stances (faster, but a heuristic: the result becomes a lower bound).
    prune_dominated: bool = False
    #: Plan again at every stance and take only the plan's first move (receding horizon).
    replan: bool = False

    def __post_init__(self) -> None:
        """Reject a horizon or cap that cannot search."""
        if not (isinstance(self.horizon, int) and self.horizon >= 1):
            raise ValueError(f'horizon: expected an integer >= 1, got {self.horizon!r}')
        if not (isinstance(self.max_states, int) and self.max_states >= 1):
            raise ValueError(f'max_states: expected an integer >= 1, got {self.max_states!r}')


@dataclass(frozen=True)
class OracleResult:
    """The best walk found by the search."""

    #: Largest body distance reached within the horizon, capped at the goal line, metres.
    distance: float
    #: The actions of the best walk, in order (may be shorter than the horizon).
    actions: tuple[int, ...]
    #: The stances of the best walk, the start first.
    states: tuple[WalkState, ...]
    #: True when no stance was dropped: ``distance`` is the optimum, else a lower bound.
    exact: bool
    #: Whether the best walk reaches the goal line.
    reached_goal: bool
    #: Distinct stances at each level, the start's level first.
    level_sizes: tuple[int, ...] = field(default=())
    #: Stances expanded (each evaluates every admissible action once).
    expanded: int = 0


def _dominated(level: dict[WalkState, tuple], model: WalkingModel) -> set[WalkState]:
    """Return the stances of a level dominated by another (see module docstring)."""
    cache = cache_for(model)
    order = sorted(level, key=lambda s: (-s.body, [-f for f in s.feet]))
    kept: list[tuple[WalkState, frozenset]] = []
    dropped: set[WalkState] = set()
    for state in order:
        actions = frozenset(cache.transitions(state))
        for other, other_actions in kept:
            if (other.body >= state.body and other_actions == actions
                    and all(a >= b for a, b in zip(other.feet, state.feet))):
                dropped.add(state)
                break
        else:
            kept.append((state, actions))
    return dropped


def capped_advance(model: WalkingModel, start: WalkState, end: WalkState) -> float:
    """Return the body distance from ``start`` to ``end``, capped at the goal line, metres."""
    walked = model.distance(end.body) - model.distance(start.body)
    return min(walked, distance_to_goal(model, start))


def goal_body_index(model: WalkingModel, state: WalkState) -> float:
    """Return the smallest body index on the goal line for a walk from ``state`` (inf: never)."""
    if abs(math.cos(model.start.yaw)) < 1e-9:
        return math.inf
    left = distance_to_goal(model, state)
    body = state.body + max(0, int(math.floor(left / model.step_size)) - 1)
    while not model.is_goal(WalkState(body, state.feet)):
        body += 1
    return body


def best_distance(model: WalkingModel, state: WalkState, *, horizon: int = 11,
                  max_states: int = 200_000, prune_dominated: bool = False) -> OracleResult:
    """Search the largest capped body distance reachable in ``horizon`` steps from ``state``."""
    cache = cache_for(model)
    start = state
    goal_body = goal_body_index(model, start)

    def score(candidate: WalkState, depth: int) -> tuple[int, int, int]:
        # Capped distance first; at the goal fewer steps, elsewhere feet further forward.
        if candidate.body >= goal_body:
            return (goal_body, -depth, 0)
        return (candidate.body, -horizon - 1, sum(candidate.feet))

    # Each level maps a stance to (parent stance, action) of the first path found to it.
    levels: list[dict[WalkState, tuple[WalkState | None, int | None]]] = [{start: (None, None)}]
    best_state, best_level = start, 0
    best_score = score(start, 0)
    exact = True
    expanded = 0
    for depth in range(1, horizon + 1):
        nxt: dict[WalkState, tuple[WalkState | None, int | None]] = {}
        for current in levels[-1]:
            if current.body >= goal_body:
                continue
            expanded += 1
            for transition in cache.moves(current):
                if transition.next_state not in nxt:
                    nxt[transition.next_state] = (current, transition.action)
        if not nxt:
            break
        if prune_dominated:
            dropped = _dominated(nxt, model)
            if dropped:
                exact = False
                nxt = {s: v for s, v in nxt.items() if s not in dropped}
        if len(nxt) > max_states:
            exact = False
            keep = sorted(nxt, key=lambda s: (-s.body, -sum(s.feet)))[:max_states]
            nxt = {s: nxt[s] for s in keep}
        levels.append(nxt)
        # Only the furthest stances of a level can beat the best so far.
        top = max(candidate.body for candidate in nxt)
        if min(top, goal_body) >= best_score[0]:
            for candidate in nxt:
                if candidate.body >= min(top, goal_body):
                    value = score(candidate, depth)
                    if value > best_score:
                        best_state, best_level, best_score = candidate, depth, value
    path = [best_state]
    actions: list[int] = []
    for depth in range(best_level, 0, -1):
        parent, action = levels[depth][path[-1]]
        path.append(parent)
        actions.append(action)
    path.reverse()
    actions.reverse()
    return OracleResult(
        distance=capped_advance(model, start, best_state),
        actions=tuple(actions), states=tuple(path), exact=exact,
        reached_goal=model.is_goal(best_state), level_sizes=tuple(len(lv) for lv in levels),
        expanded=expanded)


class OraclePolicy:
    """Follow the oracle's best K-step walk; search again when it ends or the stance differs.

    With ``replan`` set, search again at every stance (the receding-horizon oracle).
    """

    name = 'oracle'

    def __init__(self, config: OracleConfig | None = None) -> None:
        """Build the policy."""
        self.config = config or OracleConfig()
        if self.config.replan:
            self.name = 'horizon_oracle'
        self._plan: list[tuple[WalkState, int]] = []
        self.searches = 0
        self.last_result: OracleResult | None = None

    def plan(self, model: WalkingModel, state: WalkState) -> OracleResult:
        """Search from ``state`` and keep the best walk as the plan."""
        c = self.config
        result = best_distance(model, state, horizon=c.horizon, max_states=c.max_states,
                               prune_dominated=c.prune_dominated)
        self.searches += 1
        self.last_result = result
        self._plan = list(zip(result.states[:-1], result.actions))
        return result

    def decide(self, model: WalkingModel, state: WalkState) -> Decision:
        """Return the next action of the plan (searching first if it has none for ``state``)."""
        if self.config.replan or not self._plan or self._plan[0][0] != state:
            self.plan(model, state)
        if not self._plan:
            moves = cache_for(model).moves(state)
            if not moves:
                return deadlock_decision('oracle')
            # The search found no advance at all: make the move the heuristic would make.
            best = max(moves, key=lambda t: (t.reward, t.foot_progress, -t.action))
            return Decision(best.action, 'oracle', best, {'planned': False})
        _, action = self._plan.pop(0)
        transition = cache_for(model).move(state, action)
        exact = self.last_result.exact if self.last_result else True
        return Decision(action, 'oracle', transition, {'planned': True, 'exact': exact})

    def learn(self, model: WalkingModel, transition: Transition, next_state: WalkState) -> None:
        """Do nothing: the oracle does not learn; another stance triggers a new search."""

    def reset(self) -> None:
        """Drop the current plan."""
        self._plan = []
