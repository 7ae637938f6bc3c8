# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Relative mounting of two sensors from 1,000 overlapping samples (weighted Wahba)."""

import numpy as np
import pytest

from sun_sensor_ros.core.errors import CalibrationError
from sun_sensor_ros.core.fusion.mounting import relative_mounting, rpy_deg_of
from sun_sensor_ros.core.fusion.spacecraft import MountedSensor, simulate_sensors, Trajectory
from sun_sensor_ros.core.rates import mounting_matrix

# the quadrant on +X as designed; the array beside it, mounted 0.3 / 0.2 / 0.4 deg off
QUADRANT = MountedSensor('quadrant', 'quadrant', (0.0, 90.0, 0.0))
ARRAY = MountedSensor('array', 'array', (0.3, 90.2, -0.4))


def _overlap(n, seed):
    """Return a run of ``n`` suns within 4 deg of +X (both fields) and its decodes."""
    rng = np.random.default_rng(seed)
    off = np.radians(rng.uniform(-4.0, 4.0, (n, 2)))
    sun = np.column_stack([np.ones(n), np.tan(off[:, 0]), np.tan(off[:, 1])])
    sun /= np.linalg.norm(sun, axis=1, keepdims=True)
    traj = Trajectory(np.arange(n) * 0.1, sun, -sun, np.ones(n, bool), np.zeros((n, 3)),
                      np.zeros((n, 3)))
    return simulate_sensors(traj, (QUADRANT, ARRAY), rng)


def test_relative_mounting_within_0_05_deg_from_1000_samples():
    res = _overlap(1000, 1)
    q, a = res['quadrant'], res['array']
    both = q.valid & a.valid
    assert both.sum() >= 990
    fit = relative_mounting(q.vector[:1000], q.sigma_deg[:1000], a.vector[:1000],
                            a.sigma_deg[:1000])
    truth = QUADRANT.matrix.T @ ARRAY.matrix
    err = fit.rotation @ truth.T            # exp([theta x]) of the error, quadrant axes
    theta = np.array([err[2, 1] - err[1, 2], err[0, 2] - err[2, 0], err[1, 0] - err[0, 1]]) / 2
    err_deg = np.degrees(np.linalg.norm(theta))
    assert err_deg < 0.05                   # the bar
    assert np.all(np.abs(np.degrees(theta)) < 4.0 * fit.sigma_deg)   # and its sigma covers
    assert fit.chi2_per_dof < 2.0
    got = fit.mounting_of_b(QUADRANT.rpy_deg)   # near pitch 90 another rpy of one rotation
    assert np.degrees(np.arccos((np.trace(mounting_matrix(got).T @ ARRAY.matrix) - 1) / 2)) \
        < 0.05


def test_rpy_round_trip_and_bad_sets():
    for rpy in ((10.0, -20.0, 30.0), (0.0, 0.0, 0.0), (-170.0, 45.0, 120.0)):
        np.testing.assert_allclose(rpy_deg_of(mounting_matrix(rpy)), rpy, atol=1e-9)
    v = np.tile([[0.0, 0.0, 1.0]], (50, 1))
    s = np.full(50, 0.1)
    with pytest.raises(CalibrationError, match='every axis'):
        relative_mounting(v, s, v, s)
    with pytest.raises(CalibrationError, match='at least'):
        relative_mounting(v[:5], s[:5], v[:5], s[:5])
    with pytest.raises(CalibrationError, match='paired'):
        relative_mounting(v, s, v[:10], s[:10])
