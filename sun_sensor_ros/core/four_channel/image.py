# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Four-channel telemetry images: 2x2, row 0 = ``[A, B]``, row 1 = ``[D, C]``, volts or counts.

The quadrant's layout, which every four-channel kind shares (the PSD's ``[X1, X2, Y1,
Y2]`` sit where A, B, C, D do): A at (-x, +y), B at (+x, +y), C at (+x, -y), D at (-x, -y),
seen from the sun side, so the image shows the quadrant detector as it lies. 32FC1 / 64FC1
carry the raw unit (volts); 16UC1 / mono16 carry raw ADC counts, converted with
``signal.counts_to_v``. (The error texts name the quadrant telemetry for every kind: they
are part of the published status, kept as they were.)
"""

from typing import Protocol, Tuple

import numpy as np

from sun_sensor_ros.core.errors import InputError

__all__ = ['ENCODINGS', 'images_from_signals', 'signals_from_images']

ENCODINGS = ('32FC1', '64FC1', '16UC1', 'mono16')
COUNT_ENCODINGS = ('16UC1', 'mono16')
# Image cells in row order [A, B, D, C] -> core channel order [A, B, C, D] (and back).
_TO_CORE = [0, 1, 3, 2]


class _Counts(Protocol):
    """What the conversion needs of a configuration: the raw units per ADC count."""

    counts_to_v: float


def signals_from_images(values: np.ndarray, encoding: str, cfg: _Counts) -> np.ndarray:
    """Return the channel volts ``(n, 4)`` ``[A, B, C, D]`` of images ``(n, 2, 2)``.

    ``values`` are the images' values as sent (:func:`sun_sensor_ros.io.image.image_to_array`).
    Raises InputError naming the field: an encoding the sensor does not send, a height or
    width other than 2, a non-finite value (data, with image, row and column).
    """
    if encoding not in ENCODINGS:
        raise InputError('encoding', f"'{encoding}' is not a quadrant telemetry encoding; "
                         'expected one of ' + ', '.join(ENCODINGS))
    if values.shape[1] != 2:
        raise InputError('height', f'quadrant telemetry has height 2, got {values.shape[1]}')
    if values.shape[2] != 2:
        raise InputError('width', f'quadrant telemetry has width 2, got {values.shape[2]}')
    bad = ~np.isfinite(values)
    if bad.any():
        i, r, c = np.argwhere(bad)[0]
        raise InputError('data', f'non-finite value {values[i, r, c]} at row {r}, column {c}')
    signals_v = values.reshape(-1, 4)[:, _TO_CORE]
    if encoding in COUNT_ENCODINGS:
        signals_v = signals_v * float(cfg.counts_to_v)
    return signals_v


def images_from_signals(signals_v: np.ndarray, cfg: object) -> Tuple[np.ndarray, str]:
    """Return ``(values (n, 2, 2), '32FC1')``: the telemetry images of channel volts (n, 4)."""
    s = np.asarray(signals_v, dtype=np.float64).reshape(-1, 4)
    return s[:, _TO_CORE].reshape(-1, 2, 2), '32FC1'
