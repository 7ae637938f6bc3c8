# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""HORYU-IV quadrant-photodiode pinhole sun sensor: ROS-free numpy decoding core.

Equations cited as (eq. N) are those of Faizullin, Hiraki, Cho, "Improvement of sun angle
accuracy from in-orbit data of a quadrant photodiode sun sensor" (2017).
"""

from sun_sensor_ros.core.quadrant.config import QUADRANT_PARAMS, QuadrantConfig
from sun_sensor_ros.core.quadrant.decode import decode_quadrant
from sun_sensor_ros.core.quadrant.polynomial import fit_odd_polynomial

__all__ = ['QUADRANT_PARAMS', 'QuadrantConfig', 'decode_quadrant', 'fit_odd_polynomial']
