# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The PSD sensor's gap model: Gaussian residuals of its four electrode channels.

The four-channel likelihood (:class:`~sun_sensor_ros.core.four_channel.gap_model.
FourChannelGapModel`) on the PSD's configuration, simulator and decoder.
"""

from typing import Any, Mapping, Optional, Tuple

import numpy as np

from sun_sensor_ros.core.four_channel.gap_model import FourChannelGapModel
from sun_sensor_ros.core.psd.config import PsdConfig
from sun_sensor_ros.core.psd.decode import decode_psd
from sun_sensor_ros.core.psd.sim import PsdSimParams, simulate_psd

__all__ = ['PsdGapModel']


class PsdGapModel(FourChannelGapModel):
    """Gap model of the PSD sensor (raw = four electrode readings [X1, X2, Y1, Y2])."""

    sensor = 'psd'
    channel_labels = ('X1', 'X2', 'Y1', 'Y2')

    def _nominal(self, values: Mapping[str, Any]) -> Tuple[Any, Any]:
        """Return (PsdConfig, PsdSimParams) of ``values``."""
        cfg = PsdConfig.from_params(values)
        return cfg, PsdSimParams.from_config(cfg)

    def _simulate(self, sun: np.ndarray, params: Any,
                  earth_ref: Optional[np.ndarray] = None) -> np.ndarray:
        """Return the noise-free PSD readings (n, 4) for suns (n, 3) (no Earth albedo)."""
        return simulate_psd(sun, params, None)

    def _decode(self, raw: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Decode readings (n, 4) as the node does: (vectors (n, 3), valid (n,))."""
        res = decode_psd(np.asarray(raw, dtype=np.float64), self.cfg)
        return np.asarray(res.vector), np.asarray(res.valid, dtype=bool)
