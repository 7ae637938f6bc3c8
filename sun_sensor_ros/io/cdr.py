# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Fast CDR (little-endian XCDR1) codecs for the few message types of the bag hot path.

``sun_sensor_bag process`` must handle more than 20,000 messages/s in Python. The generic
rosbags (de)serializers cost 10-30 us per message for sensor_msgs/Image and
diagnostic_msgs/DiagnosticArray; these hand-written codecs for exactly those layouts cost a
few microseconds and produce the same bytes (tests compare them with rosbags and rclpy
byte for byte). Anything unexpected (big-endian CDR, a short buffer) raises ValueError so
the caller can fall back to rosbags.

Alignment is relative to the first byte after the 4-byte encapsulation header; strings are
a uint32 length that counts the terminating NUL, then the bytes and the NUL.
"""

import struct
from typing import Any, List, Optional, Sequence, Tuple

__all__ = [
    'ImageView',
    'OutputEncoder',
    'decode_image',
    'decode_images_uniform',
    'decode_imu_rates',
    'decode_vector3_stamped',
    'encode_image',
    'encode_vector3_stamped',
]

_ENCAPSULATION_LE = b'\x00\x01\x00\x00'
_U32 = struct.Struct('<I')
_STAMP = struct.Struct('<iI')
_XYZ = struct.Struct('<ddd')


class ImageView:
    """The sensor_msgs/Image fields of a CDR buffer, as attributes.

    ``header.stamp.sec`` / ``.nanosec`` and ``header.frame_id`` work as on a message (the
    view is its own header and stamp, so decoding allocates one object); ``data`` is the
    pixel bytes.
    """

    __slots__ = ('sec', 'nanosec', 'frame_id', 'height', 'width', 'encoding',
                 'is_bigendian', 'step', 'data')

    @property
    def header(self) -> 'ImageView':
        """Return this object, which has the header fields ``stamp`` and ``frame_id``."""
        return self

    @property
    def stamp(self) -> 'ImageView':
        """Return this object, which has the stamp fields ``sec`` and ``nanosec``."""
        return self


_HEAD = struct.Struct('<iII')
_II = struct.Struct('<II')
_III = struct.Struct('<III')


def decode_image(buf: bytes) -> ImageView:
    """Decode a CDR sensor_msgs/Image; ValueError if it is not a well-formed LE buffer."""
    if buf[:4] != _ENCAPSULATION_LE:
        raise ValueError('not little-endian CDR')
    v = ImageView()
    v.sec, v.nanosec, n = _HEAD.unpack_from(buf, 4)
    end = 16 + n  # absolute offsets below; CDR alignment is relative to byte 4
    if n == 0 or end > len(buf) or buf[end - 1] != 0:
        raise ValueError('bad frame_id string')
    v.frame_id = buf[16:end - 1].decode('utf-8')
    pos = end + (-(end - 4) & 3)
    v.height, v.width, n = _III.unpack_from(buf, pos)
    start = pos + 12
    end = start + n
    if n == 0 or end > len(buf) or buf[end - 1] != 0:
        raise ValueError('bad encoding string')
    v.encoding = buf[start:end - 1].decode('utf-8')
    v.is_bigendian = buf[end]
    pos = end + 1
    pos += -(pos - 4) & 3
    v.step, n = _II.unpack_from(buf, pos)
    start = pos + 8
    if start + n > len(buf):
        raise ValueError('image data runs past the end of the buffer')
    v.data = buf[start:start + n]
    return v


_XYZ_RATES = struct.Struct('<3d')


def decode_imu_rates(buf: bytes) -> Tuple[int, float, float, float]:
    """Return ``(stamp ns, w_x, w_y, w_z)`` of a CDR sensor_msgs/Imu (rad/s).

    Only the stamp and ``angular_velocity`` are read (the tracker's gyro input). ValueError
    if it is not a well-formed little-endian buffer.
    """
    if buf[:4] != _ENCAPSULATION_LE:
        raise ValueError('not little-endian CDR')
    sec, nanosec, n = _HEAD.unpack_from(buf, 4)
    end = 16 + n
    if n == 0 or end > len(buf) or buf[end - 1] != 0:
        raise ValueError('bad frame_id string')
    pos = end + (-(end - 4) & 7)          # orientation: doubles, 8-aligned (relative to 4)
    pos += 32 + 72                        # orientation (4 doubles), its covariance (9)
    if pos + 24 > len(buf):
        raise ValueError('Imu message too short')
    wx, wy, wz = _XYZ_RATES.unpack_from(buf, pos)
    return sec * 1_000_000_000 + nanosec, wx, wy, wz


def decode_images_uniform(bufs: Sequence[bytes]
                          ) -> Optional[Tuple[ImageView, List[int], List[int], Any]]:
    """Split n CDR Images that differ only in stamp and pixel values, without a loop per field.

    Returns ``(first image, secs, nanosecs, payload (n, nbytes) uint8)`` when every buffer
    has the length and the header bytes (frame_id, size, encoding, step) of the first, else
    None (decode those one by one with :func:`decode_image`).
    """
    import numpy as np
    if not bufs:
        return None
    try:
        first = decode_image(bufs[0])
    except (ValueError, IndexError, UnicodeDecodeError, TypeError, struct.error):
        return None
    size = len(bufs[0])
    start = size - len(first.data)
    ref = bufs[0][12:start]
    for b in bufs:
        if len(b) != size or b[12:start] != ref or b[:4] != _ENCAPSULATION_LE:
            return None
    flat = np.frombuffer(b''.join(bufs), dtype=np.uint8).reshape(len(bufs), size)
    stamps = np.ascontiguousarray(flat[:, 4:12]).view('<u4')
    secs = stamps[:, 0].astype('<u4').view('<i4').tolist()
    nanosecs = stamps[:, 1].tolist()
    return first, secs, nanosecs, flat[:, start:]


def decode_vector3_stamped(buf: bytes) -> Tuple[int, int, float, float, float]:
    """Decode a CDR geometry_msgs/Vector3Stamped to ``(sec, nanosec, x, y, z)``.

    ValueError if it is not a well-formed little-endian buffer (the frame_id is skipped).
    """
    if buf[:4] != _ENCAPSULATION_LE or len(buf) < 16:
        raise ValueError('not a little-endian CDR Vector3Stamped')
    sec, nanosec, n = _HEAD.unpack_from(buf, 4)
    end = 16 + n
    if n == 0 or end > len(buf) or buf[end - 1] != 0:
        raise ValueError('bad frame_id string')
    pos = end + (-(end - 4) & 7)
    if pos + 24 != len(buf):
        raise ValueError(f'{len(buf)} bytes, a Vector3Stamped with this frame_id has '
                         f'{pos + 24}')
    x, y, z = _XYZ.unpack_from(buf, pos)
    return sec, nanosec, x, y, z


def _enc_string(text: str) -> bytes:
    """Return a CDR string and the padding that aligns what follows to 4 bytes."""
    raw = text.encode('utf-8')
    n = len(raw) + 1
    return _U32.pack(n) + raw + b'\x00' * (1 + (-(n) & 3))


class OutputEncoder:
    """Encode the outputs of one sensor (fixed frame_id, name, hardware_id) quickly.

    The constant parts of both messages are encoded once; strings that repeat (keys,
    flag names, small integers) come from a cache. Each string is stored with the padding
    that aligns the next field, which is position-independent because every string of
    these messages starts 4-aligned; the trailing padding of the last string is cut.
    """

    def __init__(self, frame_id: str, name: str, hardware_id: str) -> None:
        """Precompute the constant byte blocks."""
        fid = _enc_string(frame_id)
        # Vector3Stamped: stamp (8) + frame_id, then the doubles aligned to 8.
        after = 8 + 4 + len(frame_id.encode('utf-8')) + 1
        self._vec_mid = fid[:4 + len(frame_id.encode('utf-8')) + 1] + b'\x00' * (-after & 7)
        # DiagnosticArray: stamp + frame_id (padded to 4) + count 1; then per status.
        self._diag_mid = fid + _U32.pack(1)
        self._name_hw = (_enc_string(name), _enc_string(hardware_id))

    def encode_vector(self, sec: int, nanosec: int, x: float, y: float, z: float) -> bytes:
        """Return a CDR geometry_msgs/Vector3Stamped."""
        return b''.join((_ENCAPSULATION_LE, _STAMP.pack(sec, nanosec), self._vec_mid,
                         _XYZ.pack(x, y, z)))

    def encode_statuses(self, secs: Sequence[int], nanosecs: Sequence[int], cols: Any
                        ) -> List[bytes]:
        """Return the CDR DiagnosticArrays (one status each) of n statuses given as columns.

        ``cols`` is a :class:`sun_sensor_ros.io.status.StatusColumns`: message ``i`` holds
        level ``cols.levels[i]``, message ``cols.messages[i]`` and the values
        ``cols.values(i)``. The only DiagnosticArray encoder of the package (a chunk of one
        message is the node's usual case).
        """
        name, hw = self._name_hw
        vals, value = _VALUES, _value
        enc_cols = []
        for key, column in zip(cols.keys, cols.columns):
            kb = _KEYS.get(key) or _key(key)
            enc_cols.append([kb + (vals.get(v) or value(v)) for v in column])
        last = cols.columns[-1] if cols.columns else None
        head = _ENCAPSULATION_LE
        mid = self._diag_mid
        pack = _STAMP.pack
        err_key = _KEYS.get('error') or _key('error')
        out = []
        for i, (sec, nanosec, level, message, error) in enumerate(zip(
                secs, nanosecs, cols.levels, cols.messages, cols.errors)):
            n_values = len(enc_cols) + (1 if error else 0)
            parts = [head, pack(sec, nanosec), mid, _LEVELS[level], name,
                     vals.get(message) or value(message), hw, _U32.pack(n_values)]
            parts += [c[i] for c in enc_cols]
            if error:
                parts.append(err_key + (vals.get(error) or value(error)))
                tail = error
            elif last is not None:
                tail = last[i]
            else:
                out.append(b''.join(parts))
                continue
            b = b''.join(parts)
            cut = -(len(tail.encode('utf-8')) + 1) & 3
            out.append(b[:len(b) - cut] if cut else b)
        return out


# Encoded strings (with their alignment padding) of keys and of values that repeat (flag
# names, small integers, messages); unique values (decoded floats) are encoded each time.
_KEYS: dict = {}
_VALUES: dict = {}
_PADS = tuple(b'\x00' * (1 + (-n & 3)) for n in range(4))


def _key(key: str) -> bytes:
    b = _KEYS[key] = _enc_string(key)
    return b


def _value(text: str) -> bytes:
    raw = text.encode('utf-8')
    n = len(raw) + 1
    b = _U32.pack(n) + raw + _PADS[n & 3]
    if len(_VALUES) < 8192 and (len(raw) < 4 or not text[-1].isdigit()):
        _VALUES[text] = b  # keep the repeating kinds only: short values, names, messages
    return b


# level byte + padding to the 4-aligned name string, for OK, WARN, ERROR, STALE
_LEVELS = tuple(bytes((i, 0, 0, 0)) for i in range(4))


def _put_string(out: bytearray, text: str) -> None:
    pad = -(len(out) - 4) & 3
    if pad:
        out += b'\x00' * pad
    raw = text.encode('utf-8')
    out += _U32.pack(len(raw) + 1)
    out += raw
    out += b'\x00'


def _header(sec: int, nanosec: int, frame_id: str) -> bytearray:
    out = bytearray(_ENCAPSULATION_LE)
    out += _STAMP.pack(sec, nanosec)
    _put_string(out, frame_id)
    return out


def encode_vector3_stamped(sec: int, nanosec: int, frame_id: str,
                           x: float, y: float, z: float) -> bytes:
    """Serialize a geometry_msgs/Vector3Stamped."""
    out = _header(sec, nanosec, frame_id)
    pad = -(len(out) - 4) & 7
    if pad:
        out += b'\x00' * pad
    out += _XYZ.pack(x, y, z)
    return bytes(out)


def encode_image(sec: int, nanosec: int, frame_id: str, height: int, width: int,
                 encoding: str, step: int, data: bytes, is_bigendian: int = 0) -> bytes:
    """Serialize a sensor_msgs/Image (``data`` the raw pixel bytes)."""
    out = _header(sec, nanosec, frame_id)
    pad = -(len(out) - 4) & 3
    if pad:
        out += b'\x00' * pad
    out += struct.pack('<II', height, width)
    _put_string(out, encoding)
    out.append(int(is_bigendian) & 0xFF)
    pad = -(len(out) - 4) & 3
    if pad:
        out += b'\x00' * pad
    out += struct.pack('<II', step, len(data))
    out += data
    return bytes(out)
