# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Cramer-Rao bound of the quadrant sensor's sun direction, per sample, in degrees.

The parameters are the two per-axis angles and the source intensity (a nuisance
parameter, unknown unless ``intensity_known``). The Jacobian of the noise-free simulator
output w.r.t. them is taken by central differences, so every modelled effect (gaps,
cosine factor, finite source, saturation, gains) enters the bound. The noise is white
Gaussian per channel with variance ``noise_sigma_v^2 + lsb^2 / 12`` (the ADC's uniform
rounding error added as an equivalent Gaussian). The bound on the angular error is
``sqrt(trace(G C G^T))`` with ``C`` the 2 x 2 angle block of the inverse Fisher matrix and
``G = d s / d(alpha_x, alpha_y)`` (3 x 2), because a small perturbation of a unit vector
perpendicular to it has length equal to the angle it turns by.

This module uses the simulator through a callable, so the core does not import ``sim``:
pass ``simulate`` = ``lambda sun: simulate_quadrant(sun, p_noise_free)``.
"""

from typing import Callable

import numpy as np

from sun_sensor_ros.core.frames import angles_to_vector, vector_to_angles

__all__ = ['crb_deg', 'fisher_bound_angles']


def fisher_bound_angles(simulate: Callable[[np.ndarray, float], np.ndarray],
                        sun: np.ndarray, sigma_v: float, intensity_known: bool = False,
                        step_rad: float = 2e-6, rel_step: float = 1e-6) -> np.ndarray:
    """Return the Cramer-Rao covariance (N, 2, 2) of (alpha_x, alpha_y) in rad^2.

    ``simulate(sun (N, 3), intensity_scale) -> (N, 4)`` V is the noise-free signal model
    (the scale multiplies the nominal intensity). ``sigma_v`` is the per-channel 1-sigma.
    """
    sun = np.asarray(sun, dtype=np.float64)
    ang = vector_to_angles(sun)
    cols = []
    for i in range(2):
        d = np.zeros(2)
        d[i] = step_rad
        hi = simulate(angles_to_vector(*(ang + d).T), 1.0)
        lo = simulate(angles_to_vector(*(ang - d).T), 1.0)
        cols.append((hi - lo) / (2.0 * step_rad))
    if not intensity_known:
        base = angles_to_vector(*ang.T)
        hi = simulate(base, 1.0 + rel_step)
        lo = simulate(base, 1.0 - rel_step)
        cols.append((hi - lo) / (2.0 * rel_step))
    jac = np.stack(cols, axis=-1)                       # (N, 4, P)
    fisher = np.einsum('nki,nkj->nij', jac, jac) / (sigma_v * sigma_v)
    with np.errstate(invalid='ignore'):
        cov = np.linalg.pinv(fisher, hermitian=True)
    return cov[:, :2, :2]


def crb_deg(simulate: Callable[[np.ndarray, float], np.ndarray], sun: np.ndarray,
            sigma_v: float, intensity_known: bool = False) -> np.ndarray:
    """Per-sample Cramer-Rao bound (N,) on the sun-vector angular error, in degrees.

    See :func:`fisher_bound_angles` for the arguments. Zero-information directions (no
    light) give a very large bound rather than an exception.
    """
    sun = np.asarray(sun, dtype=np.float64)
    cov = fisher_bound_angles(simulate, sun, sigma_v, intensity_known)
    ang = vector_to_angles(sun)
    h = 1e-7
    g = np.stack([(angles_to_vector(*(ang + d).T) - angles_to_vector(*(ang - d).T)) / (2 * h)
                  for d in (np.array([h, 0.0]), np.array([0.0, h]))], axis=-1)  # (N, 3, 2)
    var = np.einsum('nai,nij,naj->n', g, cov, g)
    return np.degrees(np.sqrt(np.maximum(var, 0.0)))
