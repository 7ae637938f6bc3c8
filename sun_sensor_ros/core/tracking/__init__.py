# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Tracking over time: a filter on the unit sphere per input stream (ROS-free).

:class:`~sun_sensor_ros.core.tracking.tracker.SunTracker` runs the error-state Kalman filter
of :mod:`~sun_sensor_ros.core.tracking.filter` over a stream's decoded samples and its gyro
rates; a kind's ``track.py`` (:mod:`~sun_sensor_ros.core.tracking.model`) says how its
samples' errors are distributed and decodes, against the prediction, the samples its
memoryless decoder must reject. :mod:`~sun_sensor_ros.core.tracking.paths` simulates
paths, gyro rates and the kinds' samples for the tests and the bench. docs/tracking.md
describes the design.
"""
