<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>hexapod_terrain</name>
  <version>0.1.0</version>
  <description>Terrain footprint maps for the hexapod demining walker: grid terrain, map_server files, seeded generators, complexity, and the terrain node.</description>
  <maintainer email="hexapod-maintainers@example.org">Hexapod demining maintainers</maintainer>
  <license>Apache-2.0</license>

  <depend>hexapod_msgs_py</depend>
  <depend>rclpy</depend>
  <depend>nav_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>std_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>std_srvs</depend>
  <depend>python3-numpy</depend>
  <depend>python3-scipy</depend>
  <depend>python3-yaml</depend>
  <depend>python3-pil</depend>
  <depend>python3-matplotlib</depend>


  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
