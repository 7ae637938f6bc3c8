# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The CSS decoder: accuracy and honest sigma over the sphere, flags, albedo, batches."""

import numpy as np
import pytest

from sun_sensor_ros.core.css import CssConfig, CssDecoder, decode_css, EXTRAS
from sun_sensor_ros.core.css.nominal import pyramid
from sun_sensor_ros.core.css.sim import CssSimParams, simulate_css
from sun_sensor_ros.core.errors import InputError
from sun_sensor_ros.core.flags import Flag
from sun_sensor_ros.core.frames import angular_error_deg

# The nominal assembly, 1 % noise, a dark level that keeps the noise off the ADC's zero.
CFG = CssConfig(dark_offset_v=(0.1,) * 6, calibration_status='nominal-model')


def _sphere(n, seed):
    v = np.random.default_rng(seed).normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def _outside_eclipse(n, seed, margin_deg=72.0):
    """Suns and Earth directions (n', 3) at least ``margin_deg`` apart (sun not hidden)."""
    sun, earth = _sphere(n, seed), _sphere(n, seed + 1)
    keep = angular_error_deg(sun, earth) > margin_deg
    return sun[keep], earth[keep]


def test_noise_free_round_trip_over_the_sphere():
    cfg = CFG.replace(noise_sigma_v=0.0, adc_bits=0)
    sun = _sphere(4000, 1)
    res = decode_css(simulate_css(sun, CssSimParams.from_config(cfg)), cfg)
    assert res.valid.all()
    assert np.max(angular_error_deg(res.vector, sun)) < 1e-6


def test_noisy_accuracy_and_sigma_over_the_whole_sphere():
    sun = _sphere(20000, 2)
    raw = simulate_css(sun, CssSimParams.from_config(CFG), np.random.default_rng(3))
    res = decode_css(raw, CFG.replace(albedo_unmodelled_sigma=0.0))
    assert res.valid.all()          # six faces: every direction, two lit faces included
    err = angular_error_deg(res.vector, sun)
    rms = np.sqrt(np.mean(err ** 2))
    # 1 % noise on each lit face: about 0.01 rad per tangent axis
    assert 0.7 < rms < 0.9
    ratio = rms / np.sqrt(np.mean(res.sigma_deg ** 2))
    assert 0.9 < ratio < 1.1
    # the terminators' two answers are in the sigma: no output beyond 5 sigma
    assert np.max(err / res.sigma_deg) < 5.0
    assert set(np.unique(res.extras['lit_diodes'])) == {1, 2, 3}


def test_two_lit_faces_decode_from_the_dark_pair():
    # the sun in the XY plane: only +X and +Y lit; +-Z read zero and pin s_z
    a = np.radians(np.linspace(5.0, 85.0, 200))
    sun = np.stack([np.cos(a), np.sin(a), np.zeros_like(a)], axis=1)
    raw = simulate_css(sun, CssSimParams.from_config(CFG), np.random.default_rng(4))
    res = decode_css(raw, CFG.replace(albedo_unmodelled_sigma=0.0))
    assert res.valid.all()
    assert np.sqrt(np.mean(angular_error_deg(res.vector, sun) ** 2)) < 1.0


def test_the_back_of_a_pyramid_is_too_few_lit_not_a_wrong_vector():
    cfg = CssConfig.from_params({'geometry.normals': pyramid(4, 45.0),
                                 'signal.dark_offset_v': [0.1] * 5,
                                 'albedo.unmodelled_sigma': 0.0})
    sun = _sphere(6000, 5)
    res = decode_css(simulate_css(sun, CssSimParams.from_config(cfg),
                                  np.random.default_rng(6)), cfg)
    back = sun[:, 2] < -0.2
    # behind the base only one side diode (or none) sees the sun: no direction follows
    assert not res.valid[back].any()
    assert np.all(res.flags[back] & int(Flag.TOO_FEW_LIT | Flag.NO_SUN))
    front = sun[:, 2] > 0.5
    assert res.valid[front].all()
    err = angular_error_deg(res.vector[res.valid], sun[res.valid])
    assert np.max(err / res.sigma_deg[res.valid]) < 5.0


def test_eclipse_is_no_sun():
    sun = _sphere(50, 7)
    raw = simulate_css(sun, CssSimParams.from_config(CFG), np.random.default_rng(8),
                       sun_scale=np.zeros(50))
    res = decode_css(raw, CFG)
    assert np.all(res.flags & int(Flag.NO_SUN))
    assert np.isnan(res.vector).all()


def test_a_blinded_or_stuck_diode_fails_the_consistency_test():
    sun = _sphere(400, 9)
    sun = sun[(sun[:, 0] < -0.3) & (np.abs(sun[:, 1]) > 0.2) & (np.abs(sun[:, 2]) > 0.2)]
    raw = simulate_css(sun, CssSimParams.from_config(CFG), np.random.default_rng(10))
    ok = decode_css(raw, CFG.replace(albedo_unmodelled_sigma=0.0))
    assert ok.valid.all()
    stuck = raw.copy()
    stuck[:, 0] = 0.1 + 1.2      # +X faces away from the sun but reads 0.6 of the sun
    res = decode_css(stuck, CFG.replace(albedo_unmodelled_sigma=0.0))
    assert np.all(res.flags & int(Flag.OUTLIER_REJECTED))
    assert not res.valid.any()


@pytest.mark.parametrize('with_earth', [True, False])
def test_earth_albedo_corrected_with_the_earth_direction_and_covered_without(with_earth):
    sun, earth = _outside_eclipse(12000, 11)
    raw = simulate_css(sun, CssSimParams.from_config(CFG, earth_albedo=0.3),
                       np.random.default_rng(12), earth=earth)
    res = decode_css(raw, CFG, earth if with_earth else None)
    err = angular_error_deg(res.vector, sun)
    v = res.valid
    rms = np.sqrt(np.mean(err[v] ** 2))
    assert np.all(res.extras['earth_corrected'] == int(with_earth))
    if with_earth:
        assert v.all()
        assert rms < 1.0            # the bar for the CSS with the Earth given
    else:
        assert v.mean() > 0.99
        assert rms > 3.0            # 30 % albedo uncorrected: degrees
        assert 0.8 < rms / np.sqrt(np.mean(res.sigma_deg[v] ** 2)) < 1.25
    assert np.max(err[v] / res.sigma_deg[v]) < 5.0


def test_uncorrected_albedo_without_its_sigma_is_overconfident():
    # the reason albedo.unmodelled_sigma exists: without it the sigma does not cover
    sun, earth = _outside_eclipse(4000, 13)
    raw = simulate_css(sun, CssSimParams.from_config(CFG, earth_albedo=0.3),
                       np.random.default_rng(14), earth=earth)
    res = decode_css(raw, CFG.replace(albedo_unmodelled_sigma=0.0, chi2_probability=1e-15))
    v = res.valid
    err = angular_error_deg(res.vector[v], sun[v])
    assert np.mean(err > 3.0 * res.sigma_deg[v]) > 0.3


def test_a_clipped_diode_is_left_out():
    cfg = CFG.replace(full_scale_v=2.2, counts_to_v=2.2 / 4095.0,
                      channel_gain=(1.3,) + (1.0,) * 5)
    sun = np.array([[0.95, 0.25, 0.18]])
    sun = sun / np.linalg.norm(sun)
    raw = simulate_css(np.repeat(sun, 20, axis=0), CssSimParams.from_config(cfg),
                       np.random.default_rng(15))
    assert np.all(raw[:, 0] >= 2.2 - 1e-9)      # +X at the top code
    res = decode_css(raw, cfg)
    # +X censored: -X reads zero, so s_x is held one way only: no direction
    assert np.all(res.flags & int(Flag.SATURATED_UNCORRECTABLE))
    sun2 = np.array([[0.85, 0.4, 0.35]])
    sun2 = sun2 / np.linalg.norm(sun2)
    cfg2 = cfg.replace(normals=cfg.normals + (0.577, 0.577, 0.577), polarity=(1,) * 7,
                       channel_map=tuple(range(7)), channel_gain=(1.3,) + (1.0,) * 6,
                       dark_offset_v=(0.1,) * 7)
    raw2 = simulate_css(np.repeat(sun2, 20, axis=0), CssSimParams.from_config(cfg2),
                        np.random.default_rng(16))
    assert np.all(raw2[:, 0] >= 2.2 - 1e-9)
    res2 = decode_css(raw2, cfg2)
    # a seventh diode on the diagonal replaces it
    assert np.all(res2.flags & int(Flag.SATURATED_COMPENSATED))
    assert res2.valid.all()
    assert np.max(angular_error_deg(res2.vector, sun2)) < 5.0 * np.max(res2.sigma_deg)


def test_one_sample_decodes_to_the_same_bits_alone_and_in_any_batch():
    sun, earth = _outside_eclipse(300, 17)
    raw = simulate_css(sun, CssSimParams.from_config(CFG, earth_albedo=0.3),
                       np.random.default_rng(18), earth=earth)
    whole = decode_css(raw, CFG, earth)
    order = np.random.default_rng(19).permutation(len(raw))
    shuffled = decode_css(raw[order], CFG, earth[order])
    np.testing.assert_array_equal(shuffled.vector, whole.vector[order])
    np.testing.assert_array_equal(shuffled.sigma_deg, whole.sigma_deg[order])
    for i in (0, 7, len(raw) - 1):
        one = decode_css(raw[i], CFG, earth[i])
        np.testing.assert_array_equal(one.vector[0], whole.vector[i])
        np.testing.assert_array_equal(one.flags[0], whole.flags[i])
        for f in EXTRAS:
            np.testing.assert_array_equal(one.extras[f.name][0], whole.extras[f.name][i])


def test_bad_rows_are_bad_input_and_bad_arrays_name_the_field():
    raw = simulate_css(_sphere(4, 20), CssSimParams.from_config(CFG), np.random.default_rng(0))
    raw[1, 2] = np.nan
    raw[2, 3] = -1.0          # far below the dark level: impossible light
    raw[3, 4] = 50.0          # above the ADC range
    res = decode_css(raw, CFG)
    assert res.flags[0] & int(Flag.NOT_CALIBRATED) == 0
    assert res.valid[0]
    assert np.all(res.flags[1:] == int(Flag.BAD_INPUT))
    assert np.all(decode_css(np.zeros((3, 5)), CFG).flags == int(Flag.BAD_INPUT))
    with pytest.raises(InputError, match="'raw'"):
        decode_css(np.zeros((2, 2, 6)), CFG)
    with pytest.raises(InputError, match="'earth'"):
        decode_css(np.zeros((2, 6)), CFG, np.zeros((3, 3)))
    assert decode_css(raw[:1], CFG.replace(calibration_status='uncalibrated')).flags[0] \
        & int(Flag.NOT_CALIBRATED)


def test_channel_map_polarity_and_gains_are_undone():
    cmap = (3, 0, 5, 1, 4, 2)
    cfg = CFG.replace(channel_map=cmap, polarity=(1, -1, 1, -1, 1, 1),
                      dark_offset_v=(0.1, 3.0, 0.1, 3.1, 0.1, 0.1),
                      channel_gain=(1.0, 0.8, 1.2, 1.0, 0.9, 1.1))
    sun = _sphere(3000, 21)
    raw = simulate_css(sun, CssSimParams.from_config(cfg), np.random.default_rng(22))
    res = decode_css(raw, cfg.replace(albedo_unmodelled_sigma=0.0))
    assert res.valid.mean() > 0.999
    assert np.sqrt(np.mean(angular_error_deg(res.vector, sun)[res.valid] ** 2)) < 1.0
    wrong = decode_css(raw, cfg.replace(channel_map=tuple(range(6))))
    assert np.sqrt(np.nanmean(angular_error_deg(wrong.vector, sun) ** 2)) > 5.0 \
        or wrong.valid.mean() < 0.5


def test_a_held_earth_direction_corrects_the_readings_stamped_close_to_it():
    sun, earth = _outside_eclipse(400, 31)
    raw = simulate_css(sun, CssSimParams.from_config(CFG, earth_albedo=0.3),
                       np.random.default_rng(32), earth=earth)
    dec = CssDecoder(CFG)
    stamps = np.full(len(raw), 5_000_000_000, np.int64)
    assert np.all(dec.decode(raw, stamps).extras['earth_corrected'] == 0)   # none held
    per_row = dec.decode(raw, stamps, earth)
    # one Earth direction held (a tumbling spacecraft: one sample each), fresh and stale
    dec.set_earth(5_100_000_000, 3.0 * earth[0])        # any length
    near = dec.decode(raw[:1], stamps[:1])
    assert near.extras['earth_corrected'][0] == 1
    np.testing.assert_array_equal(near.vector[0], per_row.vector[0])
    late = stamps[:1] + int(CFG.earth_max_age_s * 1e9) + 100_000_001
    assert dec.decode(raw[:1], late).extras['earth_corrected'][0] == 0
    assert dec.decode(raw[:1]).extras['earth_corrected'][0] == 0            # no stamps
    with pytest.raises(InputError, match="'earth'"):
        dec.set_earth(0, np.array([0.0, np.nan, 1.0]))
    assert dec.decode(raw[:1], stamps[:1]).extras['earth_corrected'][0] == 1  # kept
    dec.reset()
    assert dec.decode(raw[:1], stamps[:1]).extras['earth_corrected'][0] == 0
