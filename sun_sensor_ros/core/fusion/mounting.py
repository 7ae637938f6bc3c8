# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Relative mounting of two sun sensors from samples where both see the sun (Wahba).

Where sensors A and B see the sun at the same stamps, ``a_k = R b_k`` with ``R`` the
rotation from B's frame into A's (``R = R_A^T R_B`` of their mountings). The weighted
Wahba problem ``min sum w_k |a_k - R b_k|^2`` with ``w_k = 1 / (var_a,k + var_b,k)`` (the
per-axis variances of the two samples, ``sigma_deg^2 / 2`` each) is solved by the SVD of
``sum w_k a_k b_k^T`` (Markley's solution, a proper rotation). The 1-sigma of the result
is that of the small rotation ``theta`` (A's axes, ``R_true = exp([theta x]) R``): its
covariance is the inverse of the information ``sum w_k (I - a_k a_k^T)``, scaled by the
reduced chi-square when the fit is worse than the sigmas say (never scaled down).
"""

from dataclasses import dataclass
import math
from typing import Sequence, Tuple

import numpy as np

from sun_sensor_ros.core.errors import CalibrationError
from sun_sensor_ros.core.rates import mounting_matrix

__all__ = ['RelativeMounting', 'relative_mounting', 'rpy_deg_of']

#: Fewest sample pairs of a relative mounting.
MIN_PAIRS = 10


@dataclass(frozen=True)
class RelativeMounting:
    """A fitted relative rotation.

    Attributes:
        rotation: (3, 3) R, B's frame into A's (``a = R b``).
        covariance_rad2: (3, 3) covariance of the small rotation about A's axes.
        sigma_deg: (3,) 1-sigma (deg) about A's x, y, z.
        pairs: samples used.
        rms_deg: RMS angle between ``a_k`` and ``R b_k`` (deg).
        chi2_per_dof: the weighted residual per degree of freedom (1 when the sigmas hold).

    """

    rotation: np.ndarray
    covariance_rad2: np.ndarray
    sigma_deg: np.ndarray
    pairs: int
    rms_deg: float
    chi2_per_dof: float

    def mounting_of_b(self, rpy_a_deg: Sequence[float]) -> Tuple[float, float, float]:
        """Return B's ``mounting.rpy_deg`` from A's: ``R_B = R_A R``."""
        return rpy_deg_of(mounting_matrix(rpy_a_deg) @ self.rotation)

    def sigma_in_body_deg(self, rpy_a_deg: Sequence[float]) -> np.ndarray:
        """Return the 1-sigma (3,) deg about the body axes (A's covariance turned by R_A)."""
        ra = mounting_matrix(rpy_a_deg)
        return np.degrees(np.sqrt(np.clip(np.diag(ra @ self.covariance_rad2 @ ra.T), 0, None)))


def rpy_deg_of(r: np.ndarray) -> Tuple[float, float, float]:
    """Return URDF roll, pitch, yaw (deg) of R (3, 3) = Rz(yaw) Ry(pitch) Rx(roll)."""
    pitch = -math.asin(max(-1.0, min(1.0, float(r[2, 0]))))
    roll = math.atan2(float(r[2, 1]), float(r[2, 2]))
    yaw = math.atan2(float(r[1, 0]), float(r[0, 0]))
    return tuple(float(math.degrees(x)) for x in (roll, pitch, yaw))


def relative_mounting(a: np.ndarray, sigma_a_deg: np.ndarray, b: np.ndarray,
                      sigma_b_deg: np.ndarray) -> RelativeMounting:
    """Fit R with ``a_k = R b_k`` from paired unit vectors (n, 3) and their sigmas (n,).

    Pairs with a NaN vector or sigma are left out. Raises CalibrationError when fewer than
    :data:`MIN_PAIRS` remain or the directions do not constrain every axis (all parallel).
    """
    a = np.asarray(a, dtype=np.float64).reshape(-1, 3)
    b = np.asarray(b, dtype=np.float64).reshape(-1, 3)
    sa = np.asarray(sigma_a_deg, dtype=np.float64).reshape(-1)
    sb = np.asarray(sigma_b_deg, dtype=np.float64).reshape(-1)
    if not (len(a) == len(b) == len(sa) == len(sb)):
        raise CalibrationError(f'relative mounting: {len(a)}, {len(b)}, {len(sa)} and '
                               f'{len(sb)} rows: the samples are not paired')
    ok = (np.isfinite(a).all(axis=1) & np.isfinite(b).all(axis=1) & np.isfinite(sa)
          & np.isfinite(sb) & (sa > 0) & (sb > 0))
    if ok.sum() < MIN_PAIRS:
        raise CalibrationError(f'relative mounting: {int(ok.sum())} samples where both '
                               f'sensors see the sun, at least {MIN_PAIRS} needed')
    a = a[ok] / np.linalg.norm(a[ok], axis=1, keepdims=True)
    b = b[ok] / np.linalg.norm(b[ok], axis=1, keepdims=True)
    w = 1.0 / (np.radians(sa[ok]) ** 2 / 2.0 + np.radians(sb[ok]) ** 2 / 2.0)
    u, _, vt = np.linalg.svd((w[:, None] * a).T @ b)
    d = np.diag([1.0, 1.0, np.linalg.det(u) * np.linalg.det(vt)])
    r = u @ d @ vt
    info = np.einsum('k,kij->ij', w, np.eye(3)[None] - a[:, :, None] * a[:, None, :])
    if np.linalg.cond(info) > 1e12:
        raise CalibrationError('relative mounting: the sun directions do not constrain '
                               'every axis (all along one line)')
    res = a - b @ r.T
    chi2 = float(np.sum(w * np.sum(res ** 2, axis=1)))
    dof = max(2 * len(a) - 3, 1)
    scale = max(1.0, chi2 / dof)
    cov = np.linalg.inv(info) * scale
    ang = np.degrees(np.arcsin(np.clip(np.linalg.norm(np.cross(a, b @ r.T), axis=1), 0, 1)))
    return RelativeMounting(r, cov, np.degrees(np.sqrt(np.diag(cov))), int(len(a)),
                            float(np.sqrt(np.mean(ang ** 2))), chi2 / dof)
