# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Launch modal_node with the packaged gearbox parameters.

``ros2 launch planet_gear_ros modal_node.launch.py --show-args`` lists the
arguments (doc/how-to/run_the_node.md). An argument left empty sets nothing, so
the params file's value holds; one given overrides the file.
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.substitutions import FindPackageShare

#: Launch argument -> node parameter, set only where the argument is not empty.
NODE_PARAMETERS = {
    'recording_dir': 'rerun_recording_dir',
    'recording_path': 'rerun_recording_path',
    'rerun_url': 'rerun_url',
}


def _node(context):
    """Return the node with the arguments given (empty ones set nothing)."""
    given = {parameter: LaunchConfiguration(argument).perform(context)
             for argument, parameter in NODE_PARAMETERS.items()}
    overrides = {name: value for name, value in given.items() if value}
    return [Node(
        package='planet_gear_ros',
        executable='modal_node',
        name=LaunchConfiguration('node_name'),
        namespace=LaunchConfiguration('namespace'),
        parameters=[LaunchConfiguration('params_file')] + ([overrides] if overrides else []),
        ros_arguments=['--log-level', LaunchConfiguration('log_level')],
        output='screen')]


def generate_launch_description():
    """Return the launch description for one modal_node."""
    return LaunchDescription([
        DeclareLaunchArgument(
            'params_file',
            default_value=PathJoinSubstitution(
                [FindPackageShare('planet_gear_ros'), 'config', 'gearbox.yaml']),
            description='ROS 2 parameters file for modal_node'),
        DeclareLaunchArgument(
            'namespace', default_value='',
            description='Namespace to run modal_node in'),
        DeclareLaunchArgument(
            'node_name', default_value='modal_node',
            description='Name of the node (its parameter services and diagnostics name)'),
        DeclareLaunchArgument(
            'log_level', default_value='info',
            description='Log level: debug, info, warn, error or fatal (debug adds the '
                        'spectrum and critical-speed tables of every revision)'),
        DeclareLaunchArgument(
            'recording_dir', default_value='',
            description='Directory the node may write recordings in (rerun_recording_dir, '
                        'read-only at run time); empty: as in params_file'),
        DeclareLaunchArgument(
            'recording_path', default_value='',
            description='Recording file (.rrd) inside recording_dir (rerun_recording_path); '
                        'empty: as in params_file'),
        DeclareLaunchArgument(
            'rerun_url', default_value='',
            description='Rerun viewer to stream to, rerun+http://127.0.0.1:9876/proxy '
                        '(rerun_url); empty: as in params_file'),
        OpaqueFunction(function=_node),
    ])
