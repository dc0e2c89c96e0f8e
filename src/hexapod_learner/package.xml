<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>hexapod_learner</name>
  <version>0.1.0</version>
  <description>Gait decisions for the hexapod: exact heuristic, T-map production system, Q-learning, composed controller, oracle, training and evaluation tools, and the learner node.</description>
  <maintainer email="hexapod-maintainers@example.org">Hexapod demining maintainers</maintainer>
  <license>Apache-2.0</license>

  <depend>hexapod_msgs_py</depend>
  <depend>hexapod_terrain</depend>
  <depend>hexapod_planner</depend>
  <depend>rclpy</depend>
  <depend>std_srvs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>python3-numpy</depend>
  <depend>python3-yaml</depend>
  <!-- Gymnasium is not packaged by Debian/Ubuntu: pip, through rosdep. -->
  <depend>python3-gymnasium-pip</depend>
  <depend>python3-matplotlib</depend>
  <exec_depend>python3-ray-pip</exec_depend>
  <exec_depend>python3-optuna-pip</exec_depend>


  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
