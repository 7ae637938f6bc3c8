# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
r"""Launch both sun-sensor nodes with their shipped YAML, and optionally the simulator.

Usage on a ROS 2 Jazzy install (after ``colcon build`` and sourcing the workspace)::

    ros2 launch sun_sensor_ros sun_sensors.launch.py
    ros2 launch sun_sensor_ros sun_sensors.launch.py sim:=true
    ros2 launch sun_sensor_ros sun_sensors.launch.py quadrant_params:=/path/my_fit.yaml \\
        use_sim_time:=true

The quadrant node runs in namespace ``quadrant`` (``/quadrant/raw`` -> ``/quadrant/sun_vector``,
``/quadrant/status``), the array node in ``array``; ``sim:=true`` adds ``sun_sensor_sim``
publishing ``/quadrant/raw``, ``/array/raw`` and the truth topics. Where the ``launch``
package is not installed, use :mod:`sun_sensor_ros.launching` (or ``sun_sensor_demo``).
This file only imports ``launch`` inside :func:`generate_launch_description`, so it can be
imported (and checked) anywhere.
"""

import os


def generate_launch_description():
    """Return the LaunchDescription of the two sensor nodes and the optional simulator."""
    from ament_index_python.packages import get_package_share_directory
    from launch import LaunchDescription
    from launch.actions import DeclareLaunchArgument
    from launch.conditions import IfCondition
    from launch.substitutions import LaunchConfiguration
    from launch_ros.actions import Node

    share = get_package_share_directory('sun_sensor_ros')
    config = os.path.join(share, 'config')
    use_sim_time = LaunchConfiguration('use_sim_time')
    quadrant_params = LaunchConfiguration('quadrant_params')
    array_params = LaunchConfiguration('array_params')
    sim_params = LaunchConfiguration('sim_params')
    return LaunchDescription([
        DeclareLaunchArgument('sim', default_value='false',
                              description='also start the sun_sensor_sim telemetry simulator'),
        DeclareLaunchArgument('use_sim_time', default_value='false',
                              description='nodes follow /clock (bag replay with --clock)'),
        DeclareLaunchArgument('quadrant_params',
                              default_value=os.path.join(config, 'horyu4_quadrant.yaml'),
                              description='parameter YAML of the quadrant node'),
        DeclareLaunchArgument('array_params',
                              default_value=os.path.join(config, 'descent_array.yaml'),
                              description='parameter YAML of the array node'),
        DeclareLaunchArgument('sim_params',
                              default_value=os.path.join(config, 'sun_sensor_sim.yaml'),
                              description='parameter YAML of the simulator'),
        Node(package='sun_sensor_ros', executable='quadrant_sun_sensor',
             name='quadrant_sun_sensor', namespace='quadrant', output='screen',
             parameters=[quadrant_params, {'use_sim_time': use_sim_time}]),
        Node(package='sun_sensor_ros', executable='array_sun_sensor',
             name='array_sun_sensor', namespace='array', output='screen',
             parameters=[array_params, {'use_sim_time': use_sim_time}]),
        Node(package='sun_sensor_ros', executable='sun_sensor_sim', name='sun_sensor_sim',
             output='screen', condition=IfCondition(LaunchConfiguration('sim')),
             parameters=[sim_params, {
                 'quadrant.params_file': quadrant_params,
                 'array.params_file': array_params}]),
    ])
