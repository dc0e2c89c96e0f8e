"""Online tabular Q-learning with Boltzmann exploration (the source's Alg. 2).

With ``(p, r)`` the 12-D state key of a stance, ``t`` an action, ``c = l ** n`` the reward
(body advance ``l``) and ``(p', r')`` the key of the stance reached, each executed step
updates::

    Q(p, r, t) += a * (c + g * max_t' Q(p', r', t') - Q(p, r, t))
    a = a0 * n0 / (n0 + n(p, r, t))

where ``n(p, r, t)`` counts the earlier updates of the entry (so the first update uses
``a0``), ``g`` is the discount ``gamma`` and the max runs over the moves (admissible actions
that change the stance, see :mod:`hexapod_learner.policy`) of the stance reached.  At the
goal line or in a deadlock nothing follows, so the target is ``c`` alone.  The end of a
K-step pass is a time limit, not an end of the task: it is bootstrapped like any other step.

Actions are drawn with probability proportional to ``exp(Q(p, r, t) / L)`` over the moves of
the stance; the temperature ``L`` decays with every decision ``k`` made while learning,
``L_k = max(Lmin, L0 * b ** k)``.  With learning off, or ``L`` at 0, the choice is greedy;
ties of ``Q`` (e.g. on a key never seen) are broken by the exact heuristic's order, so an
untrained table walks like the heuristic.

Two options make a learner that cannot fall below where it starts (both off by default, which
reproduces the source):

* ``q_init_mode='heuristic'``: an entry never updated is worth its move's one-step reward
  followed by a steady walk at ``q_init_pace`` metres per step,
  ``Q0(p, r, t) = c(t) + g * pace ** n / (1 - g)``.  The greedy choice of an untrained
  table is then the heuristic's, and a move tried once competes with untried ones on the
  scale of returns instead of beating every untried move with any reward at all (with
  ``Q0 = 0`` and rewards >= 0 it does).  The pace should be about what the walk makes per
  step: a larger one makes untried moves look better than they are (the optimistic
  variant, as is ``q_init`` set high), and a zero-advance move into a stance with one big
  untried move would then beat a steady walk.
* ``temperature_schedule='state'``: the temperature decays per visit of the state key,
  ``L = max(Lmin, L0 * b ** n(p, r))`` with ``n(p, r)`` the updates made at the key, so a
  stance met late is still explored (with the source's per-decision clock, it is not).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from itertools import repeat
import math
import random
from typing import Any, Sequence

from hexapod_planner.model import Transition, WalkingModel, WalkState
from ..policy import actual_reward, cache_for, deadlock_decision, Decision, StanceInfo
from ..tables import QTable


@dataclass
class QLearningConfig:
    """Parameters of Alg. 2 (names of the source in brackets)."""

    #: Initial learning rate [a0], in (0, 1].
    alpha0: float = 0.5
    #: Learning-rate decay constant [n0]: ``a = a0 * n0 / (n0 + n)`` after ``n`` updates.
    n0: float = 20.0
    #: Discount factor [g] of the next stance's value, in [0, 1].
    gamma: float = 0.9
    #: Initial Boltzmann temperature [L0], in reward units (metres of advance for n = 1).
    temperature0: float = 0.3
    #: Lowest temperature [Lmin] the schedule decays to.
    temperature_min: float = 0.001
    #: Temperature decay factor per decision [b], in (0, 1]: ``L_k = max(Lmin, L0 * b ** k)``.
    temperature_decay: float = 0.9997
    #: Value of an entry never updated (0 = neutral: every reward is >= 0).
    q_init: float = 0.0
    #: How an entry never updated is valued: 'constant' (``q_init``) or 'heuristic'
    #: (its move's one-step reward, then a steady walk: ``c + g * pace ** n / (1 - g)``).
    q_init_mode: str = 'constant'
    #: The steady pace of ``q_init_mode='heuristic'``, metres per step.
    q_init_pace: float = 0.1
    #: What the goal line is worth with ``q_init_mode='heuristic'``: a steady walk at this
    #: pace for ever, ``goal_pace ** n / (1 - g)`` (metres per step; see ``goal_value``).
    goal_pace: float = 0.15
    #: Clock of the temperature: 'global' (per decision, the source) or 'state' (per visit
    #: of the state key: updates made at the key).
    temperature_schedule: str = 'global'
    #: Update the table and explore; off: greedy decisions, table read-only.
    learning: bool = True
    #: Seed of the exploration's random generator (None: from the operating system).
    seed: int | None = None

    def __post_init__(self) -> None:
        """Reject values outside the ranges of the update rule."""
        check_q_config(self)
        if self.temperature_schedule not in ('global', 'state'):
            raise ValueError("temperature_schedule: expected 'global' or 'state', got "
                             f'{self.temperature_schedule!r}')


def check_q_config(config: Any) -> None:
    """Validate the Q-learning fields shared by Alg. 2 and Alg. 3."""
    if not 0.0 < config.alpha0 <= 1.0:
        raise ValueError(f'alpha0: expected a number in (0, 1], got {config.alpha0!r}')
    if not config.n0 > 0:
        raise ValueError(f'n0: expected a number > 0, got {config.n0!r}')
    if not 0.0 <= config.gamma <= 1.0:
        raise ValueError(f'gamma: expected a number in [0, 1], got {config.gamma!r}')
    for name in ('temperature0', 'temperature_min'):
        value = getattr(config, name, 0.0)
        if not (math.isfinite(value) and value >= 0):
            raise ValueError(f'{name}: expected a number >= 0, got {value!r}')
    decay = getattr(config, 'temperature_decay', 1.0)
    if not 0.0 < decay <= 1.0:
        raise ValueError(f'temperature_decay: expected a number in (0, 1], got {decay!r}')
    for name in ('q_init_pace', 'goal_pace'):
        pace = getattr(config, name, 0.0)
        if not (isinstance(pace, (int, float)) and math.isfinite(pace) and pace >= 0):
            raise ValueError(f'{name}: expected a number >= 0, got {pace!r}')
    mode = getattr(config, 'q_init_mode', 'constant')
    if mode not in Q_INIT_MODES:
        raise ValueError(f'q_init_mode: expected one of {", ".join(Q_INIT_MODES)}, got {mode!r}')


#: How an entry never updated is valued (see the module docstring).
Q_INIT_MODES = ('constant', 'heuristic')


def steady_walk(config: Any, pace: float, reward_exponent: float = 1.0) -> float:
    """Return ``pace ** n / (1 - g)``, a walk at ``pace`` metres per step for ever."""
    # g = 1 would make the walk's value unbounded.
    return pace ** reward_exponent / max(1.0 - config.gamma, 0.01)


def initial_value(config: Any, transition: Transition, reward_exponent: float = 1.0) -> float:
    """Return the value of a never-updated entry for the move ``transition``."""
    if getattr(config, 'q_init_mode', 'constant') == 'heuristic':
        # The step's reward, then a steady walk.
        pace = getattr(config, 'q_init_pace', 0.1)
        return transition.reward + config.gamma * steady_walk(config, pace, reward_exponent)
    return config.q_init


def initial_bonus(config: Any) -> float | None:
    """Return what :func:`initial_value` adds to a move's reward, or None for 'constant'.

    ``initial_value(config, t) == t.reward + initial_bonus(config)`` to the bit (the same
    operations in the same order), computed once per decision instead of once per move.
    """
    if getattr(config, 'q_init_mode', 'constant') != 'heuristic':
        return None
    return config.gamma * steady_walk(config, getattr(config, 'q_init_pace', 0.1))


def goal_value(config: Any, model: WalkingModel) -> tuple[float, bool]:
    """Return ``(max Q', terminal)`` of a stance on the goal line.

    The source's rule: the walk ends there, nothing follows (0, terminal).  With
    ``q_init_mode='heuristic'`` every other stance is worth at least a steady walk, so an
    end worth 0 taught the learners to stop short of the goal line (the composed controller
    lost 1-2 steps on most basic terrains that way).  The goal is worth a steady walk at
    ``goal_pace`` for ever, ``goal_pace ** n / (1 - g)``: above the initial values' pace,
    so that reaching it beats walking on, and below the longest step (``dkSmax``), because
    the stances near the goal share table keys with stances far from it, and a goal worth
    much more than a walk made those keys worth more than any walk that does not reach the
    goal within the explorations.  0.15 m was chosen on training and validation seeds
    (0.12-0.18 walk alike; 0.1 and 0.2 each lose steps on some basic family).
    """
    if getattr(config, 'q_init_mode', 'constant') != 'heuristic':
        return 0.0, True
    return steady_walk(config, getattr(config, 'goal_pace', 0.15), model.reward_exponent), False


def learning_rate(alpha0: float, n0: float, updates: int) -> float:
    """Return ``a = a0 * n0 / (n0 + n)`` for an entry updated ``n`` times before."""
    return alpha0 * n0 / (n0 + updates)


def temperature(decisions: int, *, temperature0: float, temperature_min: float,
                temperature_decay: float) -> float:
    """Return ``L_k = max(Lmin, L0 * b ** k)`` after ``k`` exploring decisions."""
    return max(temperature_min, temperature0 * temperature_decay ** decisions)


def q_target(reward: float, next_best: float, *, gamma: float, terminal: bool) -> float:
    """Return the target ``c + g * max Q(p', r', t')`` (``c`` alone at a terminal stance)."""
    return reward if terminal else reward + gamma * next_best


def boltzmann_probabilities(values: Sequence[float], temperature_value: float) -> list[float]:
    """Return ``exp(Q / L)`` normalised; a zero temperature puts all mass on the maxima."""
    top = max(values)
    if temperature_value <= 0:
        best = [1.0 if v == top else 0.0 for v in values]
        return [b / sum(best) for b in best]
    weights = [math.exp((v - top) / temperature_value) for v in values]
    total = sum(weights)
    return [w / total for w in weights]


def greedy_move(table: QTable, key: int, ranked: Sequence[Transition],
                config: Any = None) -> Transition:
    """Return the move of largest ``Q``; ``ranked`` is best first by the exact heuristic.

    ``max`` returns the first of equal values, so ties of ``Q`` go to the heuristic's order.
    ``config`` (with ``q_init_mode``) values the entries never updated.
    """
    row = table.values.get(key)
    heuristic = config is not None and getattr(config, 'q_init_mode', '') == 'heuristic'
    if row is None and not heuristic:
        return ranked[0]
    row = row or {}
    if heuristic:
        bonus = initial_bonus(config)
        return max(ranked, key=lambda t: row.get(t.action, t.reward + bonus))
    q_init = table.q_init
    return max(ranked, key=lambda t: row.get(t.action, q_init))


def greedy_position(table: QTable, info: StanceInfo, config: Any) -> int:
    """Return the position in ``info.ranked`` of :func:`greedy_move`'s move, from C loops.

    The values of the moves in ranked order (``map`` over the row), then the first position
    of their maximum: the move ``max(ranked, key=...)`` returns (values are never NaN).
    """
    row = table.values.get(info.key)
    if config is not None and getattr(config, 'q_init_mode', '') == 'heuristic':
        values = info.initial_values(initial_bonus(config))
        if row is not None:
            values = list(map(row.get, info.actions, values))
    elif row is None:
        return 0
    else:
        values = list(map(row.get, info.actions, repeat(table.q_init)))
    return values.index(max(values))


def move_value(table: QTable, key: int, transition: Transition, config: Any) -> float:
    """Return ``Q(p, r, t)`` of a move, valuing a never-updated entry by ``config``."""
    row = table.values.get(key)
    if row is not None and transition.action in row:
        return row[transition.action]
    return initial_value(config, transition)


class QUpdater:
    """The update rule on a table: the part Alg. 2 and Alg. 3 share."""

    def __init__(self, table: QTable, config: Any) -> None:
        """Bind the rule to a table and a config with alpha0, n0 and gamma."""
        self.table = table
        self.config = config
        self.updates = 0

    @property
    def config(self) -> Any:
        """The settings of the rule (replacing them recomputes what derives from them)."""
        return self._config

    @config.setter
    def config(self, value: Any) -> None:
        self._config = value
        # initial_bonus is asked by every update; it depends on the settings only.
        self._bonus = initial_bonus(value)
        self._from_table = not getattr(value, 'successor_evaluation', True)

    def next_value(self, model: WalkingModel, next_state: WalkState) -> tuple[float, bool]:
        """Return ``max_t' Q(p', r', t')`` over the moves of a stance, and if it is terminal."""
        cache = cache_for(model)
        if self._from_table and not cache.known(next_state):
            # Score from the table alone: the successor's key and its stored row, or the
            # steady walk of an untried stance; no evaluation of the successor's moves.
            if model.is_goal(next_state):
                return goal_value(self.config, model)
            row = self.table.values.get(cache.key(next_state))
            if row:
                return max(row.values()), False
            if getattr(self.config, 'q_init_mode', 'constant') == 'heuristic':
                return steady_walk(self.config, self.config.q_init_pace,
                                   model.reward_exponent), False
            return self.table.q_init, False
        info = cache.info(next_state)
        if info.goal:
            return goal_value(self.config, model)
        if not info.actions:
            return 0.0, True
        if not getattr(model, 'fast_evaluation', True):
            return self._reference_next_value(info)
        bonus = self._bonus
        if bonus is not None:
            # max over row.get(action, reward + bonus) of the moves, in ranked order, in C.
            initials = info.initial_values(bonus)
            row = self.table.values.get(info.key)
            return max(initials if row is None else map(row.get, info.actions, initials)), False
        return self.table.best_value(info.key, info.actions), False

    def _reference_next_value(self, info: StanceInfo) -> tuple[float, bool]:
        """Return :meth:`next_value` of a stance with moves by the reference path."""
        bonus = initial_bonus(self.config)
        if bonus is not None:
            row = self.table.values.get(info.key) or {}
            return max(row.get(t.action, t.reward + bonus) for t in info.ranked), False
        return self.table.best_value(info.key, info.actions), False

    def update(self, model: WalkingModel, state: WalkState, action: int, reward: float,
               next_state: WalkState) -> float:
        """Apply one Q-learning update for a step; return the new ``Q(p, r, t)``."""
        cache = cache_for(model)
        key = cache.key(state)
        next_best, terminal = self.next_value(model, next_state)
        config = self.config
        target = q_target(reward, next_best, gamma=config.gamma, terminal=terminal)
        alpha = learning_rate(config.alpha0, config.n0, self.table.count(key, action))
        self.updates += 1
        initial = None
        if not getattr(model, 'fast_evaluation', True):
            if getattr(config, 'q_init_mode', 'constant') == 'heuristic':
                predicted = cache.info(state).transitions.get(action)
                if predicted is not None:
                    initial = initial_value(config, predicted)
        elif self._bonus is not None:
            predicted = cache.info(state).transitions.get(action)
            if predicted is not None:
                # initial_value: the move's reward plus initial_bonus, to the bit.
                initial = predicted.reward + self._bonus
        return self.table.update(key, action, target, alpha, initial=initial)


class QTablePolicy:
    """What both Q-learning policies share: the table, its updater, the seed, the switches.

    Subclasses set ``name`` and the default config, and implement ``decide`` and ``learn``.
    """

    name = 'qtable'

    def __init__(self, config: Any, *, table: QTable | None = None) -> None:
        """Build the policy over a (possibly pre-filled) table."""
        self.config = config
        self.table = table if table is not None else QTable(q_init=self.config.q_init)
        self.updater = QUpdater(self.table, self.config)
        self.rng = random.Random(self.config.seed)

    @property
    def learning(self) -> bool:
        """Whether the policy explores and updates."""
        return self.config.learning

    @learning.setter
    def learning(self, value: bool) -> None:
        self.config.learning = bool(value)

    def configure(self, **changes: Any) -> None:
        """Change parameters at run time (validated; the table is kept)."""
        self.config = replace(self.config, **changes)
        self.updater.config = self.config
        if 'seed' in changes:
            self.rng.seed(self.config.seed)

    @property
    def tables(self) -> dict[str, QTable]:
        """The tables to save, by name."""
        return {'q': self.table}

    def set_tables(self, tables: dict) -> None:
        """Replace the tables with loaded ones (missing names keep the current table)."""
        if 'q' in tables:
            self.table = tables['q']
            self.updater.table = self.table


class QLearningPolicy(QTablePolicy):
    """Alg. 2: Boltzmann exploration, one update per executed step."""

    name = 'qlearning'

    def __init__(self, config: QLearningConfig | None = None, *,
                 table: QTable | None = None) -> None:
        """Build the policy over a (possibly pre-filled) table."""
        super().__init__(config or QLearningConfig(), table=table)
        #: Exploring decisions made so far: the clock of the temperature schedule.
        self.decisions = 0

    @property
    def temperature(self) -> float:
        """The current Boltzmann temperature ``L`` of the per-decision clock."""
        return self.temperature_at(None)

    def temperature_at(self, key: int | None) -> float:
        """Return ``L`` at a state key: per visit of the key, or per decision (the source)."""
        c = self.config
        clock = (self.table.visits(key) if key is not None and c.temperature_schedule == 'state'
                 else self.decisions)
        return temperature(clock, temperature0=c.temperature0, temperature_min=c.temperature_min,
                           temperature_decay=c.temperature_decay)

    def decide(self, model: WalkingModel, state: WalkState) -> Decision:
        """Draw a move by Boltzmann exploration (greedy when not learning)."""
        info = cache_for(model).info(state)
        ranked = info.ranked
        if not ranked:
            return deadlock_decision('qlearning')
        key = info.key
        explored = False
        level = self.temperature_at(key) if self.config.learning else 0.0
        if self.config.learning:
            self.decisions += 1
        config = self.config
        if level > 0 and len(ranked) > 1:
            values = [move_value(self.table, key, t, config) for t in ranked]
            chosen = self.rng.choices(ranked, boltzmann_probabilities(values, level))[0]
            explored = move_value(self.table, key, chosen, config) < max(values)
        else:
            chosen = greedy_move(self.table, key, ranked, config)
        return Decision(chosen.action, 'qlearning', chosen,
                        {'key': key, 'explored': explored,
                         'q': move_value(self.table, key, chosen, config)})

    def learn(self, model: WalkingModel, transition: Transition, next_state: WalkState) -> None:
        """Update ``Q`` for the executed step (reward from the advance actually made)."""
        if not self.config.learning:
            return
        reward = actual_reward(model, transition.state, next_state)
        self.updater.update(model, transition.state, transition.action, reward, next_state)

    def reset(self) -> None:
        """Keep everything: the schedule runs on over walks, the table is kept."""

    def schedule_state(self) -> dict[str, int]:
        """Return the exploration clock, saved with the table so training can resume."""
        return {'decisions': self.decisions}

    def set_schedule_state(self, values: dict) -> None:
        """Restore the exploration clock saved by :meth:`schedule_state`."""
        self.decisions = int(values.get('decisions', self.decisions))
