"""``ros2 launch hexapod_sim hexapod.launch.py``: the four nodes with one parameter file.

On a full ROS 2 Jazzy install (launch and launch_ros present).  Arguments mirror the plain
launcher ``hexapod_launch``: terrain, backend, method, max_steps, gui, params_file; and
``record:=true`` records every topic into ``record_path`` (MCAP) with ``hexapod_record``;
``map:=sensed`` walks on the map the mapping node builds from the sim's sensors (a fifth
node; the truth goes to the sim alone), ``map:=known`` (the default) on the truth.

It behaves like ``hexapod_launch``: a node that exits with an error (a bad parameter at
start: one FATAL line) shuts the whole launch down; the launch ends when the walk does
(``hexapod_walk_watch``) unless ``stop_at_goal:=false``; every node asks the kernel for
SIGTERM when the launch process dies (``node_tools.die_with_parent``), so even a SIGTERM or
SIGKILL of ``ros2 launch`` leaves no node running, and the learner saves its table then.
"""

import os
from typing import Any

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, RegisterEventHandler
from launch.actions import SetEnvironmentVariable
from launch.conditions import IfCondition
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import EnvironmentVariable, LaunchConfiguration, PythonExpression
from launch_ros.actions import Node

from hexapod_sim.execution.landing import BACKEND_PLACEMENT_TOLERANCE


def shutdown_on_error(event: Any, context: Any) -> list:
    """Return the actions after a node exited: Shutdown if it failed, else nothing."""
    if event.returncode in (0, None):
        return []
    return [EmitEvent(event=Shutdown(
        reason=f'{event.process_name} exited with code {event.returncode}'))]


def shutdown_after_walk(event: Any, context: Any) -> list:
    """Return the actions after the walk watcher exited: always Shutdown."""
    return [EmitEvent(event=Shutdown(reason='the walk ended (stop_at_goal)'))]


def placement_tolerance() -> PythonExpression:
    """Return the tolerance all three model nodes plan with: the argument, or the backend's."""
    given, backend = LaunchConfiguration('placement_tolerance'), LaunchConfiguration('backend')
    return PythonExpression([
        "float('", given, "') if '", given, "' else ", repr(BACKEND_PLACEMENT_TOLERANCE),
        "['", backend, "']"])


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
        DeclareLaunchArgument('placement_tolerance', default_value='',
                              description='metres kept beyond the safety margin for where '
                                          "the feet really land; '' = the backend's "
                                          'measured figure (docs/safety.md)'),
        DeclareLaunchArgument('method', default_value='composed',
                              description='composed | heuristic | tmap | q | q3'),
        DeclareLaunchArgument('max_steps', default_value='200', description='step budget'),
        DeclareLaunchArgument('gui', default_value='false', description='PyBullet GUI window'),
        DeclareLaunchArgument('record', default_value='false',
                              description='record every topic into record_path (MCAP)'),
        DeclareLaunchArgument('record_path', default_value='walk.mcap',
                              description='the MCAP file of record:=true'),
        DeclareLaunchArgument('map', default_value='known',
                              description="known (the truth) | sensed (the mapping node's map "
                                          "from the sim's sensors)"),
        DeclareLaunchArgument('stop_at_goal', default_value='true',
                              description='shut the launch down when the walk ends (goal, '
                                          'deadlock, step budget); false keeps it running'),
    ]
    # Stay on this machine unless the user chose a discovery range.
    discovery = SetEnvironmentVariable(
        'ROS_AUTOMATIC_DISCOVERY_RANGE',
        EnvironmentVariable('ROS_AUTOMATIC_DISCOVERY_RANGE', default_value='LOCALHOST'))
    # The walking model must be the same in planner, learner and sim: one tolerance for all.
    mode = {'map': LaunchConfiguration('map')}
    shared = {'placement_tolerance': placement_tolerance(), **mode}
    sensed = IfCondition(PythonExpression(["'", LaunchConfiguration('map'), "' == 'sensed'"]))
    nodes = [
        Node(package='hexapod_terrain', executable='terrain_node', output='screen',
             parameters=[params, {'terrain': LaunchConfiguration('terrain'), **mode}]),
        Node(package='hexapod_planner', executable='planner_node', output='screen',
             parameters=[params, shared]),
        Node(package='hexapod_learner', executable='learner_node', output='screen',
             parameters=[params, {'method': LaunchConfiguration('method')}, shared]),
        Node(package='hexapod_sim', executable='sim_node', output='screen',
             parameters=[params, {'backend': LaunchConfiguration('backend'),
                                  'max_steps': LaunchConfiguration('max_steps'),
                                  'gui': LaunchConfiguration('gui')}, shared]),
        Node(package='hexapod_terrain', executable='mapping_node', output='screen',
             condition=sensed, parameters=[params]),
        Node(package='hexapod_sim', executable='hexapod_record', output='screen',
             condition=IfCondition(LaunchConfiguration('record')),
             parameters=[{'path': LaunchConfiguration('record_path')}]),
    ]
    watcher = Node(package='hexapod_sim', executable='hexapod_walk_watch', output='screen',
                   condition=IfCondition(LaunchConfiguration('stop_at_goal')))
    handlers = [RegisterEventHandler(OnProcessExit(target_action=node, on_exit=shutdown_on_error))
                for node in nodes]
    handlers.append(RegisterEventHandler(OnProcessExit(target_action=watcher,
                                                       on_exit=shutdown_after_walk)))
    return LaunchDescription([*arguments, discovery, *nodes, watcher, *handlers])
