# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The batch decode result returned by every decoder."""

from dataclasses import dataclass, field
from typing import Dict

import numpy as np

from sun_sensor_ros.core.flags import is_valid

__all__ = ['DecodeResult']


@dataclass
class DecodeResult:
    """Decoded batch of N samples.

    Attributes:
        vector: (N, 3) sun unit vectors in the sensor frame; NaN rows where invalid.
        flags: (N,) uint32 bitmask of :class:`sun_sensor_ros.core.flags.Flag`.
        sigma_deg: (N,) estimated 1-sigma angle error in degrees (NaN where invalid).
        extras: per-sample (N,) arrays reported in the status message, keyed by name
            (for example ``lit_quadrants``, ``saturated_channel``, ``edges_x``).

    """

    vector: np.ndarray
    flags: np.ndarray
    sigma_deg: np.ndarray
    extras: Dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def valid(self) -> np.ndarray:
        """(N,) bool: True where no invalid flag is set."""
        return is_valid(self.flags)

    def __len__(self) -> int:
        """Return the number of samples N."""
        return int(self.flags.shape[0])

    def row(self, i: int) -> 'DecodeResult':
        """Return sample ``i`` as a batch of one (views, no copy)."""
        return DecodeResult(self.vector[i:i + 1], self.flags[i:i + 1], self.sigma_deg[i:i + 1],
                            {k: v[i:i + 1] for k, v in self.extras.items()})
