"""The ``ros2 launch`` file's structure, imported with a small fake of launch and launch_ros.

launch, launch_ros and ros2cli are not on PyPI, so the pip environment cannot run
``ros2 launch``; the launch file is imported here against stand-ins that record what it
builds, and the behaviour it promises is checked on that record: every node's exit with an
error shuts the launch down, a clean exit does not, and the walk watcher (``stop_at_goal``,
default true) ends the launch.  The node side (PDEATHSIG, exit 0 on a signal, the table
saved on SIGTERM) is tested with real processes in test_signals.py.
"""

import importlib.util
import sys
import types

import pytest

from hexapod_msgs_py.domain import StepOutcome
from hexapod_sim.bringup.walk_watch import EXIT_GOAL, EXIT_NOT_REACHED, walk_end
from hexapod_sim.execution.landing import BACKEND_PLACEMENT_TOLERANCE
from rosenv import REPO

LAUNCH_FILE = REPO / 'src' / 'hexapod_sim' / 'launch' / 'hexapod.launch.py'


class Recorded:
    """A stand-in for any launch class: keeps its arguments."""

    def __init__(self, *args, **kwargs):
        self.args, self.kwargs = args, kwargs

    def __repr__(self):
        return f'{type(self).__name__}({self.args}, {self.kwargs})'


def _fake_modules():
    kinds = {
        'launch': ['LaunchDescription'],
        'launch.actions': ['DeclareLaunchArgument', 'EmitEvent', 'RegisterEventHandler',
                           'SetEnvironmentVariable'],
        'launch.conditions': ['IfCondition'],
        'launch.event_handlers': ['OnProcessExit'],
        'launch.events': ['Shutdown'],
        'launch.substitutions': ['EnvironmentVariable', 'LaunchConfiguration',
                                 'PythonExpression'],
        'launch_ros': [],
        'launch_ros.actions': ['Node'],
        'ament_index_python': [],
        'ament_index_python.packages': [],
    }
    modules = {}
    for name, classes in kinds.items():
        module = types.ModuleType(name)
        for cls in classes:
            setattr(module, cls, type(cls, (Recorded,), {}))
        modules[name] = module
    modules['ament_index_python.packages'].get_package_share_directory = (
        lambda package: f'/opt/share/{package}')
    return modules


@pytest.fixture
def launch_description(monkeypatch):
    """Return (the launch file's module, the LaunchDescription it generated)."""
    for name, module in _fake_modules().items():
        monkeypatch.setitem(sys.modules, name, module)
    spec = importlib.util.spec_from_file_location('hexapod_launch_file', LAUNCH_FILE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module, module.generate_launch_description()


def _entities(description, kind):
    return [e for e in description.args[0] if type(e).__name__ == kind]


class Exited:
    """A ProcessExited event as launch passes it to on_exit."""

    def __init__(self, returncode, process_name='sim_node-4'):
        self.returncode, self.process_name = returncode, process_name


def test_every_node_exit_with_an_error_shuts_the_launch_down(launch_description):
    module, description = launch_description
    nodes = _entities(description, 'Node')
    executables = [n.kwargs['executable'] for n in nodes]
    assert executables[:4] == ['terrain_node', 'planner_node', 'learner_node', 'sim_node']
    handlers = [h.args[0] for h in _entities(description, 'RegisterEventHandler')]
    assert all(type(h).__name__ == 'OnProcessExit' for h in handlers)
    watched = {id(h.kwargs['target_action']): h.kwargs['on_exit'] for h in handlers}
    for node in nodes:
        assert id(node) in watched, node.kwargs['executable']
    for node in nodes[:5]:
        on_exit = watched[id(node)]
        assert on_exit(Exited(0), None) == []
        [emit] = on_exit(Exited(1), None)
        assert type(emit.kwargs['event']).__name__ == 'Shutdown'
        assert 'sim_node-4 exited with code 1' in emit.kwargs['event'].kwargs['reason']


def test_the_walk_watcher_ends_the_launch_only_with_stop_at_goal(launch_description):
    module, description = launch_description
    arguments = {a.args[0]: a.kwargs for a in _entities(description, 'DeclareLaunchArgument')}
    assert arguments['stop_at_goal']['default_value'] == 'true'
    [watcher] = [n for n in _entities(description, 'Node')
                 if n.kwargs['executable'] == 'hexapod_walk_watch']
    condition = watcher.kwargs['condition']
    assert type(condition).__name__ == 'IfCondition'
    assert condition.args[0].args == ('stop_at_goal',)
    [handler] = [h.args[0] for h in _entities(description, 'RegisterEventHandler')
                 if h.args[0].kwargs['target_action'] is watcher]
    for code in (0, 1):
        [emit] = handler.kwargs['on_exit'](Exited(code, 'hexapod_walk_watch-6'), None)
        assert type(emit.kwargs['event']).__name__ == 'Shutdown'


def _outcome(**fields):
    base = {'step': 7, 'stamp_ns': 1, 'executed': True, 'reason': '', 'body_advance': 0.1,
            'predicted_advance': 0.1, 'margin': 0.05, 'feet': ((0.0, 0.0, 0.0),) * 6}
    return StepOutcome(**{**base, **fields})


def test_the_walk_watcher_knows_when_a_walk_ends():
    assert walk_end(_outcome()) is None
    assert walk_end(_outcome(extras={'walk_ended': 'false'})) is None
    assert walk_end(_outcome(reached_goal=True))[0] == EXIT_GOAL
    assert walk_end(_outcome(deadlock=True))[0] == EXIT_NOT_REACHED
    code, what = walk_end(_outcome(extras={'walk_ended': 'step budget used up'}))
    assert code == EXIT_NOT_REACHED and 'step budget' in what


def _evaluate(expression, **arguments):
    """Evaluate a recorded PythonExpression with launch arguments substituted, as launch does."""
    text = ''.join(part if isinstance(part, str) else arguments[part.args[0]]
                   for part in expression.args[0])
    return eval(text)  # noqa: S307 (the launch file's own expression, as PythonExpression does)


def test_planner_learner_and_sim_plan_with_the_backends_placement_tolerance(launch_description):
    module, description = launch_description
    arguments = {a.args[0]: a.kwargs for a in _entities(description, 'DeclareLaunchArgument')}
    assert arguments['placement_tolerance']['default_value'] == ''
    model_nodes = {n.kwargs['executable']: n for n in _entities(description, 'Node')
                   if n.kwargs['executable'] in ('planner_node', 'learner_node', 'sim_node')}
    assert len(model_nodes) == 3
    for name, node in model_nodes.items():
        [expression] = [p['placement_tolerance'] for p in node.kwargs['parameters']
                        if isinstance(p, dict) and 'placement_tolerance' in p]
        for backend, tolerance in BACKEND_PLACEMENT_TOLERANCE.items():
            assert _evaluate(expression, backend=backend, placement_tolerance='') == tolerance
        assert _evaluate(expression, backend='pybullet', placement_tolerance='0') == 0.0
    assert BACKEND_PLACEMENT_TOLERANCE['kinematic'] == 0.0
    assert BACKEND_PLACEMENT_TOLERANCE['pybullet'] > 0.0


def test_map_sensed_starts_the_mapping_node_and_every_node_walks_the_same_map(launch_description):
    module, description = launch_description
    arguments = {a.args[0]: a.kwargs for a in _entities(description, 'DeclareLaunchArgument')}
    assert arguments['map']['default_value'] == 'known'
    nodes = {n.kwargs['executable']: n for n in _entities(description, 'Node')}
    [condition] = [nodes['mapping_node'].kwargs['condition']]
    assert _evaluate(condition.args[0], map='sensed') is True
    assert _evaluate(condition.args[0], map='known') is False
    for name in ('terrain_node', 'planner_node', 'learner_node', 'sim_node'):
        given = [p['map'] for p in nodes[name].kwargs['parameters']
                 if isinstance(p, dict) and 'map' in p]
        assert [g.args[0] for g in given] == ['map'], name
