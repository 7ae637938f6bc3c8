# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""CSS calibration: normals, gains and dark levels back from a simulated measurement set."""

import numpy as np
import pytest

from sun_sensor_ros.core.css import CssConfig, decode_css, KIND
from sun_sensor_ros.core.css.sim import CssSimParams, simulate_css
from sun_sensor_ros.core.errors import CalibrationError
from sun_sensor_ros.core.frames import angular_error_deg
from sun_sensor_ros.core.measurements import MeasurementSet
from sun_sensor_ros.core.parts import CALIBRATION, part

BASE = CssConfig(dark_offset_v=(0.1,) * 6, calibration_status='nominal-model')
CAL = part(KIND, CALIBRATION)


def _truth(seed):
    rng = np.random.default_rng(seed)
    normals = BASE.unit_normals + rng.normal(0.0, 0.03, (6, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    gains = tuple(1.0 + rng.normal(0.0, 0.06, 6))
    darks = tuple(0.1 + rng.normal(0.0, 0.02, 6))
    return normals, gains, darks


def _set(p, n, seed):
    rng = np.random.default_rng(seed)
    sun = rng.normal(size=(n, 3))
    sun /= np.linalg.norm(sun, axis=1, keepdims=True)
    return MeasurementSet('css', np.arange(n) * 0.1, sun, simulate_css(sun, p, rng))


def test_normals_gains_and_dark_levels_are_recovered_within_their_sigma():
    normals, gains, darks = _truth(1)
    p = CssSimParams.from_config(BASE, normals=tuple(normals.ravel()), channel_gain=gains,
                                 dark_offset_v=darks)
    fit = CAL.calibrate(_set(p, 3000, 2), BASE.to_params())
    got = np.array(fit.values['geometry.normals']).reshape(-1, 3)
    err_deg = angular_error_deg(got, normals)
    assert np.max(err_deg) < 0.1            # 1.7 deg misalignments fitted to < 0.1 deg
    np.testing.assert_allclose(fit.values['signal.channel_gain'], gains, atol=3e-3)
    np.testing.assert_allclose(fit.values['signal.dark_offset_v'], darks, atol=2e-3)
    assert fit.values['calibration.status'] == 'fitted'
    # each element within 4 of its stated sigma
    truth = {**{f'geometry.normals[{i}]': v for i, v in enumerate(normals.ravel())},
             **{f'signal.channel_gain[{i}]': v for i, v in enumerate(gains)},
             **{f'signal.dark_offset_v[{i}]': v for i, v in enumerate(darks)}}
    z = [abs(q.value - truth[q.name]) / q.sigma for q in fit.params if q.sigma > 1e-6]
    assert len(z) >= 30 and max(z) < 4.0
    # the calibrated values decode the set better than the nominal ones
    ms = _set(p, 2000, 3)
    cal = decode_css(ms.raw, CssConfig.from_params(fit.values).replace(
        albedo_unmodelled_sigma=0.0))
    nom = decode_css(ms.raw, BASE.replace(albedo_unmodelled_sigma=0.0))
    rms_cal = np.sqrt(np.mean(angular_error_deg(cal.vector, ms.sun)[cal.valid] ** 2))
    rms_nom = np.sqrt(np.mean(angular_error_deg(nom.vector, ms.sun)[nom.valid] ** 2))
    assert rms_cal < 0.9 < rms_nom


def test_an_inverted_channel_is_found_and_fixed():
    # d2 is an inverting stage about 3.0 V; the YAML knows the level, not the sign
    darks = (0.1, 0.1, 3.0, 0.1, 0.1, 0.1)
    p = CssSimParams.from_config(BASE, polarity=(1, 1, -1, 1, 1, 1), dark_offset_v=darks)
    fit = CAL.calibrate(_set(p, 1000, 4), BASE.replace(dark_offset_v=darks).to_params())
    assert fit.values['signal.polarity'] == [1, 1, -1, 1, 1, 1]
    assert fit.values['signal.dark_offset_v'][2] == pytest.approx(3.0, abs=5e-3)
    assert any('d2' in n for n in fit.notes)


def test_gains_only_keep_the_normals():
    p = CssSimParams.from_config(BASE, channel_gain=(1.1,) + (1.0,) * 5)
    fit = CAL.calibrate(_set(p, 600, 5), BASE.to_params(), fit=['signal.channel_gain'])
    assert fit.values['geometry.normals'] == pytest.approx(list(BASE.normals))
    assert fit.values['signal.channel_gain'][0] == pytest.approx(1.1, abs=5e-3)
    assert {q.name.split('[')[0] for q in fit.params} == {'signal.channel_gain'}


def test_a_face_the_set_does_not_cover_is_named():
    rng = np.random.default_rng(6)
    sun = rng.normal(size=(500, 3))
    sun[:, 0] = -np.abs(sun[:, 0])              # never in front of +X
    sun /= np.linalg.norm(sun, axis=1, keepdims=True)
    p = CssSimParams.from_config(BASE)
    ms = MeasurementSet('css', np.arange(500) * 0.1, sun, simulate_css(sun, p, rng))
    with pytest.raises(CalibrationError, match='diode d0'):
        CAL.calibrate(ms, BASE.to_params())
    with pytest.raises(CalibrationError, match='--fit'):
        CAL.calibrate(ms, BASE.to_params(), fit=['geometry.pinhole_height_mm'])
