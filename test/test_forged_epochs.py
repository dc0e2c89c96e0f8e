"""Forged epochs, stances from the future, reset bursts and stale routes: the walk goes on.

Each test reproduces a failure of issues 17 and 19 with the four nodes in one process (the
harness: ``test/walk_graph.py``; the fixture ``walk`` of ``test/conftest.py``) and shows that
the graph now survives it.
"""

from __future__ import annotations

from nav_msgs.srv import LoadMap
import numpy as np
import pytest
from rclpy.parameter import Parameter
from std_srvs.srv import Trigger

from hexapod_msgs_py import names
from hexapod_msgs_py.qos import qos_for_topic
from hexapod_terrain.grid import CellClass
from walk_graph import running_walk, SPEC  # noqa: I100, I201 (the test folder's own module)

pytestmark = [pytest.mark.ros, pytest.mark.slow]


def _publish_map(walk, terrain, *, stamp, epoch):
    """Publish a terrain's three messages from the probe, as a forger on the domain would."""
    from hexapod_terrain.messages import terrain_to_msgs
    msgs = terrain_to_msgs(terrain, stamp_ns=stamp, epoch_ns=epoch)
    topics = (names.FOOTPRINT_MAP_TOPIC, names.ELEVATION_TOPIC, names.MARKERS_TOPIC)
    publishers = []
    for msg, topic in zip(msgs, topics):
        publisher = walk.probe.node.create_publisher(type(msg), topic, qos_for_topic(topic))
        publisher.publish(msg)
        publishers.append(publisher)
    return publishers


def _free_copy(real):
    free = real.with_overrides()
    free.classes[:] = CellClass.SAFE
    free.mines = ()
    return free


def test_a_free_map_of_epoch_2_31_s_locks_nobody_out_and_loadmap_still_works(walk, capfd):
    assert walk.until(lambda: walk.ended(4))
    real, epoch = walk.terrain.terrain, walk.terrain.stamp_ns
    far = (2 ** 31 - 1) * 10 ** 9
    keep = _publish_map(walk, _free_copy(real), stamp=far, epoch=far)
    nodes = (walk.planner, walk.learner, walk.sim)
    walk.probe.spin_for(1.0)
    for n in nodes:
        assert n.assembler.epoch_ns == epoch, n.get_name()
        assert np.array_equal(n.assembler.terrain.forbidden(), real.forbidden()), n.get_name()
    assert walk.sim.loop.step == 4
    assert 'ahead of this node' in capfd.readouterr().err
    # The real walk goes on: a reset and a LoadMap are adopted by every node.
    assert walk.call(Trigger, names.RESET_EPISODE_SERVICE, Trigger.Request()).success
    assert walk.until(lambda: all(n.assembler.epoch_ns == walk.terrain.stamp_ns for n in nodes)
                      and walk.ended(4))
    answer = walk.call(LoadMap, names.LOAD_MAP_SERVICE, LoadMap.Request(map_url=SPEC))
    assert answer.result == LoadMap.Response.RESULT_SUCCESS
    assert walk.until(lambda: all(n.assembler.epoch_ns == walk.terrain.stamp_ns for n in nodes)
                      and walk.ended(4))
    assert 'older than the current epoch' not in capfd.readouterr().err
    del keep


def test_a_forged_epoch_within_the_clock_rule_is_overtaken_by_the_terrain_node(walk, capfd):
    assert walk.until(lambda: walk.ended(4))
    real = walk.terrain.terrain
    forged = walk.terrain.get_clock().now().nanoseconds + 2 * 10 ** 9
    keep = _publish_map(walk, _free_copy(real), stamp=forged, epoch=forged)
    nodes = (walk.planner, walk.learner, walk.sim)
    # The terrain node answers with its own terrain as a newer epoch; every node follows it.
    assert walk.until(lambda: walk.terrain.stamp_ns > forged and all(
        n.assembler.epoch_ns == walk.terrain.stamp_ns for n in nodes) and walk.ended(4))
    for n in nodes:
        assert np.array_equal(n.assembler.terrain.forbidden(), real.forbidden()), n.get_name()
    assert np.array_equal(walk.sim.loop.backend.model.terrain.forbidden(), real.forbidden())
    assert 're-asserting terrain' in capfd.readouterr().err
    del keep


def test_300_rapid_resets_get_300_answers(ros_probe):
    from rclpy.qos import QoSProfile
    from hexapod_terrain.terrain_node import TerrainNode
    terrain = TerrainNode(context=ros_probe.context, parameter_overrides=[
        Parameter('terrain', value=SPEC)])
    ros_probe.executor.add_node(terrain)
    try:
        # The client keeps every response (a default client keeps 10): the server is tested.
        client = ros_probe.node.create_client(Trigger, names.RESET_EPISODE_SERVICE,
                                              qos_profile=QoSProfile(depth=1000))
        assert client.wait_for_service(timeout_sec=10.0)
        futures = [client.call_async(Trigger.Request()) for _ in range(300)]
        assert ros_probe.spin_until(lambda: all(f.done() for f in futures), 30.0), \
            sum(f.done() for f in futures)
        answers = [f.result() for f in futures]
        refused = [a for a in answers if not a.success]
        # No simulator confirms the first reset's stance: the others are refused, each with
        # why, until the reset times out (a few seconds on a loaded machine).
        assert answers[0].success and len(refused) >= 250
        assert all('a reset is in progress' in a.message for a in refused)
    finally:
        ros_probe.executor.remove_node(terrain)
        terrain.destroy_node()


def test_a_stance_999_stamped_4_s_ahead_right_after_a_reset_does_not_stall_the_walk(walk):
    from diagnostic_msgs.msg import DiagnosticArray
    from hexapod_msgs_py.conversions import leg_state_to_msg, step_outcome_to_msg
    from hexapod_msgs_py.domain import LegState
    import dataclasses
    assert walk.until(lambda: walk.ended(4))
    real = walk.learner.loop.stance
    last = walk.outcomes[-1]
    qos = {t: qos_for_topic(t) for t in (names.LEG_STATE_TOPIC, names.STEP_OUTCOME_TOPIC)}
    legs = walk.probe.node.create_publisher(DiagnosticArray, names.LEG_STATE_TOPIC,
                                            qos[names.LEG_STATE_TOPIC])
    outcomes = walk.probe.node.create_publisher(DiagnosticArray, names.STEP_OUTCOME_TOPIC,
                                                qos[names.STEP_OUTCOME_TOPIC])
    assert walk.call(Trigger, names.RESET_EPISODE_SERVICE, Trigger.Request()).success
    ahead = walk.probe.node.get_clock().now().nanoseconds + 4 * 10 ** 9
    forged = dataclasses.replace(real, step=999, stamp_ns=ahead)
    extras = {**last.extras, 'next_step': '999', 'next_stamp_ns': str(ahead),
              'terrain_stamp_ns': str(walk.terrain.stamp_ns),
              'walk_epoch_ns': str(walk.terrain.stamp_ns)}
    legs.publish(leg_state_to_msg(LegState(step=999, stamp_ns=ahead, p=forged.p, r=forged.r,
                                           feet=forged.feet, body=forged.body)))
    outcomes.publish(step_outcome_to_msg(dataclasses.replace(
        last, step=999, stamp_ns=ahead, extras=extras)))
    # The restarted walk goes on (it stalled until the next reset when the learner took 999).
    assert walk.until(lambda: walk.sim.assembler.epoch_ns == walk.terrain.stamp_ns
                      and walk.ended(4), 15.0), (walk.sim.loop.step, walk.learner.loop.stance)
    walk.probe.spin_until(lambda: walk.probe.node.get_clock().now().nanoseconds > ahead, 6.0)
    walk.probe.spin_for(0.5)
    assert walk.learner.loop.stance.step == 4, 'the forged stance must not be taken later'


def test_a_same_epoch_copy_whose_markers_carry_no_mines_does_not_stall_the_walk(ros_domain):
    with running_walk(ros_domain, max_steps=12) as walk:
        assert walk.until(lambda: walk.sim.loop.step >= 2)
        real = walk.terrain.terrain
        bare = real.with_overrides()
        bare.mines = ()
        stamp = walk.terrain.stamp_ns + 10 ** 6
        keep = _publish_map(walk, bare, stamp=stamp, epoch=walk.terrain.stamp_ns)
        assert walk.until(lambda: walk.sim.assembler.stamp_ns == stamp)
        # The walk goes on to its goal (x = 2.55 m, 11 steps) without a stall.
        assert walk.until(lambda: bool(walk.sim.loop.finished), 30.0), (
            walk.sim.loop.step, walk.outcomes[-1].reason)
        assert walk.sim.loop.finished == 'goal reached'
        assert len([o for o in walk.outcomes if o.reason == 'reset: initial stance']) == 1
        del keep


def test_loadmap_during_a_route_walk_follows_the_new_walks_route_to_the_goal(ros_domain):
    with running_walk(ros_domain, max_steps=200, terrain='', follow_route=True) as walk:
        assert walk.until(lambda: walk.sim.loop.step >= 3, 60.0)
        answer = walk.call(LoadMap, names.LOAD_MAP_SERVICE,
                           LoadMap.Request(map_url='minefield:density=6'))
        assert answer.result == LoadMap.Response.RESULT_SUCCESS
        epoch = walk.terrain.stamp_ns
        assert walk.until(lambda: walk.sim.assembler.epoch_ns == epoch
                          and bool(walk.sim.loop.finished), 90.0), walk.outcomes[-1].reason
        assert walk.sim.loop.finished == 'goal reached', walk.sim.loop.finished
        assert walk.sim.loop.route_epoch_ns == epoch
