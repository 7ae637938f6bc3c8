# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""A small, seeded version of the withheld-effect validation (full matrix: bench_gap.py)."""

import numpy as np
import pytest

from sun_sensor_ros.gap.diagnose import diagnose
from sun_sensor_ros.gap.validate import (default_values, format_summary, NONE, run_case,
                                         simulate_case, summarise)


@pytest.fixture(scope='module')
def qvalues():
    return default_values('quadrant')


@pytest.fixture(scope='module')
def avalues():
    return default_values('array')


def test_quadrant_effect_free_data_has_no_gap(qvalues):
    r = run_case('quadrant', qvalues, [], 500, seed=21)
    assert r['predicted'] == NONE
    assert r['verdict'] == 'no significant gap'


@pytest.mark.parametrize('effect', ['saturation_crosstalk', 'dark_offset', 'front_end'])
def test_quadrant_obvious_effects_are_identified(qvalues, effect):
    r = run_case('quadrant', qvalues, [effect], 500, seed=22)
    assert r['predicted'] == effect
    assert r['selected'][0] == effect
    # The fitted model shrinks the gap nearly as much as the true model.
    assert r['shrink_pct'] >= 0.9 * r['oracle_shrink_pct']
    assert r['oracle_shrink_pct'] > 30


def test_quadrant_front_end_fit_finds_the_inverted_channels_and_levels(qvalues):
    # The discrete fit of the front end: which channels read inverted, about which level.
    from sun_sensor_ros.core.quadrant.gap_model import QuadrantGapModel
    ms, truth, pairs = simulate_case('quadrant', qvalues, ['front_end'], 500,
                                     np.random.default_rng(5))
    (effect, (channels, levels)), = pairs
    model = QuadrantGapModel(ms, qvalues)
    idx = np.arange(len(ms))
    nu = np.array([np.log(truth.intensity_v / model.base.intensity_v)])
    base = model.with_nuisance(model.base, nu)
    got_channels, got_levels = model.fit_discrete(effect, base, nu, idx)
    assert got_channels == channels
    assert np.allclose(got_levels, levels, atol=2e-3)
    clean, _, _ = simulate_case('quadrant', qvalues, [], 500, np.random.default_rng(6))
    clean_model = QuadrantGapModel(clean, qvalues)
    assert clean_model.fit_discrete(effect, clean_model.base, np.zeros(1), idx) == ((), ())


ARRAY_SUBSET = ['mask_offset', 'threshold_offset', 'dead_pixels']


def test_array_effect_free_and_mask_offset(avalues):
    clean = run_case('array', avalues, [], 250, seed=23, effect_names=ARRAY_SUBSET)
    assert clean['predicted'] == NONE
    r = run_case('array', avalues, ['mask_offset'], 250, seed=24, effect_names=ARRAY_SUBSET)
    assert r['predicted'] == 'mask_offset'
    assert r['shrink_pct'] >= 0.9 * r['oracle_shrink_pct']
    s = summarise('array', ARRAY_SUBSET, [clean, r])
    assert s['no_gap_rate'] == 1.0 and s['top1_rate'] == 1.0
    # The true model beats the baseline on held-out data: the effect is observable.
    assert r['oracle_observable'] and s['n_observable'] == 1
    assert s['top1_rate_observable'] == 1.0
    # A run whose effect even the true model cannot show is left out of that rate only.
    hidden = dict(r, predicted=NONE, oracle_observable=False)
    s2 = summarise('array', ARRAY_SUBSET, [clean, r, hidden])
    assert s2['top1_rate'] == 0.5 and s2['top1_rate_observable'] == 1.0
    assert s['confusion']['mask_offset']['mask_offset'] == 1
    text = format_summary(s)
    assert 'confusion matrix' in text and 'top-1 identification: 100.0%' in text


@pytest.mark.parametrize('effect', ['stray_light', 'threshold_offset'])
def test_array_stray_light_and_threshold_offset_are_told_apart(avalues, effect):
    # The background grows as 1 / cos of the sun's incidence and follows the slits' view
    # factor; a threshold offset is the same at every pixel and angle.
    pair = ['stray_light', 'threshold_offset']
    r = run_case('array', avalues, [effect], 400, seed=25, effect_names=pair)
    assert r['predicted'] == effect
    assert r['equivalent'] == []
    assert r['shrink_pct'] >= 0.9 * r['oracle_shrink_pct'] > 30


def test_array_greedy_addition_that_only_refines_the_first_effect_is_pruned(avalues):
    # A mask height error alone: fitting a rotation together with it refines the coarse
    # height fit, which wins on held-out data; refitting the height alone from there shows
    # that the rotation itself is not needed (diagnose._prune).
    pair = ['mask_height_error', 'mask_rotation']
    ms, _, _ = simulate_case('array', avalues, ['mask_height_error'], 600,
                             np.random.default_rng(16000))
    rep = diagnose(ms, avalues, seed=16000, localise_gap=False, effect_names=pair)
    steps = rep['selected']['steps']
    assert [s.get('added') for s in steps[:2]] == pair
    assert steps[2].get('removed') == 'mask_rotation' and abs(steps[2]['loss_t']) < 4.0
    assert rep['selected']['effects'] == ['mask_height_error']
    assert rep['verdict'] == 'gap explained by mask_height_error'


def test_a_discrete_effect_that_finds_nothing_is_the_baseline(qvalues):
    # No channel inverted in effect-free data: the front-end fit finds nothing, and its
    # refit must not be credited with what it adds to the baseline's optimisation (an
    # empty dead-pixel list was once "the gap" of an effect-free truthless array spin).
    ms, _, _ = simulate_case('quadrant', qvalues, [], 400, np.random.default_rng(8))
    rep = diagnose(ms, qvalues, seed=8, localise_gap=False,
                   effect_names=['front_end', 'dark_offset'])
    fe = next(e for e in rep['effects'] if e['name'] == 'front_end')
    assert fe['params']['front_end']['inverted_channels'] == []
    assert fe['heldout']['loss_gain'] == 0.0 and not fe['significant']
    fit = rep['_fits']['single']['front_end']
    assert fit.absent() == ['front_end']
    assert np.array_equal(fit.nuisance, rep['_fits']['baseline'].nuisance)
