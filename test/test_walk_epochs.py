"""The whole graph in one process: a walk restarts only on LoadMap or reset_episode.

It survives forged maps, parameter reloads and a sim restart, with every node agreeing.

The four nodes run on the test's private Context with the kinematic backend; one executor
spins them and the probe, so a callback that raises fails the test.
"""

from __future__ import annotations

from nav_msgs.srv import LoadMap
import numpy as np
import pytest
from rclpy.parameter import Parameter
from std_srvs.srv import Trigger

from hexapod_msgs_py import names
from hexapod_msgs_py.conversions import step_outcome_from_msg
from hexapod_msgs_py.qos import qos_for_topic
from hexapod_terrain.grid import CellClass
from rosenv import private_node

pytestmark = [pytest.mark.ros, pytest.mark.slow]

SPEC = 'minefield:length=3.0,density=4'


class Walk:
    """The four nodes and a probe that listens to the step outcomes."""

    def __init__(self, probe, *, max_steps=4, terrain=SPEC, **sim):
        """Start terrain, planner, learner and sim nodes on the probe's context."""
        from hexapod_learner.learner_node import LearnerNode
        from hexapod_planner.planner_node import PlannerNode
        from hexapod_terrain.terrain_node import TerrainNode

        self.probe = probe
        self.outcomes = []
        probe.node.create_subscription(
            type(self._outcome_type()), names.STEP_OUTCOME_TOPIC,
            lambda msg: self.outcomes.append(step_outcome_from_msg(msg)),
            qos_for_topic(names.STEP_OUTCOME_TOPIC))
        self.terrain = self.add(TerrainNode, terrain=terrain, seed=4)
        self.planner = self.add(PlannerNode)
        self.learner = self.add(LearnerNode, method='heuristic', learning=False)
        self.sim = self.start_sim(max_steps=max_steps, **sim)

    @staticmethod
    def _outcome_type():
        from diagnostic_msgs.msg import DiagnosticArray
        return DiagnosticArray()

    def add(self, factory, **overrides):
        """Create a node on the probe's context, spun by the probe's executor."""
        node = factory(context=self.probe.context, parameter_overrides=[
            Parameter(k, value=v) for k, v in overrides.items()])
        self.probe.executor.add_node(node)
        return node

    def start_sim(self, **overrides):
        """Start a (new) sim node with the kinematic backend."""
        from hexapod_sim.sim_node import SimNode
        return self.add(SimNode, **{'backend': 'kinematic', **overrides})

    def stop(self, node):
        """Remove a node from the graph."""
        self.probe.executor.remove_node(node)
        node.close() if hasattr(node, 'close') else None
        node.destroy_node()

    def until(self, predicate, timeout=30.0):
        """Spin until ``predicate()``; return it."""
        return self.probe.spin_until(predicate, timeout)

    def call(self, srv_type, name, request, timeout=20.0):
        """Call a service from the probe and return the response."""
        client = self.probe.node.create_client(srv_type, name)
        assert client.wait_for_service(timeout_sec=timeout), name
        future = client.call_async(request)
        assert self.until(future.done, timeout), f'{name} did not answer'
        return future.result()

    def ended(self, steps):
        """Whether the walk ended after ``steps`` steps and the learner answered the last stance."""  # noqa: E501
        stance = self.learner.loop.stance
        return (self.sim.loop.step == steps and bool(self.sim.loop.finished) and stance is not None
                and (stance.step, stance.stamp_ns) == (self.sim.loop.step, self.sim.loop.stamp_ns)
                and self.learner.loop.last is not None)

    def close(self):
        """Stop every node."""
        for node in (self.sim, self.learner, self.planner, self.terrain):
            self.stop(node)


@pytest.fixture
def walk(ros_domain):
    """Yield a running four-node graph whose walk stops after four steps."""
    with private_node('probe', domain_id=ros_domain) as probe:
        graph = Walk(probe)
        try:
            yield graph
        finally:
            graph.close()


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
