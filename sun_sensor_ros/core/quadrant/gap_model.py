# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The quadrant sensor's gap model: Gaussian residuals of its four photodiode channels.

The four-channel likelihood (:class:`~sun_sensor_ros.core.four_channel.gap_model.
FourChannelGapModel`: noise estimated from the data, intensity nuisance, errors in
variables for references that are not truth) on the quadrant's configuration, simulator
(with the extended Earth albedo) and decoder.
"""

from typing import Any, Mapping, Optional, Tuple

import numpy as np

from sun_sensor_ros.core.four_channel.gap_model import FourChannelGapModel
from sun_sensor_ros.core.quadrant.config import QuadrantConfig
from sun_sensor_ros.core.quadrant.decode import decode_quadrant
from sun_sensor_ros.core.quadrant.effects import earth_peak_v
from sun_sensor_ros.core.quadrant.sim import QuadrantSimParams, simulate_quadrant

__all__ = ['QuadrantGapModel']


class QuadrantGapModel(FourChannelGapModel):
    """Gap model of the HORYU-IV quadrant sensor (raw = four channel voltages)."""

    sensor = 'quadrant'
    channel_labels = ('A', 'B', 'C', 'D')

    def _nominal(self, values: Mapping[str, Any]) -> Tuple[Any, Any]:
        """Return (QuadrantConfig, QuadrantSimParams) of ``values``."""
        cfg = QuadrantConfig.from_params(values)
        return cfg, QuadrantSimParams.from_config(cfg)

    def _simulate(self, sun: np.ndarray, params: Any,
                  earth_ref: Optional[np.ndarray] = None) -> np.ndarray:
        """Return the noise-free channel voltages (n, 4) for suns (n, 3)."""
        return simulate_quadrant(sun, params, None, earth_ref)

    def _decode(self, raw: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Decode voltages (n, 4) as the node does: (vectors (n, 3), valid (n,))."""
        res = decode_quadrant(np.asarray(raw, dtype=np.float64), self.cfg)
        return np.asarray(res.vector), np.asarray(res.valid, dtype=bool)

    def _earth_peak_v(self, params: Any) -> float:
        """Return :func:`~sun_sensor_ros.core.quadrant.effects.earth_peak_v`."""
        return earth_peak_v(params)
