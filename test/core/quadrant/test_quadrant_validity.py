# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Quadrant validity over wide sun cones and the checks one by one.

Batch invariance of the flags is tested in test_quadrant_batch_invariance.py.
"""

import math
import os

import numpy as np
import pytest

from sun_sensor_ros.calibration.common import load_sensor_params
from sun_sensor_ros.core.flags import Flag, flag_names
from sun_sensor_ros.core.frames import angles_to_vector, angular_error_deg
from sun_sensor_ros.core.quadrant.config import QuadrantConfig
from sun_sensor_ros.core.quadrant.decode import decode_quadrant
from sun_sensor_ros.core.quadrant.nominal import decoder_variants
from sun_sensor_ros.core.quadrant.sim import QuadrantSimParams, simulate_quadrant

_ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__)))))
FS_V = 3.3


@pytest.fixture(scope='module')
def shipped():
    """Return the shipped YAML per decoder method (polynomial: a plain-ratio refit)."""
    values, _ = load_sensor_params(os.path.join(_ROOT, 'config', 'horyu4_quadrant.yaml'),
                                   'quadrant')
    return decoder_variants(QuadrantConfig.from_params(values), samples=6000)


def _cone(n, rng, max_deg, min_deg=0.0):
    c = rng.uniform(math.cos(math.radians(max_deg)), math.cos(math.radians(min_deg)), n)
    s = np.sqrt(1.0 - c * c)
    phi = rng.uniform(0.0, 2.0 * math.pi, n)
    return np.stack([s * np.cos(phi), s * np.sin(phi), c], axis=-1)


def _box(n, rng, lim_deg):
    a = np.radians(rng.uniform(-lim_deg, lim_deg, (n, 2)))
    return angles_to_vector(a[:, 0], a[:, 1])


def _bad_valid(cfg, sun, seed):
    sim = QuadrantSimParams.from_config(cfg)
    res = decode_quadrant(simulate_quadrant(sun, sim, np.random.default_rng(seed)), cfg)
    err = angular_error_deg(res.vector, sun)
    bad = res.valid & (err > np.maximum(0.5, 5.0 * res.sigma_deg))
    return res, int(bad.sum())


@pytest.mark.parametrize('noise', [0.002, 0.0005])
@pytest.mark.parametrize('method', ['polynomial', 'polynomial_gaps', 'forward'])
def test_no_valid_output_is_far_off_in_wide_cones(shipped, method, noise):
    cfg = shipped[method].replace(noise_sigma_v=noise * FS_V)
    rng = np.random.default_rng(31)
    for max_deg, min_deg, n in ((20.0, 0.0, 6000), (60.0, 0.0, 3000), (90.0, 80.0, 1000)):
        sun = _cone(n, rng, max_deg, min_deg)
        res, bad = _bad_valid(cfg, sun, 7)
        assert bad == 0, (max_deg, min_deg)
    # The fine region itself stays valid.
    res, bad = _bad_valid(cfg, _box(4000, rng, 4.5), 8)
    assert bad == 0 and res.valid.mean() >= 0.99


@pytest.mark.parametrize('sat_method', ['none', 'paper', 'censored'])
@pytest.mark.parametrize('method', ['polynomial_gaps', 'forward'])
def test_clipped_channels_and_crosstalk_do_not_fake_a_lit_side(shipped, method, sat_method):
    # U_sat well below a single element's full signal: far off the fine region one
    # element clips and its crosstalk leak lights the neighbours.
    cfg = shipped[method].replace(u_sat_v=0.945, crosstalk_k=0.2, saturation_method=sat_method)
    rng = np.random.default_rng(32)
    res, bad = _bad_valid(cfg, _cone(5000, rng, 20.0), 9)
    assert bad == 0
    if sat_method != 'none':
        assert res.valid.sum() > 100           # clipped samples inside are still decoded


def _one(cfg, s):
    return decode_quadrant(np.asarray(s, dtype=np.float64), cfg)


@pytest.mark.parametrize('method', ['polynomial', 'polynomial_gaps', 'forward'])
def test_spot_beyond_a_gap_line_is_out_of_fine_fov(shipped, method):
    cfg = shipped[method]
    sim = QuadrantSimParams.from_config(cfg, noise_sigma_v=0.0, adc_bits=0)
    # 7 deg: the spot centre 0.61 mm off, A and D dark (zero up to rounding without noise).
    sun = angles_to_vector(np.radians([-7.0, -7.0, 0.0]), np.radians([0.0, 2.0, 0.0]))
    sig = simulate_quadrant(sun, sim)
    assert np.all(np.abs(sig[:2, [0, 3]]) < 1e-12)
    res = decode_quadrant(sig, cfg)
    assert np.all(res.flags[:2] & (Flag.OUT_OF_FINE_FOV | Flag.TOO_FEW_LIT))
    assert not res.valid[:2].any()
    assert res.valid[2]
    # A dark side that reads 4 sigma of noise is still dark; 8 sigma of the right light
    # pattern (both elements of that side) is lit.
    sigma = cfg.effective_sigma_v
    for level, valid in ((4.0, False), (8.0, True)):
        s = sig[0].copy()
        s[[0, 3]] = level * sigma / math.sqrt(2.0)
        assert _one(cfg, s).valid[0] == valid


def test_residual_intensity_and_sigma_checks(shipped):
    cfg = shipped['forward']
    centre = np.array([0.5, 0.5, 0.5, 0.5])
    assert _one(cfg, centre).valid[0]
    # No disc gives this saddle: the fit lands at the centre with a residual of 0.1 V.
    saddle = _one(cfg, [0.6, 0.4, 0.6, 0.4])
    assert not saddle.valid[0] and saddle.flags[0] & Flag.OUT_OF_FINE_FOV
    # Half the light of U_max: implausible (tolerance 30 %); 10 % more is fine.
    assert not _one(cfg, 0.5 * centre).valid[0]
    assert _one(cfg, 1.1 * centre).valid[0]
    assert _one(cfg.replace(intensity_tolerance=0.6), 0.5 * centre).valid[0]
    # The sigma limit.
    assert not _one(cfg.replace(max_sigma_deg=1e-3), centre).valid[0]
    assert not _one(cfg.replace(max_chi2=0.0), [0.51, 0.5, 0.5, 0.5]).valid[0]


@pytest.mark.parametrize('noise', [0.002, 0.0005])
def test_leak_from_a_spot_beyond_the_edge_is_not_trusted(shipped, noise):
    # The bench's heavy-clipping case: U_sat at 60 % of the peak channel, k = 0.2. Beyond
    # the fine region one element clips and its crosstalk leak alone lights the dim side,
    # which looks like a little light near the edge (check 6 of validity.py).
    base = shipped['forward'].replace(noise_sigma_v=noise * FS_V)
    rng = np.random.default_rng(33)
    clean = QuadrantSimParams.from_config(base, noise_sigma_v=0.0, adc_bits=0)
    peak = float(simulate_quadrant(_box(4000, rng, 5.0), clean).max())
    cfg = base.replace(u_sat_v=0.6 * peak, crosstalk_k=0.2, saturation_method='censored')
    for max_deg in (8.0, 12.0, 20.0):
        res, bad = _bad_valid(cfg, _cone(4000, rng, max_deg), 10)
        assert bad == 0, max_deg
    sun = _box(4000, rng, 4.5)
    v = simulate_quadrant(sun, QuadrantSimParams.from_config(cfg), rng)
    res = decode_quadrant(v, cfg)
    clipped = res.extras['saturated_channel'] >= 0
    assert clipped.mean() > 0.2
    assert res.valid[~clipped].mean() > 0.99
    # Measured 0.84 (0.2 % FS) and 1.00 (0.05 %) of the clipped draws inside +-4.5 deg.
    assert res.valid[clipped].mean() > 0.75
    err = angular_error_deg(res.vector, sun)
    assert np.all(err[res.valid] < np.maximum(0.5, 5.0 * res.sigma_deg[res.valid]))
    # One sample at a time (the node) agrees bit for bit on these draws.
    for i in range(0, 4000, 50):
        one = decode_quadrant(v[i], cfg)
        assert one.flags[0] == res.flags[i], i
        assert np.array_equal(one.vector[0], res.vector[i], equal_nan=True), i


def test_paper_compensation_under_heavy_clipping_is_checked_on_the_signals_as_read(shipped):
    base = shipped['polynomial_gaps'].replace(noise_sigma_v=0.0005 * FS_V)
    rng = np.random.default_rng(34)
    clean = QuadrantSimParams.from_config(base, noise_sigma_v=0.0, adc_bits=0)
    peak = float(simulate_quadrant(_box(4000, rng, 5.0), clean).max())
    cfg = base.replace(u_sat_v=0.6 * peak, crosstalk_k=0.2, saturation_method='paper')
    for max_deg in (8.0, 12.0):
        res, bad = _bad_valid(cfg, _cone(4000, rng, max_deg), 11)
        assert bad == 0, max_deg       # before check 6 on the read signals: ~2 % bad
        assert res.valid.sum() > 400


def test_check_6_with_elements_smaller_than_the_spot(shipped):
    # element_size < 2 r: no spot beyond the edge fits on one element, so check 6 has no
    # light bound and clipped rows are not trusted, in the batch and one-sample paths alike.
    base = shipped['forward'].replace(element_size_mm=0.95, noise_sigma_v=0.0005 * FS_V)
    rng = np.random.default_rng(35)
    clean = QuadrantSimParams.from_config(base, noise_sigma_v=0.0, adc_bits=0)
    peak = float(simulate_quadrant(_box(2000, rng, 5.0), clean).max())
    cfg = base.replace(u_sat_v=0.6 * peak, crosstalk_k=0.2, saturation_method='censored')
    v = simulate_quadrant(_cone(600, rng, 8.0), QuadrantSimParams.from_config(cfg), rng)
    res = decode_quadrant(v, cfg)
    clipped = res.extras['saturated_channel'] >= 0
    assert clipped.sum() > 50 and not res.valid[clipped].any()
    assert res.valid[~clipped].any()
    for i in range(0, 600, 7):
        one = decode_quadrant(v[i], cfg)
        assert one.flags[0] == res.flags[i], i
        assert np.array_equal(one.vector[0], res.vector[i], equal_nan=True), i


@pytest.mark.parametrize('method', ['forward', 'polynomial', 'polynomial_gaps'])
def test_a_failed_intensity_check_is_named(shipped, method):
    # Four equal channels at 1 V: the spot at the centre, the light far from the one U_max
    # implies. Only the intensity check fails, and the flag says so.
    cfg = shipped[method]
    res = _one(cfg, [1.0, 1.0, 1.0, 1.0])
    assert not res.valid[0]
    assert res.flags[0] & Flag.INTENSITY_MISMATCH and not res.flags[0] & Flag.OUT_OF_FINE_FOV
    spot = [res.extras['spot_x_mm'][0], res.extras['spot_y_mm'][0]]
    np.testing.assert_allclose(spot, [0.0, 0.0], atol=1e-9)
    assert 'INTENSITY_MISMATCH' in flag_names(int(res.flags[0]))
    # Within the tolerance the same signals decode; a spot off the fine region still fails
    # the geometric checks, not the intensity one.
    wide = cfg.replace(intensity_tolerance=100.0)
    assert _one(wide, [1.0, 1.0, 1.0, 1.0]).valid[0]
    far = _one(wide, [0.9, 0.0, 0.0, 0.0])
    assert far.flags[0] & (Flag.OUT_OF_FINE_FOV | Flag.TOO_FEW_LIT)
    assert not far.flags[0] & Flag.INTENSITY_MISMATCH
