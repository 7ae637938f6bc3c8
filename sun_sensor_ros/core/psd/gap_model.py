# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The PSD sensor's gap model: Gaussian residuals of its four electrode channels.

The same likelihood as the quadrant's (four channels, noise estimated from the data,
intensity nuisance, errors in variables for references that are not truth;
:class:`~sun_sensor_ros.core.quadrant.gap_model.QuadrantGapModel`), on the PSD's
configuration, simulator and decoder.
"""

from typing import Any, Mapping, Optional, Tuple

import numpy as np

from sun_sensor_ros.core.quadrant.gap_model import QuadrantGapModel

__all__ = ['PsdGapModel']


class PsdGapModel(QuadrantGapModel):
    """Gap model of the PSD sensor (raw = four electrode readings [X1, X2, Y1, Y2])."""

    sensor = 'psd'
    channel_labels = ('X1', 'X2', 'Y1', 'Y2')

    def _nominal(self, values: Mapping[str, Any]) -> Tuple[Any, Any]:
        """Return (PsdConfig, PsdSimParams) of ``values``."""
        from sun_sensor_ros.core.psd.config import PsdConfig
        from sun_sensor_ros.core.psd.sim import PsdSimParams
        cfg = PsdConfig.from_params(values)
        return cfg, PsdSimParams.from_config(cfg)

    def _simulate(self, sun: np.ndarray, params: Any,
                  earth_ref: Optional[np.ndarray] = None) -> np.ndarray:
        """Return the noise-free PSD readings (n, 4) for suns (n, 3) (no Earth albedo)."""
        from sun_sensor_ros.core.psd.sim import simulate_psd
        return simulate_psd(sun, params, None)

    def _decode(self, raw: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Decode readings (n, 4) as the node does: (vectors (n, 3), valid (n,))."""
        from sun_sensor_ros.core.psd.decode import decode_psd
        res = decode_psd(np.asarray(raw, dtype=np.float64), self.cfg)
        return np.asarray(res.vector), np.asarray(res.valid, dtype=bool)
