"""node_tools: discovery defaults and parameter descriptors (no ROS graph needed)."""

import pytest

from hexapod_msgs_py.node_tools import default_discovery_environment


@pytest.mark.parametrize('value', ['', '   '])
def test_an_empty_discovery_range_counts_as_unset(value):
    env = default_discovery_environment({'ROS_AUTOMATIC_DISCOVERY_RANGE': value})
    assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'


def test_a_chosen_discovery_range_is_kept():
    assert default_discovery_environment({})['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    env = default_discovery_environment({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET'})
    assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'SUBNET'
