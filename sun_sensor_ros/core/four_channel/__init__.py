# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""What every kind of four analog channels shares (the quadrant and the PSD use it).

The message path (:mod:`~sun_sensor_ros.core.four_channel.kind`: a 2x2 telemetry image,
:mod:`~sun_sensor_ros.core.four_channel.image`), the optional parts built on it
(:mod:`~sun_sensor_ros.core.four_channel.parts`: measurement-set columns, the simulation and
calibration parts, the gap part), the unmodelled effects of a pinhole over four channels
(:mod:`~sun_sensor_ros.core.four_channel.effects`) and the Gaussian channel likelihood of the
gap diagnosis (:mod:`~sun_sensor_ros.core.four_channel.gap_model`). Beside this package the
four-channel kinds share the front end (:mod:`sun_sensor_ros.core.frontend`, its kernel in
:mod:`sun_sensor_ros.core.kernels`) and the geometry-free regression decoder
(:mod:`sun_sensor_ros.core.regression`). No kind imports another kind.
"""
