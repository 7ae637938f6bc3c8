# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Files, bags, images and parameters: conversions between the outside world and the core."""
