# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
r"""Launch the sun-sensor nodes with their shipped YAML, and optionally the simulator.

Usage on a ROS 2 Jazzy install (after ``colcon build`` and sourcing the workspace)::

    ros2 launch sun_sensor_ros sun_sensors.launch.py
    ros2 launch sun_sensor_ros sun_sensors.launch.py sim:=true
    ros2 launch sun_sensor_ros sun_sensors.launch.py sim:=true use_sim_time:=true
    ros2 launch sun_sensor_ros sun_sensors.launch.py quadrant_params:=/path/my_fit.yaml

Each sensor kind (``sensors:=quadrant,array``, default every registered kind) runs in the
namespace of its name (``/quadrant/raw`` -> ``/quadrant/sun_vector``, ``/quadrant/status``);
``sim:=true`` adds ``sun_sensor_sim`` publishing ``/<kind>/raw`` and the truth topics (and
``/clock`` with ``use_sim_time:=true``). ``sim`` and ``use_sim_time`` take what launch
conditions take (``true``, ``True``, ``1``, ``false``, ``0``), and every parameter file must
exist: a bad value stops the launch before any node starts.

The decisions are made by :func:`sun_sensor_ros.launch_plan.plan_launch` (ROS-free, shared
with :class:`sun_sensor_ros.launching.Launcher`); this file only turns its plan into
actions. It imports ``launch`` inside :func:`generate_launch_description` only, so it can
be imported (and checked) anywhere.
"""

import os


def generate_launch_description():
    """Return the LaunchDescription: the declared arguments and the planned nodes."""
    from ament_index_python.packages import get_package_share_directory
    from launch import LaunchDescription
    from launch.actions import DeclareLaunchArgument, OpaqueFunction
    from launch.substitutions import LaunchConfiguration
    from launch_ros.actions import Node

    from sun_sensor_ros.launch_plan import launch_arguments, plan_launch

    config = os.path.join(get_package_share_directory('sun_sensor_ros'), 'config')
    arguments = launch_arguments(config)

    def nodes(context):
        # Raises LaunchError naming the argument: launch reports it and starts nothing.
        values = {a.name: LaunchConfiguration(a.name).perform(context) for a in arguments}
        return [Node(package='sun_sensor_ros', executable=n.executable, name=n.name,
                     namespace=n.namespace or None, output='screen',
                     arguments=list(n.arguments), parameters=[*n.params_files, n.params])
                for n in plan_launch(values, config)]

    return LaunchDescription(
        [DeclareLaunchArgument(a.name, default_value=a.default, description=a.description,
                               choices=list(a.choices) or None) for a in arguments]
        + [OpaqueFunction(function=nodes)])
