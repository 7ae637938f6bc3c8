# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Body-frame fusion of several sun sensors (ROS-free; the node is a thin layer on it).

Each sensor's sun vector and ``sigma_deg`` is turned into the body frame by its mounting,
brought to one stamp (gyro propagation, else the nearest within a tolerance) and fused on
the sphere with a covariance; a sensor that disagrees with the others is excluded by name
and rejoins when it agrees (:mod:`sun_sensor_ros.core.fusion.fuse`). The simulated
spacecraft of the tests and benchmarks: :mod:`sun_sensor_ros.core.fusion.spacecraft`.
"""

from sun_sensor_ros.core.fusion.config import FUSION_PARAMS, FusionConfig, SensorMount
from sun_sensor_ros.core.fusion.fuse import FusedSample, FusionCore

__all__ = ['FUSION_PARAMS', 'FusedSample', 'FusionConfig', 'FusionCore', 'SensorMount']
