# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""PSD calibration (physical geometry and regression) and a quick gap validation."""

import numpy as np
import pytest

from sun_sensor_ros.calibration.lab_sensors import grid_deg
from sun_sensor_ros.core.errors import CalibrationError
from sun_sensor_ros.core.frames import angles_to_vector
from sun_sensor_ros.core.measurements import MeasurementSet
from sun_sensor_ros.core.parts import CALIBRATION, part, SIMULATION
from sun_sensor_ros.core.registry import get_kind

KIND = get_kind('psd')
SIM, CAL = part(KIND, SIMULATION), part(KIND, CALIBRATION)


def _set(seed=3, **truth):
    cfg = KIND.config({})
    a = np.radians(grid_deg(20.0, 1.0))
    sun = angles_to_vector(a[:, 0], a[:, 1])
    raw = SIM.simulate(sun, SIM.sim_params(cfg, **truth), np.random.default_rng(seed))
    return MeasurementSet('psd', 0.1 * np.arange(len(sun)), sun, raw)


def test_physical_fit_recovers_the_geometry():
    ms = _set(pinhole_offset_mm=(0.08, -0.05), height_error_mm=0.2, pincushion_k=0.27)
    out = CAL.calibrate(ms, KIND.config({}).to_params(), model='physical')
    got = {p.name: (p.value, p.sigma) for p in out.params}
    for name, true in (('geometry.pinhole_height_mm', 5.2),
                       ('geometry.pinhole_offset_x_mm', 0.08),
                       ('geometry.pinhole_offset_y_mm', -0.05),
                       ('geometry.pincushion_k', 0.27)):
        value, sigma = got[name]
        assert 0.0 < sigma and abs(value - true) < 4.0 * sigma + 1e-3, (name, value, sigma)
    assert out.values['calibration.status'] == 'fitted'
    # the written values decode the set as well as its noise allows (stated sigma ~0.4 deg)
    assert out.stages[0]['rms'] < 0.5
    KIND.config(out.values)


def test_regression_fit_and_the_model_choice():
    ms = _set()
    out = CAL.calibrate(ms, KIND.config({}).to_params(), model='regression')
    assert out.values['decoder.method'] == 'regression'
    cfg = KIND.config(out.values)
    res = KIND.decoder(cfg).decode(ms.raw)
    assert res.valid.mean() > 0.95
    err = np.degrees(np.linalg.norm(np.cross(res.vector[res.valid], ms.sun[res.valid]), axis=1))
    assert np.sqrt(np.mean(err ** 2)) < 0.6
    assert CAL.calibration_models == ('physical', 'regression')


def test_calibration_errors_name_the_problem():
    ms = _set()
    base = KIND.config({}).to_params()
    with pytest.raises(CalibrationError, match='--fit geometry.gap_mm'):
        CAL.calibrate(ms, base, fit=['geometry.gap_mm'])
    with pytest.raises(CalibrationError, match="model 'spline'"):
        CAL.calibrate(ms, base, model='spline')
    with pytest.raises(CalibrationError, match='samples'):
        CAL.calibrate(MeasurementSet('psd', ms.t[:5], ms.sun[:5], ms.raw[:5]), base)


def test_gap_validation_identifies_withheld_psd_effects():
    from sun_sensor_ros.gap.validate import run_validation
    s = run_validation('psd', 1, 0, 800, effect_names=['pinhole_offset', 'pincushion_error'],
                       progress=False)
    assert s['per_effect_top1'] == {'pinhole_offset': 1.0, 'pincushion_error': 1.0}
    assert s['no_gap_rate'] == 1.0
    assert s['shrink_vs_oracle'] > 0.9
