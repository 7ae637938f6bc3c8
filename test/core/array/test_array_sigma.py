# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Every array decoder's sigma_deg against its errors (RMS z near 1, test/core/conftest.py).

The shipped YAML (1-bit readout, ``decoder.method: auto``, the interval intersection)
simulated by the kind's own simulator (the sun as a 0.53 deg disc, pixel noise) over
+-60 deg per axis; then the multi-bit readouts (the weighted sub-pixel mean) and the other
``decoder.method`` choices (``intersect`` is ``auto``'s) on the same suns.
"""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from sun_sensor_ros.core.array.decode import decode_array
from sun_sensor_ros.core.array.sim import ArraySimParams, simulate_array
from sun_sensor_ros.core.frames import angles_to_vector
from sun_sensor_ros.core.registry import get_kind
from sun_sensor_ros.io.params import load_params_file

KIND = get_kind('array')
SHIPPED = Path(__file__).resolve().parents[3] / 'config' / KIND.params_file


@pytest.fixture(scope='module')
def shipped():
    """Return the shipped configuration, 6,000 suns over +-60 deg per axis and their codes.

    The codes are simulated once per readout depth (``codes(bits)``): the methods decode
    the same frames.
    """
    cfg = KIND.config(load_params_file(SHIPPED, KIND.node_name))
    a = np.radians(np.random.default_rng(30).uniform(-60.0, 60.0, (6000, 2)))
    sun = angles_to_vector(a[:, 0], a[:, 1])
    cache = {}

    def codes(bits):
        if bits not in cache:
            sim = ArraySimParams.from_config(replace(cfg, readout_bits=bits))
            cache[bits] = simulate_array(sun, sim, np.random.default_rng(31))
        return cache[bits]
    return cfg, sun, codes


def _check(check, shipped, **changes):
    cfg, sun, codes = shipped
    cfg = replace(cfg, **changes)
    res, _ = decode_array(*codes(cfg.readout_bits), cfg)
    assert res.valid.mean() > 0.8
    return check(res.vector, res.sigma_deg, res.valid, sun)


def test_one_bit_intersection_sigma_states_its_errors(shipped, sigma_check):
    cfg = shipped[0]
    assert cfg.readout_bits == 1 and cfg.method == 'auto'
    # measured: RMS z 1.014 (1.014 / 1.022 / 1.005); 0.90 (0.97 / 0.89 / 0.85) with the
    # per-axis sigmas combined by a plain hypot, before the Jacobian of the direction
    _check(sigma_check, shipped)


@pytest.mark.parametrize('bits', [
    pytest.param(2, marks=pytest.mark.xfail(strict=True, reason=(
        'the 2-bit weighted mean under-states its errors: RMS z 1.346 (1.537 / 1.434 / '
        '1.007 centre / middle / edge); its sigma is the weighted spread of the edges over '
        'sqrt(k - 1) (combine._combine_weighted), cause not traced'))),
    4, 8])
def test_weighted_sub_pixel_mean_sigma_states_its_errors(shipped, sigma_check, bits):
    # measured: 4 bits RMS z 1.040 (1.073 / 1.002 / 1.044), 8 bits 0.983 (1.054 / 0.958 /
    # 0.932). The sigma is the weighted spread of a handful of edges, itself noisy, so z has
    # heavy tails and both sit near the band's ends: on 30,000 other frames 4 bits 1.045
    # (1.059 / 1.023 / 1.053), 8 bits 0.974 (1.048 / 0.961 / 0.907); on 6,000 with other
    # seeds the 4-bit centre reached 1.10 and the 8-bit edge 0.91
    _check(sigma_check, shipped, readout_bits=bits)


def test_centre_slit_sigma_states_its_errors(shipped, sigma_check):
    # measured: RMS z 1.021 (1.017 / 1.014 / 1.031)
    _check(sigma_check, shipped, method='center_slit')


def _mean_xfail(method, bits, reason):
    return pytest.param(method, bits, marks=pytest.mark.xfail(strict=True, reason=reason))


@pytest.mark.parametrize('method, bits', [
    _mean_xfail('average', 1, 'RMS z 0.709 (0.691 / 0.722 / 0.714): the mean 1-bit '
                'interval width / sqrt(12 k) over-states the mean of k edges '
                '(combine._combine_mean)'),
    _mean_xfail('average', 8, 'RMS z 0.071 (0.064 / 0.067 / 0.082): the 1-bit interval '
                'width stands for the error of sub-pixel edges (combine._combine_mean)'),
    _mean_xfail('center_slit', 8, 'RMS z 0.090 (0.065 / 0.072 / 0.123): the 1-bit interval '
                'width stands for the error of sub-pixel edges (combine._combine_mean)'),
])
def test_mean_methods_sigma_states_their_errors(shipped, sigma_check, method, bits):
    _check(sigma_check, shipped, method=method, readout_bits=bits)
