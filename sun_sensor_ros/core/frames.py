# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Sensor-frame geometry shared by both sensors.

Sensor frame: +Z is the boresight, out of the sensor face; X and Y lie in the detector
plane. The sun vector ``s`` is the unit vector from the sensor toward the sun. The per-axis
angles are ``alpha_x = atan2(s_x, s_z)`` and ``alpha_y = atan2(s_y, s_z)`` (rad), which is
what a turntable rotating about the sensor's Y (resp. X) axis sweeps. Light entering an
aperture at detector-plane height ``h`` lands at ``-h * (s_x / s_z, s_y / s_z)`` relative
to the aperture: the spot moves *away* from the sun.
"""

from typing import Dict, Optional

import numpy as np

__all__ = [
    'angles_to_vector',
    'angular_error_deg',
    'compare_decoded',
    'normalize',
    'spot_to_vector',
    'tangent_basis',
    'vector_to_angles',
    'vector_to_spot',
]


def tangent_basis(sun: np.ndarray, ref: Optional[np.ndarray] = None) -> np.ndarray:
    """Return two orthonormal tangent directions (n, 2, 3) of directions ``sun`` (n, 3).

    ``e1 = ref x s``, ``e2 = s x e1``. By default ``ref`` is the sensor's Y axis (X near
    the Y axis), so ``e1`` lies in the plane of the vector and the sensor's X axis: near
    the boresight they are the two angles' directions. A given ``ref`` (n, 3) is another
    frame's Y axis (one turned with the attitude). Normalised here.
    """
    s = np.asarray(sun, dtype=np.float64)
    s = s / np.linalg.norm(s, axis=-1, keepdims=True)
    if ref is None:
        ref = np.where(np.abs(s[:, 1:2]) < 0.9, np.array([[0.0, 1.0, 0.0]]),
                       np.array([[1.0, 0.0, 0.0]]))
    e1 = np.cross(ref, s)
    e1 /= np.linalg.norm(e1, axis=-1, keepdims=True)
    return np.stack([e1, np.cross(s, e1)], axis=1)


def normalize(v: np.ndarray) -> np.ndarray:
    """Return ``v / |v|`` along the last axis; zero or non-finite rows become NaN.

    Shape (..., 3) in, (..., 3) out.
    """
    v = np.asarray(v, dtype=np.float64)
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    with np.errstate(invalid='ignore', divide='ignore'):
        out = v / n
    bad = ~np.isfinite(out).all(axis=-1) | (n[..., 0] == 0)
    out[bad] = np.nan
    return out


def angles_to_vector(alpha_x_rad: np.ndarray, alpha_y_rad: np.ndarray) -> np.ndarray:
    """Sun unit vector (..., 3) from the per-axis angles (rad), for ``s_z > 0``.

    ``s ∝ (tan alpha_x, tan alpha_y, 1)``.
    """
    tx = np.tan(np.asarray(alpha_x_rad, dtype=np.float64))
    ty = np.tan(np.asarray(alpha_y_rad, dtype=np.float64))
    return normalize(np.stack([tx, ty, np.ones_like(tx)], axis=-1))


def vector_to_angles(s: np.ndarray) -> np.ndarray:
    """Per-axis angles (..., 2) in rad, ``(atan2(s_x, s_z), atan2(s_y, s_z))``."""
    s = np.asarray(s, dtype=np.float64)
    return np.stack([np.arctan2(s[..., 0], s[..., 2]), np.arctan2(s[..., 1], s[..., 2])],
                    axis=-1)


def vector_to_spot(s: np.ndarray, height_mm: float) -> np.ndarray:
    """Light-spot centre (..., 2) in mm, ``-h * (s_x/s_z, s_y/s_z)``, aperture at origin."""
    s = np.asarray(s, dtype=np.float64)
    with np.errstate(invalid='ignore', divide='ignore'):
        return -height_mm * s[..., :2] / s[..., 2:3]


def spot_to_vector(spot_mm: np.ndarray, height_mm: float) -> np.ndarray:
    """Sun unit vector (..., 3) from the spot centre (..., 2) in mm: inverse of vector_to_spot."""
    spot = np.asarray(spot_mm, dtype=np.float64)
    return normalize(np.concatenate(
        [-spot, np.full(spot.shape[:-1] + (1,), float(height_mm))], axis=-1))


def angular_error_deg(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Angle between unit vectors ``a`` and ``b`` (..., 3), in degrees, robust near 0.

    Uses ``atan2(|a x b|, a . b)``, accurate for tiny angles, unlike ``acos``.
    """
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    cross = np.linalg.norm(np.cross(a, b), axis=-1)
    dot = np.sum(a * b, axis=-1)
    return np.degrees(np.arctan2(cross, dot))


def compare_decoded(vm: np.ndarray, okm: np.ndarray, vs: np.ndarray, oks: np.ndarray
                    ) -> Dict[str, np.ndarray]:
    """Compare measured and simulated decodes of the same n samples.

    ``vm``/``vs`` (n, 3) decoded unit vectors, ``okm``/``oks`` (n,) their validity. Returns
    'err_deg' (n,) the angle between them (NaN where either is invalid), 'd_deg' (n, 2) the
    per-axis differences alpha_meas - alpha_sim in deg, 'valid_meas', 'valid_sim'.
    """
    both = okm & oks
    err = np.full(len(okm), np.nan)
    d = np.full((len(okm), 2), np.nan)
    if both.any():
        err[both] = angular_error_deg(vm[both], vs[both])
        d[both] = np.degrees(vector_to_angles(vm[both]) - vector_to_angles(vs[both]))
    return {'err_deg': err, 'd_deg': d, 'valid_meas': okm, 'valid_sim': oks}
