"""The whole graph in one process: a walk restarts only on LoadMap or reset_episode.

It survives forged maps, parameter reloads and a sim restart, with every node agreeing.

The graph is the fixture ``walk`` of ``test/conftest.py`` (the harness: ``test/walk_graph.py``).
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

pytestmark = [pytest.mark.ros, pytest.mark.slow]


def test_start_up_has_no_warning_and_reset_and_loadmap_restart_the_walk(walk, capfd, tmp_path):
    assert walk.until(lambda: walk.ended(4)), walk.outcomes[-3:]
    started = capfd.readouterr().err
    assert 'WARN' not in started and 'ERROR' not in started, started
    # /hexapod/reset_episode is the terrain node's: every node restarts the walk.
    answer = walk.call(Trigger, names.RESET_EPISODE_SERVICE, Trigger.Request())
    assert answer.success and 'start pose' in answer.message
    epoch = walk.terrain.stamp_ns
    assert walk.until(lambda: walk.sim.assembler.epoch_ns == epoch and walk.ended(4))
    assert walk.planner.assembler.epoch_ns == walk.learner.assembler.epoch_ns == epoch
    resets = [o for o in walk.outcomes if o.reason == 'reset: initial stance']
    assert len(resets) == 2 and int(resets[-1].extras['walk_epoch_ns']) == epoch
    # LoadMap: a new terrain, a new walk; the terrain parameter follows it.
    other = 'minefield:length=3.0,density=2'
    assert walk.call(LoadMap, names.LOAD_MAP_SERVICE,
                     LoadMap.Request(map_url=other)).result == LoadMap.Response.RESULT_SUCCESS
    assert walk.terrain.get_parameter('terrain').value == other
    epoch = walk.terrain.stamp_ns
    assert walk.until(lambda: walk.sim.assembler.epoch_ns == epoch and walk.ended(4))
    loaded = walk.terrain.terrain
    assert loaded.name.startswith('minefield:density=2.0')
    assert np.array_equal(walk.sim.loop.model.terrain.forbidden(), loaded.forbidden())
    # A later change of the seed reloads the loaded map's spec, not the start-up one.
    assert walk.terrain.set_parameters([Parameter('seed', value=5)])[0].successful
    assert walk.terrain.terrain.name == 'minefield:density=2.0,length=3.0,seed=5'
    assert walk.until(lambda: walk.sim.assembler.epoch_ns == walk.terrain.stamp_ns
                      and walk.ended(4))
    logged = capfd.readouterr().err
    assert 'does not fit the model' not in logged and 'ERROR' not in logged, logged


def test_a_forged_free_map_is_refused_by_every_node_and_the_interlock_keeps_mines(walk, capfd):
    from hexapod_terrain.messages import terrain_to_msgs
    assert walk.until(lambda: walk.ended(4))
    real = walk.terrain.terrain
    assert real.forbidden().any()
    free = real.with_overrides()
    free.classes[:] = CellClass.SAFE
    free.mines = ()
    stamp = walk.terrain.stamp_ns + 10 ** 9
    node = walk.probe.node
    # The forger copies the current walk epoch and stamps its map newer.
    msgs = terrain_to_msgs(free, stamp_ns=stamp, epoch_ns=walk.terrain.stamp_ns)
    topics = (names.FOOTPRINT_MAP_TOPIC, names.ELEVATION_TOPIC, names.MARKERS_TOPIC)
    for msg, topic in zip(msgs, topics):
        node.create_publisher(type(msg), topic, qos_for_topic(topic)).publish(msg)
    nodes = (walk.planner, walk.learner, walk.sim)
    assert walk.until(lambda: all(n.assembler.stamp_ns == stamp for n in nodes))
    for n in nodes:
        assert np.array_equal(n.assembler.terrain.forbidden(), real.forbidden()), n.get_name()
    assert np.array_equal(walk.sim.loop.backend.model.terrain.forbidden(), real.forbidden())
    assert walk.sim.loop.step == 4, 'a refused map must not restart the walk'
    assert capfd.readouterr().err.count('refused a new map') >= 3


def test_sim_parameters_reloaded_or_changed_keep_the_stance_and_a_restart_resumes(walk):
    assert walk.until(lambda: walk.ended(4))
    backend, feet = walk.sim.loop.backend, walk.sim.loop.backend.feet
    # `ros2 param load` of the node's own dump: every value equal, nothing happens.
    same = [Parameter(name, value=value) for name, value in walk.sim.loop.values.items()]
    assert all(r.successful for r in walk.sim.set_parameters(same))
    assert walk.sim.loop.backend is backend and walk.sim.loop.step == 4
    # A change that needs a new undercarriage keeps the stance and the step count.
    assert walk.sim.set_parameters([Parameter('detect_deadlock', value=False)])[0].successful
    assert walk.sim.loop.backend is not backend and walk.sim.loop.step == 4
    assert np.allclose(walk.sim.loop.backend.feet, feet)
    # Raising the budget and restarting the sim: it resumes at stance 4 and walks on.
    walk.stop(walk.sim)
    walk.sim = walk.start_sim(max_steps=6)
    assert walk.until(lambda: walk.sim.loop.backend is not None)
    assert walk.until(lambda: walk.ended(6)), walk.outcomes[-3:]
    assert [o for o in walk.outcomes if o.reason.startswith('reset: resumed stance 4')]
    assert len([o for o in walk.outcomes if o.reason == 'reset: initial stance']) == 1


def test_a_new_stamp_of_the_same_map_changes_nothing_and_an_added_mine_keeps_the_stance(walk):
    from hexapod_terrain.grid import Mine
    from hexapod_terrain.messages import terrain_to_msgs
    assert walk.until(lambda: walk.ended(4))
    topics = (names.FOOTPRINT_MAP_TOPIC, names.ELEVATION_TOPIC, names.MARKERS_TOPIC)
    publishers = [None, None, None]

    def publish(terrain, stamp):
        msgs = terrain_to_msgs(terrain, stamp_ns=stamp, epoch_ns=walk.terrain.stamp_ns)
        for i, (msg, topic) in enumerate(zip(msgs, topics)):
            if publishers[i] is None:
                publishers[i] = walk.probe.node.create_publisher(type(msg), topic,
                                                                 qos_for_topic(topic))
            publishers[i].publish(msg)

    real = walk.terrain.terrain
    backend = walk.sim.loop.backend
    stamp = walk.terrain.stamp_ns + 10 ** 9
    publish(real, stamp)
    assert walk.until(lambda: walk.sim.assembler.stamp_ns == stamp)
    walk.probe.spin_for(0.3)
    assert walk.sim.loop.backend is backend and walk.sim.loop.step == 4
    # A mine far ahead of the robot: more forbidden cells, the same walk, the same stance.
    more = real.with_overrides()
    more.mines = (*real.mines, Mine(real.goal_line_x() - 0.1, 0.1, 0.03))
    more.mark_mines()
    assert more.forbidden().sum() > real.forbidden().sum()
    publish(more, stamp + 1)
    assert walk.until(lambda: walk.sim.loop.backend is not backend)
    assert walk.until(lambda: any(o.reason == 'reset: stance 4 kept on the updated terrain'
                                  for o in walk.outcomes))
    assert walk.sim.loop.step == 4
    assert np.array_equal(walk.sim.loop.model.terrain.forbidden(), more.forbidden())
    assert walk.until(lambda: walk.planner.assembler.terrain.forbidden().sum()
                      == more.forbidden().sum())
    assert len([o for o in walk.outcomes if o.reason == 'reset: initial stance']) == 1


#: The sensed walk's field: the model-level sensed walk reaches its goal with sensor seed 0
#: (`hexapod_evaluate --policies heuristic --terrain minefield:length=2.0,density=2 --seed 4
#: --map sensed --sensor-seed 0`: 9 steps, no wait).
SENSED_FIELD = 'minefield:length=2.0,density=2'


def test_a_sensed_walk_of_the_graph_reaches_the_goal_without_a_controller_reading_the_truth(
        ros_domain):
    from hexapod_planner.geometry import Geometry
    from hexapod_terrain.clearance import Clearance
    from hexapod_terrain.generators import generate
    from nav_msgs.msg import OccupancyGrid
    from walk_graph import running_walk

    with running_walk(ros_domain, max_steps=60, terrain=SENSED_FIELD, map_mode='sensed',
                      sensor_seed=0) as walk:
        probability = []
        walk.probe.node.create_subscription(OccupancyGrid, names.MINE_PROBABILITY_TOPIC,
                                            probability.append,
                                            qos_for_topic(names.MINE_PROBABILITY_TOPIC))
        assert walk.until(lambda: bool(walk.sim.loop.finished), 40), walk.outcomes[-3:]
        assert walk.sim.loop.finished == 'goal reached', walk.outcomes[-3:]
        node = walk.probe.node
        for topic in (names.TRUTH_FOOTPRINT_MAP_TOPIC, names.TRUTH_ELEVATION_TOPIC,
                      names.TRUTH_MARKERS_TOPIC):
            readers = {i.node_name for i in node.get_subscriptions_info_by_topic(topic)}
            # The sim (physics, sensors), the mapping node (the survey: grid, start, goal,
            # epoch) and the terrain node (its own epochs) read the truth; no controller does.
            assert 'sim_node' in readers and not readers & {'planner_node', 'learner_node'}, (
                topic, readers)
        for topic in (names.FOOTPRINT_MAP_TOPIC, names.ELEVATION_TOPIC, names.MARKERS_TOPIC):
            writers = {i.node_name for i in node.get_publishers_info_by_topic(topic)}
            readers = {i.node_name for i in node.get_subscriptions_info_by_topic(topic)}
            controllers = {'planner_node', 'learner_node', 'sim_node'}
            assert writers == {'mapping_node'} and controllers <= readers, (topic, writers)
        assert probability and max(probability[-1].data) > 50  # a mine was found
        assert walk.mapping.sweeps > 3
        # Measured with the truth: no foot of any stance within the margin of a true mine.
        geometry = Geometry()
        truth = Clearance(generate(SENSED_FIELD, seed=4), foot_radius=geometry.foot_radius,
                          safety_margin=geometry.safety_margin, edge=False)
        feet = np.array([foot for o in walk.outcomes for foot in o.feet])
        assert len(feet) >= 6 * 8
        assert truth.gap(feet[:, 0], feet[:, 1]).min() >= geometry.safety_margin
        assert not [o for o in walk.outcomes if 'never swept' in o.reason]
        # reset_episode: a new walk epoch, a new map from nothing, the walk again to the goal.
        walked = len(walk.outcomes)
        assert walk.call(Trigger, names.RESET_EPISODE_SERVICE, Trigger.Request()).success
        epoch = walk.terrain.stamp_ns
        assert walk.until(lambda: walk.sim.assembler.epoch_ns == epoch
                          and walk.sim.loop.finished == 'goal reached', 40), walk.outcomes[-3:]
        assert walk.mapping.core.epoch_ns == epoch == walk.planner.assembler.epoch_ns
        feet = np.array([foot for o in walk.outcomes[walked:] for foot in o.feet])
        assert truth.gap(feet[:, 0], feet[:, 1]).min() >= geometry.safety_margin
