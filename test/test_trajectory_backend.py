"""The sim node's ``trajectory`` backend against a small fake joint-trajectory controller.

The test node plays the terrain node and the learner (it publishes the terrain and the
decisions) and a controller: it takes each ``/hexapod/joint_trajectory`` and, while it is
switched on, reports the trajectory's last point on ``/hexapod/joint_states`` a little
later, as joint_trajectory_controller's state would.  A step counts as executed only once
that feedback arrives; without it the step is refused when ``feedback_timeout`` runs out.
"""

import time

from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import OccupancyGrid
import pytest
from sensor_msgs.msg import Image, JointState
from trajectory_msgs.msg import JointTrajectory
from visualization_msgs.msg import MarkerArray

from hexapod_msgs_py import names
from hexapod_msgs_py.conversions import gait_decision_to_msg, step_outcome_from_msg
from hexapod_msgs_py.domain import GaitDecision
from hexapod_msgs_py.legs import index_to_action
from hexapod_msgs_py.qos import qos_for_topic
from hexapod_planner.model import WalkingModel
from hexapod_sim.physics.kinematics import JOINT_NAMES
from hexapod_terrain.generators import generate
from hexapod_terrain.messages import terrain_to_msgs
from rosenv import node_process, wait_for

pytestmark = [pytest.mark.ros, pytest.mark.slow]


class FakeController:
    """Answers each trajectory with its last point as joint states, after ``delay`` seconds."""

    def __init__(self, probe, delay=0.3):
        """Subscribe to the trajectories and advertise the joint states."""
        self.probe, self.delay, self.on = probe, delay, True
        self.trajectories, self.due = [], []
        probe.node.create_subscription(JointTrajectory, names.JOINT_TRAJECTORY_TOPIC,
                                       self._on_trajectory,
                                       qos_for_topic(names.JOINT_TRAJECTORY_TOPIC))
        self.states = probe.node.create_publisher(JointState, names.JOINT_STATES_TOPIC,
                                                  qos_for_topic(names.JOINT_STATES_TOPIC))
        probe.node.create_timer(0.05, self._report)

    def _on_trajectory(self, msg):
        self.trajectories.append(msg)
        if self.on:
            self.due.append((time.monotonic() + self.delay, msg))

    def _report(self):
        while self.due and self.due[0][0] <= time.monotonic():
            _, msg = self.due.pop(0)
            state = JointState(name=list(msg.joint_names),
                               position=list(msg.points[-1].positions))
            state.header.stamp = self.probe.node.get_clock().now().to_msg()
            self.states.publish(state)


def test_a_step_is_executed_once_the_controller_reports_its_end(ros_probe, ros_domain):
    terrain = generate('minefield:length=2.5,density=4', seed=4)
    model = WalkingModel(terrain)
    with node_process('hexapod_sim.sim_node', '-p', 'backend:=trajectory',
                      '-p', 'feedback_timeout:=1.5', '-p', 'step_duration:=0.5',
                      domain_id=ros_domain) as sim:
        controller = FakeController(ros_probe)
        outcomes = []
        ros_probe.node.create_subscription(
            DiagnosticArray, names.STEP_OUTCOME_TOPIC,
            lambda msg: outcomes.append(step_outcome_from_msg(msg)),
            qos_for_topic(names.STEP_OUTCOME_TOPIC))
        keep = [ros_probe.node.create_publisher(t, topic, qos_for_topic(topic))
                for t, topic in zip((OccupancyGrid, Image, MarkerArray),
                                    (names.FOOTPRINT_MAP_TOPIC, names.ELEVATION_TOPIC,
                                     names.MARKERS_TOPIC))]
        for publisher, msg in zip(keep, terrain_to_msgs(terrain, stamp_ns=1_000)):
            publisher.publish(msg)
        decisions = ros_probe.node.create_publisher(DiagnosticArray, names.GAIT_DECISION_TOPIC,
                                                    qos_for_topic(names.GAIT_DECISION_TOPIC))
        assert wait_for(lambda: outcomes and decisions.get_subscription_count() > 0,
                        ros_probe, 30), sim.lines
        assert wait_for(lambda: controller.states.get_subscription_count() > 0, ros_probe)

        state = model.initial_state()

        def decide(outcome):
            best = max((t for t in model.evaluate_all(state) if t.moved),
                       key=lambda t: t.advance)
            decisions.publish(gait_decision_to_msg(GaitDecision(
                step=int(outcome.extras['next_step']),
                stamp_ns=int(outcome.extras['next_stamp_ns']), lift=index_to_action(best.action),
                targets=model.feet_points(best.next_state), body_advance=best.advance,
                method='heuristic', margin=best.margin)))
            return best

        # With the controller on: the trajectory goes out first, the outcome follows its
        # feedback, and the new stance is where the trajectory ends.
        seen = len(outcomes)
        best = decide(outcomes[-1])
        assert wait_for(lambda: len(outcomes) > seen, ros_probe, 20), sim.lines
        executed = outcomes[-1]
        assert executed.executed and executed.step == 0, (executed, sim.lines)
        assert len(controller.trajectories) == 1
        trajectory = controller.trajectories[0]
        assert tuple(trajectory.joint_names) == JOINT_NAMES
        assert len(trajectory.points) > 2
        last = trajectory.points[-1].time_from_start
        assert last.sec + last.nanosec * 1e-9 == pytest.approx(0.5)
        for actual, expected in zip(executed.feet, model.feet_points(best.next_state)):
            assert actual == pytest.approx(expected, abs=1e-6)

        # With the controller silent: nothing moves, and the step is refused with the reason
        # once the timeout has run out.
        controller.on = False
        state = best.next_state
        seen = len(outcomes)
        started = time.monotonic()
        decide(executed)
        assert wait_for(lambda: len(outcomes) > seen, ros_probe, 20), sim.lines
        refused = outcomes[-1]
        assert time.monotonic() - started >= 1.4
        assert not refused.executed and refused.step == 1
        assert 'no joint states' in refused.reason, refused.reason
        assert refused.feet == executed.feet
        assert len(controller.trajectories) == 2
        assert sim.running
