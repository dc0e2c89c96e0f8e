"""The learner's ``table`` parameter set at run time is checked like at start.

An in-process learner node on a private Context (no graph needed): the terrain arrives
through the node's own assembler, the path changes through ``set_parameters``.
"""

import pytest
import rclpy
from rclpy.context import Context
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions

from hexapod_learner.factory import make_policy, save_policy_tables
from hexapod_learner.learner_node import LearnerNode
from hexapod_learner.tables import load_tables
from hexapod_planner.model import WalkingModel
from hexapod_terrain.generators import generate
from hexapod_terrain.messages import terrain_to_msgs

pytestmark = pytest.mark.ros

SPEC = 'minefield:length=2.5,density=2'


@pytest.fixture
def learner(ros_domain):
    context = Context()
    rclpy.init(context=context, domain_id=ros_domain,
               signal_handler_options=SignalHandlerOptions.NO)
    node = LearnerNode(context=context,
                       parameter_overrides=[Parameter('method', value='stochastic')])
    try:
        yield node
    finally:
        node.destroy_node()
        context.try_shutdown()


def _give_terrain(node, terrain):
    """Feed the three terrain messages through the node's assembler, as its topics do."""
    for kind, msg in zip(('grid', 'elevation', 'markers'), terrain_to_msgs(terrain, stamp_ns=9)):
        built = node.assembler.add(kind, msg)
    node._on_terrain(built)


def _set_table(node, path):
    return node.set_parameters([Parameter('table', value=str(path))])[0]


def test_a_runtime_table_path_is_checked_and_a_foreign_file_never_written_over(
        learner, tmp_path):
    _give_terrain(learner, generate(SPEC))
    notes = tmp_path / 'notes.txt'
    notes.write_text('password: hunter2\n')
    refused = _set_table(learner, notes)
    assert not refused.successful and 'notes.txt' in refused.reason
    assert 'not a hexapod_learner table file' in refused.reason
    assert learner.get_parameter('table').value == ''
    folder = _set_table(learner, tmp_path)
    assert not folder.successful and 'is a folder' in folder.reason
    # Neither a save on request nor the one on shutdown touches the refused file.
    assert learner.save() == 'no table path set (parameter table)'
    learner.close()
    assert notes.read_text() == 'password: hunter2\n'

    fresh = tmp_path / 'new.table'
    assert _set_table(learner, fresh).successful
    assert learner.save() == ''
    assert load_tables(fresh).tables


def test_a_runtime_table_of_ours_is_loaded_and_one_of_another_model_refused(learner, tmp_path):
    terrain = generate(SPEC)
    _give_terrain(learner, terrain)
    model = WalkingModel(terrain)
    trained = make_policy('stochastic', learner.config, seed=1)
    trained.learn(model, model.evaluate_all(model.initial_state())[0], model.initial_state())
    good = tmp_path / 'trained.table'
    save_policy_tables(good, trained, model)
    assert _set_table(learner, good).successful
    assert sum(len(t) for t in learner.policy.tables.values()) == sum(
        len(t) for t in trained.tables.values()) > 0

    from hexapod_learner.tables import save_tables
    from hexapod_planner.model import Discretisation
    other = tmp_path / 'other.table'
    save_tables(other, trained.tables, discretisation=Discretisation(3, 3),
                actions=model.actions)
    before = other.read_bytes()
    refused = _set_table(learner, other)
    assert not refused.successful and 'p levels' in refused.reason
    learner.close()
    assert other.read_bytes() == before
    # The shutdown save went to the accepted path.
    assert load_tables(good, discretisation=model.discretisation, actions=model.actions)
