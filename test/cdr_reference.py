# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Test helpers: a plain DiagnosticArray encoder, and one status through the package's.

:func:`encode_diagnostic_array` writes any DiagnosticArray field by field (the reference
the tests hold rosbags and the package's fast encoder to); :func:`encode_status` encodes
one status with the package's only DiagnosticArray encoder,
:meth:`sun_sensor_ros.io.cdr.OutputEncoder.encode_statuses`.
"""

import struct
from typing import Sequence, Tuple

from sun_sensor_ros.io.cdr import OutputEncoder
from sun_sensor_ros.io.status import StatusColumns

_ENCAPSULATION_LE = b'\x00\x01\x00\x00'
_U32 = struct.Struct('<I')


def _put_string(out: bytearray, text: str) -> None:
    pad = -(len(out) - 4) & 3
    out += b'\x00' * pad
    raw = text.encode('utf-8')
    out += _U32.pack(len(raw) + 1) + raw + b'\x00'


def encode_diagnostic_array(sec: int, nanosec: int, frame_id: str,
                            statuses: Sequence[Tuple[int, str, str, str,
                                                     Sequence[Tuple[str, str]]]]) -> bytes:
    """Serialize a diagnostic_msgs/DiagnosticArray.

    ``statuses``: ``(level, name, message, hardware_id, [(key, value), ...])`` each.
    """
    out = bytearray(_ENCAPSULATION_LE) + struct.pack('<iI', sec, nanosec)
    _put_string(out, frame_id)
    out += b'\x00' * (-(len(out) - 4) & 3)
    out += _U32.pack(len(statuses))
    for level, name, message, hardware_id, values in statuses:
        out.append(int(level) & 0xFF)
        _put_string(out, name)
        _put_string(out, message)
        _put_string(out, hardware_id)
        out += b'\x00' * (-(len(out) - 4) & 3)
        out += _U32.pack(len(values))
        for key, value in values:
            _put_string(out, key)
            _put_string(out, value)
    return bytes(out)


def encode_status(enc: OutputEncoder, sec: int, nanosec: int, level: int, message: str,
                  values: Sequence[Tuple[str, str]]) -> bytes:
    """Return ``enc``'s CDR DiagnosticArray of one status with these values."""
    cols = StatusColumns([level], [message], [k for k, _ in values],
                         [[v] for _, v in values], [''])
    return enc.encode_statuses([sec], [nanosec], cols)[0]
