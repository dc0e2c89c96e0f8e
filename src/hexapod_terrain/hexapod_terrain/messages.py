"""A terrain as the three standard messages of the terrain topics, and back (no node).

The terrain node publishes, all with the same stamp (the time the terrain was loaded):

* ``nav_msgs/OccupancyGrid`` on ``/terrain/footprint_map``: 0 safe, 100 forbidden, -1 unknown;
* ``sensor_msgs/Image`` (32FC1) on ``/terrain/elevation``, aligned with the grid;
* ``visualization_msgs/MarkerArray`` on ``/terrain/markers``: the mines (namespace ``mines``),
  the start pose (an ARROW in namespace ``start``) and the goal line (a LINE_STRIP in
  namespace ``goal``), so that RViz shows them and every node learns them from the wire;
  and the terrain's name (its file or generator spec) as a TEXT_VIEW_FACING marker in
  namespace ``name`` over the start, so that the nodes' logs name the terrain they walk on.

:class:`TerrainAssembler` lets a node rebuild the :class:`Terrain` once all three messages of
one stamp have arrived, whatever order the latched topics deliver them in, and applies the
monotonic map-safety rule of :mod:`hexapod_terrain.map_guard`: the footprint map's
``info.map_load_time`` is the walk epoch, and within one epoch a new map may add forbidden
cells but never clear one.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Protocol

import numpy as np

from .grid import CellClass, Mine, Pose2D, Terrain
from .map_guard import MapGuard, MapVerdict

START_NAMESPACE = 'start'
GOAL_NAMESPACE = 'goal'
NAME_NAMESPACE = 'name'


def terrain_to_msgs(terrain: Terrain, *, stamp_ns: int,
                    epoch_ns: int | None = None) -> tuple[Any, Any, Any]:
    """Return ``(OccupancyGrid, Image, MarkerArray)`` of a terrain, all stamped ``stamp_ns``.

    ``epoch_ns`` (default: ``stamp_ns``) is the walk epoch, the grid's ``info.map_load_time``.
    """
    from geometry_msgs.msg import Point, Pose, Vector3
    from std_msgs.msg import ColorRGBA
    from visualization_msgs.msg import Marker

    from hexapod_msgs_py.conversions import (elevation_to_msg, header_to_msg, mines_to_msg,
                                             occupancy_grid_to_msg, stamp_to_msg,
                                             yaw_to_quaternion)
    origin = (terrain.origin.x, terrain.origin.y, terrain.origin.yaw)
    grid = occupancy_grid_to_msg(terrain.occupancy(), resolution=terrain.resolution,
                                 origin=origin, stamp_ns=stamp_ns)
    grid.info.map_load_time = stamp_to_msg(stamp_ns if epoch_ns is None else epoch_ns)
    elevation = elevation_to_msg(terrain.elevation, stamp_ns=stamp_ns)
    markers = mines_to_msg([(m.x, m.y, m.radius) for m in terrain.mines], stamp_ns=stamp_ns)
    header = header_to_msg(stamp_ns, 'map')
    start = terrain.start_pose()
    markers.markers.append(Marker(
        header=header, ns=START_NAMESPACE, id=0, type=Marker.ARROW, action=Marker.ADD,
        pose=Pose(position=Point(x=start.x, y=start.y, z=0.02),
                  orientation=yaw_to_quaternion(start.yaw)),
        scale=Vector3(x=0.3, y=0.04, z=0.04), color=ColorRGBA(r=0.1, g=0.4, b=1.0, a=1.0)))
    goal_x = terrain.goal_line_x()
    _, height = terrain.size_m
    markers.markers.append(Marker(
        header=header, ns=GOAL_NAMESPACE, id=0, type=Marker.LINE_STRIP, action=Marker.ADD,
        pose=Pose(orientation=yaw_to_quaternion(0.0)),
        points=[Point(x=goal_x, y=terrain.origin.y, z=0.01),
                Point(x=goal_x, y=terrain.origin.y + height, z=0.01)],
        scale=Vector3(x=0.02), color=ColorRGBA(r=0.0, g=0.8, b=0.0, a=1.0)))
    if terrain.name:
        markers.markers.append(Marker(
            header=header, ns=NAME_NAMESPACE, id=0, type=Marker.TEXT_VIEW_FACING,
            action=Marker.ADD, text=terrain.name,
            pose=Pose(position=Point(x=start.x, y=start.y, z=0.3),
                      orientation=yaw_to_quaternion(0.0)),
            scale=Vector3(z=0.06), color=ColorRGBA(r=1.0, g=1.0, b=1.0, a=1.0)))
    return grid, elevation, markers


def terrain_from_msgs(grid_msg: Any, elevation_msg: Any, markers_msg: Any, *,
                      name: str = 'from-topics') -> Terrain:
    """Rebuild a terrain from its three messages; ValueError when they do not fit together.

    Forbidden cells come back as OBSTACLE, except cells inside a mine marker (MINE).  The
    terrain is named by its ``name`` marker, else ``name``.
    """
    from hexapod_msgs_py.conversions import (elevation_from_msg, mines_from_msg,
                                             occupancy_grid_from_msg, quaternion_to_yaw)
    grid = occupancy_grid_from_msg(grid_msg)
    elevation = elevation_from_msg(elevation_msg)
    if elevation.shape != grid.cells.shape:
        raise ValueError(f'elevation: shape {elevation.shape} does not match the footprint map '
                         f'{grid.cells.shape}')
    classes = np.full(grid.cells.shape, CellClass.OBSTACLE, dtype=np.uint8)
    classes[grid.cells == 0] = CellClass.SAFE
    classes[grid.cells < 0] = CellClass.UNKNOWN
    start, goal_x = None, None
    for marker in markers_msg.markers:
        if marker.ns == START_NAMESPACE and marker.action == marker.ADD:
            p = marker.pose.position
            start = Pose2D(float(p.x), float(p.y), quaternion_to_yaw(marker.pose.orientation))
        elif marker.ns == GOAL_NAMESPACE and marker.action == marker.ADD and marker.points:
            goal_x = float(marker.points[0].x)
        elif marker.ns == NAME_NAMESPACE and marker.action == marker.ADD and marker.text:
            name = marker.text
    for value, field in ((start and start.x, 'start.x'), (goal_x, 'goal x')):
        if value is not None and not math.isfinite(value):
            raise ValueError(f'markers: {field} is not finite ({value!r})')
    mines = tuple(Mine(x, y, r) for x, y, r in mines_from_msg(markers_msg))
    terrain = Terrain(grid.resolution, Pose2D(*grid.origin), classes, elevation, mines=mines,
                      start=start, goal_x=goal_x, name=name)
    forbidden = classes != CellClass.SAFE
    terrain.mark_mines()
    # A mine marker never makes a cell safe, and never hides unknown ground.
    terrain.classes[~forbidden] = CellClass.SAFE
    terrain.classes[grid.cells < 0] = CellClass.UNKNOWN
    return terrain


class TerrainSource(Protocol):
    """The terrain a node receives, as its core object reads it (a :class:`TerrainAssembler`)."""

    @property
    def terrain(self) -> Terrain | None:
        """The current terrain."""

    @property
    def stamp_ns(self) -> int | None:
        """Stamp of the newest complete terrain received (adopted or not)."""

    @property
    def epoch_ns(self) -> int | None:
        """The walk epoch of the current terrain."""

    @property
    def new_walk(self) -> bool:
        """Whether the current terrain began a new walk epoch."""


class TerrainAssembler:
    """Keeps the latest terrain messages and yields a Terrain when one stamp's three are in.

    Each complete set passes the node's :class:`~hexapod_terrain.map_guard.MapGuard`
    (``union=True`` for the simulator's interlock); :attr:`verdict` says what happened to the
    last one, :attr:`new_walk` whether the current terrain began a new walk epoch.
    """

    def __init__(self, *, union: bool = False, sensed: bool = False,
                 truth: bool = False) -> None:
        """Start with nothing received.

        ``sensed``: the maps are the robot's own, guarded as such (:class:`MapGuard`);
        ``truth``: assemble the ground truth's topics (``/sim/truth/*``, the simulator's in a
        sensed walk) instead of ``/terrain/*``.
        """
        self._latest: dict[str, Any] = {}
        self.guard = MapGuard(union=union, sensed=sensed)
        self.truth = truth
        #: Stamp of the newest complete set received (adopted or not).
        self.stamp_ns: int | None = None
        self.terrain: Terrain | None = None
        self.verdict: MapVerdict | None = None
        #: Why the set completed by the last :meth:`add` was (partly) refused, or ''.
        self.refusal = ''

    @property
    def epoch_ns(self) -> int | None:
        """The walk epoch of the current terrain (the map's ``info.map_load_time``)."""
        return self.guard.epoch_ns

    @property
    def new_walk(self) -> bool:
        """Whether the last adopted map began a new walk epoch."""
        return self.verdict is not None and self.verdict.new_walk

    def subscribe(self, node: Any, on_terrain: Callable[[Terrain], None],
                  on_refused: Callable[[], None] | None = None) -> None:
        """Subscribe ``node`` to the terrain topics; call ``on_terrain`` with each new terrain.

        A malformed message is logged on the node and dropped; the previous terrain stays.
        A map refused by the monotonic rule is logged as an error, then ``on_refused`` is
        called (:attr:`stamp_ns` is the refused map's: stances may name it).
        """
        from hexapod_msgs_py.qos import qos_for_topic

        def receive(kind: str, msg: Any) -> None:
            self.refusal = ''
            try:
                terrain = self.add(kind, msg, now_ns=node.get_clock().now().nanoseconds)
            except ValueError as error:
                node.get_logger().error(f'dropped a malformed terrain message ({kind}): {error}')
                return
            if self.refusal:
                node.get_logger().error(f'refused a new map: {self.refusal}')
            if terrain is not None:
                on_terrain(terrain)
            elif self.refusal and on_refused is not None:
                on_refused()

        for topic, kind, msg_type in terrain_topics(truth=self.truth):
            node.create_subscription(msg_type, topic, lambda msg, k=kind: receive(k, msg),
                                     qos_for_topic(topic))

    def add(self, kind: str, msg: Any, *, now_ns: int | None = None) -> Terrain | None:
        """Store a message of ``kind`` ('grid', 'elevation', 'markers'); return a new Terrain or None.

        None also when the set is complete but the map guard kept the current terrain
        (:attr:`verdict` says why), and when its stamp or walk epoch lies more than
        :data:`~hexapod_msgs_py.validation.MAX_STAMP_AHEAD_NS` ahead of ``now_ns`` (the
        receiver's clock; not checked when None): a map from the future would make every
        real map look older, so it is refused like any other stamp from the future
        (:attr:`refusal` says so).  Raises ValueError (and keeps the previous terrain) when
        the messages are malformed.
        """  # noqa: E501 (summary line; shortening would reword it)
        from hexapod_msgs_py.conversions import stamp_from_msg
        from hexapod_msgs_py.validation import check_stamp_not_ahead

        if kind not in ('grid', 'elevation', 'markers'):
            raise ValueError(f'kind: expected grid, elevation or markers, got {kind!r}')
        self._latest[kind] = msg
        if len(self._latest) < 3:
            return None
        stamps = {stamp_from_msg(self._latest['grid'].header.stamp),
                  stamp_from_msg(self._latest['elevation'].header.stamp)}
        marker_stamps = {stamp_from_msg(m.header.stamp) for m in self._latest['markers'].markers}
        if len(stamps) != 1 or not marker_stamps <= stamps:
            return None
        stamp = stamps.pop()
        if stamp == self.stamp_ns:
            return None
        epoch = stamp_from_msg(self._latest['grid'].info.map_load_time)
        if now_ns is not None:
            try:
                check_stamp_not_ahead(stamp, now_ns, 'map header.stamp')
                check_stamp_not_ahead(epoch, now_ns, 'map info.map_load_time (walk epoch)')
            except ValueError as error:
                self.refusal = f'{error}; the current terrain stays'
                return None
        terrain = terrain_from_msgs(self._latest['grid'], self._latest['elevation'],
                                    self._latest['markers'])
        self.stamp_ns = stamp
        self.verdict = self.guard.admit(terrain, epoch)
        self.refusal = self.verdict.refused
        if not self.verdict.changed and not self.verdict.new_walk:
            return None
        self.terrain = self.verdict.terrain
        return self.terrain


def terrain_topics(*, truth: bool = False) -> tuple[tuple[str, str, type], ...]:
    """Return ``(topic, kind, message type)`` of the three latched terrain topics, in order.

    ``truth``: the ground truth's topics of a sensed walk (``/sim/truth/*``).
    """
    from nav_msgs.msg import OccupancyGrid
    from sensor_msgs.msg import Image
    from visualization_msgs.msg import MarkerArray

    from hexapod_msgs_py import names
    if truth:
        return ((names.TRUTH_FOOTPRINT_MAP_TOPIC, 'grid', OccupancyGrid),
                (names.TRUTH_ELEVATION_TOPIC, 'elevation', Image),
                (names.TRUTH_MARKERS_TOPIC, 'markers', MarkerArray))
    return ((names.FOOTPRINT_MAP_TOPIC, 'grid', OccupancyGrid),
            (names.ELEVATION_TOPIC, 'elevation', Image),
            (names.MARKERS_TOPIC, 'markers', MarkerArray))


def publish_terrain(node: Any, terrain: Terrain, *, stamp_ns: int) -> list[Any]:
    """Publish a terrain's three latched messages from ``node``, as the terrain node does.

    Returns the publishers: keep them alive for late subscribers to get the latched values.
    """
    from hexapod_msgs_py.qos import qos_for_topic

    publishers = []
    for (topic, _, msg_type), msg in zip(terrain_topics(),
                                         terrain_to_msgs(terrain, stamp_ns=stamp_ns)):
        publisher = node.create_publisher(msg_type, topic, qos_for_topic(topic))
        publisher.publish(msg)
        publishers.append(publisher)
    return publishers
