# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The regression decoder method: accuracy, bits alone and in a batch, flags, validation."""

import numpy as np
import pytest

from sun_sensor_ros.core.errors import ParameterError
from sun_sensor_ros.core.flags import Flag
from sun_sensor_ros.core.frames import angles_to_vector, angular_error_deg, vector_to_angles
from sun_sensor_ros.core.frontend import light_signals
from sun_sensor_ros.core.quadrant.config import QuadrantConfig
from sun_sensor_ros.core.quadrant.decode import decode_quadrant
from sun_sensor_ros.core.quadrant.sim import QuadrantSimParams, simulate_quadrant
from sun_sensor_ros.core.regression.fit import fit_regression


def _sun(n, seed, half_deg=4.0):
    a = np.radians(np.random.default_rng(seed).uniform(-half_deg, half_deg, (n, 2)))
    return angles_to_vector(a[:, 0], a[:, 1])


def _with_fit(cfg, raw, sun, status='fitted'):
    light = light_signals(raw, cfg.dark_offset_v, cfg.polarity, cfg.channel_gain,
                          cfg.channel_map)
    fit = fit_regression(light, np.degrees(vector_to_angles(sun)))
    return QuadrantConfig.from_params({**cfg.to_params(), **fit.params(),
                                       'decoder.method': 'regression',
                                       'calibration.status': status}), fit


@pytest.fixture(scope='module')
def fitted():
    """Return a regression calibration of the nominal simulator (noise, 12-bit ADC)."""
    cfg = QuadrantConfig()
    rng = np.random.default_rng(7)
    sun = _sun(6000, 8)
    raw = simulate_quadrant(sun, QuadrantSimParams.from_config(cfg), rng)
    reg, fit = _with_fit(cfg, raw, sun)
    return cfg, reg, fit


def test_held_out_error_matches_the_cross_validated_residual(fitted):
    cfg, reg, fit = fitted
    sun = _sun(3000, 9)
    raw = simulate_quadrant(sun, QuadrantSimParams.from_config(cfg), np.random.default_rng(10))
    res = decode_quadrant(raw, reg)
    assert res.valid.mean() > 0.99
    err = angular_error_deg(res.vector[res.valid], sun[res.valid])
    rms = float(np.sqrt(np.mean(err ** 2)))
    assert rms < 0.1
    assert rms == pytest.approx(float(np.hypot(*fit.cv_rms_deg)), rel=0.25)
    # sigma_deg states the error, conservatively (the residual holds the calibration noise)
    assert 0.55 < np.sqrt(np.mean((err / res.sigma_deg[res.valid]) ** 2)) < 1.1


def test_a_sample_decodes_to_the_same_bits_alone_and_in_a_batch(fitted):
    cfg, reg, _ = fitted
    sun = _sun(64, 11, half_deg=8.0)        # some beyond the calibrated range
    raw = simulate_quadrant(sun, QuadrantSimParams.from_config(cfg), np.random.default_rng(12))
    batch = decode_quadrant(raw, reg)
    assert 0 < batch.valid.sum() < 64
    for i in range(64):
        one = decode_quadrant(raw[i], reg)
        assert np.array_equal(one.vector[0], batch.vector[i], equal_nan=True)
        assert one.flags[0] == batch.flags[i]
        assert np.array_equal(one.sigma_deg[:1], batch.sigma_deg[i:i + 1], equal_nan=True)


def test_flags_outside_the_range_clipped_and_uncalibrated(fitted):
    cfg, reg, _ = fitted
    sun = np.concatenate([_sun(50, 13, half_deg=3.0), angles_to_vector(
        np.radians(np.full(50, 5.0)), np.zeros(50))])
    raw = simulate_quadrant(sun, QuadrantSimParams.from_config(cfg), np.random.default_rng(14))
    res = decode_quadrant(raw, reg)
    assert res.valid[:50].all()
    assert not res.valid[50:].any()
    lit = (res.flags[50:] & int(Flag.TOO_FEW_LIT)) == 0
    assert lit.sum() >= 10         # four channels lit, ratios beyond the calibrated range
    assert np.all(res.flags[50:][lit] & int(Flag.OUT_OF_FINE_FOV))
    clipped = raw[:5].copy()
    clipped[:, 1] = cfg.full_scale_v
    res = decode_quadrant(clipped, reg.replace(u_sat_v=1.0))
    assert np.all(res.flags & int(Flag.SATURATED_UNCORRECTABLE))
    assert not res.valid.any()
    res = decode_quadrant(raw[:5], reg.replace(calibration_status='uncalibrated'))
    assert np.all(res.flags & int(Flag.NOT_CALIBRATED))


def test_single_axis_sweep_flags_suns_off_the_swept_line():
    # A rotation stage sweeping x only: the calibration knows nothing of y but its spread at
    # y = 0, so a sun 1 deg off the line is outside the calibrated range, not decoded as y = 0.
    cfg = QuadrantConfig()
    ax = np.radians(np.linspace(-4.0, 4.0, 2000))
    sun = angles_to_vector(ax, np.zeros_like(ax))
    sim = QuadrantSimParams.from_config(cfg)
    raw = simulate_quadrant(sun, sim, np.random.default_rng(15))
    reg, fit = _with_fit(cfg, raw, sun)
    assert fit.form == 'odd' and fit.degrees[1] == 0
    on_line = decode_quadrant(simulate_quadrant(sun[::10], sim, np.random.default_rng(16)), reg)
    assert on_line.valid.mean() > 0.97
    # the range is one spread over the whole sweep (the y ratio drifts by 0.017 towards
    # x = -4 deg), so 0.5 deg off passes only there; 1 deg off never does
    for off_deg, most in ((0.5, 0.1), (1.0, 0.0)):
        off = angles_to_vector(ax[::10], np.full(ax[::10].shape, np.radians(off_deg)))
        res = decode_quadrant(simulate_quadrant(off, sim, np.random.default_rng(17)), reg)
        assert res.valid.mean() <= most


def test_inconsistent_regression_parameters_name_the_parameter():
    with pytest.raises(ParameterError, match='regression.coef_x'):
        QuadrantConfig.from_params({'regression.degree_x': 3})
    with pytest.raises(ParameterError, match='regression.degree_y'):
        QuadrantConfig.from_params({'regression.degree_y': 4,
                                    'regression.coef_y': [0.0, 1.0, 0.0]})
    with pytest.raises(ParameterError, match='regression.pattern_x'):
        QuadrantConfig.from_params({'regression.pattern_x': [0, 0, 0, 0]})
    with pytest.raises(ParameterError, match='regression.coef_x'):
        QuadrantConfig.from_params({'regression.coef_x': [0.0, 1e9]})
