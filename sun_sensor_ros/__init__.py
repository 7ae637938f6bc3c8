# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Sun-sensor decoding, simulation, calibration and gap diagnosis.

Layers: ``core`` (ROS-free numpy decoding and geometry), ``sim`` (physics simulators),
``calibration`` and ``gap`` (fitting and diagnosis), ``io`` (files, bags, parameters),
``nodes`` (thin rclpy nodes) and ``cli`` (command-line tools). Only ``nodes`` imports rclpy.
"""

__version__ = '0.1.0'
