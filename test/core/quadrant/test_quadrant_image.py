# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Quadrant telemetry images: layout, units, rejections, round trip."""

import numpy as np
import pytest

from sun_sensor_ros.core.errors import InputError
from sun_sensor_ros.core.four_channel.image import ENCODINGS
from sun_sensor_ros.core.quadrant import KIND, QuadrantConfig


CFG = QuadrantConfig()


def _one(arr, encoding='32FC1'):
    return KIND.from_images(np.asarray(arr, dtype=float)[None], encoding, CFG)


def test_quadrant_layout_maps_to_core_order():
    # Image rows: [A, B] / [D, C]; core order [A, B, C, D].
    np.testing.assert_array_equal(_one([[1.0, 2.0], [4.0, 3.0]]), [[1.0, 2.0, 3.0, 4.0]])


def test_to_images_is_the_inverse():
    rng = np.random.default_rng(1)
    raw = rng.uniform(0.0, 2.0, (5, 4))
    values, encoding = KIND.to_images(raw, CFG)
    assert values.shape == (5, 2, 2) and encoding in ENCODINGS
    np.testing.assert_array_equal(KIND.from_images(values, encoding, CFG), raw)


@pytest.mark.parametrize('encoding', ['16UC1', 'mono16'])
def test_quadrant_counts_convert_to_volts(encoding):
    out = _one([[4095.0, 0.0], [1000.0, 2048.0]], encoding)
    c = CFG.counts_to_v
    np.testing.assert_allclose(out, [[4095 * c, 0.0, 2048 * c, 1000 * c]])


@pytest.mark.parametrize('arr, encoding, field', [
    (np.ones((1, 2)), '32FC1', 'height'),
    (np.ones((2, 3)), '32FC1', 'width'),
    (np.ones((2, 2)), 'mono8', 'encoding'),
    (np.array([[np.nan, 1.0], [1.0, 1.0]]), '64FC1', 'data'),
    (np.array([[1.0, 1.0], [1.0, -np.inf]]), '32FC1', 'data'),
])
def test_quadrant_rejects(arr, encoding, field):
    with pytest.raises(InputError) as err:
        _one(arr, encoding)
    assert err.value.field == field


def test_quadrant_non_finite_error_names_row_and_column():
    with pytest.raises(InputError, match='row 1, column 0'):
        _one([[1.0, 1.0], [np.nan, 1.0]])
