"""The mapping node in process: sweeps in, the sensed map out, bad messages dropped."""

from __future__ import annotations

from geometry_msgs.msg import PolygonStamped, PoseArray
from nav_msgs.msg import OccupancyGrid
import numpy as np
import pytest
from sensor_msgs.msg import Image, PointCloud2
from visualization_msgs.msg import MarkerArray

from hexapod_msgs_py import names
from hexapod_msgs_py.conversions import footholds_to_msg
from hexapod_msgs_py.conversions.sensing import depth_to_msg, detections_to_msg, footprint_to_msg
from hexapod_msgs_py.qos import qos_for_topic
from hexapod_terrain.generators import generate
from hexapod_terrain.grid import CellClass
from hexapod_terrain.messages import terrain_from_msgs, terrain_to_msgs, terrain_topics
from rosenv import private_node

pytestmark = pytest.mark.ros


def _publishers(node, topics):
    return {topic: node.create_publisher(msg_type, topic, qos_for_topic(topic))
            for topic, msg_type in topics}


def test_mapping_node_publishes_the_sensed_map_and_drops_bad_sweeps(ros_domain):
    from hexapod_terrain.mapping_node import MappingNode

    truth = generate('minefield:length=2.0,density=4', seed=3)
    with private_node('probe', domain_id=ros_domain) as probe:
        node = MappingNode(context=probe.context)
        probe.executor.add_node(node)
        try:
            heard = {names.FOOTPRINT_MAP_TOPIC: [], names.ELEVATION_TOPIC: [],
                     names.MARKERS_TOPIC: [], names.MINE_PROBABILITY_TOPIC: []}
            for topic, msg_type in ((names.FOOTPRINT_MAP_TOPIC, OccupancyGrid),
                                    (names.ELEVATION_TOPIC, Image),
                                    (names.MARKERS_TOPIC, MarkerArray),
                                    (names.MINE_PROBABILITY_TOPIC, OccupancyGrid)):
                probe.node.create_subscription(msg_type, topic, heard[topic].append,
                                               qos_for_topic(topic))
            now = probe.node.get_clock().now().nanoseconds
            pubs = _publishers(probe.node, [(t, m) for t, _, m in terrain_topics(truth=True)])
            for (topic, _, _), msg in zip(terrain_topics(truth=True),
                                          terrain_to_msgs(truth, stamp_ns=now)):
                pubs[topic].publish(msg)
            assert probe.spin_until(lambda: node.core.epoch_ns == now, 10)
            sensors = _publishers(probe.node, [(names.DETECTIONS_TOPIC, PointCloud2),
                                               (names.DEPTH_POINTS_TOPIC, PointCloud2)])
            sensors.update(_publishers(probe.node, [(names.SCAN_FOOTPRINT_TOPIC, PolygonStamped),
                                                    (names.FOOTHOLDS_TOPIC, PoseArray)]))
            start = truth.start_pose()
            strip = [(start.x + 0.35, start.y - 0.5), (start.x + 0.9, start.y - 0.5),
                     (start.x + 0.9, start.y + 0.5), (start.x + 0.35, start.y + 0.5)]
            x, y = np.meshgrid(np.arange(start.x - 0.4, start.x + 1.0, 0.02),
                               np.arange(start.y - 0.5, start.y + 0.5, 0.02))

            def sweep(stamp, reports, frame='map'):
                sensors[names.DETECTIONS_TOPIC].publish(
                    detections_to_msg(reports, stamp_ns=stamp, frame_id=frame))
                sensors[names.SCAN_FOOTPRINT_TOPIC].publish(footprint_to_msg(strip,
                                                                             stamp_ns=stamp))
                sensors[names.DEPTH_POINTS_TOPIC].publish(
                    depth_to_msg(x, y, np.zeros(x.shape), stamp_ns=stamp))

            report = (start.x + 0.6, start.y, 0.0, 0.03, 0.9)
            sweep(now + 1, [report])
            assert probe.spin_until(lambda: heard[names.MINE_PROBABILITY_TOPIC]
                                    and heard[names.MARKERS_TOPIC], 10)
            grid = heard[names.FOOTPRINT_MAP_TOPIC][-1]
            assert grid.info.map_load_time.sec == now // 10**9  # the truth's walk epoch
            sensed = terrain_from_msgs(grid, heard[names.ELEVATION_TOPIC][-1],
                                       heard[names.MARKERS_TOPIC][-1])
            assert [(round(m.x, 3), round(m.y, 3)) for m in sensed.mines] == [
                (round(report[0], 3), round(report[1], 3))]
            assert sensed.classes[sensed.cell_of(report[0], report[1])] == CellClass.MINE
            assert sensed.classes[sensed.cell_of(start.x + 1.5, start.y)] == CellClass.UNKNOWN
            # None of the truth's mines is in the map: only what was reported.
            assert len(truth.mines) > 1
            grid_msg = heard[names.MINE_PROBABILITY_TOPIC][-1]
            probability = np.array(grid_msg.data).reshape(grid_msg.info.height,
                                                          grid_msg.info.width)
            # One report puts most of a mine's probability on the cells around it (its
            # position error spreads it; the cells may share it four ways).
            row, col = sensed.cell_of(report[0], report[1])
            near = probability[row - 2:row + 3, col - 2:col + 3]
            assert near.min() >= 0 and near.sum() > 50 and probability.min() == -1

            # A NaN report, clouds in another frame or with wrong fields: logged and dropped,
            # nothing fused.
            cloud = detections_to_msg([report], stamp_ns=now + 2)
            cloud.data = np.full(5, np.nan, dtype='<f4').tobytes()
            sensors[names.DETECTIONS_TOPIC].publish(cloud)
            sweep(now + 3, [report], frame='odom')
            wrong = depth_to_msg(x, y, np.zeros(x.shape), stamp_ns=now + 3)
            wrong.fields[2].name = 'elevation'  # not the depth cloud's x, y, z
            sensors[names.DEPTH_POINTS_TOPIC].publish(wrong)
            probe.spin_for(0.5)
            assert node.core.stamp_ns == now + 1 and len(heard[names.MINE_PROBABILITY_TOPIC]) == 1
            # A good sweep with its stance feet is fused and published.
            feet = [(start.x + dx, start.y + dy, 0.0) for dx in (0.3, 0.0, -0.3)
                    for dy in (-0.15, 0.15)]
            sensors[names.FOOTHOLDS_TOPIC].publish(footholds_to_msg(feet, stamp_ns=now + 4))
            sweep(now + 4, [])
            assert probe.spin_until(lambda: len(heard[names.MINE_PROBABILITY_TOPIC]) == 2, 10)
            assert node.core.stamp_ns == now + 4
        finally:
            node.destroy_node()
