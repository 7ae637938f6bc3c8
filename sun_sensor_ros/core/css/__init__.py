# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Coarse sun sensor (CSS): N >= 3 cosine-law photodiodes of any normals, a sensor kind.

Raw sample ``(n, N)``: one reading per diode in the order of ``geometry.normals``;
telemetry a 1 x N image. The per-sample decoder is compiled once (numba,
:mod:`sun_sensor_ros.core.css.kernels`): importing compiles nothing, :func:`warm_up`
compiles or loads it from the cache.
"""

from sun_sensor_ros.core.css.config import CSS_PARAMS, CssConfig
from sun_sensor_ros.core.css.decode import CssDecoder, decode_css, EXTRAS, warm_up
from sun_sensor_ros.core.css.kind import KIND

__all__ = ['KIND', 'CSS_PARAMS', 'CssConfig', 'CssDecoder', 'EXTRAS', 'decode_css', 'warm_up']
