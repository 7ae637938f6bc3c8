# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Edge positions of array codes: the raw-space gap metric of the array gap model.

The pixel boundaries where a (thresholded) code changes, measured against simulated, in
pixels, matched to the nearest edge of the same polarity (capped at :data:`EDGE_CAP_PX`),
symmetric over measured and simulated edges.
"""

from typing import Tuple

import numpy as np

__all__ = ['EDGE_CAP_PX', 'edge_distances']

#: Cap of an edge distance (px): an edge with no counterpart nearby counts this much.
EDGE_CAP_PX = 5.0


def _nearest(src: np.ndarray, dst: np.ndarray, cap: float) -> np.ndarray:
    """Distance (px) from each True of ``src`` (N, M) to the nearest True of ``dst``."""
    n, m = dst.shape
    pos = np.broadcast_to(np.arange(m), (n, m))
    big = 10 ** 6
    left = np.maximum.accumulate(np.where(dst, pos, -big), axis=1)
    right = np.minimum.accumulate(np.where(dst, pos, big)[:, ::-1], axis=1)[:, ::-1]
    d = np.minimum(pos - left, right - pos).astype(np.float64)
    return np.minimum(d[src], cap)


def edge_distances(lit_meas: np.ndarray, lit_sim: np.ndarray, cap: float = EDGE_CAP_PX
                   ) -> Tuple[np.ndarray, np.ndarray]:
    """Edge-position residuals (px) of measured vs simulated lit patterns (N, P) bool.

    Returns ``(dist, frame)``: the distances of every measured edge to the nearest
    simulated edge of the same polarity and of every simulated edge to the nearest
    measured one (capped at ``cap``), and the frame index of each distance.
    """
    dm = np.diff(lit_meas.astype(np.int8), axis=1)
    ds = np.diff(lit_sim.astype(np.int8), axis=1)
    n = dm.shape[0]
    fr = np.broadcast_to(np.arange(n)[:, None], dm.shape)
    out, frames = [], []
    for sgn in (1, -1):
        a, b = dm == sgn, ds == sgn
        out += [_nearest(a, b, cap), _nearest(b, a, cap)]
        frames += [fr[a], fr[b]]
    return np.concatenate(out), np.concatenate(frames)
