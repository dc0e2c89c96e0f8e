"""The parameter file, run-time configuration, and the core importing without rclpy."""

from pathlib import Path
import subprocess
import sys

import pytest

from hexapod_learner.config import LearnerConfig, load_learner_config
from hexapod_learner.factory import make_policy

PACKAGE = Path(__file__).resolve().parents[1]


def test_parameter_file_loads_and_round_trips():
    config = load_learner_config(PACKAGE / 'config' / 'hexapod_learner.yaml')
    assert config == LearnerConfig()  # the file states the defaults
    flat = config.to_parameters()
    assert flat['method'] == 'composed' and flat['qlearning.seed'] == -1
    assert LearnerConfig.from_mapping(flat) == config


def test_unknown_or_mistyped_parameters_are_refused():
    with pytest.raises(ValueError, match='qlearning: unknown parameter'):
        LearnerConfig.from_mapping({'qlearning.alhpa0': 0.1})
    with pytest.raises(ValueError, match='unknown learner parameter'):
        LearnerConfig.from_mapping({'methd': 'q'})
    with pytest.raises(ValueError, match='stochastic.explorations'):
        LearnerConfig.from_mapping({'stochastic': {'explorations': 'many'}})
    with pytest.raises(ValueError, match='gamma'):
        LearnerConfig.from_mapping({'qlearning.gamma': 2})


def test_run_time_parameter_change_keeps_the_table():
    policy = make_policy('q', seed=0)
    policy.table.set_entry(1, 1, 0.5, 1)
    policy.configure(alpha0=0.2, temperature0=0.01)
    assert policy.config.alpha0 == 0.2 and policy.table.value(1, 1) == 0.5
    policy.learning = False
    assert not policy.config.learning


def test_every_core_module_imports_without_rclpy():
    source = PACKAGE / 'hexapod_learner'
    # Every module of the package and its sub-packages but the node (the one rclpy user).
    modules = sorted('.'.join(path.relative_to(source).with_suffix('').parts)
                     for path in source.rglob('*.py')
                     if path.stem not in ('__init__', 'learner_node'))
    assert {'config', 'node_params', 'policies.oracle', 'tools.suite'} <= set(modules)
    code = ('import sys; sys.modules["rclpy"] = None\n'
            'import importlib\n'
            f'for name in {modules!r}:\n'
            '    importlib.import_module("hexapod_learner." + name)\n'
            'assert sys.modules["rclpy"] is None\n'
            'print("ok")\n')
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr
    assert 'ok' in result.stdout
