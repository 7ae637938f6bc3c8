# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""ROS-free numpy core: frames, flags, decode results and the two sensor decoders."""
