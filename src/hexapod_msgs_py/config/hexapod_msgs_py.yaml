# The wire table of the hexapod workspace, installed to share/hexapod_msgs_py/config/ so an
# install can be checked without Python (the source of truth is hexapod_msgs_py/names.py; a
# test keeps the two equal).
#   qos latched: reliable, transient local, keep last 1 (a late subscriber gets the value)
#   qos step:    reliable, volatile, keep last 10 (the step loop; stale stances are dropped)
#   qos sensor:  reliable, volatile, keep last 10 (odometry, joint states)
topics:
  /terrain/footprint_map:      {type: nav_msgs/msg/OccupancyGrid, qos: latched, frame: map}
  /terrain/elevation:          {type: sensor_msgs/msg/Image, qos: latched, frame: map}
  /terrain/markers:            {type: visualization_msgs/msg/MarkerArray, qos: latched, frame: map}
  /hexapod/footholds:          {type: geometry_msgs/msg/PoseArray, qos: step, frame: map}
  /hexapod/leg_state:          {type: diagnostic_msgs/msg/DiagnosticArray, qos: step, frame: base_link}
  /hexapod/admissible_actions: {type: diagnostic_msgs/msg/DiagnosticArray, qos: step, frame: base_link}
  /hexapod/gait_decision:      {type: diagnostic_msgs/msg/DiagnosticArray, qos: step, frame: map}
  /hexapod/step_outcome:       {type: diagnostic_msgs/msg/DiagnosticArray, qos: step, frame: map}
  /hexapod/odom:               {type: nav_msgs/msg/Odometry, qos: sensor, frame: odom}
  /hexapod/joint_states:       {type: sensor_msgs/msg/JointState, qos: sensor, frame: ''}
  /robot_description:          {type: std_msgs/msg/String, qos: latched, frame: ''}
  /hexapod/route:              {type: nav_msgs/msg/Path, qos: latched, frame: map}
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
  feet: [r1_foot, l1_foot, r2_foot, l2_foot, r3_foot, l3_foot]
