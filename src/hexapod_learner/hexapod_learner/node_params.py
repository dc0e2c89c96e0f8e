"""The learner node's parameters: its own, the walking model's, and LearnerConfig's, with ranges.

Every parameter has a declared range or choice list (``ros2 param describe`` shows it), so
a value the learner cannot work with (``stochastic.explorations=0``,
``stochastic.depth=100000``) is refused by ``ros2 param set`` with the reason, at start or
at run time.  No rclpy here: :class:`hexapod_msgs_py.node_tools.Param` is plain data.
"""

from __future__ import annotations

from typing import Any

from hexapod_msgs_py.node_tools import Param
from hexapod_planner.model_params import MODEL_PARAMS
from .config import LearnerConfig
from .factory import ALIASES, POLICY_NAMES
from .policies.qlearning import Q_INIT_MODES

#: Largest seed a ROS integer parameter passes to numpy; -1 = from the operating system.
_SEED = {'minimum': -1, 'maximum': 2 ** 31 - 1}
_RATE = {'minimum': 1e-9, 'maximum': 1.0}
_UNIT = {'minimum': 0.0, 'maximum': 1.0}
_DECAY_CONSTANT = {'minimum': 1e-6, 'maximum': 1e9}
_Q_INIT = {'minimum': -1e6, 'maximum': 1e6}
_TEMPERATURE = {'minimum': 0.0, 'maximum': 1e3}

#: Range or choices of every LearnerConfig parameter, by its dotted ROS name.
LEARNER_LIMITS: dict[str, dict[str, Any]] = {
    # The canonical names, then their aliases (q3 = stochastic, ...).
    'method': {'choices': (*POLICY_NAMES, *sorted(ALIASES))},
    'qlearning.alpha0': _RATE, 'qlearning.n0': _DECAY_CONSTANT, 'qlearning.gamma': _UNIT,
    'qlearning.temperature0': _TEMPERATURE, 'qlearning.temperature_min': _TEMPERATURE,
    'qlearning.temperature_decay': _RATE, 'qlearning.q_init': _Q_INIT, 'qlearning.seed': _SEED,
    'stochastic.alpha0': _RATE, 'stochastic.n0': _DECAY_CONSTANT, 'stochastic.gamma': _UNIT,
    # Explorations per stance: at least one, a few hundred at most (each costs a model walk).
    'stochastic.explorations': {'minimum': 1, 'maximum': 512},
    'stochastic.depth': {'minimum': 1, 'maximum': 64},
    'stochastic.backups': {'minimum': 1, 'maximum': 16},
    'stochastic.epsilon0': _UNIT, 'stochastic.epsilon_n0': _DECAY_CONSTANT,
    'stochastic.q_init': _Q_INIT, 'stochastic.seed': _SEED,
    'stochastic.switch_margin': {'minimum': 0.0, 'maximum': 100.0},
    'composed.complexity_threshold': _UNIT,
    'composed.complex_method': {'choices': ('stochastic', 'qlearning')},
    'composed.exploration_depth': {'minimum': 1, 'maximum': 64},
    'composed.explorations': {'minimum': 1, 'maximum': 512},
    'composed.exploration_epsilon0': _UNIT,
    'composed.switch_margin': {'minimum': 0.0, 'maximum': 100.0},
    'composed.learner_q_init_mode': {'choices': Q_INIT_MODES},
    'composed.learner_alpha0': _RATE,
    'composed.learner_backups': {'minimum': 1, 'maximum': 16},
    'composed.ahead': {'minimum': 0.05, 'maximum': 10.0},
    'composed.half_width': {'minimum': 0.05, 'maximum': 5.0},
    'oracle.horizon': {'minimum': 1, 'maximum': 64},
    'oracle.max_states': {'minimum': 1, 'maximum': 50_000_000},
    'random.seed': _SEED,
    'qlearning.q_init_mode': {'choices': Q_INIT_MODES},
    'stochastic.q_init_mode': {'choices': Q_INIT_MODES},
    # The steady pace (m per step) a never-updated entry assumes after its first step.
    'qlearning.q_init_pace': {'minimum': 0.0, 'maximum': 10.0},
    'stochastic.q_init_pace': {'minimum': 0.0, 'maximum': 10.0},
    'qlearning.goal_pace': {'minimum': 0.0, 'maximum': 10.0},
    'stochastic.goal_pace': {'minimum': 0.0, 'maximum': 10.0},
    'qlearning.temperature_schedule': {'choices': ('global', 'state')},
}

#: Parameters of the node itself.
NODE_PARAMS = (
    Param('auto_decide', True, 'decide as soon as a new leg state arrives'),
    *MODEL_PARAMS,
)


def learner_params() -> tuple[Param, ...]:
    """Return every parameter: the node's and LearnerConfig's (dotted names), typed defaults."""
    params = list(NODE_PARAMS)
    for name, default in LearnerConfig().to_parameters().items():
        description = f'learner configuration {name} (see config/hexapod_learner.yaml)'
        if name == 'table':
            description = ('table file (.table) loaded at start and saved on request and on '
                           "shutdown; '' = none")
        params.append(Param(name, default, description, **LEARNER_LIMITS.get(name, {})))
    return tuple(params)


PARAMS = learner_params()
