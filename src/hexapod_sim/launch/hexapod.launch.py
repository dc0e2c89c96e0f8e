"""``ros2 launch hexapod_sim hexapod.launch.py``: the four nodes with one parameter file.

On a full ROS 2 Jazzy install (launch and launch_ros present).  Arguments mirror the plain
launcher ``hexapod_launch``: terrain, backend, method, max_steps, gui, params_file; and
``record:=true`` records every topic into ``record_path`` (MCAP) with ``hexapod_record``.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, SetEnvironmentVariable
from launch.conditions import IfCondition
from launch.substitutions import EnvironmentVariable, LaunchConfiguration
from launch_ros.actions import Node


def generate_launch_description() -> LaunchDescription:
    """Return the graph: terrain, planner, learner and sim nodes."""
    default_params = os.path.join(get_package_share_directory('hexapod_sim'), 'config',
                                  'hexapod.yaml')
    params = LaunchConfiguration('params_file')
    arguments = [
        DeclareLaunchArgument('params_file', default_value=default_params,
                              description='parameter file of the four nodes'),
        DeclareLaunchArgument('terrain', default_value='',
                              description='map_server YAML or generator spec; '
                                          "'' = default course"),
        DeclareLaunchArgument('backend', default_value='pybullet',
                              description='pybullet | kinematic | trajectory'),
        DeclareLaunchArgument('method', default_value='composed',
                              description='composed | heuristic | tmap | q | q3'),
        DeclareLaunchArgument('max_steps', default_value='200', description='step budget'),
        DeclareLaunchArgument('gui', default_value='false', description='PyBullet GUI window'),
        DeclareLaunchArgument('record', default_value='false',
                              description='record every topic into record_path (MCAP)'),
        DeclareLaunchArgument('record_path', default_value='walk.mcap',
                              description='the MCAP file of record:=true'),
    ]
    # Stay on this machine unless the user chose a discovery range.
    discovery = SetEnvironmentVariable(
        'ROS_AUTOMATIC_DISCOVERY_RANGE',
        EnvironmentVariable('ROS_AUTOMATIC_DISCOVERY_RANGE', default_value='LOCALHOST'))
    nodes = [
        Node(package='hexapod_terrain', executable='terrain_node', output='screen',
             parameters=[params, {'terrain': LaunchConfiguration('terrain')}]),
        Node(package='hexapod_planner', executable='planner_node', output='screen',
             parameters=[params]),
        Node(package='hexapod_learner', executable='learner_node', output='screen',
             parameters=[params, {'method': LaunchConfiguration('method')}]),
        Node(package='hexapod_sim', executable='sim_node', output='screen',
             parameters=[params, {'backend': LaunchConfiguration('backend'),
                                  'max_steps': LaunchConfiguration('max_steps'),
                                  'gui': LaunchConfiguration('gui')}]),
        Node(package='hexapod_sim', executable='hexapod_record', output='screen',
             condition=IfCondition(LaunchConfiguration('record')),
             parameters=[{'path': LaunchConfiguration('record_path')}]),
    ]
    return LaunchDescription([*arguments, discovery, *nodes])
