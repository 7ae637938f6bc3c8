# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Trust checks 1-6 of a decoded spot, per sample.

The checks are described in :mod:`sun_sensor_ros.core.quadrant.validity`.
Signals are 4-tuples (A, B, C, D) in V; thresholds come from the packed ``fp`` / ``ip``.
"""

import math

import numpy as np

from sun_sensor_ros.core.quadrant.kernels.jit import entry, kernel
from sun_sensor_ros.core.quadrant.kernels.layout import (CHECK6_OFF, CHECK6_REJECT,
                                                         F_CORNER_LIGHT4_V, F_CROSSTALK_K,
                                                         F_DARK_SIDE_T2, F_EDGE_MM,
                                                         F_FAR_TOLERANCE, F_FINE_HALF_MM,
                                                         F_I_REF_V, F_INTENSITY_TOL,
                                                         F_LEAK_UNCERTAINTY, F_MAX_CHI2,
                                                         F_MAX_SIGMA_DEG, F_MODEL_TOL, F_SIGMA_V,
                                                         F_U_SAT_V, I_CHECK6, INTENSITY_MISMATCH,
                                                         OUT_OF_FINE_FOV)
from sun_sensor_ros.core.quadrant.kernels.model import dot4, unit_model
from sun_sensor_ros.core.quadrant.kernels.poly import row4, sum4

# Check 6, per (axis, spot on the negative side): the bright pair and the dim neighbour of
# each bright element (elements A..D = 0..3 in the cycle A-B-C-D).
_FAR_SIDES = (((1, 2), (0, 3)), ((0, 3), (1, 2)), ((0, 1), (3, 2)), ((2, 3), (1, 0)))


@kernel
def _lit(v, t2, s2):
    """Return True when a dim channel ``v`` is lit above ``sqrt(t2)`` noise sigmas."""
    return v > 0.0 and v * v >= t2 * s2


@kernel
def _side_ok(m, u, leak, i, j, t2, s2, c):
    """Check 2 on channels (i, j): the signals projected on the model pattern ``m``.

    ``num^2 >= T^2 (sigma^2 den + c^2 (m_i^2 L_i^2 + m_j^2 L_j^2))``: the noise of the
    projection plus the uncertainty ``c`` of a removed crosstalk leak ``L``.
    """
    li = leak[i] * (c * m[i])
    lj = leak[j] * (c * m[j])
    num = m[i] * u[i] + m[j] * u[j]
    den = m[i] * m[i] + m[j] * m[j]
    return num > 0.0 and num * num >= t2 * (s2 * den + (li * li + lj * lj))


@kernel
def _chain(m, inten, u_sat, k):
    """Clip-and-crosstalk chain of the point model ``inten m``: (signals, leaks) 4-tuples."""
    e = (max(inten * m[0] - u_sat, 0.0), max(inten * m[1] - u_sat, 0.0),
         max(inten * m[2] - u_sat, 0.0), max(inten * m[3] - u_sat, 0.0))
    leak = (0.5 * k * (e[3] + e[1]), 0.5 * k * (e[0] + e[2]), 0.5 * k * (e[1] + e[3]),
            0.5 * k * (e[2] + e[0]))
    return ((min(min(inten * m[0], u_sat) + leak[0], u_sat),
             min(min(inten * m[1], u_sat) + leak[1], u_sat),
             min(min(inten * m[2], u_sat) + leak[2], u_sat),
             min(min(inten * m[3], u_sat) + leak[3], u_sat)), leak)


@kernel
def _beyond_excluded(u, clip, x, y, axis, fp, src):
    """Return True where "the spot lies beyond the edge along ``axis``" is excluded (check 6).

    The alternative explains each dim element next to a clipped bright one as leak (excess
    ``2 u_dim / k``), needs the other dim elements dark, and then implies a total light that
    a spot just beyond the edge, ``+-(r + g/2)``, must be able to hold.
    """
    k = fp[F_CROSSTALK_K]
    t2, s2 = fp[F_DARK_SIDE_T2], fp[F_SIGMA_V] * fp[F_SIGMA_V]
    pos = (x if axis == 0 else y) >= 0.0
    (b0, b1), (n0, n1) = _FAR_SIDES[2 * axis + (0 if pos else 1)]
    c0, c1 = clip[b0], clip[b1]
    v0, v1 = u[n0], u[n1]
    # a dim element next to an unclipped bright one gets no leak: lit means light
    if not (c0 or c1) or (not c0 and _lit(v0, t2, s2)) or (not c1 and _lit(v1, t2, s2)):
        return True
    inv = 2.0 / k
    edge = fp[F_EDGE_MM] if pos else -fp[F_EDGE_MM]
    far = unit_model(edge, y, fp) if axis == 0 else unit_model(x, edge, fp)
    t_max = fp[F_I_REF_V] * sum4(far)
    e0 = max(v0, 0.0) * inv if c0 else 0.0
    e1 = max(v1, 0.0) * inv if c1 else 0.0
    t0 = fp[F_U_SAT_V] + e0 if c0 else u[b0] - (0.5 * k) * e1
    t1 = fp[F_U_SAT_V] + e1 if c1 else u[b1] - (0.5 * k) * e0
    var = s2 * (((1.0 if c0 else 0.0) + (1.0 if c1 else 0.0)) * (inv * inv) + 2.0)
    return not (t0 + t1) <= t_max * (1.0 + fp[F_FAR_TOLERANCE]) + math.sqrt(t2 * var)


@kernel
def _corner_excluded(u, clip, n_clip, fp):
    """Return True where "the whole spot lies on the one clipped element" is excluded.

    Both neighbours then carry the same leak ``k e / 2``, the opposite element is dark, and
    ``U_sat + e`` fits under the light of a whole spot (``fp[F_CORNER_LIGHT4_V]``).
    """
    if n_clip != 1:
        return True
    c = 0 if clip[0] else (1 if clip[1] else (2 if clip[2] else 3))
    k = fp[F_CROSSTALK_K]
    t2, s2 = fp[F_DARK_SIDE_T2], fp[F_SIGMA_V] * fp[F_SIGMA_V]
    va, vb, vo = u[(c + 3) % 4], u[(c + 1) % 4], u[(c + 2) % 4]
    d = va - vb
    if not d * d <= t2 * (2.0 * s2) or _lit(vo, t2, s2):
        return True
    e = (max(va, 0.0) + max(vb, 0.0)) * (1.0 / k)
    light = fp[F_CORNER_LIGHT4_V + c] * (1.0 + fp[F_FAR_TOLERANCE])
    return not (fp[F_U_SAT_V] + e) <= light + math.sqrt(t2 * (s2 * (2.0 / (k * k))))


@kernel
def fit_checks(u, x, y, sigma_deg, censored, leak_v, clip, n_clip, u_read, fp, ip, src):
    """Return the flag of the first of checks 1-6 the decoded spot (x, y) mm fails, else 0.

    Check 4 (the fitted intensity against the one ``U_max`` implies) is INTENSITY_MISMATCH,
    every other OUT_OF_FINE_FOV. ``u``: the signals decoded (paper rows compensated),
    ``leak_v`` the crosstalk a compensation removed, ``censored`` decoded by the censored
    fit, ``clip`` / ``n_clip`` the clipped channels, ``u_read`` the signals as read (check 6).
    """
    half = fp[F_FINE_HALF_MM]
    if not (abs(x) <= half and abs(y) <= half):                         # check 1
        return OUT_OF_FINE_FOV
    m = unit_model(x, y, fp)
    sig = fp[F_SIGMA_V]
    i_ref = fp[F_I_REF_V]
    if censored:
        # Intensity from U_max and the clip-and-crosstalk chain in the model; the dark side
        # is judged with the predicted leak removed (a leak must not pass for light).
        inten = i_ref
        pred, leak_v = _chain(m, inten, fp[F_U_SAT_V], fp[F_CROSSTALK_K])
        u_side = (u[0] - leak_v[0], u[1] - leak_v[1], u[2] - leak_v[2], u[3] - leak_v[3])
    else:
        inten = dot4(m, u) / dot4(m, m)       # > 0: the spot is on the detector
        pred = (inten * m[0], inten * m[1], inten * m[2], inten * m[3])
        u_side = u
    t2, s2, c = fp[F_DARK_SIDE_T2], sig * sig, fp[F_LEAK_UNCERTAINTY]
    ix, jx = (0, 3) if x >= 0.0 else (1, 2)
    iy, jy = (2, 3) if y >= 0.0 else (0, 1)
    if not (_side_ok(m, u_side, leak_v, ix, jx, t2, s2, c)                 # check 2
            and _side_ok(m, u_side, leak_v, iy, jy, t2, s2, c)):
        return OUT_OF_FINE_FOV
    r = (u[0] - pred[0], u[1] - pred[1], u[2] - pred[2], u[3] - pred[3])
    tol = fp[F_MODEL_TOL] * inten
    if not dot4(r, r) <= fp[F_MAX_CHI2] * (sig * sig + tol * tol):         # check 3
        return OUT_OF_FINE_FOV
    if math.isfinite(i_ref) and i_ref > 0.0 and not (                       # check 4
            abs(inten / i_ref - 1.0) <= fp[F_INTENSITY_TOL]):
        return INTENSITY_MISMATCH
    if not sigma_deg <= fp[F_MAX_SIGMA_DEG]:                                # check 5
        return OUT_OF_FINE_FOV
    mode = ip[I_CHECK6]
    if n_clip == 0 or mode == CHECK6_OFF:
        return 0
    if mode == CHECK6_REJECT:
        return OUT_OF_FINE_FOV
    if (_beyond_excluded(u_read, clip, x, y, 0, fp, src)                    # check 6
            and _beyond_excluded(u_read, clip, x, y, 1, fp, src)
            and _corner_excluded(u_read, clip, n_clip, fp)):
        return 0
    return OUT_OF_FINE_FOV


@entry
def checks_batch(u, spot, sigma_deg, censored, leak_v, clip, u_read, fp, ip, src):
    """:func:`fit_checks` of N rows (arrays (N, 4), (N, 2), (N,), (N,) bool, (N, 4) ...)."""
    n = u.shape[0]
    ok = np.empty(n, np.bool_)
    for i in range(n):
        ci = (clip[i, 0], clip[i, 1], clip[i, 2], clip[i, 3])
        n_clip = int(ci[0]) + int(ci[1]) + int(ci[2]) + int(ci[3])
        ok[i] = fit_checks(row4(u, i), spot[i, 0], spot[i, 1], sigma_deg[i], censored[i],
                           row4(leak_v, i), ci, n_clip, row4(u_read, i), fp, ip, src) == 0
    return ok
