# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Scores of a tracker's output against the truth (the tests' and the bench's measures).

* :func:`nees`: the normalised estimation error squared of the filtered direction, the
  tangent error ``e`` against the filter's covariance, ``e^T P^-1 e`` (expectation 2);
* :func:`wrong`: valid outputs wrong by more than ``max(0.5 deg, 5 sigma)`` (the
  validity bar of every decoder);
* :func:`axis_errors_deg`: per-axis angle errors;
* :func:`reacquisition_samples`: samples from the sun's return to the first valid,
  correct filtered output.
"""

import numpy as np

from sun_sensor_ros.core.frames import angular_error_deg, tangent_basis, vector_to_angles

__all__ = ['WRONG_FLOOR_DEG', 'WRONG_SIGMAS', 'axis_errors_deg', 'nees',
           'reacquisition_samples', 'wrong']

#: An output is wrong when its error exceeds ``max(WRONG_FLOOR_DEG, WRONG_SIGMAS sigma)``.
WRONG_FLOOR_DEG = 0.5
WRONG_SIGMAS = 5.0


def nees(vector: np.ndarray, cov_rad2: np.ndarray, truth: np.ndarray) -> np.ndarray:
    """Return ``e^T P^-1 e`` (n,) of estimates ``vector`` (n, 3) with covariance (n, 3).

    ``cov_rad2`` holds (P11, P12, P22) in the tangent basis of ``vector``
    (:func:`~sun_sensor_ros.core.frames.tangent_basis`); ``e`` is the truth's offset in
    that basis. Expectation 2 for a consistent filter.
    """
    b = tangent_basis(vector)
    e = np.einsum('nkj,nj->nk', b, truth - vector)
    c = cov_rad2
    det = c[:, 0] * c[:, 2] - c[:, 1] ** 2
    return (c[:, 2] * e[:, 0] ** 2 - 2.0 * c[:, 1] * e[:, 0] * e[:, 1]
            + c[:, 0] * e[:, 1] ** 2) / det


def wrong(vector: np.ndarray, sigma_deg: np.ndarray, valid: np.ndarray, truth: np.ndarray
          ) -> np.ndarray:
    """Return (n,) bool: valid rows wrong by more than ``max(0.5 deg, 5 sigma)``."""
    err = angular_error_deg(vector, truth)
    with np.errstate(invalid='ignore'):
        return valid & ~(err <= np.maximum(WRONG_FLOOR_DEG, WRONG_SIGMAS * sigma_deg))


def axis_errors_deg(vector: np.ndarray, truth: np.ndarray) -> np.ndarray:
    """Return the per-axis angle errors (n, 2) deg (NaN where ``vector`` is)."""
    return np.degrees(vector_to_angles(vector) - vector_to_angles(truth))


def reacquisition_samples(valid: np.ndarray, ok: np.ndarray, back: int) -> int:
    """Return the samples from index ``back`` to the first row valid and ``ok``, inclusive.

    ``len(valid) - back + 1`` when there is none (never re-acquired).
    """
    hit = np.flatnonzero((valid & ok)[back:])
    return int(hit[0]) + 1 if hit.size else len(valid) - back + 1
