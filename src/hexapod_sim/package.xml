<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>hexapod_sim</name>
  <version>0.1.0</version>
  <description>PyBullet-backed (or kinematic) simulated undercarriage of the hexapod, the sim node, and the launcher of the whole graph.</description>
  <maintainer email="hexapod-maintainers@example.org">Hexapod demining maintainers</maintainer>
  <license>Apache-2.0</license>

  <depend>hexapod_msgs_py</depend>
  <depend>hexapod_terrain</depend>
  <depend>hexapod_planner</depend>
  <depend>hexapod_learner</depend>
  <depend>std_srvs</depend>
  <depend>rclpy</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>trajectory_msgs</depend>
  <depend>rcl_interfaces</depend>
  <depend>ament_index_python</depend>
  <exec_depend>tf2_msgs</exec_depend>
  <depend>python3-numpy</depend>
  <depend>python3-pil</depend>
  <depend>python3-yaml</depend>
  <depend>python3-matplotlib</depend>
  <depend>python3-imageio</depend>
  <depend>python3-pybullet</depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
