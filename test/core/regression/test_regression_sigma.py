# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The regression decoder's sigma_deg against its errors (RMS z near 1, test/core/conftest.py).

For each four-channel kind with ``decoder.method: regression`` (the quadrant and the PSD):
its shipped YAML simulated by its own simulator over a training field, a regression of
each form (``odd``, ``poly2d``) fitted there as the calibration tool's fit does, then
6,000 other suns over the same field decoded.
"""

from pathlib import Path

import numpy as np
import pytest

from sun_sensor_ros.core.frames import angles_to_vector, vector_to_angles
from sun_sensor_ros.core.frontend import effective_sigma, light_signals
from sun_sensor_ros.core.parts import part, SIMULATION
from sun_sensor_ros.core.registry import get_kind
from sun_sensor_ros.core.regression.calibrate import model_residual_deg
from sun_sensor_ros.core.regression.fit import fit_regression
from sun_sensor_ros.io.params import load_params_file

CONFIG = Path(__file__).resolve().parents[3] / 'config'
# the half-width (deg per axis) of each kind's field: the quadrant's fine field, the PSD's
# validation field
HALF_DEG = {'quadrant': 4.0, 'psd': 20.0}


def _sun(n, half_deg, seed):
    a = np.radians(np.random.default_rng(seed).uniform(-half_deg, half_deg, (n, 2)))
    return angles_to_vector(a[:, 0], a[:, 1])


def _fitted(kind, form):
    """Return the shipped configuration of ``kind`` with a regression of ``form`` fitted."""
    cfg = kind.config(load_params_file(CONFIG / kind.params_file, kind.node_name))
    sim = part(kind, SIMULATION).sim_params(cfg)
    train = _sun(6000, HALF_DEG[kind.name], 50)
    raw = part(kind, SIMULATION).simulate(train, sim, np.random.default_rng(51))
    light = light_signals(raw, cfg.dark_offset_v, cfg.polarity, cfg.channel_gain,
                          cfg.channel_map)
    fit = fit_regression(light, np.degrees(vector_to_angles(train)), forms=(form,))
    # the residual beyond the noise, as the calibration writes it
    sigma_v = effective_sigma(cfg.noise_sigma_v, cfg.full_scale_v, cfg.adc_bits)
    values = {**cfg.to_params(), **fit.params(), 'decoder.method': 'regression',
              'calibration.status': 'fitted',
              'regression.residual_deg': model_residual_deg(fit, light, sigma_v)}
    return kind.config(values), sim


def _xfail(name, form, reason):
    return pytest.param(name, form, marks=pytest.mark.xfail(strict=True, reason=reason))


# sigma_deg = sqrt(propagated noise^2 + residual^2) (core/kernels/regression.py), the
# residual the part of the CV residual the noise does not explain (model_residual_deg):
# one number for the whole field
_FLAT = 'the residual is the field average of a model error that grows towards the edge'


@pytest.mark.parametrize('name, form', [
    _xfail('quadrant', 'odd', 'RMS z 0.982 (0.688 / 0.977 / 1.210 centre / middle / edge): '
           + _FLAT),
    ('quadrant', 'poly2d'),
    _xfail('psd', 'odd', 'RMS z 0.979 (0.759 / 0.781 / 1.299): ' + _FLAT),
    ('psd', 'poly2d'),
])
def test_regression_sigma_states_its_errors(sigma_check, name, form):
    kind = get_kind(name)
    cfg, sim = _fitted(kind, form)
    sun = _sun(6000, HALF_DEG[name], 52)
    raw = part(kind, SIMULATION).simulate(sun, sim, np.random.default_rng(53))
    res = kind.decoder(cfg).decode(raw)
    assert res.valid.mean() > 0.95
    sigma_check(res.vector, res.sigma_deg, res.valid, sun)
