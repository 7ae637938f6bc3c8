# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Raw telemetry images (sensor_msgs/Image fields) to numpy, without rclpy.

The nodes and ``sun_sensor_bag`` both receive raw telemetry as sensor_msgs/Image. These
functions accept any object with the Image attributes (an rclpy message or a message
deserialised by rosbags: ``height``, ``width``, ``encoding``, ``is_bigendian``, ``step``,
``data``), check every field and return numpy arrays the decoders take:

* :func:`image_to_array` -> ``(H, W)`` float64, values as transmitted (volts or counts);
* :func:`quadrant_signals_from_image` -> ``(1, 4)`` volts in core order ``[A, B, C, D]``
  from the 2x2 layout ``row 0 = [A, B]``, ``row 1 = [D, C]``;
* :func:`array_codes_from_image` -> ``(codes_x, codes_y)`` uint8 readout codes from the
  ``2`` or ``2R`` rows (row ``2r`` the X array, row ``2r + 1`` the Y array, read ``r``).

Batched twins for many messages of one layout (``sun_sensor_bag process``, a node's
backlog): :func:`images_to_array` -> ``(n, H, W)``, :func:`quadrant_signals_from_images`,
:func:`array_codes_from_images`; each equals stacking the single-image results (same
element-wise operations) and raises on any problem, so the caller converts that batch one
image at a time to name the message.

Every problem raises :class:`sun_sensor_ros.errors.InputError` naming the field
(``encoding``, ``height``, ``width``, ``step`` or ``data``) and the reason.
"""

from typing import Any, Dict, Optional, Sequence, Tuple

import numpy as np

from sun_sensor_ros.errors import InputError

__all__ = [
    'ARRAY_ENCODINGS',
    'ENCODINGS',
    'QUADRANT_COUNT_ENCODINGS',
    'QUADRANT_ENCODINGS',
    'array_codes_from_image',
    'array_codes_from_images',
    'image_to_array',
    'images_to_array',
    'payload_to_array',
    'quadrant_signals_from_image',
    'quadrant_signals_from_images',
]

# encoding -> (numpy kind and size, bytes per value); single channel only.
ENCODINGS: Dict[str, Tuple[str, int]] = {
    '32FC1': ('f4', 4),
    '64FC1': ('f8', 8),
    '16UC1': ('u2', 2),
    'mono16': ('u2', 2),
    'mono8': ('u1', 1),
    '8UC1': ('u1', 1),
}
QUADRANT_ENCODINGS = ('32FC1', '64FC1', '16UC1', 'mono16')
QUADRANT_COUNT_ENCODINGS = ('16UC1', 'mono16')
ARRAY_ENCODINGS = ('mono8', '8UC1')

# Resolved dtypes, so the per-message path does not build them each time.
_DTYPES = {(enc, big): np.dtype(('>' if big else '<') + kind)
           for enc, (kind, _) in ENCODINGS.items() for big in (False, True)}


def _as_bytes(data: Any) -> np.ndarray:
    """Return the image payload as a flat uint8 array without copying when possible."""
    if isinstance(data, np.ndarray):
        if data.dtype != np.uint8:
            raise InputError('data', f'expected uint8 bytes, got a {data.dtype} array')
        return np.ascontiguousarray(data).reshape(-1)
    try:
        return np.frombuffer(data, dtype=np.uint8)
    except (TypeError, ValueError, BufferError):
        pass
    # rclpy accepts Python sequences when a message is built by hand; the slow path is only
    # for those, never for messages that arrive from the middleware.
    try:
        arr = np.asarray(data)
    except (TypeError, ValueError) as exc:
        raise InputError('data', f'not a byte buffer ({type(data).__name__}): {exc}') from None
    if arr.ndim != 1 or (arr.size and (arr.dtype.kind not in 'iu' or arr.min() < 0
                                       or arr.max() > 255)):
        raise InputError('data', f'not a sequence of bytes ({type(data).__name__})')
    return arr.astype(np.uint8)


def image_to_array(msg: Any) -> np.ndarray:
    """Convert a sensor_msgs/Image-like object to an ``(H, W)`` float64 array.

    Supported encodings: 32FC1, 64FC1 (values as sent), 16UC1 and mono16 (raw ADC counts),
    mono8 and 8UC1 (codes). ``is_bigendian`` selects the byte order of multi-byte values.
    ``step`` (bytes per row) must be at least ``width * bytes_per_value``; rows may carry
    padding after the values, which is skipped. ``len(data)`` must equal ``height * step``.

    Raises:
        InputError: naming the field (encoding, height, width, step or data) and the reason.

    """
    encoding = getattr(msg, 'encoding', None)
    if not isinstance(encoding, str):
        raise InputError('encoding', f'expected a string, got {encoding!r}')
    spec = ENCODINGS.get(encoding)
    if spec is None:
        raise InputError('encoding', f"unsupported encoding '{encoding}'; expected one of "
                         + ', '.join(ENCODINGS))
    height = _dimension(msg, 'height')
    width = _dimension(msg, 'width')
    step = _dimension(msg, 'step', allow_zero=True)
    nbytes = spec[1]
    if step < width * nbytes:
        raise InputError('step', f'{step} bytes is less than width * {nbytes} = '
                         f'{width * nbytes} bytes for {encoding}')
    buf = _as_bytes(getattr(msg, 'data', None))
    if buf.size != height * step:
        raise InputError('data', f'has {buf.size} bytes, expected height * step = '
                         f'{height} * {step} = {height * step}')
    dtype = _DTYPES[(encoding, bool(getattr(msg, 'is_bigendian', False)))]
    if step == width * nbytes:
        values = buf.view(dtype) if nbytes == 1 else np.frombuffer(buf, dtype=dtype)
        return values.reshape(height, width).astype(np.float64)
    # Padded rows: a strided view over the raw bytes skips the padding without a copy.
    values = np.ndarray((height, width), dtype=dtype, buffer=buf, strides=(step, nbytes))
    return values.astype(np.float64)


def images_to_array(msgs: Sequence[Any]) -> Optional[np.ndarray]:
    """Convert n Image-like objects of one layout to ``(n, H, W)`` float64, or None.

    None when the messages differ in encoding, size, step or byte order, or the first one
    is malformed, or a payload has the wrong length (convert those one by one with
    :func:`image_to_array` for the error). Otherwise equal to stacking
    :func:`image_to_array` of each.
    """
    first = msgs[0]
    layout = (first.encoding, first.height, first.width, first.step, first.is_bigendian)
    datas = []
    for m in msgs:
        if (m.encoding, m.height, m.width, m.step, m.is_bigendian) != layout:
            return None
        d = m.data
        if not isinstance(d, (bytes, bytearray, memoryview)):
            if not isinstance(d, np.ndarray) or d.dtype != np.uint8:
                try:
                    d = memoryview(d).cast('B')
                except (TypeError, ValueError):
                    return None
        datas.append(d)
    payload = np.frombuffer(b''.join(datas), dtype=np.uint8)
    if payload.size != len(datas) * len(datas[0]):
        return None  # payloads of different lengths
    return payload_to_array(first, payload.reshape(len(datas), -1))


def payload_to_array(first: Any, payload: np.ndarray) -> Optional[np.ndarray]:
    """Convert n images laid out like ``first`` to ``(n, H, W)`` float64, or None.

    ``payload`` (n, nbytes) uint8 holds each image's ``data``; None when ``first`` is
    malformed or ``nbytes`` is not ``height * step``.
    """
    try:
        image_to_array(first)
    except InputError:
        return None
    encoding, height, width, step = first.encoding, first.height, first.width, first.step
    if payload.ndim != 2 or payload.shape[1] != height * step:
        return None
    size = ENCODINGS[encoding][1]
    dtype = _DTYPES[(encoding, bool(first.is_bigendian))]
    n = payload.shape[0]
    if step == width * size:
        flat = np.ascontiguousarray(payload)
        return flat.view(dtype).reshape(n, height, width).astype(np.float64)
    buf = np.ascontiguousarray(payload)
    values = np.ndarray((n, height, width), dtype=dtype, buffer=buf,
                        strides=(height * step, step, size))
    return values.astype(np.float64)


def _dimension(msg: Any, field: str, allow_zero: bool = False) -> int:
    value = getattr(msg, field, None)
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise InputError(field, f'expected an integer, got {value!r}')
    value = int(value)
    if value < 0 or (value == 0 and not allow_zero):
        raise InputError(field, f'must be positive, got {value}')
    return value


def _require_finite(arr: np.ndarray) -> None:
    if not np.isfinite(arr).all():
        r, c = np.argwhere(~np.isfinite(arr))[0]
        raise InputError('data', f'non-finite value {arr[r, c]} at row {r}, column {c}')


def quadrant_signals_from_image(arr: np.ndarray, encoding: str, cfg: Any) -> np.ndarray:
    """Return the quadrant channel voltages ``(1, 4)`` in core order ``[A, B, C, D]``.

    Args:
        arr: ``(2, 2)`` array from :func:`image_to_array`: row 0 = ``[A, B]``, row 1 =
            ``[D, C]`` (A at -x,+y; B at +x,+y; C at +x,-y; D at -x,-y).
        encoding: the image encoding; 32FC1 / 64FC1 carry volts, 16UC1 / mono16 carry raw
            ADC counts converted with ``cfg.counts_to_v`` (V per count).
        cfg: the quadrant configuration (``QuadrantConfig``).

    Raises:
        InputError: wrong shape (field height or width), an encoding the quadrant sensor does
            not send, or non-finite values (field data).

    """
    if encoding not in QUADRANT_ENCODINGS:
        raise InputError('encoding', f"'{encoding}' is not a quadrant telemetry encoding; "
                         'expected one of ' + ', '.join(QUADRANT_ENCODINGS))
    if arr.shape[0] != 2:
        raise InputError('height', f'quadrant telemetry has height 2, got {arr.shape[0]}')
    if arr.shape[1] != 2:
        raise InputError('width', f'quadrant telemetry has width 2, got {arr.shape[1]}')
    _require_finite(arr)
    flat = arr.reshape(4)
    # Image order [A, B, D, C] -> core order [A, B, C, D].
    signals_v = flat[[0, 1, 3, 2]].reshape(1, 4)
    if encoding in QUADRANT_COUNT_ENCODINGS:
        signals_v = signals_v * float(cfg.counts_to_v)
    return signals_v


def array_codes_from_image(arr: np.ndarray, encoding: str, cfg: Any
                           ) -> Tuple[np.ndarray, np.ndarray]:
    """Return the readout codes ``(codes_x, codes_y)`` of one array-sensor frame.

    Args:
        arr: ``(2R, P)`` array from :func:`image_to_array`; row ``2r`` is read ``r`` of the
            X array, row ``2r + 1`` read ``r`` of the Y array; pixel 0 at -X (resp. -Y).
        encoding: mono8 (or 8UC1); each value a code ``0 .. 2**cfg.readout_bits - 1``.
        cfg: the array configuration (``ArrayConfig``: ``pixel_count``, ``readout_bits``).

    Returns:
        uint8 arrays ``(1, P)`` each for a single read (height 2), ``(1, R, P)`` for R reads.

    Raises:
        InputError: wrong encoding, an odd height, a width other than the pixel count, or a
            code outside the readout range (field data, with its row and column).

    """
    if encoding not in ARRAY_ENCODINGS:
        raise InputError('encoding', f"'{encoding}' is not an array telemetry encoding; "
                         'expected one of ' + ', '.join(ARRAY_ENCODINGS))
    height, width = arr.shape
    if height % 2:
        raise InputError('height', f'array telemetry has height 2 or 2R (R reads), got {height}')
    pixel_count = int(cfg.pixel_count)
    if width != pixel_count:
        raise InputError('width', f'expected the pixel count {pixel_count}, got {width}')
    top = (1 << int(cfg.readout_bits)) - 1
    if top < 255 and arr.max() > top:
        r, c = np.argwhere(arr > top)[0]
        raise InputError('data', f'code {int(arr[r, c])} at row {r}, column {c} exceeds '
                         f'{top} for {int(cfg.readout_bits)}-bit readout')
    codes = arr.astype(np.uint8)
    if height == 2:
        return codes[0:1], codes[1:2]
    return codes[0::2][None], codes[1::2][None]


def quadrant_signals_from_images(arr: np.ndarray, encoding: str, cfg: Any) -> np.ndarray:
    """Return ``(n, 4)`` volts ``[A, B, C, D]`` of n 2x2 images ``(n, 2, 2)`` of one encoding.

    The batched :func:`quadrant_signals_from_image` (same values); raises InputError when
    any image is unusable (the caller then converts them one by one to name the problem).
    """
    if encoding not in QUADRANT_ENCODINGS:
        raise InputError('encoding', f"'{encoding}' is not a quadrant telemetry encoding")
    if arr.ndim != 3 or arr.shape[1:] != (2, 2):
        raise InputError('height', f'quadrant telemetry is 2x2, got {arr.shape[1:]}')
    if not np.isfinite(arr).all():
        raise InputError('data', 'non-finite value')
    signals_v = arr.reshape(-1, 4)[:, [0, 1, 3, 2]]
    if encoding in QUADRANT_COUNT_ENCODINGS:
        signals_v = signals_v * float(cfg.counts_to_v)
    return signals_v


def array_codes_from_images(arr: np.ndarray, encoding: str, cfg: Any
                            ) -> Tuple[np.ndarray, np.ndarray]:
    """Return ``(codes_x, codes_y)`` ``(n, P)`` or ``(n, R, P)`` of n images ``(n, 2R, P)``.

    The batched :func:`array_codes_from_image` (same codes); raises InputError when any
    image is unusable (the caller then converts them one by one to name the problem).
    """
    if encoding not in ARRAY_ENCODINGS:
        raise InputError('encoding', f"'{encoding}' is not an array telemetry encoding")
    n, height, width = arr.shape
    if height % 2 or width != int(cfg.pixel_count):
        raise InputError('height', f'unexpected array telemetry size {height} x {width}')
    top = (1 << int(cfg.readout_bits)) - 1
    if top < 255 and arr.max() > top:
        raise InputError('data', f'a code exceeds {top}')
    codes = arr.astype(np.uint8)
    if height == 2:
        return codes[:, 0], codes[:, 1]
    return codes[:, 0::2], codes[:, 1::2]
