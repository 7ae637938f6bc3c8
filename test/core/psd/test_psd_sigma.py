# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Every PSD decoder's sigma_deg against its errors (RMS z near 1, test/core/conftest.py).

The shipped YAML (tetra-lateral, ``decoder.method: ratio``, 0.2 % FS noise, 12-bit ADC)
simulated by the kind's own simulator over +-20 deg per axis (the kind's validation field);
the duo-lateral ratio decoder on the same suns. The regression decoder:
test/core/regression/test_regression_sigma.py.
"""

from pathlib import Path

import numpy as np
import pytest

from sun_sensor_ros.core.frames import angles_to_vector
from sun_sensor_ros.core.parts import GAP, part
from sun_sensor_ros.core.psd import decode_psd
from sun_sensor_ros.core.psd.sim import PsdSimParams, simulate_psd
from sun_sensor_ros.core.registry import get_kind
from sun_sensor_ros.io.params import load_params_file

KIND = get_kind('psd')
SHIPPED = Path(__file__).resolve().parents[3] / 'config' / KIND.params_file


def _sun(n, seed):
    half = part(KIND, GAP).validation_fov_deg
    a = np.radians(np.random.default_rng(seed).uniform(-half, half, (n, 2)))
    return angles_to_vector(a[:, 0], a[:, 1])


@pytest.fixture(scope='module')
def shipped():
    """Return the shipped configuration and 6,000 suns over the validation field."""
    return KIND.config(load_params_file(SHIPPED, KIND.node_name)), _sun(6000, 40)


def _check(check, cfg, sun, seed=41):
    raw = simulate_psd(sun, PsdSimParams.from_config(cfg), np.random.default_rng(seed))
    res = decode_psd(raw, cfg)
    assert res.valid.mean() > 0.99
    return check(res.vector, res.sigma_deg, res.valid, sun)


def test_tetra_lateral_ratio_sigma_states_its_errors(shipped, sigma_check):
    cfg, sun = shipped
    assert cfg.lateral == 'tetra' and cfg.decoder_method == 'ratio'
    # measured: RMS z 1.018 (0.984 / 1.029 / 1.042 centre / middle / edge)
    _check(sigma_check, cfg, sun)


def test_duo_lateral_ratio_sigma_states_its_errors(shipped, sigma_check):
    cfg, sun = shipped
    # measured: RMS z 1.001 (0.982 / 1.023 / 0.997)
    _check(sigma_check, cfg.replace(lateral='duo'), sun)
