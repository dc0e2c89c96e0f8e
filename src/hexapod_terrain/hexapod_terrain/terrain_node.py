"""The terrain node: publishes the footprint map, elevation and markers; serves GetMap/LoadMap.

A thin adapter: the terrain comes from :mod:`hexapod_terrain.generators` (a map_server YAML
file or a generator spec), its messages from :mod:`hexapod_terrain.messages`.

Topics (transient-local, so a late subscriber still gets them): ``/terrain/footprint_map``,
``/terrain/elevation``, ``/terrain/markers``.  Services: ``/terrain/get_map``
(``nav_msgs/srv/GetMap``), ``/terrain/load_map`` (``nav_msgs/srv/LoadMap``: ``map_url`` is a
YAML path, a ``file://`` URL of one, or a generator spec; a bad one is refused, the old
terrain stays, and the reason is logged and returned in the response map's
``header.frame_id``; a good one also becomes the ``terrain`` parameter) and
``/hexapod/reset_episode`` (``std_srvs/srv/Trigger``: the walk starts again; refused with the
reason while the previous reset is still in progress, so that every call gets an answer).

Every map this node publishes on purpose (at start, on LoadMap, on a change of its
parameters, on reset_episode) begins a new walk epoch: the footprint map's
``info.map_load_time`` is set to the new stamp, and every node that sees it restarts the walk
from the start pose (see :mod:`hexapod_terrain.map_guard` and docs/wire.md).

The node also listens to its own topics (:mod:`hexapod_terrain.epoch_guard`): a map of a
newer walk epoch that it did not publish, and whose content differs from its terrain, is
answered at once by republishing its terrain as a still newer epoch, so a forged epoch
cannot lock the terrain node out; its own epochs always lie after every epoch it has seen.

With ``map:=sensed`` the node publishes the same three messages on ``/sim/truth/*``
instead, which only the simulator reads (its physics and its sensors); the controller's
``/terrain/*`` then come from the mapping node (:mod:`hexapod_terrain.mapping_node`), and
epochs are opened here as before (the mapping node takes them from the truth's map).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import OccupancyGrid
from nav_msgs.srv import GetMap, LoadMap
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile
from sensor_msgs.msg import Image
from std_srvs.srv import Trigger
from visualization_msgs.msg import MarkerArray

from hexapod_msgs_py import names
from hexapod_msgs_py.node_tools import declare_params, Param, run_node, startup_parameter
from hexapod_msgs_py.qos import latched_qos, qos_for_topic
from .epoch_guard import EpochGuard, RESET_TIMEOUT_S, SERVICE_QUEUE_DEPTH, walk_epoch_of
from .files import path_from_url
from .generators import default_terrain_path, load_terrain_arg
from .grid import Pose2D, Terrain
from .map_mode import is_sensed, MAP_PARAM
from .messages import terrain_to_msgs, terrain_topics, TerrainAssembler
from .walk_bounds import check_walk

PARAMS = (
    Param('terrain', '', 'map_server YAML file or generator spec (e.g. minefield:seed=3); '
          "'' is the embedded default course; LoadMap sets it to the map it loaded"),
    Param('seed', 7, 'seed of a generated terrain', minimum=0, maximum=2 ** 31 - 1),
    Param('start', '', "start pose override 'X,Y[,YAW]' (m, rad) inside the map; '' keeps the "
          "terrain's"),
    Param('goal_x', float('inf'), 'goal line override x (m), ahead of the start; inf keeps the '
          "terrain's", minimum=-1e6, maximum=float('inf')),
    MAP_PARAM,
)


def load_from_values(values: dict[str, Any]) -> Terrain:
    """Build the terrain the parameters describe (ValueError/OSError with the reason)."""
    start = Pose2D.parse(values['start']) if values['start'] else None
    goal = values['goal_x'] if values['goal_x'] != float('inf') else None
    spec = values['terrain'] or str(default_terrain_path())
    return check_walk(load_terrain_arg(spec, start=start, goal_x=goal, seed=values['seed']))


def _missing_file(map_url: str) -> bool:
    """Return whether ``map_url`` (path or file:// URL) names a YAML file that is not there."""
    try:
        path = path_from_url(map_url)
    except ValueError:
        return False  # load_terrain_arg refuses it with the reason
    return path.endswith(('.yaml', '.yml')) and not Path(path).exists()


class TerrainNode(Node):
    """Publishes one terrain at a time and swaps it on LoadMap."""

    def __init__(self, **kwargs: Any) -> None:
        """Declare parameters, load and publish the terrain, offer the map services."""
        super().__init__('terrain_node', **kwargs)
        declare_params(self, PARAMS, self._on_params)
        qos = latched_qos()
        #: map:=sensed: the truth goes to the simulator only (module docstring).
        self.sensed = is_sensed({'map': self.get_parameter('map').value})
        topics = [topic for topic, _, _ in terrain_topics(truth=self.sensed)]
        self.grid_pub = self.create_publisher(OccupancyGrid, topics[0], qos)
        self.elevation_pub = self.create_publisher(Image, topics[1], qos)
        self.markers_pub = self.create_publisher(MarkerArray, topics[2], qos)
        # A deep request queue: a burst of calls is answered (refused), not dropped.
        services = QoSProfile(depth=SERVICE_QUEUE_DEPTH)
        self.create_service(GetMap, names.GET_MAP_SERVICE, self._get_map, qos_profile=services)
        self.create_service(LoadMap, names.LOAD_MAP_SERVICE, self._load_map,
                            qos_profile=services)
        self.create_service(Trigger, names.RESET_EPISODE_SERVICE, self._reset_episode,
                            qos_profile=services)
        self.epochs = EpochGuard()
        # The node's own topics, as every other node assembles them: foreign epochs show up.
        self.assembler = TerrainAssembler(truth=self.sensed)
        self.assembler.subscribe(self, self._on_topic_terrain)
        self.create_subscription(DiagnosticArray, names.STEP_OUTCOME_TOPIC, self._on_outcome,
                                 qos_for_topic(names.STEP_OUTCOME_TOPIC))
        self.terrain: Terrain | None = None
        self.messages: tuple[Any, Any, Any] | None = None
        self.stamp_ns: int | None = None
        #: The terrain already loaded for a parameter change in progress (LoadMap's own).
        self._loaded: Terrain | None = None
        values = {p.name: self.get_parameter(p.name).value for p in PARAMS}
        with startup_parameter('start'):
            Pose2D.parse(values['start']) if values['start'] else None
        with startup_parameter('terrain'):
            terrain = load_from_values(values)
        self.publish(terrain)

    def publish(self, terrain: Terrain) -> None:
        """Make ``terrain`` current and publish its messages: one new stamp, a new walk epoch."""
        stamp = self.epochs.next_epoch(self.get_clock().now().nanoseconds)
        self.stamp_ns = stamp
        self.messages = terrain_to_msgs(terrain, stamp_ns=stamp, epoch_ns=stamp)
        self.terrain = terrain
        grid, elevation, markers = self.messages
        self.grid_pub.publish(grid)
        self.elevation_pub.publish(elevation)
        self.markers_pub.publish(markers)
        self.get_logger().info(
            f'terrain {terrain.name!r}: {terrain.cols}x{terrain.rows} cells '
            f'at {terrain.resolution} m, '
            f'{len(terrain.mines)} mines, start {terrain.start_pose()}, '
            f'goal x={terrain.goal_line_x():.2f}')

    def _on_params(self, changes: dict[str, Any]) -> str:
        if 'map' in changes and changes['map'] != self.get_parameter('map').value:
            return ('map: the graph walks one kind of map (known or sensed), chosen at start; '
                    'restart the graph to change it')
        if self._loaded is not None:
            return ''  # LoadMap records the terrain it has just published
        values = {p.name: self.get_parameter(p.name).value for p in PARAMS}
        values.update(changes)
        if set(changes) <= {'map'}:
            return ''  # the same map mode: nothing to reload
        try:
            terrain = load_from_values(values)
        except (ValueError, OSError) as error:
            return str(error)
        self.publish(terrain)
        return ''

    def _on_topic_terrain(self, terrain: Terrain) -> None:
        epoch, stamp = self.assembler.epoch_ns, self.assembler.stamp_ns
        if not self.epochs.is_foreign(stamp, epoch, self.assembler.new_walk, terrain,
                                      self.terrain):
            return
        self.get_logger().warning(
            f'a map of walk epoch {epoch / 1e9:.3f} s that this node did not publish opened a '
            f'new walk on {names.FOOTPRINT_MAP_TOPIC}; re-asserting terrain '
            f'{self.terrain.name!r} as a newer walk epoch')
        self.publish(self.terrain)

    def _on_outcome(self, msg: DiagnosticArray) -> None:
        self.epochs.note_outcome_epoch(walk_epoch_of(msg))

    def _reset_episode(self, request: Any, response: Any) -> Any:
        busy = self.epochs.reset_in_progress(self.get_clock().now().nanoseconds)
        if busy:
            response.success, response.message = False, busy
            self.get_logger().info(f'reset_episode refused: {busy}')
            return response
        self.publish(self.terrain)
        self.epochs.reset_started(self.stamp_ns, RESET_TIMEOUT_S)
        response.success = True
        response.message = (f'walk reset: terrain {self.terrain.name!r} republished as a new walk '
                            'epoch; the sim puts the robot at the start pose, the planner and '
                            'the learner start the walk again (tables kept)')
        self.get_logger().info(response.message)
        return response

    def _get_map(self, request: Any, response: Any) -> Any:
        response.map = self.messages[0]
        return response

    def _load_map(self, request: Any, response: Any) -> Any:
        values = {p.name: self.get_parameter(p.name).value for p in PARAMS}
        values['terrain'] = request.map_url
        if _missing_file(request.map_url):
            return self._refuse(response, response.RESULT_MAP_DOES_NOT_EXIST,
                                f'{request.map_url}: no such map file')
        try:
            terrain = load_from_values(values)
        except FileNotFoundError as error:
            return self._refuse(response, response.RESULT_MAP_DOES_NOT_EXIST, str(error))
        except (ValueError, OSError) as error:
            return self._refuse(response, response.RESULT_INVALID_MAP_DATA, str(error))
        self.publish(terrain)
        # Keep the parameter equal to what is loaded, so that a later change of seed or
        # start reloads this map, not the old one.
        self._loaded = terrain
        try:
            self.set_parameters([Parameter('terrain', value=request.map_url)])
        finally:
            self._loaded = None
        response.map = self.messages[0]
        response.result = response.RESULT_SUCCESS
        return response

    def _refuse(self, response: Any, code: int, reason: str) -> Any:
        self.get_logger().error(f'LoadMap refused, the current terrain stays: {reason}')
        response.result = code
        response.map.header.frame_id = f'error: {reason}'[:1000]
        return response


def main(args: Sequence[str] | None = None) -> int:
    """Run the terrain node (``ros2 run hexapod_terrain terrain_node``)."""
    return run_node(TerrainNode, args, name='terrain_node', description=__doc__,
                    params=PARAMS)


if __name__ == '__main__':
    raise SystemExit(main())
