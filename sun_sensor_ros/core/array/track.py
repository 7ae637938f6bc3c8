# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The array kind's part of the tracking: a 1-bit sample is a cell, not a Gaussian.

The 1-bit interval intersection (:mod:`sun_sensor_ros.core.array.combine`) returns the
midpoint of the cell where every matched edge's pixel interval agrees, and
``sigma = width / sqrt(12)`` per axis: the error is uniform over the cell, and it does not
average out while the sun stands still (the same cell repeats). The tracker therefore gets
each axis as a cell of half-width ``sqrt(3) sigma`` about the decoded angle, blurred by a
small Gaussian (:data:`EDGE_BLUR`, the edges' threshold jitter and the calibration); the
filter intersects the moving cells over time
(:func:`~sun_sensor_ros.core.tracking.update.interval_update`). Where the decoder's sigma is
the floor or comes from edges that disagree, or with more than one bit (the weighted
sub-pixel mean), the sample is Gaussian with the decoder's per-axis sigma.

Nothing is resolved against the prediction yet (``resolvable`` 0): the default mask keeps
every alias far apart, so AMBIGUOUS samples are rare.
"""

import math
from typing import Tuple

import numpy as np

from sun_sensor_ros.core.array.combine import SIGMA_FLOOR_DEG
from sun_sensor_ros.core.array.config import ArrayConfig
from sun_sensor_ros.core.flags import Flag
from sun_sensor_ros.core.result import DecodeResult
from sun_sensor_ros.core.tracking.model import TrackModel

__all__ = ['ArrayTrack', 'EDGE_BLUR', 'TRACK']

#: Gaussian 1-sigma of a cell's edges, as a fraction of its half-width (with a floor of
#: the decoder's sigma floor): an edge pixel near the 0.5 threshold flips with the noise.
#: 0.35 makes the normalised estimation error squared of the bench's diagonal sweeps 1.1
#: with and without a gyro (0.1: 1.9, overconfident; 0.5: 1.45 without a gyro).
EDGE_BLUR = 0.35
_SQRT3 = math.sqrt(3.0)
# Flags under which the decoder's sigma is not a cell width (edges dropped / disagreeing).
_NOT_A_CELL = int(Flag.EDGES_REJECTED | Flag.DEAD_PIXELS_MASKED)


class ArrayTrack(TrackModel):
    """Per-axis errors of the array's decoder: 1-bit cells, else Gaussian."""

    def axis_errors(self, result: DecodeResult, cfg: ArrayConfig
                    ) -> Tuple[np.ndarray, np.ndarray]:
        """Return per-axis Gaussian 1-sigma and cell half-widths (n, 2) rad (module doc)."""
        sd = np.radians(np.column_stack([result.extras['sigma_x_deg'],
                                         result.extras['sigma_y_deg']]))
        n = len(result)
        half = np.zeros((n, 2))
        one_bit = cfg.readout_bits == 1 and cfg.method in ('auto', 'intersect')
        if not one_bit:
            return sd, half
        floor = math.radians(SIGMA_FLOOR_DEG)
        cell = (np.asarray(result.flags, dtype=np.int64) & _NOT_A_CELL) == 0
        cell = cell[:, None] & (sd > floor * (1.0 + 1e-9))
        half = np.where(cell, _SQRT3 * sd, 0.0)
        sig = np.where(cell, np.maximum(EDGE_BLUR * half, floor), sd)
        return sig, half


#: The array kind's track model (:func:`sun_sensor_ros.core.tracking.model.track_model`).
TRACK = ArrayTrack()
