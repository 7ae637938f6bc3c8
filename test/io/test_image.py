# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Tests for sun_sensor_ros.io.image (raw telemetry images to numpy, ROS-free)."""

import array
from types import SimpleNamespace

import numpy as np
import pytest

from sun_sensor_ros.errors import InputError
from sun_sensor_ros.io.image import (array_codes_from_image, image_to_array,
                                     quadrant_signals_from_image)

DTYPES = {'32FC1': 'f4', '64FC1': 'f8', '16UC1': 'u2', 'mono16': 'u2', 'mono8': 'u1',
          '8UC1': 'u1'}


def _msg(values, encoding, bigendian=False, pad=0, data_kind='bytes'):
    arr = np.asarray(values).astype(('>' if bigendian else '<') + DTYPES[encoding])
    h, w = arr.shape
    rows = [arr[r].tobytes() + b'\xee' * pad for r in range(h)]
    raw = b''.join(rows)
    data = {'bytes': raw, 'array': array.array('B', raw), 'memoryview': memoryview(raw),
            'numpy': np.frombuffer(raw, np.uint8).copy()}[data_kind]
    return SimpleNamespace(height=h, width=w, encoding=encoding, is_bigendian=int(bigendian),
                           step=w * arr.itemsize + pad, data=data)


@pytest.mark.parametrize('encoding', sorted(DTYPES))
@pytest.mark.parametrize('bigendian', [False, True])
@pytest.mark.parametrize('data_kind', ['bytes', 'array', 'memoryview', 'numpy'])
def test_round_trip_every_encoding_byte_order_and_buffer_type(encoding, bigendian, data_kind):
    values = np.array([[1, 2, 3], [250, 7, 0]], dtype=float)
    out = image_to_array(_msg(values, encoding, bigendian, data_kind=data_kind))
    assert out.dtype == np.float64 and out.shape == (2, 3)
    np.testing.assert_array_equal(out, values)


def test_float_values_exact_and_padded_rows_skipped():
    values = np.array([[0.125, -1.5], [3.25, 1e-3]])
    out = image_to_array(_msg(values, '64FC1', pad=5))
    np.testing.assert_array_equal(out, values)
    out = image_to_array(_msg(values, '32FC1', bigendian=True, pad=3))
    np.testing.assert_allclose(out, values.astype(np.float32))


def test_big_endian_is_honoured():
    # 0x0102 big-endian is 258; read little-endian it would be 513.
    msg = SimpleNamespace(height=1, width=1, encoding='16UC1', is_bigendian=1, step=2,
                          data=b'\x01\x02')
    assert image_to_array(msg)[0, 0] == 258
    msg.is_bigendian = 0
    assert image_to_array(msg)[0, 0] == 513


@pytest.mark.parametrize('change, field, text', [
    ({'encoding': 'rgb8'}, 'encoding', 'unsupported'),
    ({'encoding': None}, 'encoding', 'string'),
    ({'height': 0}, 'height', 'positive'),
    ({'width': -1}, 'width', 'positive'),
    ({'height': 2.0}, 'height', 'integer'),
    ({'step': 3}, 'step', 'less than'),
    ({'data': b'\x00' * 7}, 'data', '7 bytes'),
    ({'data': b''}, 'data', '0 bytes'),
    ({'data': np.zeros(4, np.float32)}, 'data', 'uint8'),
    ({'data': 12}, 'data', 'byte'),
    ({'data': None}, 'data', 'byte'),
])
def test_errors_name_the_field(change, field, text):
    msg = _msg([[1.0, 2.0], [3.0, 4.0]], '16UC1')
    for k, v in change.items():
        setattr(msg, k, v)
    with pytest.raises(InputError) as err:
        image_to_array(msg)
    assert err.value.field == field
    assert text in str(err.value) and f"'{field}'" in str(err.value)


def test_python_list_data_is_accepted_and_range_checked():
    msg = _msg([[1, 2]], 'mono8')
    msg.data = [1, 2]
    np.testing.assert_array_equal(image_to_array(msg), [[1, 2]])
    msg.data = [1, 300]
    with pytest.raises(InputError, match="'data'"):
        image_to_array(msg)


class _Cfg:
    counts_to_v = 3.3 / 4095
    pixel_count = 4
    readout_bits = 1


def test_quadrant_layout_maps_to_core_order():
    # Image rows: [A, B] / [D, C]; core order [A, B, C, D].
    arr = np.array([[1.0, 2.0], [4.0, 3.0]])
    np.testing.assert_array_equal(quadrant_signals_from_image(arr, '32FC1', _Cfg()),
                                  [[1.0, 2.0, 3.0, 4.0]])


@pytest.mark.parametrize('encoding', ['16UC1', 'mono16'])
def test_quadrant_counts_convert_to_volts(encoding):
    arr = np.array([[4095.0, 0.0], [1000.0, 2048.0]])
    out = quadrant_signals_from_image(arr, encoding, _Cfg())
    np.testing.assert_allclose(out, [[3.3, 0.0, 2048 * 3.3 / 4095, 1000 * 3.3 / 4095]])


@pytest.mark.parametrize('arr, encoding, field', [
    (np.ones((1, 2)), '32FC1', 'height'),
    (np.ones((2, 3)), '32FC1', 'width'),
    (np.ones((2, 2)), 'mono8', 'encoding'),
    (np.array([[np.nan, 1.0], [1.0, 1.0]]), '64FC1', 'data'),
    (np.array([[1.0, 1.0], [1.0, -np.inf]]), '32FC1', 'data'),
])
def test_quadrant_rejects(arr, encoding, field):
    with pytest.raises(InputError) as err:
        quadrant_signals_from_image(arr, encoding, _Cfg())
    assert err.value.field == field


def test_quadrant_non_finite_error_names_row_and_column():
    with pytest.raises(InputError, match='row 1, column 0'):
        quadrant_signals_from_image(np.array([[1.0, 1.0], [np.nan, 1.0]]), '32FC1', _Cfg())


def test_array_single_and_multi_read_rows():
    arr = np.array([[0, 1, 1, 0], [1, 0, 0, 1]], dtype=float)
    cx, cy = array_codes_from_image(arr, 'mono8', _Cfg())
    assert cx.dtype == np.uint8 and cx.shape == (1, 4) and cy.shape == (1, 4)
    np.testing.assert_array_equal(cx, [[0, 1, 1, 0]])
    np.testing.assert_array_equal(cy, [[1, 0, 0, 1]])
    # three reads: rows 2r (X) and 2r + 1 (Y)
    arr = np.arange(24, dtype=float).reshape(6, 4) % 2
    cfg = _Cfg()
    cx, cy = array_codes_from_image(arr, 'mono8', cfg)
    assert cx.shape == (1, 3, 4) and cy.shape == (1, 3, 4)
    np.testing.assert_array_equal(cx[0], arr[0::2])
    np.testing.assert_array_equal(cy[0], arr[1::2])


@pytest.mark.parametrize('arr, encoding, field', [
    (np.zeros((3, 4)), 'mono8', 'height'),
    (np.zeros((2, 5)), 'mono8', 'width'),
    (np.zeros((2, 4)), '32FC1', 'encoding'),
    (np.array([[0, 2, 0, 0], [0, 0, 0, 0]], dtype=float), 'mono8', 'data'),
])
def test_array_rejects(arr, encoding, field):
    with pytest.raises(InputError) as err:
        array_codes_from_image(arr, encoding, _Cfg())
    assert err.value.field == field


def test_array_code_range_follows_bits():
    cfg = _Cfg()
    cfg.readout_bits = 8
    arr = np.full((2, 4), 255.0)
    cx, _ = array_codes_from_image(arr, 'mono8', cfg)
    assert cx.max() == 255
    cfg.readout_bits = 4
    with pytest.raises(InputError, match='exceeds 15'):
        array_codes_from_image(arr, 'mono8', cfg)
