"""The planner node's route: latched on /hexapod/route and served as GetPlan, in process."""

import math

from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Path
from nav_msgs.srv import GetPlan
import pytest

from hexapod_msgs_py import names
from hexapod_msgs_py.conversions import route_from_msg, yaw_to_quaternion
from hexapod_msgs_py.qos import qos_for_topic
from hexapod_planner.planner_node import PlannerNode
from hexapod_terrain.generators import generate
from hexapod_terrain.messages import publish_terrain

pytestmark = [pytest.mark.ros]


def _publish_terrain(probe, terrain):
    """Publish the terrain's three latched messages from the test node, as the terrain node."""
    return publish_terrain(probe.node, terrain, stamp_ns=1)


def _call(probe, client, request):
    assert client.wait_for_service(timeout_sec=10)
    future = client.call_async(request)
    assert probe.spin_until(future.done, 20)
    return future.result()


def test_route_is_latched_and_served_and_no_route_is_an_empty_plan(ros_probe):
    terrain = generate('dense_minefield:seed=5')
    planner = PlannerNode(context=ros_probe.context)
    ros_probe.executor.add_node(planner)
    try:
        routes = []
        ros_probe.node.create_subscription(Path, names.ROUTE_TOPIC, routes.append,
                                           qos_for_topic(names.ROUTE_TOPIC))
        keep = _publish_terrain(ros_probe, terrain)  # noqa: F841 (publishers must live)
        assert ros_probe.spin_until(lambda: routes, 30)
        segments = route_from_msg(routes[-1])
        assert len(segments) >= 2
        x, y, yaw, _ = segments[0]
        start = terrain.start_pose()
        assert (x, y, yaw) == pytest.approx((start.x, start.y, start.yaw))
        last_x, _, last_yaw, last_length = segments[-1]
        assert last_x + math.cos(last_yaw) * last_length == pytest.approx(terrain.goal_line_x(),
                                                                          abs=0.02)

        client = ros_probe.node.create_client(GetPlan, names.GET_ROUTE_SERVICE)
        request = GetPlan.Request()
        request.start = PoseStamped()
        request.start.header.frame_id = names.MAP_FRAME
        request.start.pose.position.x, request.start.pose.position.y = start.x, start.y
        request.start.pose.orientation = yaw_to_quaternion(0.0)
        request.goal.header.frame_id = names.MAP_FRAME
        request.goal.pose.position.x = 2.5
        served = route_from_msg(_call(ros_probe, client, request).plan)
        assert served and served[-1][0] + math.cos(served[-1][2]) * served[-1][3] == (
            pytest.approx(2.5, abs=0.02))

        request.goal.pose.position.x = 50.0  # beyond the map: no corridor reaches it
        assert _call(ros_probe, client, request).plan.poses == []
        request.start.header.frame_id = 'odom'
        assert _call(ros_probe, client, request).plan.poses == []
    finally:
        ros_probe.executor.remove_node(planner)
        planner.destroy_node()
