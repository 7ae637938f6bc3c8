# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Tracking a sensor that sees the whole sphere: never the mirror image of a sun behind it."""

import numpy as np

from sun_sensor_ros.core.tracking import scenarios as sc
from sun_sensor_ros.core.tracking.filter import MIN_BORESIGHT_Z
from sun_sensor_ros.core.tracking.paths import Path


def _round_the_sphere(rate_hz=20.0, speed_deg_s=10.0, turns=1.0):
    """Return a path of the sun once round the sensor in its y-z plane, through its back."""
    n = int(round(turns * 360.0 / speed_deg_s * rate_hz))
    t = np.arange(n) / rate_hz
    a = np.radians(speed_deg_s * t)
    sun = np.stack([np.full(n, 0.2), np.sin(a), np.cos(a)], axis=1)
    sun /= np.linalg.norm(sun, axis=1, keepdims=True)
    ang = np.degrees(np.stack([np.arctan2(sun[:, 0], sun[:, 2]),
                               np.arctan2(sun[:, 1], sun[:, 2])], axis=1))
    return Path((t * 1e9).astype(np.int64), sun, ang, np.ones(n, bool), t, np.zeros((n, 3)))


def test_coarse_sensor_track_stays_in_front_and_is_never_wrong(css):
    # The six-face CSS decodes every direction; the filter's angles describe the front
    # hemisphere only (a measured sun behind would start a track at its mirror image).
    kind, cfg = css
    path = _round_the_sphere()
    r = sc.run_case(kind, cfg, path, seed=3, gyro=False)
    behind = path.sun[:, 2] <= MIN_BORESIGHT_Z
    assert behind.mean() > 0.4 and r.measurement.valid[behind].mean() > 0.9
    wrong_measured, wrong_filtered = r.wrong_counts()
    assert wrong_filtered == 0
    assert r.filtered.valid[~behind].mean() > 0.5      # tracked where the angles hold
