"""What the learner and the sim tell a user at start-up and shutdown, and what they do not print.

The learner names its method and where its tables come from (or that they start empty) and,
on shutdown, what it saved.  That the sim names its terrain by its spec, and that pybullet's
C-level banner (``argv[0]=``, ``pybullet build time``) stays out of the output, is checked on
the output of the PyBullet launcher walk of test_graph.py (a sim started here for it alone
would cost a node process and a PyBullet world more).
"""

import pytest
from rclpy.parameter import Parameter

from hexapod_msgs_py import names
from hexapod_terrain.generators import generate
from hexapod_terrain.messages import publish_terrain
from rosenv import node_process, private_node, wait_for

pytestmark = [pytest.mark.ros, pytest.mark.slow]

SPEC = 'minefield:length=2.5,density=4'


def _publish_terrain(probe, terrain):
    """Publish the terrain's three latched messages from the test node, as the terrain node."""
    return publish_terrain(probe.node, terrain, stamp_ns=1)


def _has(proc, text):
    return any(text in line for line in proc.lines)


def test_learner_says_where_its_tables_come_from_and_what_it_saved(ros_probe, ros_domain,
                                                                   tmp_path):
    table = tmp_path / 'tables.hexq'
    terrain = generate(SPEC, seed=4)
    with node_process('hexapod_learner.learner_node', '-p', 'method:=composed',
                      '-p', f'table:={table}', domain_id=ros_domain) as first:
        assert wait_for(lambda: _has(first, 'decision method'), ros_probe), first.lines
        keep = _publish_terrain(ros_probe, terrain)
        assert wait_for(lambda: _has(first, 'loaded') or ros_probe.node.count_subscribers(
            names.MARKERS_TOPIC) > 0, ros_probe)
        # The tables are saved with the terrain's model: wait until the learner has built it
        # (a fixed wait raced with a loaded machine).
        assert wait_for(lambda: _has(first, 'terrain model ready'), ros_probe), first.lines
    start = [line for line in first.lines if 'decision method' in line][0]
    assert 'composed' in start and 'tables start empty' in start and str(table) in start
    saved = [line for line in first.lines if 'table entries to' in line]
    assert saved and f'to {table}' in saved[0] and 'saved' in saved[0], first.lines
    assert table.exists()
    assert not any('Failed to publish' in line for line in first.lines), '\n'.join(first.lines)
    del keep

    with node_process('hexapod_learner.learner_node', '-p', 'method:=composed',
                      '-p', f'table:={table}', domain_id=ros_domain) as second:
        assert wait_for(lambda: _has(second, 'decision method'), ros_probe), second.lines
    start = [line for line in second.lines if 'decision method' in line][0]
    assert f'tables from {table}' in start, second.lines

    with node_process('hexapod_learner.learner_node', '-p', 'method:=heuristic',
                      domain_id=ros_domain) as plain:
        assert wait_for(lambda: _has(plain, 'decision method'), ros_probe), plain.lines
    assert any('heuristic' in line and 'no tables' in line for line in plain.lines), plain.lines


@pytest.mark.parametrize('which', ['sim', 'learner'])
def test_a_node_logs_its_loop_at_every_level_more_than_once(ros_domain, capfd, which):
    # rclpy refuses a second severity from one call site: the node's log hook must not be one.
    from hexapod_learner.learner_node import LearnerNode
    from hexapod_sim.sim_node import SimNode
    with private_node('probe', domain_id=ros_domain) as probe:
        if which == 'sim':
            node = SimNode(context=probe.context,
                           parameter_overrides=[Parameter('backend', value='kinematic')])
        else:
            node = LearnerNode(context=probe.context)
        try:
            for level in ('info', 'warning', 'error', 'debug') * 2:
                node.loop.log(level, f'a {level} line')
        finally:
            node.destroy_node()
    logged = capfd.readouterr().err
    for tag, level in (('INFO', 'info'), ('WARN', 'warning'), ('ERROR', 'error')):
        assert logged.count(f'a {level} line') == 2 and f'[{tag}]' in logged, logged
