# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The array gap model: edge metric, cached irradiance, probit likelihood, dead pixels."""

from dataclasses import replace

import numpy as np
import pytest
from scipy.special import log_ndtr

from sun_sensor_ros.calibration.common import load_sensor_params
from sun_sensor_ros.core.array.effects import ARRAY_EFFECTS
from sun_sensor_ros.core.array.gap_model import (_log_ndtr_pair, ArrayGapModel, edge_distances,
                                                 LOG_FLOOR)
from sun_sensor_ros.core.array.sim import array_irradiance, simulate_array
from sun_sensor_ros.core.frames import angles_to_vector
from sun_sensor_ros.core.measurements import MeasurementSet


def test_edge_distances_hand_example():
    meas = np.array([[0, 0, 1, 1, 1, 0, 0, 0]], dtype=bool)   # rising 1|2, falling 4|5
    sim = np.array([[0, 0, 0, 1, 1, 1, 1, 0]], dtype=bool)    # rising 2|3, falling 6|7
    d, f = edge_distances(meas, sim)
    assert sorted(d.tolist()) == [1.0, 1.0, 2.0, 2.0]
    assert set(f.tolist()) == {0}
    d, _ = edge_distances(meas, meas)
    assert d.tolist() == [0.0, 0.0, 0.0, 0.0]
    d, _ = edge_distances(meas, np.zeros_like(meas))         # no simulated edge: capped
    assert d.tolist() == [5.0, 5.0]


def test_log_ndtr_pair_matches_scipy_above_the_floor():
    z = np.linspace(-12, 12, 2001)
    on, off = _log_ndtr_pair(z)
    assert on == pytest.approx(np.maximum(log_ndtr(z), LOG_FLOOR), abs=1e-9)
    assert off == pytest.approx(np.maximum(log_ndtr(-z), LOG_FLOOR), abs=1e-9)


def _set(p, n=150, seed=0):
    rng = np.random.default_rng(seed)
    sun = angles_to_vector(*np.radians(rng.uniform(-40, 40, (n, 2))).T)
    cx, cy = simulate_array(sun, p, rng)
    return MeasurementSet('array', np.arange(n) * 0.01, sun, np.stack([cx, cy], axis=1))


@pytest.fixture(scope='module')
def values():
    return load_sensor_params(None, 'array')[0]


def test_cached_analog_equals_the_simulator(values):
    from sun_sensor_ros.core.array.sim import ArraySimParams
    ms = _set(ArraySimParams())
    model = ArrayGapModel(ms, values)
    p = replace(model.base, intensity=0.9, stray_light=0.12, source_order=(2, 6))
    idx = np.arange(len(ms))
    ax, ay = model.analog(p, idx)
    rx, ry = array_irradiance(ms.sun, p)
    assert ax == pytest.approx(rx, abs=1e-12) and ay == pytest.approx(ry, abs=1e-12)
    ax2, _ = model.analog(replace(p, intensity=1.1), idx)     # cache hit, rescaled
    rx2, _ = array_irradiance(ms.sun, replace(p, intensity=1.1))
    assert ax2 == pytest.approx(rx2, abs=1e-12)


def test_likelihood_prefers_the_true_readout(values):
    from sun_sensor_ros.core.array.sim import ArraySimParams
    truth = ArraySimParams(readout_error_rate=0.05)
    ms = _set(truth, n=200, seed=3)
    model = ArrayGapModel(ms, values)
    idx = np.arange(len(ms))
    nu = np.array([0.0, np.log(0.01)])
    clean = model.with_nuisance(model.base, nu)
    noisy = ARRAY_EFFECTS['readout_errors'].apply(clean, np.array([0.05]))
    l0 = model.sample_loss(clean, nu, idx)
    l1 = model.sample_loss(noisy, nu, idx)
    assert np.sum(l1) < np.sum(l0) - 50.0
    # The burst mixture only adds likelihood; frames that fit without it are unchanged.
    tiny = ARRAY_EFFECTS['readout_errors'].apply(clean, np.array([1e-9]))
    lt = model.sample_loss(tiny, nu, idx)
    assert np.all(lt <= l0 + 1e-6)
    ok = l0 < 1.0
    assert ok.sum() > 50 and lt[ok] == pytest.approx(l0[ok], abs=1e-5)


def test_dead_pixels_are_found_from_the_data(values):
    from sun_sensor_ros.core.array.sim import ArraySimParams
    truth = ArraySimParams(dead_pixels_x=(70,), dead_pixels_y=(60, 75))
    ms = _set(truth, n=400, seed=5)
    model = ArrayGapModel(ms, values)
    nu = model.nuisance_start()
    p = model.with_nuisance(model.base, nu)
    found = model.fit_discrete(ARRAY_EFFECTS['dead_pixels'], p, nu, np.arange(len(ms)))
    assert found == ((70,), (60, 75))


def test_pixel_count_mismatch_is_named(values):
    from sun_sensor_ros.core.array.sim import ArraySimParams
    from sun_sensor_ros.core.errors import MeasurementSetError
    ms = _set(ArraySimParams(pixel_count=100), n=20)
    with pytest.raises(MeasurementSetError, match='pixel_count'):
        ArrayGapModel(ms, values)


def test_measured_codes_decode_as_a_time_series_only_when_they_are_one(values):
    from sun_sensor_ros.core.array.sim import ArraySimParams
    random_set = _set(ArraySimParams(), n=60)
    model = ArrayGapModel(random_set, values)
    assert model.decoding.startswith('decoded sample by sample (the truth moves')
    assert model.decoded_measured()[1].all()
    # a slow sweep at 100 Hz with two frames of another direction's codes
    n = 60
    a = np.linspace(-10.0, 10.0, n)
    sun = angles_to_vector(np.radians(a), np.zeros(n))
    cx, cy = simulate_array(sun, ArraySimParams(), np.random.default_rng(1))
    ox, oy = simulate_array(angles_to_vector(np.radians([35.0, 35.0]), np.zeros(2)),
                            ArraySimParams(), np.random.default_rng(2))
    cx[[20, 40]], cy[[20, 40]] = ox, oy
    ms = MeasurementSet('array', np.arange(n) * 0.01, sun, np.stack([cx, cy], axis=1))
    model = ArrayGapModel(ms, values)
    assert model.decoding == 'decoded as a time series (jump rejection on)'
    vec, ok = model.decoded_measured()
    assert ok.tolist() == [i not in (20, 40) for i in range(n)]
    # the simulated decode of the same (sorted) samples runs with their stamps too
    idx = np.arange(10, 50)
    res = model.angle_residual(model.base, idx)
    assert res['valid_sim'].all() and not res['valid_meas'][[10, 30]].any()


def test_cached_analog_adds_the_extended_albedo_linearly(values):
    from sun_sensor_ros.core.array.sim import ArraySimParams
    ms = _set(ArraySimParams(), n=40)
    model = ArrayGapModel(ms, values)
    eff = ARRAY_EFFECTS['extended_albedo']
    idx = np.arange(len(ms))
    for th in ([2.0, 30.0, 40.0, 60.0], [5.0, 30.0, 40.0, 60.0], [2.0, 120.0, 45.0, 70.0]):
        p = replace(eff.apply(model.base, np.array(th)), intensity=0.9, source_order=(2, 6))
        ax, ay = model.analog(p, idx)
        rx, ry = array_irradiance(ms.sun, p)
        assert ax == pytest.approx(rx, abs=1e-12) and ay == pytest.approx(ry, abs=1e-12)


def _gof_z(model, p, nu, idx):
    loss = model.sample_loss(p, nu, idx)
    e, v = model.expected_loss_stats(p, nu, idx)
    return float((np.sum(loss) - np.sum(e)) / np.sqrt(np.sum(v)))


def test_a_stated_reference_error_is_integrated_out(values):
    from sun_sensor_ros.core.array.sim import ArraySimParams
    from sun_sensor_ros.core.reference import perturb_reference, with_reference_sigma
    truth = ArraySimParams()
    ms = _set(truth, n=300, seed=7)
    ms.sun = perturb_reference(ms.sun, np.radians(0.1), np.random.default_rng(8))
    plain = ArrayGapModel(ms, values)
    with_reference_sigma(ms, 0.1)
    weighed = ArrayGapModel(ms, values)
    assert plain.sigma_ref_rad is None and weighed.sigma_ref_rad is not None
    idx = np.arange(len(ms))
    nu = weighed.oracle_nuisance(truth)
    p = weighed.with_nuisance(weighed.base, nu)
    # Taken as truth the references are far from the codes; weighed, the true model fits
    # them as its own expectation says.
    assert _gof_z(plain, p, nu, idx) > 20.0
    assert abs(_gof_z(weighed, p, nu, idx)) < 3.0
    assert np.sum(weighed.sample_loss(p, nu, idx)) < 0.3 * np.sum(plain.sample_loss(p, nu, idx))
    # A real effect still costs: a 0.05 mm mask offset is far worse than the truth.
    off = ARRAY_EFFECTS['mask_offset'].apply(p, np.array([0.05, 0.0]))
    assert np.sum(weighed.sample_loss(off, nu, idx)) > np.sum(
        weighed.sample_loss(p, nu, idx)) + 100.0
    assert weighed.noise_summary()['reference_sigma_deg_median'] == pytest.approx(0.1)
