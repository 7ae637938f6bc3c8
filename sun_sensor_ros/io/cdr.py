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
from typing import Any, Sequence, Tuple

import numpy as np

__all__ = [
    'ImageView',
    'decode_image',
    'encode_diagnostic_array',
    'encode_vector3_stamped',
]

_ENCAPSULATION_LE = b'\x00\x01\x00\x00'
_U32 = struct.Struct('<I')
_STAMP = struct.Struct('<iI')
_XYZ = struct.Struct('<ddd')


class _Stamp:
    __slots__ = ('sec', 'nanosec')

    def __init__(self, sec: int, nanosec: int) -> None:
        self.sec = sec
        self.nanosec = nanosec


class _Header:
    __slots__ = ('stamp', 'frame_id')

    def __init__(self, stamp: _Stamp, frame_id: str) -> None:
        self.stamp = stamp
        self.frame_id = frame_id


class ImageView:
    """The sensor_msgs/Image fields of a CDR buffer; ``data`` is a uint8 view (no copy)."""

    __slots__ = ('header', 'height', 'width', 'encoding', 'is_bigendian', 'step', 'data')

    def __init__(self, header: _Header, height: int, width: int, encoding: str,
                 is_bigendian: int, step: int, data: np.ndarray) -> None:
        self.header = header
        self.height = height
        self.width = width
        self.encoding = encoding
        self.is_bigendian = is_bigendian
        self.step = step
        self.data = data


def _string(buf: bytes, pos: int) -> Tuple[str, int]:
    pos = (pos + 3) & ~3
    (n,) = _U32.unpack_from(buf, 4 + pos)
    end = pos + 4 + n
    if n == 0 or 4 + end > len(buf) or buf[3 + end] != 0:
        raise ValueError('bad CDR string')
    return buf[8 + pos:3 + end].decode('utf-8'), end


def decode_image(buf: bytes) -> ImageView:
    """Decode a CDR sensor_msgs/Image; ValueError if it is not a well-formed LE buffer."""
    if buf[:4] != _ENCAPSULATION_LE:
        raise ValueError('not little-endian CDR')
    sec, nanosec = _STAMP.unpack_from(buf, 4)
    frame_id, pos = _string(buf, 8)
    pos = (pos + 3) & ~3
    height, width = struct.unpack_from('<II', buf, 4 + pos)
    encoding, pos = _string(buf, pos + 8)
    is_bigendian = buf[4 + pos]
    pos = (pos + 1 + 3) & ~3
    step, n = struct.unpack_from('<II', buf, 4 + pos)
    start = 4 + pos + 8
    if start + n > len(buf):
        raise ValueError('image data runs past the end of the buffer')
    data = np.frombuffer(buf, dtype=np.uint8, count=n, offset=start)
    return ImageView(_Header(_Stamp(sec, nanosec), frame_id), height, width, encoding,
                     is_bigendian, step, data)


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


def encode_diagnostic_array(sec: int, nanosec: int, frame_id: str,
                            statuses: Sequence[Tuple[int, str, str, str,
                                                     Sequence[Tuple[str, str]]]]) -> bytes:
    """Serialize a diagnostic_msgs/DiagnosticArray.

    ``statuses``: ``(level, name, message, hardware_id, [(key, value), ...])`` each.
    """
    out = _header(sec, nanosec, frame_id)
    pad = -(len(out) - 4) & 3
    if pad:
        out += b'\x00' * pad
    out += _U32.pack(len(statuses))
    for level, name, message, hardware_id, values in statuses:
        out.append(int(level) & 0xFF)
        _put_string(out, name)
        _put_string(out, message)
        _put_string(out, hardware_id)
        pad = -(len(out) - 4) & 3
        if pad:
            out += b'\x00' * pad
        out += _U32.pack(len(values))
        for key, value in values:
            _put_string(out, key)
            _put_string(out, value)
    return bytes(out)


def as_stamp(obj: Any) -> Tuple[int, int]:
    """Return ``(sec, nanosec)`` of a builtin_interfaces/Time-like object."""
    return int(obj.sec), int(obj.nanosec)
