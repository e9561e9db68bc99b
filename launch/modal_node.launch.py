# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""Launch modal_node with the packaged gearbox parameters."""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch.substitutions import PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.substitutions import FindPackageShare


def generate_launch_description():
    """Return the launch description for one modal_node."""
    params_file = DeclareLaunchArgument(
        'params_file',
        default_value=PathJoinSubstitution(
            [FindPackageShare('planet_gear_ros'), 'config', 'gearbox.yaml']),
        description='ROS 2 parameters file for modal_node')
    namespace = DeclareLaunchArgument(
        'namespace', default_value='',
        description='Namespace to run modal_node in')
    node = Node(
        package='planet_gear_ros',
        executable='modal_node',
        name='modal_node',
        namespace=LaunchConfiguration('namespace'),
        parameters=[LaunchConfiguration('params_file')],
        output='screen')
    return LaunchDescription([params_file, namespace, node])
