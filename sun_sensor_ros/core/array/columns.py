# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The array's measurement-set part: one CSV column per pixel of each array.

The columns are ``x0`` to ``x{P-1}`` and ``y0`` to ``y{P-1}``. Codes are stored as uint8,
one read per sample; recorded images of any width convert without a parameter file (the
fit infers the width). A set is decoded as a stream (the
jump rejection on) only when its stamps and truth angles say it is one
(:func:`~sun_sensor_ros.core.array.jumps.time_series_check`).
"""

import re
from types import SimpleNamespace
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from sun_sensor_ros.core.array import image
from sun_sensor_ros.core.array.config import ArrayConfig
from sun_sensor_ros.core.array.jumps import time_series_check
from sun_sensor_ros.core.errors import MeasurementSetError

__all__ = ['Columns']

_PIXEL_RE = re.compile(r'^([xy])(\d+)$')
_AXES = ('x', 'y')


class Columns:
    """The array's measurement-set part (:mod:`sun_sensor_ros.core.parts`)."""

    raw_columns_text = 'x0 .. x{P-1}, y0 .. y{P-1}'
    # The sample shape depends on the pixel count.
    fixed_sample_shape = None

    def __init__(self, kind: Any) -> None:
        """Read and write the array kind's sets."""
        self.kind = kind

    def raw_columns(self, sample_shape: Tuple[int, ...]) -> List[str]:
        """Return x0 .. x{P-1}, y0 .. y{P-1} for samples (2, P)."""
        p = int(sample_shape[-1]) if sample_shape else 0
        return [f'{a}{i}' for a in _AXES for i in range(p)]

    def find_raw_columns(self, names: Sequence[str]
                         ) -> Optional[Tuple[List[int], Tuple[int, ...]]]:
        """Return the indices of x0.., y0.. (both arrays complete, or an error), or None."""
        pix: Dict[str, Dict[int, int]] = {a: {} for a in _AXES}
        for i, nm in enumerate(names):
            m = _PIXEL_RE.match(nm)
            if m:
                pix[m.group(1)][int(m.group(2))] = i
        p = max(len(pix['x']), len(pix['y']))
        if p == 0:
            return None
        for axis in _AXES:
            for k in range(p):
                if k not in pix[axis]:
                    raise MeasurementSetError(
                        f"missing column '{axis}{k}' (the {axis.upper()} array needs "
                        f'{axis}0 .. {axis}{p - 1})')
            beyond = [k for k in pix[axis] if k >= p]
            if beyond:
                raise MeasurementSetError(f"column '{axis}{beyond[0]}' beyond the {p} pixels "
                                          'of the other array')
        if p < 2:
            raise MeasurementSetError('array set needs at least 2 pixels per array')
        return [pix[a][k] for a in _AXES for k in range(p)], (2, p)

    def check_raw(self, raw: np.ndarray, columns: Sequence[str]) -> None:
        """Raise naming row and column of a code that is not an integer in 0..255."""
        if raw.ndim != 3 or raw.shape[1] != 2 or raw.shape[2] < 2:
            raise MeasurementSetError(f'raw: shape {raw.shape}, expected (N, 2, P) codes')
        flat = np.asarray(raw, dtype=np.float64).reshape(raw.shape[0], -1)
        bad = (flat < 0) | (flat > 255) | (flat != np.round(flat))
        if bad.any():
            r, c = np.argwhere(bad)[0]
            raise MeasurementSetError(f"row {r}, column '{columns[c]}': code {flat[r, c]} is "
                                      'not an integer in 0..255')

    def measurement_from_images(self, values: np.ndarray, encoding: str) -> np.ndarray:
        """Convert images of any width with codes up to 8 bits (the fit infers the width)."""
        cfg = SimpleNamespace(pixel_count=values.shape[-1], readout_bits=8)
        return image.codes_from_images(values, encoding, cfg)

    def measurement_raw(self, raw: np.ndarray) -> np.ndarray:
        """Return uint8 codes (N, 2, P); of R reads per sample the first is kept."""
        arr = np.asarray(raw)
        if arr.ndim == 4:
            arr = arr[:, :, 0]
        return arr.astype(np.uint8)

    def time_series(self, stamps_ns: np.ndarray, angles_deg: np.ndarray, cfg: ArrayConfig
                    ) -> Tuple[bool, str]:
        """Return :func:`time_series_check` with the decoder's jump parameters."""
        return time_series_check(stamps_ns, angles_deg, cfg.jump_limit_deg,
                                 cfg.max_rate_deg_s, cfg.jump_gap_s)
