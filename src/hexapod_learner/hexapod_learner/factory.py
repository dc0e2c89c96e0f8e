"""Build any decision method by name: :func:`make_policy`.

Names (and aliases): ``heuristic``; ``tmap``; ``q`` or ``qlearning`` (Alg. 2); ``q3`` or
``stochastic`` (Alg. 3); ``composed``; ``tripod``; ``random``; ``oracle``; ``horizon_oracle``
(or ``rh``: the receding-horizon oracle, plan K steps, take the first, plan again).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any, Mapping

from .config import LearnerConfig
from .policies.baselines import RandomPolicy, TripodPolicy
from .policies.composed import ComposedPolicy
from .policies.heuristic import HeuristicPolicy
from .policies.oracle import OraclePolicy
from .policies.qlearning import QLearningPolicy
from .policies.stochastic import StochasticQPolicy
from .policies.tmap import TMapPolicy
from .policy import Policy, restore_learning, ScheduledPolicy, TablePolicy
from .tables import TableFile

#: Canonical policy names.
POLICY_NAMES = ('heuristic', 'tmap', 'qlearning', 'stochastic', 'composed', 'tripod', 'random',
                'oracle', 'horizon_oracle')
#: Accepted aliases of the canonical names.
ALIASES = {'q': 'qlearning', 'q2': 'qlearning', 'alg2': 'qlearning', 'q3': 'stochastic',
           'alg3': 'stochastic', 'alg1': 'tmap', 't-map': 'tmap', 'rh': 'horizon_oracle',
           'rh_oracle': 'horizon_oracle', 'receding': 'horizon_oracle'}
#: Policies that hold tables (and so can be trained, saved and loaded).
LEARNERS = ('tmap', 'qlearning', 'stochastic', 'composed')


def canonical_name(name: str) -> str:
    """Return the canonical policy name of a name or alias; ValueError if unknown."""
    key = str(name).strip().lower()
    key = ALIASES.get(key, key)
    if key not in POLICY_NAMES:
        raise ValueError(f'unknown policy {name!r}; known: {", ".join(POLICY_NAMES)} '
                         f'(aliases: {", ".join(sorted(ALIASES))})')
    return key


def make_policy(name: str, config: LearnerConfig | Mapping[str, Any] | None = None, *,
                seed: int | None = None, tables: TableFile | None = None,
                learning: bool | None = None) -> Policy:
    """Build the policy ``name`` from a configuration (defaults when None).

    ``seed`` overrides the seeds of the random parts; ``tables`` (a loaded table file) fills
    the tables of a learner; ``learning`` overrides the learners' learning switch.
    """
    key = canonical_name(name)
    if config is None:
        config = LearnerConfig()
    elif not isinstance(config, LearnerConfig):
        config = LearnerConfig.from_mapping(config)
    q_config = config.qlearning
    s_config = config.stochastic
    r_config = config.random
    if seed is not None:
        q_config = replace(q_config, seed=seed)
        s_config = replace(s_config, seed=seed)
        r_config = replace(r_config, seed=seed)
    if learning is not None:
        q_config = replace(q_config, learning=learning)
        s_config = replace(s_config, learning=learning)
    t_config = replace(config.tmap, learning=config.tmap.learning if learning is None
                       else learning)
    policy: Any
    if key == 'heuristic':
        policy = HeuristicPolicy(config.heuristic)
    elif key == 'tmap':
        policy = TMapPolicy(t_config)
    elif key == 'qlearning':
        policy = QLearningPolicy(q_config)
    elif key == 'stochastic':
        policy = StochasticQPolicy(s_config)
    elif key == 'composed':
        composed = config.composed
        learner = (StochasticQPolicy(replace(
                       s_config, depth=composed.exploration_depth, alpha0=composed.learner_alpha0,
                       explorations=composed.explorations, backups=composed.learner_backups,
                       epsilon0=composed.exploration_epsilon0,
                       switch_margin=composed.switch_margin,
                       q_init_mode=composed.learner_q_init_mode,
                       successor_evaluation=not (composed.fast_explorations
                                                 and composed.exploration_depth == 1)))
                   if composed.complex_method == 'stochastic'
                   else QLearningPolicy(replace(q_config, alpha0=composed.learner_alpha0,
                                                q_init_mode=composed.learner_q_init_mode)))
        policy = ComposedPolicy(config.composed, tmap=TMapPolicy(t_config), learner=learner)
    elif key == 'tripod':
        policy = TripodPolicy(config.tripod)
    elif key == 'random':
        policy = RandomPolicy(r_config)
    elif key == 'horizon_oracle':
        policy = OraclePolicy(replace(config.oracle, replan=True))
    else:
        policy = OraclePolicy(config.oracle)
    if tables is not None:
        restore_learning(policy, tables.tables, tables.meta.get('schedule'))
    return policy


def save_policy_tables(path: Any, policy: Policy, model: Any, *,
                       meta: Mapping[str, Any] | None = None) -> Any:
    """Save a learner's tables atomically, with the model's discretisation and action set."""
    from .tables import save_tables

    if not isinstance(policy, TablePolicy):
        raise ValueError(f'{policy.name}: this policy has no tables to save')
    from .formulation import formulation_of

    info = {'policy': policy.name, 'formulation': formulation_of(model), **dict(meta or {})}
    if isinstance(policy, ScheduledPolicy):
        info['schedule'] = policy.schedule_state()
    return save_tables(path, policy.tables, discretisation=model.discretisation,
                       actions=model.actions, meta=info)


def load_policy_tables(path: Any, policy: Policy, model: Any) -> TableFile:
    """Load a table file into a learner; the learner is unchanged if the file is refused."""
    from .tables import load_tables

    from .formulation import formulation_of
    from .tables import TableMismatchError

    loaded = load_tables(path, discretisation=model.discretisation, actions=model.actions)
    learnt = loaded.meta.get('formulation', 'source')
    if learnt != formulation_of(model):
        raise TableMismatchError(f'{path}: learnt with the {learnt!r} formulation, the model '
                                 f'uses {formulation_of(model)!r}')
    restore_learning(policy, loaded.tables, loaded.meta.get('schedule'))
    return loaded
