# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Localising the gap: FOV maps, named regions, profiles and channel shares."""

import numpy as np
import pytest

from sun_sensor_ros.gap.regions import fov_map, localise, profile


def _data(n=4000, seed=0):
    rng = np.random.default_rng(seed)
    a = rng.uniform(-5, 5, (n, 2))
    power = np.ones(n)                           # noise level everywhere
    corner = (a[:, 0] > 3.4) & (a[:, 1] < -3.4)  # the gap sits in the +X/-Y corner
    power[corner] += 9.0
    return a, power, corner


def test_fov_map_counts_and_shares():
    a, power, corner = _data()
    m = fov_map(a, power, np.ones(len(power)), nbins=6)
    assert np.sum(m['count']) == len(power)
    assert np.sum(m['share']) == pytest.approx(1.0)
    # Bin (row = y, column = x): the +X/-Y corner is row 0, last column.
    assert m['share'][0, -1] > 0.9
    assert m['rms'][0, -1] == pytest.approx(np.sqrt(10.0), rel=0.05)


def test_named_region_is_the_corner_with_the_gap():
    a, power, corner = _data()
    t = np.arange(len(power)) * 0.1
    temp = np.where(corner, 40.0, 20.0) + np.random.default_rng(1).normal(0, 0.1, len(t))
    per_ch = np.stack([power, np.ones(len(t)), np.ones(len(t)), np.ones(len(t))], axis=1)
    out = localise(a, power, np.ones(len(t)), t, np.ones(len(t)), {'temperature_c': temp},
                   per_ch, ('A', 'B', 'C', 'D'), 1.0)
    top = out['regions'][0]
    assert top['where'] == '+X/-Y'
    assert top['alpha_x_deg'][0] > 3.0 and top['alpha_y_deg'][1] < -3.0
    assert top['share'] > 0.5
    assert out['columns']['temperature_c']['concentrated']
    assert out['channels'][0]['name'] == 'A' and out['channels'][0]['share'] == \
        pytest.approx(1.0)
    assert not out['time']['concentrated']       # the gap does not drift with time


def test_no_excess_gives_no_region():
    a = np.random.default_rng(2).uniform(-5, 5, (500, 2))
    out = localise(a, np.ones(500), np.ones(500), np.arange(500.0), np.ones(500), {})
    assert out['regions'] == []


def test_profile_of_a_constant_is_empty():
    p = profile(np.ones(50), np.ones(50), np.zeros(50))
    assert p['edges'] == [] and not p['concentrated']
