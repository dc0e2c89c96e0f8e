"""Hostile and careless input to the planner, learner, sim and terrain nodes (in-process).

Each node runs on the test's private Context next to a probe node that plays the rest of the
graph; one executor spins them all, so an exception in a callback fails the test.
"""

from __future__ import annotations

import time

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray
from nav_msgs.msg import OccupancyGrid
import pytest
from sensor_msgs.msg import Image
from visualization_msgs.msg import MarkerArray

from hexapod_msgs_py import names
from hexapod_msgs_py.conversions import (footholds_to_msg, leg_state_from_msg,
                                         step_outcome_to_msg)
from hexapod_msgs_py.domain import StepOutcome
from hexapod_msgs_py.qos import qos_for_topic
from hexapod_planner.model import WalkingModel
from hexapod_terrain.generators import generate
from hexapod_terrain.messages import terrain_to_msgs
from rosenv import private_node

pytestmark = pytest.mark.ros

SPEC = 'minefield:length=2.5,density=4'
FAR_FUTURE_NS = (2 ** 31 - 1) * 10 ** 9


@pytest.fixture(scope='module')
def terrain():
    """Return the generated terrain of these tests."""
    return generate(SPEC, seed=4)


@pytest.fixture(scope='module')
def model(terrain):
    """Return its walking model."""
    return WalkingModel(terrain)


class Graph:
    """A probe node that publishes what the other nodes of the graph would, and listens."""

    def __init__(self, probe):
        """Create the publishers and collectors on the probe node."""
        self.probe = probe
        node = probe.node
        self.terrain_pubs = [
            node.create_publisher(t, topic, qos_for_topic(topic)) for t, topic in (
                (OccupancyGrid, names.FOOTPRINT_MAP_TOPIC), (Image, names.ELEVATION_TOPIC),
                (MarkerArray, names.MARKERS_TOPIC))]
        self.feet_pub = node.create_publisher(PoseArray, names.FOOTHOLDS_TOPIC,
                                              qos_for_topic(names.FOOTHOLDS_TOPIC))
        self.outcome_pub = node.create_publisher(DiagnosticArray, names.STEP_OUTCOME_TOPIC,
                                                 qos_for_topic(names.STEP_OUTCOME_TOPIC))
        self.leg_pub = node.create_publisher(DiagnosticArray, names.LEG_STATE_TOPIC,
                                             qos_for_topic(names.LEG_STATE_TOPIC))
        self.decision_pub = node.create_publisher(DiagnosticArray, names.GAIT_DECISION_TOPIC,
                                                  qos_for_topic(names.GAIT_DECISION_TOPIC))
        self.received: dict[str, list] = {}
        for topic, msg_type in ((names.LEG_STATE_TOPIC, DiagnosticArray),
                                (names.GAIT_DECISION_TOPIC, DiagnosticArray),
                                (names.STEP_OUTCOME_TOPIC, DiagnosticArray),
                                (names.FOOTHOLDS_TOPIC, PoseArray)):
            store = self.received.setdefault(topic, [])
            node.create_subscription(msg_type, topic, store.append, qos_for_topic(topic))

    def add(self, factory, **overrides):
        """Create a node of ``factory`` on the probe's context and spin it with the probe."""
        from rclpy.parameter import Parameter
        node = factory(context=self.probe.context, parameter_overrides=[
            Parameter(name, value=value) for name, value in overrides.items()])
        self.probe.executor.add_node(node)
        return node

    def publish_terrain(self, terrain, stamp_ns, epoch_ns=None):
        """Publish a terrain's three messages, as the terrain node would."""
        msgs = terrain_to_msgs(terrain, stamp_ns=stamp_ns, epoch_ns=epoch_ns)
        for pub, msg in zip(self.terrain_pubs, msgs):
            pub.publish(msg)

    def publish_stance(self, model, state, *, step, stamp_ns, terrain_stamp_ns=None):
        """Publish a stance as the sim would: the outcome naming it, then its footholds."""
        pose = model.body_pose(state)
        extras = {'next_step': str(step), 'next_stamp_ns': str(stamp_ns),
                  'body_x': repr(pose.x), 'body_y': repr(pose.y), 'body_yaw': repr(pose.yaw)}
        if terrain_stamp_ns is not None:
            extras['terrain_stamp_ns'] = str(terrain_stamp_ns)
        self.outcome_pub.publish(step_outcome_to_msg(StepOutcome(
            step=max(step - 1, 0), stamp_ns=stamp_ns, executed=step > 0,
            reason='' if step else 'reset: initial stance', body_advance=0.0,
            predicted_advance=0.0, margin=model.margin(state), feet=model.feet_points(state),
            extras=extras)))
        self.feet_pub.publish(footholds_to_msg(model.feet_points(state), stamp_ns=stamp_ns))

    def spin_until(self, predicate, timeout=15.0):
        """Spin every node until ``predicate()`` holds."""
        return self.probe.spin_until(predicate, timeout)


def _now_ns():
    return time.time_ns()


def _leg_states(graph):
    return [leg_state_from_msg(m) for m in graph.received[names.LEG_STATE_TOPIC]]


def test_planner_survives_a_negative_stamp_and_a_far_future_stance(ros_domain, model, terrain):
    from hexapod_planner.planner_node import PlannerNode
    with private_node('probe', domain_id=ros_domain) as probe:
        graph = Graph(probe)
        planner = graph.add(PlannerNode)
        graph.publish_terrain(terrain, 1_000)
        state = model.initial_state()
        assert graph.spin_until(lambda: planner.model is not None)
        # stamp.sec = -1 cannot even be built by the validating conversion: build it by hand.
        bad = footholds_to_msg(model.feet_points(state), stamp_ns=5)
        bad.header.stamp = Time(sec=-1, nanosec=0)
        graph.feet_pub.publish(bad)
        # A stance stamped 2^31-1 s: it would make every real stance look old.
        graph.publish_stance(model, state, step=0, stamp_ns=FAR_FUTURE_NS)
        probe.spin_for(0.5)
        first = _now_ns()
        graph.publish_stance(model, state, step=0, stamp_ns=first)
        assert graph.spin_until(lambda: any(s.stamp_ns == first for s in _leg_states(graph)))
        transition = max(model.evaluate_all(state), key=lambda t: t.advance)
        second = _now_ns()
        graph.publish_stance(model, transition.next_state, step=1, stamp_ns=second)
        assert graph.spin_until(lambda: any(s.stamp_ns == second for s in _leg_states(graph)))
        assert all(s.stamp_ns != FAR_FUTURE_NS for s in _leg_states(graph))
        planner.destroy_node()


def test_a_far_future_leg_state_or_outcome_does_not_stall_the_learner(ros_domain, model, terrain):
    from hexapod_learner.learner_node import LearnerNode
    from hexapod_msgs_py.conversions import gait_decision_from_msg, leg_state_to_msg
    from hexapod_msgs_py.domain import LegState

    def leg_state(state, step, stamp):
        p, r = model.leg_state(state)
        pose = model.body_pose(state)
        return leg_state_to_msg(LegState(step=step, stamp_ns=stamp, p=p, r=r,
                                         feet=model.feet_points(state),
                                         body=(pose.x, pose.y, pose.yaw)))

    with private_node('probe', domain_id=ros_domain) as probe:
        graph = Graph(probe)
        learner = graph.add(LearnerNode, method='heuristic', learning=False)
        graph.publish_terrain(terrain, 1_000)
        assert graph.spin_until(lambda: learner.model is not None)
        state = model.initial_state()
        graph.leg_pub.publish(leg_state(state, 0, FAR_FUTURE_NS))
        graph.outcome_pub.publish(step_outcome_to_msg(StepOutcome(
            step=0, stamp_ns=FAR_FUTURE_NS, executed=True, reason='', body_advance=0.0,
            predicted_advance=0.0, margin=0.05, feet=model.feet_points(state))))
        probe.spin_for(0.5)
        decisions = graph.received[names.GAIT_DECISION_TOPIC]
        assert not decisions and learner.loop.stance is None
        now = _now_ns()
        graph.leg_pub.publish(leg_state(state, 0, now))
        assert graph.spin_until(lambda: decisions)
        assert gait_decision_from_msg(decisions[-1]).stamp_ns == now
        learner.destroy_node()
