# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Truthless gap diagnosis of the kinds beside the quadrant: the array's 1-bit codes, the PSD."""

import numpy as np
import pytest

from sun_sensor_ros.gap.diagnose import diagnose
from sun_sensor_ros.gap.truthless import grid_steps_deg
from sun_sensor_ros.gap.truthless_validate import run_truthless_case, simulate_spin
from sun_sensor_ros.gap.validate import default_values

NAMES = ['mask_offset', 'threshold_offset', 'stray_light']


@pytest.fixture(scope='module')
def values():
    return default_values('array')


def test_array_spin_with_a_threshold_offset_is_identified_and_the_sun_recovered(values):
    ms, _, _, motion = simulate_spin('array', values, ['threshold_offset'], 300,
                                     np.random.default_rng(2), varying=True)
    assert ms.truthless
    rep = diagnose(ms, values, seed=2, localise_gap=False, effect_names=NAMES)
    assert rep['effects'][0]['name'] == 'threshold_offset'
    assert rep['selected']['effects'] == ['threshold_offset']
    # The threshold offset is the intensity but for its prior, which is there with truth
    # too: no reason to call it unobservable without truth.
    assert rep['truthless']['unobservable'] == {}
    model = rep['_fits']['model']
    sun = model.sun_vectors(rep['_fits']['selected'].nuisance)
    err_deg = np.degrees(np.arccos(np.clip(np.sum(sun * motion['sun'], axis=1), -1, 1)))
    assert float(np.median(err_deg)) < 0.05


def test_array_effect_free_spin_has_no_gap(values):
    ms, _, _, _ = simulate_spin('array', values, [], 300, np.random.default_rng(3))
    rep = diagnose(ms, values, seed=3, localise_gap=False, effect_names=NAMES)
    assert rep['verdict'] == 'no significant gap'
    assert rep['truthless']['n_segments'] == 3


def test_grid_start_passes_scale_with_the_field():
    assert grid_steps_deg(5.0) == pytest.approx((0.5, 0.1))
    steps = grid_steps_deg(45.0)
    assert steps[0] == pytest.approx(4.5) and steps[-1] <= 0.2
    assert all(b < a for a, b in zip(steps, steps[1:]))


def test_psd_spin_with_a_scale_error_is_identified_and_an_effect_free_one_has_no_gap():
    # The PSD's gap model is the quadrant's with its own simulator and decoder: the
    # truthless wrapper needs nothing else of it.
    values = default_values('psd')
    names = ['pinhole_height_error', 'pinhole_offset', 'albedo']
    rec = run_truthless_case('psd', values, ['pinhole_height_error'], 900, 2001,
                             effect_names=names)
    assert rec['predicted'] == 'pinhole_height_error', rec['verdict']
    clean = run_truthless_case('psd', values, [], 900, 2000, effect_names=names)
    assert clean['predicted'] == 'none', clean['verdict']


def test_array_spin_with_a_mask_rotation_is_identified_with_the_suns_following_the_mask(values):
    # A mask turned about the boresight turns every decoded sun: only a geometry scan that
    # moves the segments' suns along with the mask (fitting._valley) sees the rotation's
    # gain, not just what it costs at the suns of the unturned mask.
    rec = run_truthless_case('array', values, ['mask_rotation'], 600, 8001,
                             effect_names=['mask_rotation', 'source_angular_size'])
    assert rec['predicted'] == 'mask_rotation', rec['verdict']
    true_deg = rec['true_params']['mask_rotation']['rotation_deg']
    fitted_deg = rec['fitted_params']['mask_rotation']['rotation_deg']
    assert abs(fitted_deg - true_deg) < 0.3
