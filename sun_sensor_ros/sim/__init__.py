# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Physics simulators of the sun sensors (ROS-free), used by tests, demos and calibration."""
