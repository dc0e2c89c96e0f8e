"""Every node parameter has a declared range or choice list; values outside it are refused.

In-process nodes on a private Context.
"""

import math

import pytest
from rclpy.parameter import Parameter

from hexapod_learner.node_params import PARAMS as LEARNER_PARAMS
from hexapod_planner.planner_node import PARAMS as PLANNER_PARAMS
from hexapod_sim.sim_node import PARAMS as SIM_PARAMS
from hexapod_terrain.mapping_node import PARAMS as MAPPING_PARAMS
from hexapod_terrain.terrain_node import PARAMS as TERRAIN_PARAMS
from rosenv import private_node

pytestmark = pytest.mark.ros

ALL = {'terrain_node': TERRAIN_PARAMS, 'mapping_node': MAPPING_PARAMS,
       'planner_node': PLANNER_PARAMS,
       'learner_node': LEARNER_PARAMS, 'sim_node': SIM_PARAMS}


@pytest.mark.parametrize('node', sorted(ALL))
def test_every_numeric_parameter_has_a_range_and_every_word_parameter_says_what_it_takes(node):
    for p in ALL[node]:
        if isinstance(p.default, (int, float)) and not isinstance(p.default, bool):
            assert p.minimum is not None and p.maximum is not None, f'{node} {p.name}'
        elif isinstance(p.default, str):
            assert p.choices or ("''" in p.description or 'file' in p.description), \
                f'{node} {p.name}: {p.description}'


def _node(probe, factory, **overrides):
    node = factory(context=probe.context, parameter_overrides=[
        Parameter(name, value=value) for name, value in overrides.items()])
    probe.executor.add_node(node)
    return node


def _refused(node, name, value):
    result = node.set_parameters([Parameter(name, value=value)])[0]
    return not result.successful and name in result.reason


def test_learner_refuses_explorations_zero_and_a_huge_depth_and_describes_the_ranges(ros_domain):
    from hexapod_learner.learner_node import LearnerNode
    with private_node('probe', domain_id=ros_domain) as probe:
        node = _node(probe, LearnerNode)
        try:
            assert _refused(node, 'stochastic.explorations', 0)
            assert _refused(node, 'stochastic.depth', 100_000)
            assert _refused(node, 'method', 'bogus')
            assert node.set_parameters([Parameter('stochastic.depth', value=5)])[0].successful
            assert node.config.stochastic.depth == 5
            descriptor = node.describe_parameter('stochastic.explorations')
            assert descriptor.integer_range[0].from_value == 1
            assert 'one of' in node.describe_parameter('method').additional_constraints
            assert node.describe_parameter('qlearning.gamma').floating_point_range[0].to_value == 1
        finally:
            node.destroy_node()


def test_sim_refuses_a_huge_stance_tolerance(ros_domain):
    from hexapod_sim.sim_node import SimNode
    with private_node('probe', domain_id=ros_domain) as probe:
        node = _node(probe, SimNode, backend='kinematic')
        try:
            assert _refused(node, 'stance_tolerance', 1e9)
            assert node.describe_parameter('stance_tolerance').floating_point_range
        finally:
            node.destroy_node()


def test_terrain_refuses_a_start_off_the_map_and_a_goal_behind_the_start_or_nan(ros_domain):
    from hexapod_terrain.terrain_node import TerrainNode
    with private_node('probe', domain_id=ros_domain) as probe:
        node = _node(probe, TerrainNode, terrain='minefield:length=2', seed=1)
        try:
            assert _refused(node, 'start', '9.0,9.0,0.0')
            assert _refused(node, 'goal_x', 0.1)
            assert _refused(node, 'goal_x', math.nan)
            assert node.set_parameters([Parameter('goal_x', value=1.5)])[0].successful
            assert node.terrain.goal_line_x() == 1.5
            assert node.describe_parameter('seed').integer_range
        finally:
            node.destroy_node()


def test_a_start_up_value_outside_the_range_names_the_parameter_and_the_reason(ros_domain):
    from hexapod_msgs_py.node_tools import StartupError
    from hexapod_sim.sim_node import SimNode
    with private_node('probe', domain_id=ros_domain) as probe:
        with pytest.raises(StartupError, match='stance_tolerance: 1000000000.0 is above the max'):
            _node(probe, SimNode, backend='kinematic', stance_tolerance=1e9)
