# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Carrying a body-frame direction between stamps by the gyro's rates."""

import numpy as np
import pytest

from sun_sensor_ros.core.fusion.align import RateBuffer, rotate


def _buffer(n=200, seed=0):
    rng = np.random.default_rng(seed)
    stamps = np.arange(n) * 100_000_000
    rates = rng.normal(0.0, 0.1, (n, 3))
    buf = RateBuffer(keep_s=100.0)
    order = rng.permutation(n)          # out of order: inserted in place
    for k in order:
        buf.add(int(stamps[k]), rates[k])
    return buf, stamps, rates


def test_carry_is_the_step_by_step_integration_both_ways():
    buf, stamps, rates = _buffer()
    v = np.array([1.0, 0.0, 0.0])
    direct = v.copy()
    for k in range(10, 60):
        direct = rotate(direct, -0.5 * (rates[k] + rates[k + 1]) * 0.1)
    there = buf.carry(v, int(stamps[10]), int(stamps[60]))
    np.testing.assert_allclose(there, direct, atol=1e-12)
    np.testing.assert_allclose(buf.carry(there, int(stamps[60]), int(stamps[10])), v,
                               atol=1e-12)


def test_a_constant_rate_turns_the_sun_the_other_way():
    buf = RateBuffer()
    w = np.array([0.0, 0.0, np.radians(10.0)])          # 10 deg/s about +Z
    for k in range(11):
        buf.add(k * 100_000_000, w)
    got = buf.carry(np.array([1.0, 0.0, 0.0]), 0, 1_000_000_000)
    np.testing.assert_allclose(got, [np.cos(np.radians(10.0)), -np.sin(np.radians(10.0)),
                                     0.0], atol=1e-12)
    # half-way between rates: the interpolated rate
    half = buf.carry(np.array([1.0, 0.0, 0.0]), 0, 550_000_000)
    np.testing.assert_allclose(np.degrees(np.arctan2(-half[1], half[0])), 5.5, atol=1e-9)


def test_coverage_and_bad_rates():
    buf, stamps, _ = _buffer(20)
    gap = 100_000_000
    assert buf.covers(int(stamps[2]), int(stamps[15]), gap)
    assert not buf.covers(int(stamps[2]), int(stamps[-1]) + 5 * gap, gap)
    assert not RateBuffer().covers(0, 1, gap)
    with pytest.raises(ValueError, match='angular_velocity'):
        buf.add(0, np.array([np.nan, 0.0, 0.0]))
