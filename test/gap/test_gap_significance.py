# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The held-out significance rules: paired t, effect size, the penalised score."""

import numpy as np
import pytest

from sun_sensor_ros.gap.significance import (effect_significance, gap_shrink,
                                             heldout_significance, MIN_SHRINK, paired_t,
                                             score)


def test_paired_t_sign_and_size():
    rng = np.random.default_rng(0)
    a = rng.normal(5.0, 1.0, 400)
    assert paired_t(a, a - 1.0 + rng.normal(0, 0.1, 400)) > 50    # b clearly better
    assert paired_t(a, a + 1.0 + rng.normal(0, 0.1, 400)) < -50
    assert paired_t(a, a) == 0.0


def test_significance_needs_an_effect_size():
    rng = np.random.default_rng(34)
    before = rng.chisquare(4, 20000) + 0.2            # a gap of 0.2 per sample over noise
    tiny = before - 0.005                             # removes 2.5 % of it, very consistently
    t, _, sig_t = heldout_significance(before, tiny)
    assert sig_t and t > 100                          # a t statistic alone would call it real
    excess = 0.2 * len(before)
    assert gap_shrink(before, tiny, excess) == pytest.approx(0.025)
    assert gap_shrink(before, tiny, excess) < MIN_SHRINK
    assert not effect_significance(before, tiny, excess)[2]
    big = before - 0.05
    assert gap_shrink(before, big, excess) == pytest.approx(0.25)
    assert effect_significance(before, big, excess)[2]
    # The denominator is never below the gain: a shrink is at most 1.
    assert gap_shrink(before, before - 0.3, excess) == pytest.approx(1.0)


def test_score_charges_log_n_per_free_parameter_on_the_loss_scaled_to_the_set():
    loss = np.full(30, 2.0)
    assert score(loss, 100, 0) == pytest.approx(200.0)
    assert score(loss, 100, 2) - score(loss, 100, 0) == pytest.approx(2.0 * np.log(100))
