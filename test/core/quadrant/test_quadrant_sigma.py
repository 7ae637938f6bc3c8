# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Every quadrant decoder's sigma_deg against its errors (RMS z near 1, test/core/conftest.py).

The shipped YAML (forward fit, the sun as a 0.53 deg disc, 0.2 % FS noise, 12-bit ADC)
simulated by the kind's own simulator over +-5 deg per axis; each ``decoder.method``
decodes the same samples: ``forward`` and ``polynomial_gaps`` with the shipped
coefficients, ``polynomial`` with a plain-ratio fit. Each ``saturation.method`` that
decodes a clipped channel (``censored``, ``paper``) on the samples with one, with U_sat at
60 % of the peak channel. ``regression``: test/core/regression/test_regression_sigma.py.
"""

from pathlib import Path

import numpy as np
import pytest

from sun_sensor_ros.core.frames import angles_to_vector, vector_to_spot
from sun_sensor_ros.core.quadrant.decode import decode_quadrant
from sun_sensor_ros.core.quadrant.polynomial import fit_polynomial_calibration
from sun_sensor_ros.core.quadrant.sim import QuadrantSimParams, simulate_quadrant
from sun_sensor_ros.core.registry import get_kind
from sun_sensor_ros.io.params import load_params_file

KIND = get_kind('quadrant')
SHIPPED = Path(__file__).resolve().parents[3] / 'config' / KIND.params_file


def _sun(n, half_deg, seed):
    a = np.radians(np.random.default_rng(seed).uniform(-half_deg, half_deg, (n, 2)))
    return angles_to_vector(a[:, 0], a[:, 1])


@pytest.fixture(scope='module')
def shipped():
    """Return the shipped configuration, its simulator and 30,000 simulated samples."""
    cfg = KIND.config(load_params_file(SHIPPED, KIND.node_name))
    sim = QuadrantSimParams.from_config(cfg)
    sun = _sun(30000, 5.0, 20)
    return cfg, sim, sun, simulate_quadrant(sun, sim, np.random.default_rng(21))


def _check(check, cfg, sun, raw):
    res = decode_quadrant(raw, cfg)
    assert res.valid.mean() > 0.8          # the fine field: the edge beyond ~4.6 deg is flagged
    return check(res.vector, res.sigma_deg, res.valid, sun)


def test_forward_sigma_states_its_errors(shipped, sigma_check):
    cfg, _, sun, raw = shipped
    assert cfg.decoder_method == 'forward'
    # measured: RMS z 1.003 (1.001 / 0.988 / 1.020 centre / middle / edge, to 6.7 deg)
    _check(sigma_check, cfg, sun, raw)


def test_polynomial_gaps_sigma_states_its_errors(shipped, sigma_check):
    cfg, _, sun, raw = shipped
    # measured: RMS z 0.974 (1.007 / 0.996 / 0.916); 0.866 (0.862 / 0.885 / 0.851) with the
    # plain ratio's noise through the slope of the gap-corrected polynomial. The edge third
    # stays near the band's end (0.904 and 0.913 with two other seeds; 0.86-0.94 on 6,000
    # samples, hence 30,000): the first-order sigma over-states the error beyond about
    # 4 deg per axis by about 10 % (z 0.86-0.93 there), cause not traced
    _check(sigma_check, cfg.replace(decoder_method='polynomial_gaps'), sun, raw)


@pytest.mark.xfail(strict=True, reason=(
    'polynomial (plain ratio) sigma under-states its errors: RMS z 1.572 (1.640 / 1.459 / 1.611): '
    'only the ratio noise is propagated; the model error of the plain polynomial (0.072 '
    'deg RMS noise-free; 0.094 deg error with noise against 0.060 deg stated) is in no '
    'sigma'))
def test_polynomial_sigma_states_its_errors(shipped, sigma_check):
    cfg, sim, sun, raw = shipped
    train = _sun(5000, 5.1, 22)
    sig = simulate_quadrant(train, sim.replace(noise_sigma_v=0.0, adc_bits=0))
    px, py, _ = fit_polynomial_calibration(sig, vector_to_spot(train, cfg.pinhole_height_mm))
    plain = cfg.replace(decoder_method='polynomial', poly_ratio='plain', poly_x=tuple(px),
                        poly_y=tuple(py))
    _check(sigma_check, plain, sun, raw)


@pytest.fixture(scope='module')
def clipping():
    """Return the shipped configuration with U_sat at 60 % of the peak channel, k = 0.2.

    And 24,000 suns over +-5 deg per axis (about 40 % of them with a clipped channel).
    """
    cfg = KIND.config(load_params_file(SHIPPED, KIND.node_name))
    clean = QuadrantSimParams.from_config(cfg, noise_sigma_v=0.0, adc_bits=0)
    sun = _sun(24000, 5.0, 27)
    peak_v = float(simulate_quadrant(sun, clean).max())
    return cfg.replace(u_sat_v=0.6 * peak_v, crosstalk_k=0.2), sun


def _check_clipped(check, cfg, sun):
    raw = simulate_quadrant(sun, QuadrantSimParams.from_config(cfg), np.random.default_rng(28))
    res = decode_quadrant(raw, cfg)
    clipped = res.valid & (res.extras['saturated_channel'] >= 0)
    return check(res.vector, res.sigma_deg, clipped, sun)


def test_censored_fit_sigma_states_its_errors_on_clipped_samples(clipping, sigma_check):
    cfg, sun = clipping
    assert cfg.saturation_method == 'censored'
    # measured: RMS z 1.019 (1.033 / 1.008 / 1.016) over the 5,340 valid samples with a
    # clipped channel (1.032 and 1.036 with two other seeds, their centre up to 1.07)
    _check_clipped(sigma_check, cfg, sun)


@pytest.mark.parametrize('method', [
    pytest.param(m, marks=pytest.mark.xfail(strict=True, reason=(
        f'the paper compensation ({m}) under-states the error of a clipped sample: RMS z '
        f'{z}: the clipped channel is rebuilt from U_max minus the others (eq. 23-26), so '
        'it carries their noise and the error of one U_max over the field (growing '
        'towards the edge, as z does); the sigma counts neither')))
    for m, z in (('polynomial_gaps', '1.811 (1.396 / 1.652 / 2.271)'),
                 ('forward', '2.190 (1.560 / 2.001 / 2.820)'))])
def test_paper_compensation_sigma_states_its_errors_on_clipped_samples(clipping, sigma_check,
                                                                       method):
    cfg, sun = clipping
    _check_clipped(sigma_check, cfg.replace(decoder_method=method, saturation_method='paper'),
                   sun)
