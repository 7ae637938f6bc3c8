# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""References that are not truth for 1-bit array codes: the reference error integrated out.

The quadrant's residual is Gaussian, so the reference error joins its covariance
(:mod:`sun_sensor_ros.core.reference`: ``sigma^2 I + sigma_ref^2 J J^T``). A 1-bit code has
no residual to whiten: the comparator reads ``a >= threshold`` with ``a`` the analog
signal. A reference error turns the sun by a small angle ``delta`` (two tangent
components, prior ``N(0, sigma_ref^2)`` each) and moves every edge of an array together: at
the DESCENT mask height 0.1 deg moves an edge by 3.6 um, eight times the 0.47 um that a 1 %
pixel noise blurs it (a pixel's lit fraction spans its 47 um). Nor do the codes pin the
shift: each edge pixel only says on which side of the threshold it is, so the likelihood
of ``delta`` is a product of steep probit cliffs around an interval of about the prior's
width, and a Gaussian (Laplace) approximation of it fails. The error is therefore
integrated out numerically (errors in variables), per frame:

``-2 log p(codes) = -2 log int p(codes | a + J delta) N(delta; 0, sigma_ref^2 I) d delta``

with ``J`` (2P x 2) the derivative of the analog signals with respect to the two tangent
angles (:func:`sun_sensor_ros.core.reference.reference_jacobian`). Every pixel of one array
sees the sun through one mask coordinate, so its ``J`` rows are parallel (to ``u_x`` for
the X array, ``u_y`` for Y): the likelihood is ``L_x(u_x . delta) L_y(u_y . delta)``, two
1-D factors on grids of :data:`GRID_HALF_WIDTH` prior sigmas, combined with the prior
weights of the correlated pair ``(u_x . delta, u_y . delta)``. Only pixels the shift can
carry across the threshold enter the integral; the others are read at the posterior mean.
The linearisation holds where it matters: a pixel's signal is linear in the edge position
while the edge crosses it.
"""

from dataclasses import dataclass

import numpy as np
from scipy.special import log_ndtr

__all__ = ['GRID_HALF_WIDTH', 'ReferenceMarginal', 'marginal_reference']

#: Half width of the integration grid in prior sigmas (the prior beyond is < 4e-6).
GRID_HALF_WIDTH = 4.5
#: Grid points per 1-D factor: at least this many, and spaced no wider than a probit
#: cliff (noise / slope of the steepest edge pixel), at most the maximum.
GRID_MIN, GRID_MAX = 41, 161
#: Frames per block of the 2-D combination (bounds the memory of the (n, G, G) weights).
_BLOCK = 256


@dataclass
class ReferenceMarginal:
    """The reference error integrated out of n frames of C = 2P pixels (X then Y).

    ``deviance`` (n,): ``-2 log`` of the marginal likelihood of the active pixels' codes;
    ``active`` (n, C) bool: the pixels in the integral; ``shift`` (n, 2) rad: the posterior
    mean of ``delta``; ``expected`` (n,): the expected deviance of the active pixels (the
    posterior mean of their code entropy plus the information the codes give on
    ``delta``, twice each).
    """

    deviance: np.ndarray
    active: np.ndarray
    shift: np.ndarray
    expected: np.ndarray


def _axis_directions(jac: np.ndarray, p: int) -> tuple:
    """Return the unit directions ``(u_x, u_y)`` (n, 2) of the X and Y rows of ``jac``.

    Each is the dominant direction of its array's rows (n, P, 2); an array the sun does
    not move (a dark frame) takes the direction at right angles to the other's.
    """
    out, size = [], []
    for half in (slice(0, p), slice(p, 2 * p)):
        m = np.einsum('nci,ncj->nij', jac[:, half], jac[:, half])
        val, vec = np.linalg.eigh(m)
        out.append(vec[:, :, 1])
        size.append(val[:, 1])
    ux, uy = out
    perp = np.stack([-ux[:, 1], ux[:, 0]], axis=1)
    none_x, none_y = size[0] <= 0.0, size[1] <= 0.0
    uy = np.where((none_y & ~none_x)[:, None], perp, uy)
    ux = np.where((none_x & ~none_y)[:, None], np.stack([uy[:, 1], -uy[:, 0]], axis=1), ux)
    both = (none_x & none_y)[:, None]
    return (np.where(both, [1.0, 0.0], ux), np.where(both, [0.0, 1.0], uy))


def _factor(a: np.ndarray, g: np.ndarray, lit: np.ndarray, on: np.ndarray, grid: np.ndarray,
            thr: float, sigma: float, floor: float):
    """Return the log-likelihood (n, G) of the active pixels and their code entropy (n, G).

    ``a``, ``g``, ``lit``, ``on`` (n, P): signals, slopes along the factor's direction,
    codes and the active mask; ``grid`` (n, G): the shifts (rad).
    """
    n, ng = grid.shape
    rows, cols = np.nonzero(on)
    ll = np.zeros((n, ng))
    ent = np.zeros((n, ng))
    if rows.size == 0:
        return ll, ent
    z = (a[rows, cols][:, None] + g[rows, cols][:, None] * grid[rows] - thr) / sigma
    l_on = np.maximum(log_ndtr(z), floor)
    l_off = np.maximum(log_ndtr(-z), floor)
    lp = np.where(lit[rows, cols][:, None], l_on, l_off)
    h = -2.0 * (np.exp(l_on) * l_on + np.exp(l_off) * l_off)
    counts = on.sum(axis=1)
    has = counts > 0
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])[has]
    ll[has] = np.add.reduceat(lp, starts, axis=0)
    ent[has] = np.add.reduceat(h, starts, axis=0)
    return ll, ent


def marginal_reference(a: np.ndarray, jac: np.ndarray, lit: np.ndarray, thr: float,
                       sigma: float, sigma_ref_rad: np.ndarray, floor: float
                       ) -> ReferenceMarginal:
    """Integrate the reference error out of 1-bit frames (see the module docstring).

    ``a`` (n, C): analog signals of both arrays (X pixels then Y, C = 2P) at the reference;
    ``jac`` (n, C, 2) their derivative with respect to the two tangent angles (rad; zero
    for pixels that read the same whatever the light, dead or hot); ``lit`` (n, C) bool the
    codes; ``thr`` the comparator threshold, ``sigma`` the pixel noise (full scale);
    ``sigma_ref_rad`` (n,) the stated per-axis reference sigma; ``floor`` the floor of a
    pixel's log-probability.
    """
    a = np.asarray(a, dtype=np.float64)
    jac = np.asarray(jac, dtype=np.float64)
    n, c = a.shape
    p = c // 2
    s_ref = np.maximum(np.asarray(sigma_ref_rad, dtype=np.float64), 1e-12)
    reach = GRID_HALF_WIDTH * s_ref[:, None]
    u = _axis_directions(jac, p)
    g, on = [], []
    for uk, half in zip(u, (slice(0, p), slice(p, c))):
        gk = np.einsum('npk,nk->np', jac[:, half], uk)
        swing = np.abs(gk) * reach
        on.append((swing >= 0.05 * sigma) & (np.abs(a[:, half] - thr) <= swing + 6.0 * sigma))
        g.append(gk)
    steep = max(float(np.max(np.abs(gk[o]), initial=0.0)) for gk, o in zip(g, on))
    span = 2.0 * GRID_HALF_WIDTH * float(np.max(s_ref))
    n_grid = int(np.clip(np.ceil(span * steep / sigma) + 1, GRID_MIN, GRID_MAX)) | 1
    unit = np.linspace(-GRID_HALF_WIDTH, GRID_HALF_WIDTH, n_grid)
    grid = s_ref[:, None] * unit[None, :]
    (lx, hx), (ly, hy) = (_factor(a[:, half], gk, lit[:, half], o, grid, thr, sigma, floor)
                          for half, gk, o in zip((slice(0, p), slice(p, c)), g, on))
    corr = np.clip(np.einsum('nk,nk->n', u[0], u[1]), -0.98, 0.98)
    dev = np.empty(n)
    mean = np.empty((n, 2))
    expected = np.empty(n)
    for b in range(0, n, _BLOCK):
        sl = slice(b, min(b + _BLOCK, n))
        r = corr[sl, None, None]
        # Prior weights of the correlated pair on the grid, normalised on the grid.
        q = (unit[None, :, None] ** 2 - 2.0 * r * unit[None, :, None] * unit[None, None, :]
             + unit[None, None, :] ** 2) / (2.0 * (1.0 - r * r))
        w = np.exp(-q)
        w /= w.sum(axis=(1, 2), keepdims=True)
        mx = lx[sl].max(axis=1, keepdims=True)
        my = ly[sl].max(axis=1, keepdims=True)
        ex, ey = np.exp(lx[sl] - mx), np.exp(ly[sl] - my)
        joint = ex[:, :, None] * w * ey[:, None, :]
        z = joint.sum(axis=(1, 2))
        post = joint / z[:, None, None]
        px, py = post.sum(axis=2), post.sum(axis=1)
        dev[sl] = -2.0 * (mx[:, 0] + my[:, 0] + np.log(z))
        # Twice the information on delta: KL(posterior || prior) on the grid.
        kl = (np.sum(px * (lx[sl] - mx), axis=1) + np.sum(py * (ly[sl] - my), axis=1)
              - np.log(z))
        expected[sl] = np.sum(px * hx[sl], axis=1) + np.sum(py * hy[sl], axis=1) + 2.0 * kl
        # Posterior mean of (u_x . delta, u_y . delta), turned back into delta.
        st = np.stack([px @ unit, py @ unit], axis=1) * s_ref[sl, None]
        basis = np.stack([u[0][sl], u[1][sl]], axis=1)          # rows u_x, u_y
        mean[sl] = _solve2(basis, st)
    return ReferenceMarginal(dev, np.hstack(on), mean, expected)


def _solve2(basis: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Solve ``basis (n, 2, 2) x = rhs (n, 2)`` (rows u_x, u_y; kept apart by the clip)."""
    det = basis[:, 0, 0] * basis[:, 1, 1] - basis[:, 0, 1] * basis[:, 1, 0]
    det = np.where(np.abs(det) < 1e-9, np.copysign(1e-9, det + 1e-30), det)
    x0 = (rhs[:, 0] * basis[:, 1, 1] - rhs[:, 1] * basis[:, 0, 1]) / det
    x1 = (basis[:, 0, 0] * rhs[:, 1] - basis[:, 1, 0] * rhs[:, 0]) / det
    return np.stack([x0, x1], axis=1)
