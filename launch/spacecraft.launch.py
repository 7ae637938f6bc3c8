# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
r"""Launch a spacecraft's sun sensors and their body-frame fusion, optionally simulated.

Usage on a ROS 2 Jazzy install (after ``colcon build`` and sourcing the workspace)::

    ros2 launch sun_sensor_ros spacecraft.launch.py sim:=true
    ros2 launch sun_sensor_ros spacecraft.launch.py fusion_params:=/path/my_fusion.yaml

The fusion YAML names the sensors (six CSS faces, the quadrant on +X, the array on +Y by
default); each runs as ``sun_sensor_node <kind>`` in its namespace, ``sun_sensor_fusion``
publishes ``/body/sun_vector`` and ``/body/status``; ``sim:=true`` adds the simulated
tumbling spacecraft. The decisions are made by
:func:`sun_sensor_ros.spacecraft_plan.plan_spacecraft` (ROS-free, tested); this file only
turns its plan into actions.
"""

import os


def generate_launch_description():
    """Return the LaunchDescription: the declared arguments and the planned nodes."""
    from ament_index_python.packages import get_package_share_directory
    from launch import LaunchDescription
    from launch.actions import DeclareLaunchArgument, OpaqueFunction
    from launch.substitutions import LaunchConfiguration
    from launch_ros.actions import Node

    from sun_sensor_ros.spacecraft_plan import plan_spacecraft, spacecraft_arguments

    config = os.path.join(get_package_share_directory('sun_sensor_ros'), 'config')
    arguments = spacecraft_arguments(config)

    def nodes(context):
        values = {a.name: LaunchConfiguration(a.name).perform(context) for a in arguments}
        return [Node(package='sun_sensor_ros', executable=n.executable, name=n.name,
                     namespace=n.namespace or None, output='screen',
                     arguments=list(n.arguments), parameters=[*n.params_files, n.params])
                for n in plan_spacecraft(values, config)]

    return LaunchDescription(
        [DeclareLaunchArgument(a.name, default_value=a.default, description=a.description,
                               choices=list(a.choices) or None) for a in arguments]
        + [OpaqueFunction(function=nodes)])
