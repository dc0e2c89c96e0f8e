<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>hexapod_planner</name>
  <version>0.1.0</version>
  <description>Walking model of the hexapod: geometry, footholds, static stability, stable action set, step transition and the (p, r) leg state; the planner node.</description>
  <maintainer email="hexapod-maintainers@example.org">Hexapod demining maintainers</maintainer>
  <license>Apache-2.0</license>

  <depend>hexapod_msgs_py</depend>
  <depend>hexapod_terrain</depend>
  <depend>rclpy</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>python3-numpy</depend>
  <depend>python3-numba</depend>
  <depend>python3-scipy</depend>
  <depend>python3-yaml</depend>


  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
