# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""CSS telemetry images: height 1, width N, column k the raw reading of diode column k.

``32FC1`` / ``64FC1`` carry the reading in ``signal.unit`` (volts by default);
``16UC1`` / ``mono16`` carry raw ADC counts, converted with ``signal.counts_to_v``. The
columns are the raw columns (``signal.channel_map`` says which feeds each normal).
"""

from typing import Tuple

import numpy as np

from sun_sensor_ros.core.css.config import CssConfig
from sun_sensor_ros.core.errors import InputError

__all__ = ['COUNT_ENCODINGS', 'ENCODINGS', 'images_from_readings', 'readings_from_images']

ENCODINGS = ('32FC1', '64FC1', '16UC1', 'mono16')
COUNT_ENCODINGS = ('16UC1', 'mono16')


def readings_from_images(values: np.ndarray, encoding: str, cfg: CssConfig,
                         width: int = 0) -> np.ndarray:
    """Return the diode readings ``(n, N)`` of images ``(n, 1, N)`` (values as sent).

    ``width`` is the expected N (0: the configuration's diode count). Raises InputError
    naming the field: an encoding the sensor does not send, a height other than 1, a width
    other than N, a non-finite value (data, with image and column).
    """
    if encoding not in ENCODINGS:
        raise InputError('encoding', f"'{encoding}' is not a CSS telemetry encoding; "
                         'expected one of ' + ', '.join(ENCODINGS))
    if values.ndim != 3 or values.shape[1] != 1:
        raise InputError('height', 'CSS telemetry has height 1, got '
                         f'{values.shape[1] if values.ndim == 3 else values.shape}')
    n_diodes = int(width) or cfg.n_diodes
    if values.shape[2] != n_diodes:
        raise InputError('width', f'expected one column per diode ({n_diodes}), got '
                         f'{values.shape[2]}')
    bad = ~np.isfinite(values)
    if bad.any():
        i, _, c = np.argwhere(bad)[0]
        raise InputError('data', f'non-finite value {values[i, 0, c]} in image {i}, '
                         f'column {c}')
    out = np.asarray(values[:, 0, :], dtype=np.float64)
    if encoding in COUNT_ENCODINGS:
        out = out * float(cfg.counts_to_v)
    return out


def images_from_readings(readings: np.ndarray, cfg: CssConfig) -> Tuple[np.ndarray, str]:
    """Return ``(values (n, 1, N), '32FC1')``: the telemetry images of readings (n, N)."""
    r = np.asarray(readings, dtype=np.float64)
    r = r.reshape(-1, r.shape[-1])
    return r[:, None, :], '32FC1'
