"""The mapping node: the robot's own map, fused from the simulator's sensors as it walks.

A thin adapter over :class:`hexapod_terrain.mapping.online.OnlineMap` (``map:=sensed``).  It
subscribes to the sensors' messages of each stance (``/hexapod/detections``,
``/hexapod/scan_footprint``, ``/hexapod/depth_points``) and the stance feet
(``/hexapod/footholds``), fuses every complete sweep, and publishes the footprint map the
controller walks on, on the topics the terrain node uses with full knowledge
(``/terrain/footprint_map``, ``/terrain/elevation``, ``/terrain/markers``, latched), stamped
with the sweep's stance, plus the mine probability (``/terrain/mine_probability``,
``nav_msgs/OccupancyGrid`` 0-100, -1 never swept).

Of the terrain node's truth topics (``/sim/truth/*``) it reads what a survey gives before the
walk and nothing else: the grid's size and resolution, the start pose, the goal line and the
walk epoch; :func:`~hexapod_terrain.mapping.sensed_map.blank_grid` drops the truth's cells,
heights and mines before anything is fused.  Each new walk epoch starts a new map.

A malformed message (NaN, wrong fields, another frame than ``map``) is logged and dropped;
the node keeps running.
"""

from __future__ import annotations

from typing import Any, Callable, Sequence

from geometry_msgs.msg import PolygonStamped, PoseArray
from nav_msgs.msg import OccupancyGrid
from rclpy.node import Node
from sensor_msgs.msg import Image, PointCloud2
from visualization_msgs.msg import MarkerArray

from hexapod_msgs_py import names
from hexapod_msgs_py.conversions import (footholds_from_msg, occupancy_grid_to_msg,
                                         stamp_from_msg, stamp_to_msg)
from hexapod_msgs_py.conversions.sensing import (depth_from_msg, detections_from_msg,
                                                 footprint_from_msg)
from hexapod_msgs_py.node_tools import declare_params, Param, param_values, run_node, \
    startup_parameter
from hexapod_msgs_py.qos import latched_qos, qos_for_topic
from .grid import Terrain
from .mapping import DetectorModel, SensedMapConfig
from .mapping.online import OnlineMap
from .messages import terrain_to_msgs, TerrainAssembler

PARAMS = (
    Param('prior_density', 16.0, 'expected mines per m^2 of unswept ground (the survey; sets '
          "the map's prior)", minimum=0.0, maximum=1000.0),
    Param('max_mine_radius', 0.06, 'largest mine radius the field may hold (the survey), m',
          minimum=0.0, maximum=0.5),
    Param('risk_per_foothold', 1e-4, 'bound on the probability of a true mine within the '
          'safety margin of a foot pad', minimum=1e-12, maximum=0.5),
    Param('detection_probability', 0.98, "the detector's Pd as the map assumes it",
          minimum=0.0, maximum=1.0),
    Param('position_sigma', 0.01, "the detector's position noise per axis as the map "
          'assumes it, m', minimum=0.0, maximum=1.0),
    Param('false_alarm_rate', 0.5, "the detector's false alarms per m^2 and sweep as the map "
          'assumes it', minimum=0.0, maximum=1000.0),
    Param('radius_sigma', 0.005, "the detector's radius estimate noise as the map assumes "
          'it, m', minimum=0.0, maximum=1.0),
)


def map_config(values: dict[str, Any]) -> SensedMapConfig:
    """Return the map settings of the parameter values (ValueError names a bad one)."""
    model = DetectorModel(detection_probability=values['detection_probability'],
                          position_sigma=values['position_sigma'],
                          false_alarm_rate=values['false_alarm_rate'],
                          radius_sigma=values['radius_sigma'])
    return SensedMapConfig(detector=model, prior_density=values['prior_density'],
                           risk_per_foothold=values['risk_per_foothold'],
                           max_mine_radius=values['max_mine_radius'])


class MappingNode(Node):
    """Publishes the map fused from the sensors' messages (see the module docstring)."""

    def __init__(self, **kwargs: Any) -> None:
        """Declare parameters, wire the sensors' topics and the map's publishers."""
        super().__init__('mapping_node', **kwargs)
        declare_params(self, PARAMS, self._on_params)
        self.values = param_values(self, PARAMS)
        with startup_parameter('risk_per_foothold'):
            config = map_config(self.values)
        self.core = OnlineMap(config)
        qos = latched_qos()
        self.grid_pub = self.create_publisher(OccupancyGrid, names.FOOTPRINT_MAP_TOPIC, qos)
        self.elevation_pub = self.create_publisher(Image, names.ELEVATION_TOPIC, qos)
        self.markers_pub = self.create_publisher(MarkerArray, names.MARKERS_TOPIC, qos)
        self.probability_pub = self.create_publisher(OccupancyGrid, names.MINE_PROBABILITY_TOPIC,
                                                     qos)
        self.survey = TerrainAssembler(truth=True)
        self.survey.subscribe(self, self._on_survey)
        self._subscribe(PointCloud2, names.DETECTIONS_TOPIC, 'detections',
                        lambda msg: detections_from_msg(msg))
        self._subscribe(PolygonStamped, names.SCAN_FOOTPRINT_TOPIC, 'footprint',
                        lambda msg: footprint_from_msg(msg))
        self._subscribe(PointCloud2, names.DEPTH_POINTS_TOPIC, 'depth',
                        lambda msg: depth_from_msg(msg))
        self.create_subscription(PoseArray, names.FOOTHOLDS_TOPIC, self._on_footholds,
                                 qos_for_topic(names.FOOTHOLDS_TOPIC))
        #: Sweeps fused and maps published in this epoch.
        self.sweeps = 0

    def _on_params(self, changes: dict[str, Any]) -> str:
        changed = sorted(k for k, v in changes.items() if v != self.values.get(k))
        if changed:
            return (f'{", ".join(changed)}: the map of a walk is built with one set of '
                    'settings; set them in the shared parameter file and restart the graph')
        return ''

    def _subscribe(self, msg_type: type, topic: str, kind: str,
                   parse: Callable[[Any], Any]) -> None:
        """Subscribe to one sensor topic: parse, hand the part to the core, publish."""
        def receive(msg: Any) -> None:
            try:
                value = parse(msg)
            except ValueError as error:
                self.get_logger().error(f'dropped a malformed message on {topic}: {error}')
                return
            if self.core.add(kind, stamp_from_msg(msg.header.stamp), value):
                self._publish()
        self.create_subscription(msg_type, topic, receive, qos_for_topic(topic))

    def _on_survey(self, terrain: Terrain) -> None:
        if not self.survey.new_walk:
            return
        self.core.start_epoch(terrain, self.survey.epoch_ns)
        self.sweeps = 0
        self.get_logger().info(
            f'walk epoch {self.survey.epoch_ns / 1e9:.3f} s: a new map of '
            f'{terrain.cols}x{terrain.rows} cells at {terrain.resolution} m (the survey: grid, '
            'start and goal only)')

    def _on_footholds(self, msg: PoseArray) -> None:
        try:
            feet = footholds_from_msg(msg)
        except ValueError as error:
            self.get_logger().error(f'dropped malformed footholds: {error}')
            return
        if self.core.add_feet(stamp_from_msg(msg.header.stamp), feet):
            self._publish()

    def _publish(self) -> None:
        """Publish the map after a fused sweep: the footprint map's three topics, the probability."""  # noqa: E501 (one-line summary; shortening would reword it)
        terrain = self.core.terrain()
        stamp, epoch = self.core.stamp_ns, self.core.epoch_ns
        grid, elevation, markers = terrain_to_msgs(terrain, stamp_ns=stamp, epoch_ns=epoch)
        self.grid_pub.publish(grid)
        self.elevation_pub.publish(elevation)
        self.markers_pub.publish(markers)
        origin = (terrain.origin.x, terrain.origin.y, terrain.origin.yaw)
        probability = occupancy_grid_to_msg(self.core.probability_percent(),
                                            resolution=terrain.resolution, origin=origin,
                                            stamp_ns=stamp)
        probability.info.map_load_time = stamp_to_msg(epoch)
        self.probability_pub.publish(probability)
        self.sweeps += 1
        if self.sweeps == 1 or self.sweeps % 20 == 0:
            self.get_logger().info(f'map of sweep {self.sweeps}: {len(terrain.mines)} reported '
                                   'mines kept')


def main(args: Sequence[str] | None = None) -> int:
    """Run the mapping node (``ros2 run hexapod_terrain mapping_node``)."""
    return run_node(MappingNode, args, name='mapping_node', description=__doc__,
                    params=PARAMS)


if __name__ == '__main__':
    raise SystemExit(main())
