"""Q-learning with the stochastic multi-exploration strategy (the source's Alg. 3).

At each stance the learner first runs ``explorations`` explorations on the terrain model.
Each starts with one of the moves not yet explored at this stance, picked epsilon-greedily
(with probability ``e`` uniformly at random, else the one of largest ``Q``); with
``explorations`` at least the number of moves every move is explored once (epsilon then
plays no part in the first step).  From the stance that move reaches, an exploration goes on
for ``depth - 1`` more epsilon-greedy steps on the model (default: to the end of a K = 11
step cycle), and then applies the Q-learning update of :mod:`.qlearning` to
each of its steps, from the last back to the first, so that what the end of the exploration
found reaches the first step at once.  Then the greedy move (largest ``Q`` after the
updates, ties by the exact heuristic's order) is executed.  The exploration rate follows
``e = e0 * n0 / (n0 + n(p, r))``, with ``n(p, r)`` the number of updates made so far at the
key of the stance where the choice is made.

With ``backups`` above 1 the updates of all the stance's explorations are made again,
each exploration from its last step back to its first: the explorations share stances, so
one explored early was valued against the initial values of stances that later
explorations valued, and the second pass lets it see them.  (With the heuristic initial
values, whose steady pace is slower than a tripod walk, the move explored last otherwise
looks best among equals.)

Exploring several steps deep matters: with one-step explorations and greedy execution, the
stances off the executed walk are never valued, so the learner keeps to the heuristic's
walk; the deeper explorations value them.

Because the explorations already updated ``Q`` for the step that is executed, :meth:`learn`
updates again only when the stance actually reached differs from the model's prediction
(on a real robot, a slip or a refused step).
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from hexapod_planner.model import Transition, WalkingModel, WalkState
from .qlearning import check_q_config, greedy_move, greedy_position, move_value, QTablePolicy
from ..policy import actual_reward, cache_for, deadlock_decision, Decision, StanceInfo
from ..tables import QTable


@dataclass
class StochasticConfig:
    """Parameters of Alg. 3 (names of the source in brackets)."""

    #: Initial learning rate [a0], in (0, 1].
    alpha0: float = 0.5
    #: Learning-rate decay constant [n0]: ``a = a0 * n0 / (n0 + n)`` after ``n`` updates.
    n0: float = 20.0
    #: Discount factor [g] of the next stance's value, in [0, 1].
    gamma: float = 0.9
    #: One-step model explorations per stance (updates of ``Q``); >= the number of moves
    #: (at most 17 for the default geometry) explores every move once.
    explorations: int = 17
    #: Steps of each exploration: its first move, then ``depth - 1`` epsilon-greedy moves on
    #: the model, updated from the last back to the first (1 = one-step explorations).
    depth: int = 11
    #: Backward passes of the update over a stance's explorations: 1 updates each as it
    #: ends (the source); each further pass updates all of them again, last step to first,
    #: so that the moves explored first also see what the later explorations found.
    backups: int = 1
    #: Initial exploration rate [e0] of the epsilon-greedy choice, in [0, 1].
    epsilon0: float = 0.5
    #: Decay constant of the exploration rate: ``e = e0 * n0 / (n0 + n(p, r))``.
    epsilon_n0: float = 20.0
    #: Value of an entry never updated (0 = neutral: every reward is >= 0).
    q_init: float = 0.0
    #: How an entry never updated is valued: 'constant' (``q_init``) or 'heuristic' (its
    #: move's one-step reward then a steady walk, see :mod:`.qlearning`).
    q_init_mode: str = 'constant'
    #: The steady pace of ``q_init_mode='heuristic'``, metres per step.
    q_init_pace: float = 0.1
    #: What the goal line is worth with ``q_init_mode='heuristic'``: a steady walk at this
    #: pace for ever, ``goal_pace ** n / (1 - g)`` (metres per step; see ``goal_value``).
    goal_pace: float = 0.15
    #: Evaluate the stance each exploration reaches in full to take ``max Q`` over its moves;
    #: off: take it from the stored row of its key (or the initial value), which makes
    #: one-step explorations cost a key each instead of a full evaluation.
    successor_evaluation: bool = True
    #: Leave the exact heuristic's move only for a move whose ``Q`` is larger by at least
    #: this much (0: the greedy move, the source's rule).
    switch_margin: float = 0.0
    #: Explore and update; off: greedy decisions, table read-only.
    learning: bool = True
    #: Seed of the exploration's random generator (None: from the operating system).
    seed: int | None = None

    def __post_init__(self) -> None:
        """Reject values outside the ranges of the update rule and schedules."""
        check_q_config(self)
        if not (isinstance(self.explorations, int) and self.explorations >= 0):
            raise ValueError(f'explorations: expected an integer >= 0, got {self.explorations!r}')
        if not (isinstance(self.depth, int) and self.depth >= 1):
            raise ValueError(f'depth: expected an integer >= 1, got {self.depth!r}')
        if not (isinstance(self.backups, int) and self.backups >= 1):
            raise ValueError(f'backups: expected an integer >= 1, got {self.backups!r}')
        if not (isinstance(self.switch_margin, (int, float)) and math.isfinite(self.switch_margin)
                and self.switch_margin >= 0):
            raise ValueError(f'switch_margin: expected a number >= 0, got {self.switch_margin!r}')
        if not 0.0 <= self.epsilon0 <= 1.0:
            raise ValueError(f'epsilon0: expected a number in [0, 1], got {self.epsilon0!r}')
        if not self.epsilon_n0 > 0:
            raise ValueError(f'epsilon_n0: expected a number > 0, got {self.epsilon_n0!r}')


def exploration_rate(epsilon0: float, epsilon_n0: float, visits: int) -> float:
    """Return ``e = e0 * n0 / (n0 + n)`` after ``n`` updates at a state key."""
    return epsilon0 * epsilon_n0 / (epsilon_n0 + visits)


class StochasticQPolicy(QTablePolicy):
    """Alg. 3: epsilon-greedy model explorations with updates, then the greedy move."""

    name = 'stochastic'

    def __init__(self, config: StochasticConfig | None = None, *,
                 table: QTable | None = None) -> None:
        """Build the policy over a (possibly pre-filled) table."""
        super().__init__(config or StochasticConfig(), table=table)
        self.explorations_made = 0

    def _epsilon_greedy(self, key: int, moves: list[Transition]) -> int:
        """Return the index in ``moves`` of an epsilon-greedy choice at a state key."""
        config = self.config
        rate = exploration_rate(config.epsilon0, config.epsilon_n0, self.table.visits(key))
        if len(moves) > 1 and self.rng.random() < rate:
            return self.rng.randrange(len(moves))
        best = greedy_move(self.table, key, moves, config)
        return next(i for i, t in enumerate(moves) if t is best)

    def _epsilon_greedy_move(self, info: StanceInfo) -> Transition:
        """Return :meth:`_epsilon_greedy`'s choice among all the moves of a stance.

        The same draws from the generator in the same order; the greedy move by
        :func:`greedy_position` (the values of the row in C) instead of ``greedy_move``.
        """
        config = self.config
        moves = info.ranked
        rate = exploration_rate(config.epsilon0, config.epsilon_n0, self.table.visits(info.key))
        if len(moves) > 1 and self.rng.random() < rate:
            return moves[self.rng.randrange(len(moves))]
        return moves[greedy_position(self.table, info, config)]

    def _rollout(self, model: WalkingModel, first: Transition) -> list[Transition]:
        """Explore ``first`` then ``depth - 1`` epsilon-greedy steps; update last to first."""
        info_of = cache_for(model).info
        path = [first]
        depth = self.config.depth
        fast = getattr(model, 'fast_evaluation', True)
        while len(path) < depth:
            info = info_of(path[-1].next_state)
            if info.goal or not info.ranked:
                break
            if fast:
                path.append(self._epsilon_greedy_move(info))
            else:
                moves = list(info.ranked)
                path.append(moves[self._epsilon_greedy(info.key, moves)])
        self._back_up(model, path)
        return path

    def _back_up(self, model: WalkingModel, path: list[Transition]) -> None:
        """Update each step of an exploration, backwards, so its end reaches its first step."""
        update = self.updater.update
        for move in reversed(path):
            update(model, move.state, move.action, move.reward, move.next_state)

    def explore(self, model: WalkingModel, state: WalkState) -> int:
        """Run the explorations of one stance on the model; return the updates made."""
        config = self.config
        info = cache_for(model).info(state)
        if config.explorations >= len(info.ranked):
            # Every move is explored once: the epsilon-greedy order would change nothing.
            firsts = list(info.ranked)
        else:
            left = list(info.ranked)
            firsts = [left.pop(self._epsilon_greedy(info.key, left))
                      for _ in range(config.explorations)]
        if config.depth == 1:
            paths = [[move] for move in firsts]
            for path in paths:
                self._back_up(model, path)
        else:
            paths = [self._rollout(model, move) for move in firsts]
        for _ in range(config.backups - 1):
            for path in paths:
                self._back_up(model, path)
        made = config.backups * sum(len(path) for path in paths)
        self.explorations_made += made
        return made

    def decide(self, model: WalkingModel, state: WalkState) -> Decision:
        """Explore on the model (when learning), then return the greedy move."""
        info = cache_for(model).info(state)
        if not info.ranked:
            return deadlock_decision('qlearning')
        made = self.explore(model, state) if self.config.learning else 0
        if getattr(model, 'fast_evaluation', True):
            chosen = info.ranked[greedy_position(self.table, info, self.config)]
        else:
            chosen = greedy_move(self.table, info.key, info.ranked, self.config)
        value = move_value(self.table, info.key, chosen, self.config)
        heuristic = info.ranked[0]
        if chosen is not heuristic and self.config.switch_margin > 0:
            heuristic_value = move_value(self.table, info.key, heuristic, self.config)
            if value - heuristic_value < self.config.switch_margin:
                chosen, value = heuristic, heuristic_value
        return Decision(chosen.action, 'qlearning', chosen,
                        {'key': info.key, 'explorations': made, 'q': value})

    def learn(self, model: WalkingModel, transition: Transition, next_state: WalkState) -> None:
        """Update ``Q`` again only when the step reached another stance than predicted."""
        if not self.config.learning or next_state == transition.next_state:
            return
        reward = actual_reward(model, transition.state, next_state)
        self.updater.update(model, transition.state, transition.action, reward, next_state)

    def reset(self) -> None:
        """Keep everything: the schedules depend on the table's counts only."""
