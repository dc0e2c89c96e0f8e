"""The terrain and planner nodes as processes, exercised from a test node over real topics.

One terrain node serves the module: the planner test runs first, on its start-up map; the
terrain node's own test comes last, since it loads another map.
"""

import math
from types import SimpleNamespace

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray
from nav_msgs.msg import OccupancyGrid
from nav_msgs.srv import GetMap, LoadMap
import pytest
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter
from sensor_msgs.msg import Image
from visualization_msgs.msg import MarkerArray

from hexapod_msgs_py import names
from hexapod_msgs_py.conversions import (admissible_actions_from_msg, footholds_to_msg,
                                         leg_state_from_msg, step_outcome_to_msg)
from hexapod_msgs_py.domain import StepOutcome
from hexapod_msgs_py.qos import qos_for_topic
from hexapod_planner.model import WalkingModel
from hexapod_terrain.generators import generate
from hexapod_terrain.messages import terrain_from_msgs
from rosenv import claim_domain_id, node_process, private_node, wait_for

pytestmark = [pytest.mark.ros, pytest.mark.slow]

SPEC = 'minefield:length=3.0,density=4'


def _collect(probe, msg_type, topic, store):
    probe.node.create_subscription(msg_type, topic, store.append, qos_for_topic(topic))


def _call(probe, client, request, timeout=20.0):
    assert client.wait_for_service(timeout_sec=timeout), f'{client.srv_name} never appeared'
    future = client.call_async(request)
    assert wait_for(future.done, probe, timeout)
    return future.result()


@pytest.fixture(scope='module')
def terrain_node():
    """Run one terrain node on SPEC for the module, with a test node in its private domain."""
    lease = claim_domain_id()
    try:
        with private_node('probe', domain_id=lease.domain_id) as probe, \
                node_process('hexapod_terrain.terrain_node', '-p', f'terrain:={SPEC}',
                             '-p', 'seed:=4', domain_id=lease.domain_id) as proc:
            yield SimpleNamespace(probe=probe, proc=proc, domain_id=lease.domain_id)
    finally:
        lease.release()


def test_planner_publishes_leg_state_of_each_stance_and_drops_bad_input(terrain_node):
    ros_probe = terrain_node.probe
    with node_process('hexapod_planner.planner_node',
                      domain_id=terrain_node.domain_id) as planner:
        model = WalkingModel(generate(SPEC, seed=4))
        state = model.initial_state()
        states, actions = [], []
        _collect(ros_probe, DiagnosticArray, names.LEG_STATE_TOPIC, states)
        _collect(ros_probe, DiagnosticArray, names.ADMISSIBLE_ACTIONS_TOPIC, actions)
        feet_pub = ros_probe.node.create_publisher(PoseArray, names.FOOTHOLDS_TOPIC,
                                                   qos_for_topic(names.FOOTHOLDS_TOPIC))
        outcome_pub = ros_probe.node.create_publisher(DiagnosticArray, names.STEP_OUTCOME_TOPIC,
                                                      qos_for_topic(names.STEP_OUTCOME_TOPIC))

        def publish_stance(step, stamp, state, feet=None):
            pose = model.body_pose(state)
            feet_pub.publish(footholds_to_msg(feet or model.feet_points(state), stamp_ns=stamp))
            outcome_pub.publish(step_outcome_to_msg(StepOutcome(
                step=max(step - 1, 0), stamp_ns=stamp, executed=step > 0,
                reason='' if step else 'reset: initial stance', body_advance=0.0,
                predicted_advance=0.0, margin=model.margin(state), feet=model.feet_points(state),
                extras={'next_step': str(step), 'next_stamp_ns': str(stamp),
                        'body_x': repr(pose.x), 'body_y': repr(pose.y),
                        'body_yaw': repr(pose.yaw)})))

        publish_stance(0, 1_000, state)
        assert wait_for(lambda: states and actions, ros_probe, 30), planner.lines
        leg_state = leg_state_from_msg(states[-1])
        p, r = model.leg_state(state)
        assert leg_state.step == 0 and leg_state.stamp_ns == 1_000
        assert leg_state.p == pytest.approx(p) and leg_state.r == pytest.approx(r)
        admissible = admissible_actions_from_msg(actions[-1])
        assert admissible.step == 0
        assert [a for a, _ in admissible.actions] == list(model.admissible_actions(state))

        # A malformed stance (a NaN foot) is dropped with a log line; the node keeps going.
        bad = list(model.feet_points(state))
        bad[2] = (math.nan, 0.0, 0.0)
        feet_pub.publish(_raw_footholds(bad, 2_000))
        ros_probe.spin_for(1.0)
        assert len(states) == 1 and planner.running

        step = model.step(state, max(model.evaluate_all(state), key=lambda t: t.advance).action)
        publish_stance(1, 3_000, step.next_state)
        assert wait_for(lambda: len(states) >= 2, ros_probe, 20), planner.lines
        second = leg_state_from_msg(states[-1])
        assert (second.step, second.stamp_ns) == (1, 3_000)
        assert second.r == pytest.approx(model.leg_state(step.next_state)[1])
        assert any('dropped footholds' in line for line in planner.lines)


def test_terrain_node_latches_serves_and_refuses_bad_files(terrain_node, tmp_path):
    ros_probe, proc = terrain_node.probe, terrain_node.proc
    grids, images, markers = [], [], []
    get_map = ros_probe.node.create_client(GetMap, names.GET_MAP_SERVICE)
    load_map = ros_probe.node.create_client(LoadMap, names.LOAD_MAP_SERVICE)
    assert get_map.wait_for_service(timeout_sec=20)
    # Subscribing only now: transient-local delivery to a late subscriber.
    _collect(ros_probe, OccupancyGrid, names.FOOTPRINT_MAP_TOPIC, grids)
    _collect(ros_probe, Image, names.ELEVATION_TOPIC, images)
    _collect(ros_probe, MarkerArray, names.MARKERS_TOPIC, markers)
    assert wait_for(lambda: grids and images and markers, ros_probe), proc.lines
    expected = generate(SPEC, seed=4)
    terrain = terrain_from_msgs(grids[-1], images[-1], markers[-1])
    assert (terrain.classes == 0).tolist() == (expected.classes == 0).tolist()
    assert len(terrain.mines) == len(expected.mines) > 0
    assert terrain.start_pose().x == pytest.approx(expected.start_pose().x)
    assert grids[-1].header.frame_id == names.MAP_FRAME
    assert set(grids[-1].data) <= {0, 100}

    served = _call(ros_probe, get_map, GetMap.Request())
    assert list(served.map.data) == list(grids[-1].data)

    bad = tmp_path / 'bad.yaml'
    bad.write_text('image: nowhere.png\nresolution: 0\n')
    refused = _call(ros_probe, load_map, LoadMap.Request(map_url=str(bad)))
    assert refused.result != LoadMap.Response.RESULT_SUCCESS
    assert 'bad.yaml' in refused.map.header.frame_id
    missing = _call(ros_probe, load_map, LoadMap.Request(map_url=str(tmp_path / 'no.yaml')))
    assert missing.result == LoadMap.Response.RESULT_MAP_DOES_NOT_EXIST
    still = _call(ros_probe, get_map, GetMap.Request())
    assert list(still.map.data) == list(grids[-1].data)
    assert proc.running

    loaded = _call(ros_probe, load_map, LoadMap.Request(map_url='flat:length=2.0'))
    assert loaded.result == LoadMap.Response.RESULT_SUCCESS
    assert wait_for(lambda: len(grids) >= 2 and grids[-1].info.width != grids[0].info.width,
                    ros_probe)
    assert set(grids[-1].data) == {0}

    params = ros_probe.node.create_client(SetParameters, '/terrain_node/set_parameters')
    answer = _call(ros_probe, params, SetParameters.Request(
        parameters=[Parameter('seed', value=-3).to_parameter_msg()]))
    assert not answer.results[0].successful and 'seed' in answer.results[0].reason
    assert proc.running


def _raw_footholds(points, stamp):
    """Build a PoseArray by hand, bypassing the validating conversion (for bad input)."""
    from geometry_msgs.msg import Pose

    from hexapod_msgs_py.conversions import header_to_msg
    msg = PoseArray(header=header_to_msg(stamp, names.MAP_FRAME))
    for x, y, z in points:
        pose = Pose()
        pose.position.x, pose.position.y, pose.position.z = float(x), float(y), float(z)
        pose.orientation.w = 1.0
        msg.poses.append(pose)
    return msg
