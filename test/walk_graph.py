"""The four-node graph in one process, for the walk-epoch tests: a probe listens to the outcomes.

The four nodes run on the test's private Context with the kinematic backend; one executor
spins them and the probe, so a callback that raises fails the test.  ``test/conftest.py``
gives the tests a running graph as the fixture ``walk``; :func:`running_walk` starts one
with other settings.
"""

from __future__ import annotations

from collections.abc import Iterator
import contextlib

from rclpy.parameter import Parameter

from hexapod_msgs_py import names
from hexapod_msgs_py.conversions import step_outcome_from_msg
from hexapod_msgs_py.qos import qos_for_topic
from rosenv import private_node

SPEC = 'minefield:length=3.0,density=4'


class Walk:
    """The four nodes and a probe that listens to the step outcomes."""

    def __init__(self, probe, *, max_steps=4, terrain=SPEC, map_mode='known', **sim):
        """Start terrain, planner, learner and sim nodes on the probe's context.

        ``map_mode='sensed'``: a sensed walk, with the mapping node as a fifth node.
        """
        from hexapod_learner.learner_node import LearnerNode
        from hexapod_planner.planner_node import PlannerNode
        from hexapod_terrain.mapping_node import MappingNode
        from hexapod_terrain.terrain_node import TerrainNode

        self.probe = probe
        self.outcomes = []
        probe.node.create_subscription(
            type(self._outcome_type()), names.STEP_OUTCOME_TOPIC,
            lambda msg: self.outcomes.append(step_outcome_from_msg(msg)),
            qos_for_topic(names.STEP_OUTCOME_TOPIC))
        mode = {'map': map_mode} if map_mode != 'known' else {}
        self.terrain = self.add(TerrainNode, terrain=terrain, seed=4, **mode)
        self.mapping = self.add(MappingNode) if map_mode == 'sensed' else None
        self.planner = self.add(PlannerNode, **mode)
        self.learner = self.add(LearnerNode, method='heuristic', learning=False, **mode)
        self.sim = self.start_sim(max_steps=max_steps, **mode, **sim)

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
        for node in (self.sim, self.learner, self.planner, self.mapping, self.terrain):
            if node is not None:
                self.stop(node)


@contextlib.contextmanager
def running_walk(domain_id: int, **settings) -> Iterator[Walk]:
    """Yield a running four-node graph (see :class:`Walk` for ``settings``); stop it after."""
    with private_node('probe', domain_id=domain_id) as probe:
        graph = Walk(probe, **settings)
        try:
            yield graph
        finally:
            graph.close()
