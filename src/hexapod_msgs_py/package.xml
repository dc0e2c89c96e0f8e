<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>hexapod_msgs_py</name>
  <version>0.1.0</version>
  <description>Shared typed contract of the hexapod demining walker: names, QoS, leg order, action encoding and conversions to standard ROS messages.</description>
  <maintainer email="hexapod-maintainers@example.org">Hexapod demining maintainers</maintainer>
  <license>Apache-2.0</license>

  <depend>rclpy</depend>
  <depend>builtin_interfaces</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>std_srvs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>trajectory_msgs</depend>
  <depend>rcl_interfaces</depend>
  <!-- /tf is published where tf2_msgs is installed (a full ROS install); optional. -->
  <exec_depend>tf2_msgs</exec_depend>
  <depend>python3-numpy</depend>
  <!-- MCAP bags (not packaged by Debian/Ubuntu): pip, through rosdep. -->
  <exec_depend>python3-mcap-pip</exec_depend>
  <exec_depend>python3-mcap-ros2-support-pip</exec_depend>


  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-yaml</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
