"""The interface every gait decision method shares, and a memo of what they ask the model.

A policy looks at a stance of the walking model and answers with a :class:`Decision`: the
action (a leg-lift bit mask of :mod:`hexapod_msgs_py.legs`), the method that made it (one of
:data:`hexapod_msgs_py.domain.METHODS`) and the model's :class:`Transition` for it.  Learning
policies also :meth:`Policy.learn` from the step that was actually made.

Every policy chooses only among the *moves* of a stance: the admissible actions (statically
stable, see :meth:`WalkingModel.admissible`) whose step changes the stance.  An admissible
action that leaves the stance as it is would be a no-op the walk could repeat for ever, so it
is never chosen while a move exists; a stance without moves is a deadlock, and the decision
then carries no transition and ``info['reason'] == 'deadlock'``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from itertools import compress, repeat
from operator import itemgetter, ne
from typing import Any, Mapping, Protocol, runtime_checkable
import weakref

from hexapod_planner.model import Transition, WalkingModel, WalkState


@dataclass(frozen=True)
class Decision:
    """One gait decision: what to lift, who decided, and the model's prediction of the step."""

    #: Action index (bit ``i`` set when leg ``i`` lifts); None when no step can be made.
    action: int | None
    #: The method that made the decision, one of :data:`hexapod_msgs_py.domain.METHODS`.
    method: str
    #: The model's prediction of the step, or None when no step can be made (see ``info``).
    transition: Transition | None
    #: Extra facts: ``reason`` when there is no transition, ``hit`` for the T-map, ...
    info: Mapping[str, Any] = field(default_factory=dict)


@runtime_checkable
class Policy(Protocol):
    """The small interface of every decision method."""

    #: Name under which :func:`hexapod_learner.factory.make_policy` builds the policy.
    name: str

    def decide(self, model: WalkingModel, state: WalkState) -> Decision:
        """Return the decision for ``state`` (learners may also update tables while searching)."""

    def learn(self, model: WalkingModel, transition: Transition, next_state: WalkState) -> None:
        """Learn from the step ``transition`` predicted and the stance ``next_state`` reached."""

    def reset(self) -> None:
        """Forget the per-walk state (phase, plan, exploration of this walk); keep the tables."""


@runtime_checkable
class TablePolicy(Protocol):
    """A policy that learns tables (T-map, Q-tables): they can be read, replaced and saved."""

    @property
    def tables(self) -> dict[str, Any]:
        """Return the learned tables by name."""

    def set_tables(self, tables: dict) -> None:
        """Replace the learned tables (a loaded table file, another policy's tables)."""


@runtime_checkable
class ScheduledPolicy(Protocol):
    """A policy whose exploration schedule (visit counts) travels with its tables."""

    def schedule_state(self) -> dict[str, int]:
        """Return the exploration schedule's counters."""

    def set_schedule_state(self, values: dict) -> None:
        """Restore the exploration schedule's counters."""


@runtime_checkable
class PreparedPolicy(Protocol):
    """A policy (or part of one) that builds something once per terrain, when the terrain loads.

    The composed controller's complexity profile is one: built in :meth:`prepare` rather than
    inside the first decision, so that decision is not the slow one.
    """

    def prepare(self, model: WalkingModel) -> None:
        """Build what deciding on ``model`` needs, now."""


def prepare_for(policy: Any, model: WalkingModel) -> None:
    """Let ``policy`` (or a part of one) prepare for ``model`` if it is a PreparedPolicy."""
    if isinstance(policy, PreparedPolicy):
        policy.prepare(model)


def policy_tables(policy: Any) -> dict[str, Any]:
    """Return a policy's learned tables by name ({} for a policy that learns none)."""
    return dict(policy.tables) if isinstance(policy, TablePolicy) else {}


def restore_learning(policy: Any, tables: Mapping[str, Any] | None, schedule: Any) -> None:
    """Give ``policy`` tables and an exploration schedule where it has them; others ignore them."""
    if tables is not None and isinstance(policy, TablePolicy):
        policy.set_tables(dict(tables))
    if isinstance(schedule, dict) and isinstance(policy, ScheduledPolicy):
        policy.set_schedule_state(schedule)


def deadlock_decision(method: str, **info: Any) -> Decision:
    """Return the decision of a stance without moves."""
    return Decision(None, method, None, {'reason': 'deadlock', **info})


def heuristic_rank(transition: Transition) -> tuple[float, float, int]:
    """Return the exact heuristic's order: reward, then foot progress, then lower action index."""
    return transition.reward, transition.foot_progress, -transition.action


def best_by_heuristic(moves: tuple[Transition, ...]) -> Transition:
    """Return the move with the largest immediate reward (ties: see :func:`heuristic_rank`)."""
    return max(moves, key=heuristic_rank)


def actual_reward(model: WalkingModel, state: WalkState, next_state: WalkState) -> float:
    """Return ``c = l ** n`` for the body advance ``l`` actually made between two stances."""
    advance = max(0.0, model.distance(next_state.body) - model.distance(state.body))
    return advance ** model.reward_exponent


_ACTION = itemgetter(0)
_NEXT_STATE = itemgetter(2)
_REWARD = itemgetter(4)
#: The first two fields of :func:`heuristic_rank` (reward, foot progress) of a transition.
_REWARD_PROGRESS = itemgetter(4, 6)


class StanceInfo:
    """What the policies ask about one stance, computed once."""

    __slots__ = ('key', 'goal', 'transitions', 'moves', 'ranked', 'actions', 'rewards',
                 '_initials')

    def __init__(self, model: WalkingModel, state: WalkState, key: int) -> None:
        """Evaluate every admissible action of the stance."""
        #: The 12-D table key.
        self.key = key
        #: Whether the body is on the goal line.
        self.goal = model.is_goal(state)
        found = model.evaluate_all(state)
        if not getattr(model, 'fast_evaluation', True):
            # The reference path (what the fast one below is compared with).
            self.transitions = {t.action: t for t in found}
            self.moves = tuple(t for t in self.transitions.values() if t.moved)
            self.ranked = tuple(sorted(self.moves, key=heuristic_rank, reverse=True))
            self.actions = tuple(t.action for t in self.ranked)
            self.rewards = tuple(t.reward for t in self.ranked)
            self._initials = (None, [])
            return
        #: Action -> transition of every admissible action.
        self.transitions = dict(zip(map(_ACTION, found), found))
        #: The admissible transitions that change the stance, in action order.
        self.moves = tuple(compress(found, map(ne, map(_NEXT_STATE, found), repeat(state))))
        #: The moves best first by the exact heuristic's order (see :func:`heuristic_rank`).
        in_order = list(map(_ACTION, self.moves))
        if in_order == sorted(in_order):
            # A stable sort keeps equal elements in their order even with reverse=True: with
            # the moves in ascending action order, ties of (reward, foot progress) stay so,
            # which is what heuristic_rank's -action asks.
            self.ranked = tuple(sorted(self.moves, key=_REWARD_PROGRESS, reverse=True))
        else:
            self.ranked = tuple(sorted(self.moves, key=heuristic_rank, reverse=True))
        #: The actions of ``ranked``.
        self.actions = tuple(map(_ACTION, self.ranked))
        #: The rewards of ``ranked``.
        self.rewards = tuple(map(_REWARD, self.ranked))
        self._initials: tuple[float | None, list[float]] = (None, [])

    def initial_values(self, bonus: float) -> list[float]:
        """Return ``reward + bonus`` of each move of ``ranked`` (memo of the last ``bonus``)."""
        known, values = self._initials
        if known != bonus:
            values = [reward + bonus for reward in self.rewards]
            self._initials = (bonus, values)
        return values


class ModelCache:
    """Memo of the table key, the admissible transitions and the moves of each stance.

    The walking model caches single steps; this adds what the policies ask per stance, so that
    a T-map hit or a Q-table look-up on a known stance costs a few dictionary look-ups.
    Bounded: when ``max_states`` stances are held, the memo starts again empty.
    """

    def __init__(self, model: WalkingModel, *, max_states: int = 200_000) -> None:
        """Bind the memo to one model (weakly: the cache lives as long as its model)."""
        # A strong reference would keep the key of the WeakKeyDictionary below alive for
        # ever (its value would hold it), so no model and none of its tables were ever freed.
        self._model = weakref.ref(model)
        self.max_states = max_states
        self._keys: dict[WalkState, int] = {}
        self._infos: dict[WalkState, StanceInfo] = {}

    @property
    def model(self) -> WalkingModel:
        """The model this memo belongs to."""
        model = self._model()
        if model is None:
            raise ReferenceError('the walking model of this cache was freed')
        return model

    def clear(self) -> None:
        """Forget every stance."""
        self._keys.clear()
        self._infos.clear()

    def key(self, state: WalkState) -> int:
        """Return the 12-D table key of a stance (see :meth:`WalkingModel.key`)."""
        key = self._keys.get(state)
        if key is None:
            if len(self._keys) >= self.max_states:
                self._keys.clear()
            key = self._keys[state] = self.model.key(state)
        return key

    def known(self, state: WalkState) -> bool:
        """Return whether a stance has been fully evaluated already."""
        return state in self._infos

    def info(self, state: WalkState) -> StanceInfo:
        """Return everything known about a stance (evaluating it on first use)."""
        found = self._infos.get(state)
        if found is None:
            if len(self._infos) >= self.max_states:
                self._infos.clear()
            found = self._infos[state] = StanceInfo(self.model, state, self.key(state))
        return found

    def transitions(self, state: WalkState) -> dict[int, Transition]:
        """Return action -> transition for every admissible action of a stance."""
        return self.info(state).transitions

    def moves(self, state: WalkState) -> tuple[Transition, ...]:
        """Return the admissible transitions that change the stance, in action order."""
        return self.info(state).moves

    def ranked(self, state: WalkState) -> tuple[Transition, ...]:
        """Return the moves best first by the exact heuristic's order."""
        return self.info(state).ranked

    def is_goal(self, state: WalkState) -> bool:
        """Return whether the body of a stance is on the goal line."""
        return self.info(state).goal

    def move(self, state: WalkState, action: int) -> Transition | None:
        """Return the transition of ``action`` if it is admissible and moves, else None.

        Checks only this one action when the stance has not been fully evaluated yet, which
        keeps a T-map hit on a new stance cheap.
        """
        known = self._infos.get(state)
        if known is not None:
            found = known.transitions.get(action)
        elif action in self.model.actions and self.model.admissible(state, action):
            found = self.model.step(state, action)
        else:
            found = None
        return found if found is not None and found.moved else None

    def is_terminal(self, state: WalkState) -> bool:
        """Return whether a walk ends in this stance: goal line reached or deadlock."""
        info = self.info(state)
        return info.goal or not info.moves


_CACHES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def clear_caches(model: WalkingModel) -> None:
    """Forget what the model and the shared memo know, so the next walk is timed from cold."""
    cache = _CACHES.get(model)
    if cache is not None:
        cache.clear()
    model.clear_cache()


#: The model asked for last (a weak reference) and its memo: a learner asks for one model
#: thousands of times in a row.  Both are let go when the model is freed.
_LAST: list = [lambda: None, None]


def _forget_last(ref: weakref.ref) -> None:
    """Let go of the last memo when its model is freed."""
    if _LAST[0] is ref:
        _LAST[0], _LAST[1] = (lambda: None), None


def cache_for(model: WalkingModel) -> ModelCache:
    """Return the memo shared by every policy for ``model`` (made on first use)."""
    if _LAST[0]() is model:
        return _LAST[1]
    cache = _CACHES.get(model)
    if cache is None:
        cache = _CACHES[model] = ModelCache(model)
    _LAST[0], _LAST[1] = weakref.ref(model, _forget_last), cache
    return cache
