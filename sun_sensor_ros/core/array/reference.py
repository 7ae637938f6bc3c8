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
from typing import Any, Optional, Tuple

import numpy as np
from scipy.special import log_ndtr

__all__ = ['GRID_HALF_WIDTH', 'ReferenceMarginal', 'marginal_reference', 'weigh_frames']

#: Half width of the integration grid in prior sigmas (the prior beyond is < 4e-6).
GRID_HALF_WIDTH = 4.5
#: Grid points per 1-D factor: the first size whose spacing is no wider than a probit
#: cliff (noise / slope of the steepest edge pixel), at most the last.
GRID_SIZES = (41, 81, 121, 161)
#: Step of the tabulated prior correlation of the pair (u_x . delta, u_y . delta).
CORR_STEP = 0.02
_CORR_MAX = 0.98
_TABLES: dict = {}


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
    expected: Optional[np.ndarray]


def _axis_directions(jac: np.ndarray, p: int) -> Tuple[np.ndarray, np.ndarray]:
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
            thr: float, sigma: float, floor: float, entropy: bool
            ) -> Tuple[np.ndarray, Optional[np.ndarray]]:
    """Return the log-likelihood (n, G) of the active pixels and their code entropy (n, G).

    ``a``, ``g``, ``lit``, ``on`` (n, P): signals, slopes along the factor's direction,
    codes and the active mask; ``grid`` (n, G): the shifts (rad). The entropy (twice, in
    nats) only with ``entropy``, else None.
    """
    n, ng = grid.shape
    rows, cols = np.nonzero(on)
    ll = np.zeros((n, ng))
    ent = np.zeros((n, ng)) if entropy else None
    if rows.size == 0:
        return ll, ent
    z = (a[rows, cols][:, None] + g[rows, cols][:, None] * grid[rows] - thr) / sigma
    sgn = np.where(lit[rows, cols], 1.0, -1.0)[:, None]
    counts = on.sum(axis=1)
    has = counts > 0
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])[has]
    ll[has] = np.add.reduceat(np.maximum(log_ndtr(sgn * z), floor), starts, axis=0)
    if entropy:
        l_on = np.maximum(log_ndtr(z), floor)
        l_off = np.maximum(log_ndtr(-z), floor)
        ent[has] = np.add.reduceat(-2.0 * (np.exp(l_on) * l_on + np.exp(l_off) * l_off),
                                   starts, axis=0)
    return ll, ent


def _prior_table(n_grid: int) -> np.ndarray:
    """Return the prior weights (K, G, G) of the pair on the unit grid per tabulated corr.

    Correlations ``-0.98, -0.96, ..., 0.98`` (:data:`CORR_STEP`); each table sums to 1.
    """
    if n_grid not in _TABLES:
        unit = np.linspace(-GRID_HALF_WIDTH, GRID_HALF_WIDTH, n_grid)
        r = np.arange(-_CORR_MAX, _CORR_MAX + 1e-9, CORR_STEP)[:, None, None]
        q = (unit[None, :, None] ** 2 - 2.0 * r * unit[None, :, None] * unit[None, None, :]
             + unit[None, None, :] ** 2) / (2.0 * (1.0 - r * r))
        w = np.exp(-q)
        _TABLES[n_grid] = w / w.sum(axis=(1, 2), keepdims=True)
    return _TABLES[n_grid]


def marginal_reference(a: np.ndarray, jac: np.ndarray, lit: np.ndarray, thr: float,
                       sigma: float, sigma_ref_rad: np.ndarray, floor: float,
                       entropy: bool = True) -> ReferenceMarginal:
    """Integrate the reference error out of 1-bit frames (see the module docstring).

    ``a`` (n, C): analog signals of both arrays (X pixels then Y, C = 2P) at the reference;
    ``jac`` (n, C, 2) their derivative with respect to the two tangent angles (rad; zero
    for pixels that read the same whatever the light, dead or hot); ``lit`` (n, C) bool the
    codes; ``thr`` the comparator threshold, ``sigma`` the pixel noise (full scale);
    ``sigma_ref_rad`` (n,) the stated per-axis reference sigma; ``floor`` the floor of a
    pixel's log-probability. ``entropy`` False leaves ``expected`` None (faster: the
    fits need only the deviance).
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
    need = span * steep / sigma + 1.0
    n_grid = next((k for k in GRID_SIZES if k >= need), GRID_SIZES[-1])
    unit = np.linspace(-GRID_HALF_WIDTH, GRID_HALF_WIDTH, n_grid)
    grid = s_ref[:, None] * unit[None, :]
    (lx, hx), (ly, hy) = (_factor(a[:, half], gk, lit[:, half], o, grid, thr, sigma, floor,
                                  entropy)
                          for half, gk, o in zip((slice(0, p), slice(p, c)), g, on))
    corr = np.einsum('nk,nk->n', u[0], u[1])
    k_corr = np.rint((np.clip(corr, -_CORR_MAX, _CORR_MAX) + _CORR_MAX) / CORR_STEP).astype(int)
    table = _prior_table(n_grid)
    ex = np.exp(lx - lx.max(axis=1, keepdims=True))
    ey = np.exp(ly - ly.max(axis=1, keepdims=True))
    wy, wx = np.empty_like(ey), np.empty_like(ex)
    for k in np.unique(k_corr):
        rows = k_corr == k
        wy[rows] = ey[rows] @ table[k].T          # sum_j W_ij ey_j
        wx[rows] = ex[rows] @ table[k]            # sum_i W_ij ex_i
    z = np.sum(ex * wy, axis=1)
    px, py = ex * wy / z[:, None], ey * wx / z[:, None]
    dev = -2.0 * (lx.max(axis=1) + ly.max(axis=1) + np.log(z))
    expected = None
    if entropy:
        # Twice the information on delta: KL(posterior || prior) on the grid.
        kl = (np.sum(px * (lx - lx.max(axis=1, keepdims=True)), axis=1)
              + np.sum(py * (ly - ly.max(axis=1, keepdims=True)), axis=1) - np.log(z))
        expected = np.sum(px * hx, axis=1) + np.sum(py * hy, axis=1) + 2.0 * kl
    # Posterior mean of (u_x . delta, u_y . delta), turned back into delta.
    st = np.stack([px @ unit, py @ unit], axis=1) * s_ref[:, None]
    mean = _solve2(np.stack([u[0], u[1]], axis=1), st)
    return ReferenceMarginal(dev, np.hstack(on), mean, expected)


def _solve2(basis: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Solve ``basis (n, 2, 2) x = rhs (n, 2)`` (rows u_x, u_y; kept apart by the clip)."""
    det = basis[:, 0, 0] * basis[:, 1, 1] - basis[:, 0, 1] * basis[:, 1, 0]
    det = np.where(np.abs(det) < 1e-9, np.copysign(1e-9, det + 1e-30), det)
    x0 = (rhs[:, 0] * basis[:, 1, 1] - rhs[:, 1] * basis[:, 0, 1]) / det
    x1 = (basis[:, 0, 0] * rhs[:, 1] - basis[:, 1, 0] * rhs[:, 0]) / det
    return np.stack([x0, x1], axis=1)


def weigh_frames(a: np.ndarray, jac: np.ndarray, codes: Tuple[np.ndarray, np.ndarray],
                 params: Any, sigma_ref_rad: np.ndarray, floor: float, entropy: bool
                 ) -> Tuple[np.ndarray, ReferenceMarginal]:
    """Integrate the reference error out of frames read with simulator ``params``.

    ``a`` (n, 2P) and ``jac`` (n, 2P, 2) as :func:`marginal_reference` takes them (dead and
    hot pixels of ``params`` read what they read whatever the sun: their rows are zeroed);
    ``codes``: the 1-bit codes (n, P) of the X and Y arrays. Returns the signals (n, 2P) at
    each frame's posterior-mean sun and the :class:`ReferenceMarginal`.
    """
    jac = np.array(jac, dtype=np.float64)
    p = a.shape[1] // 2
    for k, axis in enumerate(('x', 'y')):
        fixed = list(getattr(params, f'dead_pixels_{axis}')) + list(
            getattr(params, f'hot_pixels_{axis}'))
        if fixed:
            jac[:, k * p + np.asarray(fixed, int)] = 0.0
    lit = np.hstack([codes[0] > 0, codes[1] > 0])
    marg = marginal_reference(a, jac, lit, float(params.threshold + params.threshold_offset),
                              max(float(params.noise_sigma), 1e-4), sigma_ref_rad, floor,
                              entropy=entropy)
    return a + np.einsum('nck,nk->nc', jac, marg.shift), marg
