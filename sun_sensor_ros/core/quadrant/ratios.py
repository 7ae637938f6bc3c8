# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Signal ratios (eq. 1-2) and gap accounting (eq. 3-5 and 12) of Faizullin et al. 2017.

All functions take channel signals (N, 4) ordered [A, B, C, D] in V, already
dark-offset-subtracted and gain-corrected.
"""

from typing import Tuple

import numpy as np

from sun_sensor_ros.core.quadrant.geometry import element_and_gap_areas

__all__ = [
    'gap_corrected_ratios',
    'gap_signals',
    'ratio_sigma',
    'ratios',
]


def ratios(signals_v: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Return ``(x0, y0)``, each (N,), per eq. 1-2.

    ``x0 = ((B + C) - (A + D)) / (A + B + C + D)``,
    ``y0 = ((A + B) - (C + D)) / (A + B + C + D)``. A zero sum gives NaN.
    """
    s = np.asarray(signals_v, dtype=np.float64)
    a, b, c, d = s[:, 0], s[:, 1], s[:, 2], s[:, 3]
    total = a + b + c + d
    with np.errstate(invalid='ignore', divide='ignore'):
        inv = 1.0 / total
        return ((b + c) - (a + d)) * inv, ((a + b) - (c + d)) * inv


def _sum4(a: np.ndarray) -> np.ndarray:
    return ((a[:, 0] + a[:, 1]) + a[:, 2]) + a[:, 3]


def gap_signals(signals_v: np.ndarray, spot_mm: np.ndarray, radius_mm: float,
                element_size_mm: float, gap_mm: float, k_g: float = 1.0) -> np.ndarray:
    """Lost signals on the gaps (N, 5): G_AB, G_BC, G_CD, G_AD, G_ABCD in V (eq. 5, 12).

    ``G_i = S_G_i / k_G * (A + B + C + D) / (S_A + S_B + S_C + S_D)``, the areas being
    those of a spot centred at ``spot_mm`` (N, 2), the current position estimate. With
    ``k_g = 1`` this is eq. 5.
    """
    s = np.asarray(signals_v, dtype=np.float64)
    sa, sg = element_and_gap_areas(spot_mm, radius_mm, element_size_mm, gap_mm)
    with np.errstate(invalid='ignore', divide='ignore'):
        # Fixed summation order (not .sum): a sample's result must not depend on its batch.
        scale = _sum4(s) / _sum4(sa) / k_g
    return sg * scale[:, None]


def gap_corrected_ratios(signals_v: np.ndarray, spot_mm: np.ndarray, radius_mm: float,
                         element_size_mm: float, gap_mm: float, k_g: float = 1.0
                         ) -> Tuple[np.ndarray, np.ndarray]:
    """Return gap-corrected ``(x0, y0)`` per eq. 3-4 with the gap signals of eq. 12.

    ``x0 = ((B + C + G_BC) - (A + D + G_AD)) / (A + B + C + D + G_ABCD)``,
    ``y0 = ((A + B + G_AB) - (C + D + G_CD)) / (A + B + C + D + G_ABCD)``.
    """
    s = np.asarray(signals_v, dtype=np.float64)
    g = gap_signals(s, spot_mm, radius_mm, element_size_mm, gap_mm, k_g)
    a, b, c, d = s[:, 0], s[:, 1], s[:, 2], s[:, 3]
    with np.errstate(invalid='ignore', divide='ignore'):
        inv = 1.0 / (a + b + c + d + g[:, 4])
        x0 = ((b + c + g[:, 1]) - (a + d + g[:, 3])) * inv
        y0 = ((a + b + g[:, 0]) - (c + d + g[:, 2])) * inv
    return x0, y0


def ratio_sigma(signals_v: np.ndarray, sigma_v: float) -> Tuple[np.ndarray, np.ndarray]:
    """First-order 1-sigma of ``(x0, y0)`` (each (N,)) for independent channel noise.

    ``x0 = sum_i a_i s_i / sum_i s_i`` with ``a_i = -1, +1, +1, -1`` has
    ``var(x0) = sigma^2 * sum_i (a_i - x0)^2 / S^2`` (and likewise for y0 with
    ``b_i = +1, +1, -1, -1``).
    """
    s = np.asarray(signals_v, dtype=np.float64)
    x0, y0 = ratios(s)
    total = s.sum(axis=1)
    ax = np.array([-1.0, 1.0, 1.0, -1.0])
    ay = np.array([1.0, 1.0, -1.0, -1.0])
    with np.errstate(invalid='ignore', divide='ignore'):
        sx = sigma_v * np.sqrt(((ax[None, :] - x0[:, None]) ** 2).sum(axis=1)) / total
        sy = sigma_v * np.sqrt(((ay[None, :] - y0[:, None]) ** 2).sum(axis=1)) / total
    return sx, sy
