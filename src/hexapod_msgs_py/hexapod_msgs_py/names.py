"""Every topic name, service name and frame id of the workspace, in one place.

Topics (the ``qos`` column names the function of :mod:`hexapod_msgs_py.qos`):

=========================== =================================== ======= =========
topic                       type                                qos     frame
=========================== =================================== ======= =========
/terrain/footprint_map      nav_msgs/msg/OccupancyGrid          latched map
/terrain/elevation          sensor_msgs/msg/Image (32FC1)       latched map
/terrain/markers            visualization_msgs/msg/MarkerArray  latched map
/hexapod/footholds          geometry_msgs/msg/PoseArray         state   map
/hexapod/leg_state          diagnostic_msgs/msg/DiagnosticArray state   map
/hexapod/admissible_actions diagnostic_msgs/msg/DiagnosticArray state   base_link
/hexapod/gait_decision      diagnostic_msgs/msg/DiagnosticArray step    map
/hexapod/step_outcome       diagnostic_msgs/msg/DiagnosticArray step    map
/hexapod/odom               nav_msgs/msg/Odometry               sensor  odom
/hexapod/joint_states       sensor_msgs/msg/JointState          sensor  (none)
/robot_description          std_msgs/msg/String                 latched (none)
/tf                         tf2_msgs/msg/TFMessage              tf      (each)
/tf_static                  tf2_msgs/msg/TFMessage              latched (each)
/hexapod/joint_trajectory   trajectory_msgs/msg/JointTrajectory sensor  base_link
/hexapod/route              nav_msgs/msg/Path                   latched map
=========================== =================================== ======= =========

``/tf`` and ``/tf_static`` are published where ``tf2_msgs`` is installed (a full ROS
install; :data:`OPTIONAL_INTERFACE_PACKAGES`) and always written into the recording.

The footprint map holds 0 for a safe cell, 100 for a forbidden one (a mine and its
safety disc) and -1 for unknown.  The elevation image is aligned cell for cell with the
grid, row 0 being grid row 0 (the lowest ``y``), the same order as ``OccupancyGrid.data``.
The footholds are six poses in leg order whose ``header.stamp`` is the stance stamp.
The route holds two poses per straight segment, its start and its end, both with the
segment's heading; where two segments meet the robot turns in place (same position, new
heading).  An empty route means that no route exists.

Services:

========================= =====================
service                   type
========================= =====================
/terrain/get_map          nav_msgs/srv/GetMap
/terrain/load_map         nav_msgs/srv/LoadMap
/hexapod/decide_now       std_srvs/srv/Trigger
/hexapod/save_tables      std_srvs/srv/Trigger
/hexapod/reset_episode    std_srvs/srv/Trigger
/hexapod/set_learning     std_srvs/srv/SetBool
/hexapod/get_route        nav_msgs/srv/GetPlan
========================= =====================

Frames (REP 105): ``map`` (the terrain), ``odom`` (the walk's dead-reckoning origin),
``base_link`` (the body), and one foot frame per leg, the URDF's ``R1_foot_link`` ..
``L3_foot_link`` (the centre of the foot sphere), as TF names them:

>>> foot_frame('L2')
'L2_foot_link'
>>> topic_spec(LEG_STATE_TOPIC).type_name
'diagnostic_msgs/msg/DiagnosticArray'
"""

from __future__ import annotations

from dataclasses import dataclass

from hexapod_msgs_py.legs import leg_index, LEG_NAMES

# Topics.
FOOTPRINT_MAP_TOPIC: str = '/terrain/footprint_map'
ELEVATION_TOPIC: str = '/terrain/elevation'
MARKERS_TOPIC: str = '/terrain/markers'
FOOTHOLDS_TOPIC: str = '/hexapod/footholds'
LEG_STATE_TOPIC: str = '/hexapod/leg_state'
ADMISSIBLE_ACTIONS_TOPIC: str = '/hexapod/admissible_actions'
GAIT_DECISION_TOPIC: str = '/hexapod/gait_decision'
STEP_OUTCOME_TOPIC: str = '/hexapod/step_outcome'
ODOM_TOPIC: str = '/hexapod/odom'
JOINT_STATES_TOPIC: str = '/hexapod/joint_states'
ROBOT_DESCRIPTION_TOPIC: str = '/robot_description'
TF_TOPIC: str = '/tf'
TF_STATIC_TOPIC: str = '/tf_static'
JOINT_TRAJECTORY_TOPIC: str = '/hexapod/joint_trajectory'
#: The robot's own sensors (sim_node): detector reports, the swept ground, depth samples.
DETECTIONS_TOPIC: str = '/hexapod/detections'
SCAN_FOOTPRINT_TOPIC: str = '/hexapod/scan_footprint'
DEPTH_POINTS_TOPIC: str = '/hexapod/depth_points'
ROUTE_TOPIC: str = '/hexapod/route'
#: The robot's own map (mapping_node, ``map:=sensed``): the mine probability, 0-100.
MINE_PROBABILITY_TOPIC: str = '/terrain/mine_probability'
#: The ground truth in sensing mode (terrain_node -> sim_node only): the field the sim's
#: physics and sensors are built on; no controller node subscribes to it.
TRUTH_FOOTPRINT_MAP_TOPIC: str = '/sim/truth/footprint_map'
TRUTH_ELEVATION_TOPIC: str = '/sim/truth/elevation'
TRUTH_MARKERS_TOPIC: str = '/sim/truth/markers'
#: The topics only a sensed walk (``map:=sensed``) publishes.
SENSED_WALK_TOPICS: tuple[str, ...] = (MINE_PROBABILITY_TOPIC, TRUTH_FOOTPRINT_MAP_TOPIC,
                                       TRUTH_ELEVATION_TOPIC, TRUTH_MARKERS_TOPIC)

#: Interface packages of the table that a pip install may lack (a full ROS install has them).
OPTIONAL_INTERFACE_PACKAGES: tuple[str, ...] = ('tf2_msgs',)

# Services.
GET_MAP_SERVICE: str = '/terrain/get_map'
LOAD_MAP_SERVICE: str = '/terrain/load_map'
DECIDE_NOW_SERVICE: str = '/hexapod/decide_now'
SAVE_TABLES_SERVICE: str = '/hexapod/save_tables'
RESET_EPISODE_SERVICE: str = '/hexapod/reset_episode'
SET_LEARNING_SERVICE: str = '/hexapod/set_learning'
GET_ROUTE_SERVICE: str = '/hexapod/get_route'

# Frames.
MAP_FRAME: str = 'map'
ODOM_FRAME: str = 'odom'
BASE_FRAME: str = 'base_link'

#: ``hardware_id`` of every DiagnosticStatus the workspace publishes.
HARDWARE_ID: str = 'hexapod'


def foot_frame(leg: str) -> str:
    """Return the TF frame id of the foot of leg ``leg`` (``'R1'`` -> ``'R1_foot_link'``)."""
    leg_index(leg)
    return f'{leg}_foot_link'


#: Foot frame ids in leg order.
FOOT_FRAMES: tuple[str, ...] = tuple(foot_frame(leg) for leg in LEG_NAMES)


@dataclass(frozen=True)
class TopicSpec:
    """One row of the wire table of topics."""

    name: str
    #: Interface name as ``ros2 topic list -t`` prints it, ``pkg/msg/Type``.
    type_name: str
    #: ``'latched'``, ``'state'``, ``'step'``, ``'sensor'`` or ``'tf'``: the QoS function of
    #: :mod:`hexapod_msgs_py.qos`.
    qos: str
    #: Frame of ``header.frame_id`` (empty for a message without a header).
    frame_id: str
    #: One line on what the topic carries.
    description: str


@dataclass(frozen=True)
class ServiceSpec:
    """One row of the wire table of services."""

    name: str
    #: Interface name, ``pkg/srv/Type``.
    type_name: str
    description: str


TOPICS: tuple[TopicSpec, ...] = (
    TopicSpec(FOOTPRINT_MAP_TOPIC, 'nav_msgs/msg/OccupancyGrid', 'latched', MAP_FRAME,
              'where a foot may stand: 0 safe, 100 forbidden, -1 unknown'),
    TopicSpec(ELEVATION_TOPIC, 'sensor_msgs/msg/Image', 'latched', MAP_FRAME,
              'terrain height per grid cell, 32FC1, rows in OccupancyGrid order'),
    TopicSpec(MARKERS_TOPIC, 'visualization_msgs/msg/MarkerArray', 'latched', MAP_FRAME,
              'mines as red cylinders for RViz'),
    TopicSpec(FOOTHOLDS_TOPIC, 'geometry_msgs/msg/PoseArray', 'state', MAP_FRAME,
              'six current foot positions in leg order, stamped with the stance'),
    TopicSpec(LEG_STATE_TOPIC, 'diagnostic_msgs/msg/DiagnosticArray', 'state', MAP_FRAME,
              'the 12-D state: p and r per leg, with the feet and body in map coordinates'),
    TopicSpec(ADMISSIBLE_ACTIONS_TOPIC, 'diagnostic_msgs/msg/DiagnosticArray', 'state',
              BASE_FRAME, 'the safe actions of the stance with their predicted advance'),
    TopicSpec(GAIT_DECISION_TOPIC, 'diagnostic_msgs/msg/DiagnosticArray', 'step', MAP_FRAME,
              'which legs lift, their targets, and which method decided'),
    TopicSpec(STEP_OUTCOME_TOPIC, 'diagnostic_msgs/msg/DiagnosticArray', 'step', MAP_FRAME,
              'what the undercarriage did with the decision'),
    TopicSpec(ODOM_TOPIC, 'nav_msgs/msg/Odometry', 'sensor', ODOM_FRAME,
              'body pose odom -> base_link and forward speed'),
    TopicSpec(JOINT_STATES_TOPIC, 'sensor_msgs/msg/JointState', 'sensor', '',
              'joint angles of the 18 leg joints'),
    TopicSpec(ROBOT_DESCRIPTION_TOPIC, 'std_msgs/msg/String', 'latched', '',
              'URDF of the walker'),
    TopicSpec(TF_TOPIC, 'tf2_msgs/msg/TFMessage', 'tf', '',
              'odom -> base_link and the 18 leg joints of each stance'),
    TopicSpec(TF_STATIC_TOPIC, 'tf2_msgs/msg/TFMessage', 'latched', '',
              'map -> odom and the fixed foot joints'),
    TopicSpec(JOINT_TRAJECTORY_TOPIC, 'trajectory_msgs/msg/JointTrajectory', 'sensor',
              BASE_FRAME, 'the planned motion of the 18 joints for each executed step'),
    TopicSpec(ROUTE_TOPIC, 'nav_msgs/msg/Path', 'latched', MAP_FRAME,
              'the planned route: start and end pose of each straight segment'),
    TopicSpec(DETECTIONS_TOPIC, 'sensor_msgs/msg/PointCloud2', 'sensor', MAP_FRAME,
              "the mine detector's reports at each stance: x, y, z, radius, confidence"),
    TopicSpec(SCAN_FOOTPRINT_TOPIC, 'geometry_msgs/msg/PolygonStamped', 'sensor', MAP_FRAME,
              'the ground the mine detector swept at each stance'),
    TopicSpec(DEPTH_POINTS_TOPIC, 'sensor_msgs/msg/PointCloud2', 'sensor', MAP_FRAME,
              "the depth sensor's elevation samples at each stance: x, y, z"),
    TopicSpec(MINE_PROBABILITY_TOPIC, 'nav_msgs/msg/OccupancyGrid', 'latched', MAP_FRAME,
              'the sensed mine probability per cell, 0-100, -1 never swept (map:=sensed)'),
    TopicSpec(TRUTH_FOOTPRINT_MAP_TOPIC, 'nav_msgs/msg/OccupancyGrid', 'latched', MAP_FRAME,
              "the truth's footprint map, for the simulator only (map:=sensed)"),
    TopicSpec(TRUTH_ELEVATION_TOPIC, 'sensor_msgs/msg/Image', 'latched', MAP_FRAME,
              "the truth's elevation, for the simulator only (map:=sensed)"),
    TopicSpec(TRUTH_MARKERS_TOPIC, 'visualization_msgs/msg/MarkerArray', 'latched', MAP_FRAME,
              "the truth's mines, start and goal, for the simulator only (map:=sensed)"),
)

SERVICES: tuple[ServiceSpec, ...] = (
    ServiceSpec(GET_MAP_SERVICE, 'nav_msgs/srv/GetMap', 'the current footprint map'),
    ServiceSpec(LOAD_MAP_SERVICE, 'nav_msgs/srv/LoadMap', 'load a terrain file by URL or path'),
    ServiceSpec(DECIDE_NOW_SERVICE, 'std_srvs/srv/Trigger', 'decide for the current stance now'),
    ServiceSpec(SAVE_TABLES_SERVICE, 'std_srvs/srv/Trigger', 'write the learned tables to disk'),
    ServiceSpec(RESET_EPISODE_SERVICE, 'std_srvs/srv/Trigger',
                'start the walk again from the start pose (terrain_node: a new walk epoch)'),
    ServiceSpec(SET_LEARNING_SERVICE, 'std_srvs/srv/SetBool', 'switch learning on or off'),
    ServiceSpec(GET_ROUTE_SERVICE, 'nav_msgs/srv/GetPlan',
                'plan a route from a start pose to the goal line x of the goal pose'),
)


def topic_spec(name: str) -> TopicSpec:
    """Return the wire-table row of topic ``name``; ValueError for a topic not in the table."""
    for spec in TOPICS:
        if spec.name == name:
            return spec
    raise ValueError(f'topic: {name!r} is not one of the workspace topics')
