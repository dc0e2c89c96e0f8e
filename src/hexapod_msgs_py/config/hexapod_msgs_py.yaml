# The wire table of the hexapod workspace, installed to share/hexapod_msgs_py/config/ so an
# install can be checked without Python (the source of truth is hexapod_msgs_py/names.py; a
# test keeps the two equal).
#   qos latched: reliable, transient local, keep last 1 (a late subscriber gets the value)
#   qos state:   reliable, transient local, keep last 1 (the current stance only)
#   qos step:    reliable, transient local, keep last 10 (decisions, outcomes; stale ones dropped)
#   qos sensor:  reliable, volatile, keep last 10 (odometry, joint states, joint trajectory)
#   qos tf:      reliable, volatile, keep last 100 (tf2's /tf profile)
topics:
  /terrain/footprint_map:      {type: nav_msgs/msg/OccupancyGrid, qos: latched, frame: map}
  /terrain/elevation:          {type: sensor_msgs/msg/Image, qos: latched, frame: map}
  /terrain/markers:            {type: visualization_msgs/msg/MarkerArray, qos: latched, frame: map}
  /hexapod/footholds:          {type: geometry_msgs/msg/PoseArray, qos: state, frame: map}
  /hexapod/leg_state:          {type: diagnostic_msgs/msg/DiagnosticArray, qos: state, frame: map}
  /hexapod/admissible_actions: {type: diagnostic_msgs/msg/DiagnosticArray, qos: state, frame: base_link}
  /hexapod/gait_decision:      {type: diagnostic_msgs/msg/DiagnosticArray, qos: step, frame: map}
  /hexapod/step_outcome:       {type: diagnostic_msgs/msg/DiagnosticArray, qos: step, frame: map}
  /hexapod/odom:               {type: nav_msgs/msg/Odometry, qos: sensor, frame: odom}
  /hexapod/joint_states:       {type: sensor_msgs/msg/JointState, qos: sensor, frame: ''}
  /robot_description:          {type: std_msgs/msg/String, qos: latched, frame: ''}
  /tf:                         {type: tf2_msgs/msg/TFMessage, qos: tf, frame: ''}
  /tf_static:                  {type: tf2_msgs/msg/TFMessage, qos: latched, frame: ''}
  /hexapod/joint_trajectory:   {type: trajectory_msgs/msg/JointTrajectory, qos: sensor, frame: base_link}
  /hexapod/route:              {type: nav_msgs/msg/Path, qos: latched, frame: map}
  /hexapod/detections:         {type: sensor_msgs/msg/PointCloud2, qos: sensor, frame: map}
  /hexapod/scan_footprint:     {type: geometry_msgs/msg/PolygonStamped, qos: sensor, frame: map}
  /hexapod/depth_points:       {type: sensor_msgs/msg/PointCloud2, qos: sensor, frame: map}
  /terrain/mine_probability:   {type: nav_msgs/msg/OccupancyGrid, qos: latched, frame: map}
  /sim/truth/footprint_map:    {type: nav_msgs/msg/OccupancyGrid, qos: latched, frame: map}
  /sim/truth/elevation:        {type: sensor_msgs/msg/Image, qos: latched, frame: map}
  /sim/truth/markers:          {type: visualization_msgs/msg/MarkerArray, qos: latched, frame: map}
services:
  /terrain/get_map:       nav_msgs/srv/GetMap
  /terrain/load_map:      nav_msgs/srv/LoadMap
  /hexapod/decide_now:    std_srvs/srv/Trigger
  /hexapod/save_tables:   std_srvs/srv/Trigger
  /hexapod/reset_episode: std_srvs/srv/Trigger
  /hexapod/set_learning:  std_srvs/srv/SetBool
  /hexapod/get_route:     nav_msgs/srv/GetPlan
frames:
  map: map
  odom: odom
  base: base_link
  feet: [R1_foot_link, L1_foot_link, R2_foot_link, L2_foot_link, R3_foot_link, L3_foot_link]
