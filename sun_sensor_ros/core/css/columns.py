# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The CSS's measurement-set part: one CSV column per diode, ``d0`` to ``d{N-1}``.

The diode count is the set's (the columns, or the width of recorded 1 x N images); a
set needs at least three diodes, contiguous from ``d0``.
"""

import re
from typing import Any, List, Optional, Sequence, Tuple

import numpy as np

from sun_sensor_ros.core.css import image
from sun_sensor_ros.core.errors import MeasurementSetError
from sun_sensor_ros.core.measurements import missing_columns_text

__all__ = ['Columns', 'diode_names']

_DIODE_RE = re.compile(r'^d(\d+)$')


def diode_names(n: int) -> List[str]:
    """Return the raw column names d0 .. d{n-1}."""
    return [f'd{k}' for k in range(n)]


class Columns:
    """The CSS's measurement-set part (:mod:`sun_sensor_ros.core.parts`)."""

    raw_columns_text = 'd0 .. d{N-1}'
    # The sample shape depends on the diode count.
    fixed_sample_shape = None

    def __init__(self, kind: Any) -> None:
        """Read and write the css kind's sets."""
        self.kind = kind

    def raw_columns(self, sample_shape: Tuple[int, ...]) -> List[str]:
        """Return d0 .. d{N-1} for samples (N,)."""
        return diode_names(int(sample_shape[0]) if sample_shape else 0)

    def find_raw_columns(self, names: Sequence[str]
                         ) -> Optional[Tuple[List[int], Tuple[int, ...]]]:
        """Return the indices of d0 .. d{N-1} (contiguous from d0, or an error), or None."""
        found = {int(m.group(1)): i for i, nm in enumerate(names)
                 for m in [_DIODE_RE.match(nm)] if m}
        if not found:
            return None
        n = max(found) + 1
        missing = [f'd{k}' for k in range(n) if k not in found]
        if missing:
            raise MeasurementSetError(f'{missing_columns_text(missing, names)}; the css '
                                      f'sensor needs d0 .. d{n - 1}')
        if n < 3:
            raise MeasurementSetError(f'the css sensor needs at least 3 diode columns '
                                      f'(d0, d1, d2), got {n}')
        return [found[k] for k in range(n)], (n,)

    def check_raw(self, raw: np.ndarray, columns: Sequence[str]) -> None:
        """Accept any finite readings of shape (n, N) (the generic check already ran)."""
        if raw.ndim != 2 or raw.shape[1] < 3:
            raise MeasurementSetError(f'raw: shape {raw.shape}, expected (n, N >= 3) '
                                      f'[{self.raw_columns_text}]')

    def measurement_from_images(self, values: np.ndarray, encoding: str) -> np.ndarray:
        """Return readings of recorded images of any width (the images carry N)."""
        width = int(values.shape[2]) if values.ndim == 3 else 0
        return image.readings_from_images(values, encoding, self.kind.config({}), width)

    def measurement_raw(self, raw: np.ndarray) -> np.ndarray:
        """Return the readings as float64 (n, N)."""
        return np.asarray(raw, dtype=np.float64)

    def time_series(self, stamps_ns: np.ndarray, angles_deg: np.ndarray, cfg: Any
                    ) -> Tuple[bool, str]:
        """Return ``(False, reason)``: the decoder keeps no history."""
        return False, f'the {self.kind.name} decoder keeps no history'
