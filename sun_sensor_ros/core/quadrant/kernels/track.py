# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The tracker's fit of one rejected quadrant sample against a prediction (compiled).

Maximum a posteriori Gauss-Newton on ``(p_x, p_y, I)``: the full signal model
(:func:`~sun_sensor_ros.core.quadrant.kernels.model.model`, source disc, clipping) with the
noise ``sigma^2 + (tol I)^2`` per channel and a Gaussian prior of information ``L`` on the
spot (:mod:`sun_sensor_ros.core.quadrant.track` explains when it is used).
"""

import math

import numpy as np

from sun_sensor_ros.core.quadrant.kernels.jit import entry
from sun_sensor_ros.core.quadrant.kernels.model import _solve3, dot4, model

__all__ = ['map_fit', 'spot_sigma_batch']

_RIDGE = 1e-12


@entry
def map_fit(u, x0, y0, i0, l00, l01, l11, n_iter, u_sat, sig2, tol, fp, src):
    """Fit from the prior mean ``(x0, y0)`` and ``i0``; return the fit and its checks.

    ``u`` (4,) the light signals (V); ``l`` the prior's information on the spot (1/mm^2).
    Returns ``(x, y, I, c00, c01, c11, chi2)``: the fit, the posterior covariance of the
    spot (mm^2, of the last linearisation) and the residual chi-square at the fit.
    """
    uu = (u[0], u[1], u[2], u[3])
    x, y, inten = x0, y0, i0
    inv = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    for _ in range(n_iter):
        pred, jx, jy, ji = model(x, y, inten, fp, src, True, u_sat)
        w = 1.0 / (sig2 + (tol * inten) ** 2)
        res = (uu[0] - pred[0], uu[1] - pred[1], uu[2] - pred[2], uu[3] - pred[3])
        a00 = dot4(jx, jx) * w + l00
        a01 = dot4(jx, jy) * w + l01
        a02 = dot4(jx, ji) * w
        a11 = dot4(jy, jy) * w + l11
        a12 = dot4(jy, ji) * w
        a22 = dot4(ji, ji) * w
        ridge = _RIDGE * (a00 + a11 + a22)
        dx, dy = x - x0, y - y0
        step, inv = _solve3(a00 + ridge, a01, a02, a11 + ridge, a12, a22 + ridge,
                            dot4(jx, res) * w - (l00 * dx + l01 * dy),
                            dot4(jy, res) * w - (l01 * dx + l11 * dy), dot4(ji, res) * w)
        x += step[0]
        y += step[1]
        inten += step[2]
    pred = model(x, y, inten, fp, src, True, u_sat)[0]
    res = (uu[0] - pred[0], uu[1] - pred[1], uu[2] - pred[2], uu[3] - pred[3])
    chi2 = dot4(res, res) / (sig2 + (tol * inten) ** 2)
    return x, y, inten, inv[0], inv[1], inv[3], chi2


@entry
def spot_sigma_batch(spot, inten, sig2, tol, u_sat, fp, src):
    """Return the 1-sigma (N, 2) mm of each spot coordinate from the Fisher information.

    ``spot`` (N, 2) mm, ``inten`` (N,) V; the full model, noise ``sigma^2 + (tol I)^2``,
    the intensity a free parameter (NaN rows stay NaN).
    """
    n = spot.shape[0]
    out = np.empty((n, 2))
    for i in range(n):
        _, jx, jy, ji = model(spot[i, 0], spot[i, 1], inten[i], fp, src, True, u_sat)
        w = 1.0 / (sig2 + (tol * inten[i]) ** 2)
        a00 = dot4(jx, jx) * w
        a11 = dot4(jy, jy) * w
        a22 = dot4(ji, ji) * w
        ridge = _RIDGE * (a00 + a11 + a22)
        inv = _solve3(a00 + ridge, dot4(jx, jy) * w, dot4(jx, ji) * w, a11 + ridge,
                      dot4(jy, ji) * w, a22 + ridge, 0.0, 0.0, 0.0)[1]
        out[i, 0] = math.sqrt(inv[0]) if inv[0] >= 0.0 else math.nan
        out[i, 1] = math.sqrt(inv[3]) if inv[3] >= 0.0 else math.nan
    return out
