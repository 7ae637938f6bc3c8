# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Command-line tools (argparse) built on the same core as the nodes."""
