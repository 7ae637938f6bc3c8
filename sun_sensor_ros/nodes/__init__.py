# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Thin rclpy nodes: the quadrant and array sun-sensor nodes and their shared base.

Only this package (and the bag tool's live play/record) imports rclpy. The nodes subscribe to
the relative topic ``raw`` and publish ``sun_vector``, ``status`` and ``/diagnostics``; see
:mod:`sun_sensor_ros.nodes.base`.
"""
