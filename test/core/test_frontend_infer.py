# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Reading a front end from a measurement set: unit, polarity, reference, channel order."""

import numpy as np
import pytest

from sun_sensor_ros.calibration.lab_sensors import (cosine_diodes_light, grid_deg, lab_set,
                                                    sweep_deg)
from sun_sensor_ros.core.channel_order import channel_order, in_model_order
from sun_sensor_ros.core.frontend_infer import (cosine_reference, estimate_front_end,
                                                infer_scale, intensity_reference,
                                                relative_polarity)

_DARK = [900.0, 905.0, 898.0, 902.0]


def _diodes(angles, dark=_DARK, polarity=(-1, -1, -1, -1), intensities=(1.0,), bits=10,
            fs=1023.0, seed=1):
    return lab_set(angles, lambda s: cosine_diodes_light(s, 35.0, (1.0, 1.05, 0.97, 1.02)),
                   250.0, dark, list(polarity), 1.0, bits, fs, seed, intensities)


def test_scale_of_counts_volts_and_converter_steps():
    counts = infer_scale(np.array([[12.0, 700.0], [300.0, 1001.0]]))
    assert (counts.unit, counts.full_scale, counts.adc_bits) == ('counts', 1023.0, 10)
    volts = infer_scale(np.array([[0.12, 1.7], [0.9, 2.9]]))
    assert volts.unit == 'V' and volts.full_scale == 3.0 and volts.adc_bits == 0
    steps = np.arange(0, 3000, 7)[:, None] * (3.3 / 4095) * np.ones((1, 4))
    conv = infer_scale(steps)
    assert conv.unit == 'V' and conv.adc_bits == 12 and conv.full_scale == pytest.approx(3.3)
    with pytest.raises(ValueError):
        infer_scale(np.full((3, 4), np.nan))


@pytest.mark.parametrize('polarity', [(-1, -1, -1, -1), (1, -1, 1, -1), (1, 1, 1, 1)])
def test_relative_polarity_of_any_sign_pattern(polarity):
    ms = _diodes(grid_deg(20.0, 1.0), dark=[50.0 if p > 0 else 900.0 for p in polarity],
                 polarity=polarity)
    signs, how = relative_polarity(ms.raw, ms.sun)
    rel = tuple(p * polarity[0] for p in polarity)
    assert signs == rel or signs == tuple(-p for p in rel), how


def test_two_lamp_intensities_settle_levels_only_where_the_light_varies():
    # Cosine diodes over +-40 deg: each channel's light changes several-fold with the
    # direction, so the level that stays put while the lamp changes is the reference.
    dark = [240.0, 256.0, 249.0, 262.0]
    wide = _diodes(grid_deg(40.0, 1.0), dark=dark, polarity=(1, 1, 1, 1), fs=4095.0,
                   bits=12, intensities=(1.0, 0.6))
    settled, _, how = intensity_reference(wide.raw, wide.sun, 1.0)
    assert settled is not None, how
    assert np.allclose(settled.reference, dark, atol=3.0)
    est = estimate_front_end(wide.raw, wide.sun, wide.t)
    assert est.sign_settled and est.reference_settled and est.polarity == (1, 1, 1, 1)
    # Cosine diodes in a narrow field light alike in every direction: a level traded for
    # a per-sample intensity fits as well, so the levels are a finding, not a guess.
    ms = _diodes(grid_deg(15.0, 1.5), intensities=(1.0, 0.6))
    settled, _, how = intensity_reference(ms.raw, ms.sun, 1.0)
    assert settled is None and 'not identified' in how


def test_the_cosine_law_settles_a_wide_field_and_not_a_narrow_one():
    wide = _diodes(grid_deg(25.0, 1.0), dark=[900.0] * 4)
    scale = infer_scale(wide.raw)
    settled, how = cosine_reference(wide.raw, wide.sun, (1, 1, 1, 1), 1.0, scale)
    assert settled is not None, how
    assert np.allclose(settled.reference, 900.0, atol=5.0)
    narrow = _diodes(grid_deg(4.0, 0.25), dark=[900.0] * 4)
    settled, how = cosine_reference(narrow.raw, narrow.sun, (1, 1, 1, 1), 1.0, scale)
    assert settled is None and 'too narrow' in how


def test_one_intensity_in_a_narrow_field_leaves_the_reference_open():
    ms = _diodes(grid_deg(4.0, 0.25))
    est = estimate_front_end(ms.raw, ms.sun, ms.t)
    assert not est.reference_settled
    assert any('not identified' in f for f in est.findings)


@pytest.mark.parametrize('order', [(0, 1, 2, 3), (1, 2, 3, 0), (1, 0, 3, 2), (3, 1, 2, 0)])
def test_channel_order_is_read_from_how_the_shares_move(order):
    ms = _diodes(grid_deg(20.0, 1.0), polarity=(1, 1, 1, 1), dark=[0.0] * 4)
    nominal = ms.raw.astype(float)                    # model order: the lab's own columns
    wired = nominal[:, np.argsort(order)]             # raw column order[k] is channel k
    got, how = channel_order(wired, nominal)
    assert got == order, how
    assert in_model_order(list(wired[0]), got) == list(nominal[0])


def test_a_single_axis_sweep_does_not_settle_the_channel_order():
    # channels on either side of the swept axis move alike: the order is a finding, not a
    # guess
    ms = _diodes(sweep_deg(30.0, 0.25), polarity=(1, 1, 1, 1), dark=[0.0] * 4)
    nominal = ms.raw.astype(float)
    got, how = channel_order(nominal[:, [3, 2, 1, 0]], nominal)
    assert got is None and 'not settled' in how
