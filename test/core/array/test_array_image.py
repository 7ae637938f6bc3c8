# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Array telemetry images: one and R reads, code range, rejections, round trip."""

from types import SimpleNamespace

import numpy as np
import pytest

from sun_sensor_ros.core.array import KIND
from sun_sensor_ros.core.array.image import ENCODINGS
from sun_sensor_ros.core.errors import InputError


def _cfg(bits=1):
    # The conversion reads only these two fields of an ArrayConfig (4 pixels keep it short).
    return SimpleNamespace(pixel_count=4, readout_bits=bits)


def _one(arr, encoding='mono8', cfg=None):
    return KIND.from_images(np.asarray(arr, dtype=float)[None], encoding, cfg or _cfg())


def test_array_single_and_multi_read_rows():
    arr = np.array([[0, 1, 1, 0], [1, 0, 0, 1]], dtype=float)
    raw = _one(arr)
    assert raw.dtype == np.uint8 and raw.shape == (1, 2, 4)
    np.testing.assert_array_equal(raw[0, 0], [0, 1, 1, 0])
    np.testing.assert_array_equal(raw[0, 1], [1, 0, 0, 1])
    # three reads: rows 2r (X) and 2r + 1 (Y)
    arr = np.arange(24, dtype=float).reshape(6, 4) % 2
    raw = _one(arr)
    assert raw.shape == (1, 2, 3, 4)
    np.testing.assert_array_equal(raw[0, 0], arr[0::2])
    np.testing.assert_array_equal(raw[0, 1], arr[1::2])


@pytest.mark.parametrize('reads', [1, 3])
def test_to_images_is_the_inverse(reads):
    rng = np.random.default_rng(reads)
    shape = (5, 2, 4) if reads == 1 else (5, 2, reads, 4)
    raw = rng.integers(0, 2, shape).astype(np.uint8)
    values, encoding = KIND.to_images(raw, _cfg())
    assert values.shape == (5, 2 * reads, 4) and encoding in ENCODINGS
    np.testing.assert_array_equal(KIND.from_images(values.astype(float), encoding, _cfg()), raw)


@pytest.mark.parametrize('arr, encoding, field', [
    (np.zeros((3, 4)), 'mono8', 'height'),
    (np.zeros((2, 5)), 'mono8', 'width'),
    (np.zeros((2, 4)), '32FC1', 'encoding'),
    (np.array([[0, 2, 0, 0], [0, 0, 0, 0]], dtype=float), 'mono8', 'data'),
])
def test_array_rejects(arr, encoding, field):
    with pytest.raises(InputError) as err:
        _one(arr, encoding)
    assert err.value.field == field


def test_array_code_range_follows_bits():
    arr = np.full((2, 4), 255.0)
    assert _one(arr, cfg=_cfg(8)).max() == 255
    with pytest.raises(InputError, match='exceeds 15'):
        _one(arr, cfg=_cfg(4))
