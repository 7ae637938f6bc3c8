# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Measurement updates of the tracker's error state, per sample (compiled kernels).

The error state ``d`` (5,) is the tangent error of the sun direction (2, rad) and of the
rate-like vector (3: the gyro bias, or the sun direction's rate without a gyro); ``P``
(5, 5) its covariance. A measurement is the pair of per-axis angles ``z`` (rad) whose
Jacobian ``H = [Ht, 0]`` touches the direction only (``Ht`` 2 x 2, from
:func:`~sun_sensor_ros.core.tracking.sphere.angles_jacobian`). Three kinds of update:

* :func:`gaussian_update`: ``z`` with a Gaussian error of covariance ``R`` (2 x 2): the
  Kalman update (the quadrant's and the PSD's samples).
* :func:`interval_update`: per axis, ``z`` is a quantisation cell ``[z - w, z + w]`` seen
  through a Gaussian edge noise (the array's 1-bit interval intersection). The likelihood
  ``P(a < y + e < b)`` of a Gaussian prediction ``y`` is exact in closed form: the
  posterior's mean and variance of the truncated predicted angle are moment-matched and
  carried to the whole state by the linear regression of the state on that angle. A cell
  repeated unchanged says almost nothing new; it is applied again only when the
  prediction has drifted towards its edges (less than :data:`REPEAT_MASS` of the
  predicted mass inside), which keeps a sun that does not move from shrinking the
  covariance below the cell (one sample's quantisation error does not average out).
* :func:`tracked_update`: a sample decoded against the prediction (flag TRACKED) arrives
  as a posterior ``(z, C)`` of its own likelihood and the prior ``N(zp, k^2 S0)`` the
  tracker handed to the kind (``S0 = Ht Ptt Ht^T``). Only its own information
  ``J = C^-1 - (k^2 S0)^-1`` enters, so the prior is not counted twice:
  ``d = P H^T (I + J S0)^-1 C^-1 (z - zp)``, ``P -= P H^T (I + J S0)^-1 J H P``.

Each returns the normalised innovation squared (NIS, 2 dof) of the test against the
prediction; the caller applies the gate before keeping the update.
"""

import math

from sun_sensor_ros.core.jit import kernel

__all__ = ['REPEAT_MASS', 'gaussian_update', 'interval_update', 'tracked_update']

#: An unchanged quantisation cell is applied again when less than this fraction of the
#: predicted angle lies inside it.
REPEAT_MASS = 0.9
_SQRT1_2 = math.sqrt(0.5)
_INV_SQRT_2PI = 1.0 / math.sqrt(2.0 * math.pi)


@kernel
def _pdf(x):
    return _INV_SQRT_2PI * math.exp(-0.5 * x * x)


@kernel
def _mass(al, be):
    """Return ``Phi(be) - Phi(al)`` accurately in both tails (``al <= be``)."""
    if al > 0.0:
        return 0.5 * (math.erfc(al * _SQRT1_2) - math.erfc(be * _SQRT1_2))
    if be < 0.0:
        return 0.5 * (math.erfc(-be * _SQRT1_2) - math.erfc(-al * _SQRT1_2))
    return 1.0 - 0.5 * (math.erfc(-al * _SQRT1_2) + math.erfc(be * _SQRT1_2))


@kernel
def truncated(mu, var, a, b):
    """Return (mean, variance, mass) of ``N(mu, var)`` restricted to ``[a, b]``."""
    sd = math.sqrt(var)
    al = (a - mu) / sd
    be = (b - mu) / sd
    z = _mass(al, be)
    if not z > 1e-300:
        return mu, var, 0.0
    pa, pb = _pdf(al), _pdf(be)
    r = (pa - pb) / z
    # al * pa with al = -inf is 0 (an open side): guard the products
    ta = al * pa if pa > 0.0 else 0.0
    tb = be * pb if pb > 0.0 else 0.0
    v = var * (1.0 + (ta - tb) / z - r * r)
    return mu + sd * r, max(v, 0.0), z


@kernel
def _ph(P, ht, k, out):
    """``out`` (5,) = P H_k^T for measurement row ``k`` (``ht`` = (h11, h12, h21, h22))."""
    h1, h2 = (ht[0], ht[1]) if k == 0 else (ht[2], ht[3])
    for i in range(5):
        out[i] = P[i, 0] * h1 + P[i, 1] * h2


@kernel
def _sym_update(P, a, b, m11, m12, m22):
    """``P -= [a b] M [a b]^T`` for columns ``a``, ``b`` (5,) and symmetric ``M``."""
    for i in range(5):
        ui = a[i] * m11 + b[i] * m12
        vi = a[i] * m12 + b[i] * m22
        for j in range(5):
            P[i, j] -= ui * a[j] + vi * b[j]
    for i in range(5):
        for j in range(i + 1, 5):
            m = 0.5 * (P[i, j] + P[j, i])
            P[i, j] = m
            P[j, i] = m


@kernel
def _inv2(a11, a12, a21, a22):
    det = a11 * a22 - a12 * a21
    d = 1.0 / det
    return a22 * d, -a12 * d, -a21 * d, a11 * d


@kernel
def gaussian_update(P, d, ht, nu1, nu2, r11, r12, r22, ca, cb):
    """Kalman update with innovation ``nu`` (2) and covariance ``R``; add the step to ``d``.

    ``ca``, ``cb`` (5,) are scratch. Returns the NIS.
    """
    _ph(P, ht, 0, ca)
    _ph(P, ht, 1, cb)
    s11 = ht[0] * ca[0] + ht[1] * ca[1] + r11
    s12 = ht[0] * cb[0] + ht[1] * cb[1] + r12
    s22 = ht[2] * cb[0] + ht[3] * cb[1] + r22
    i11, i12, _, i22 = _inv2(s11, s12, s12, s22)
    nis = nu1 * (i11 * nu1 + i12 * nu2) + nu2 * (i12 * nu1 + i22 * nu2)
    w1 = i11 * nu1 + i12 * nu2
    w2 = i12 * nu1 + i22 * nu2
    for i in range(5):
        d[i] += ca[i] * w1 + cb[i] * w2
    _sym_update(P, ca, cb, i11, i12, i22)
    return nis


@kernel
def interval_nis(P, ht, k, z, half, r, shift):
    """NIS of axis ``k``: the predicted angle's distance outside its cell, squared, / S."""
    h1, h2 = (ht[0], ht[1]) if k == 0 else (ht[2], ht[3])
    s = (h1 * (P[0, 0] * h1 + P[0, 1] * h2) + h2 * (P[1, 0] * h1 + P[1, 1] * h2)) + r
    dist = max(z - half - shift, shift - z - half, 0.0)
    return dist * dist / s


@kernel
def interval_update(P, d, ht, k, z, half, r, shift, repeat, ca):
    """Update axis ``k`` with the cell ``[z - half, z + half]`` and edge variance ``r``.

    ``shift`` is the predicted angle of this axis (after any earlier update of this
    sample); ``repeat`` says the cell is the one of the previous sample, which is then
    skipped while :data:`REPEAT_MASS` of the prediction lies inside. Adds the step to
    ``d``; returns the predicted mass inside the cell (0: none).
    """
    _ph(P, ht, k, ca)
    h1, h2 = (ht[0], ht[1]) if k == 0 else (ht[2], ht[3])
    s = (h1 * ca[0] + h2 * ca[1]) + r
    mean, var, mass = truncated(shift, s, z - half, z + half)
    if mass == 0.0 or (repeat and mass >= REPEAT_MASS):
        return mass
    step = (mean - shift) / s
    for i in range(5):
        d[i] += ca[i] * step
    shrink = (s - var) / (s * s)
    for i in range(5):
        for j in range(5):
            P[i, j] -= shrink * ca[i] * ca[j]
    return mass


@kernel
def tracked_update(P, d, ht, nu1, nu2, c11, c12, c22, inflation2, ca, cb):
    """Update with a TRACKED sample's posterior ``(z, C)``, its prior removed (docstring).

    ``nu = z - zp``; ``inflation2`` is ``k^2`` of the prior the kind was given. Adds the
    step to ``d``; returns the NIS of ``nu`` against ``S0 + C``.
    """
    _ph(P, ht, 0, ca)
    _ph(P, ht, 1, cb)
    s11 = ht[0] * ca[0] + ht[1] * ca[1]
    s12 = ht[0] * cb[0] + ht[1] * cb[1]
    s22 = ht[2] * cb[0] + ht[3] * cb[1]
    ci11, ci12, _, ci22 = _inv2(c11, c12, c12, c22)
    pi11, pi12, _, pi22 = _inv2(inflation2 * s11, inflation2 * s12, inflation2 * s12,
                                inflation2 * s22)
    j11, j12, j22 = ci11 - pi11, ci12 - pi12, ci22 - pi22
    # J is positive semi-definite in exact arithmetic (the prior only adds information):
    # clamp its eigenvalues at zero against rounding
    tr = 0.5 * (j11 + j22)
    dif = math.sqrt(0.25 * (j11 - j22) * (j11 - j22) + j12 * j12)
    l1, l2 = tr + dif, tr - dif
    if l2 < 0.0:
        l1 = max(l1, 0.0)
        # unit eigenvector of l1, from the better conditioned of its two forms
        ux, uy = (l1 - j22, j12) if j11 >= j22 else (j12, l1 - j11)
        n = math.sqrt(ux * ux + uy * uy)
        if n > 0.0:
            j11, j12, j22 = l1 * ux * ux / (n * n), l1 * ux * uy / (n * n), \
                l1 * uy * uy / (n * n)
        else:
            j11 = j12 = j22 = 0.0
    # A = (I + J S0)^-1
    a11, a12, a21, a22 = _inv2(1.0 + j11 * s11 + j12 * s12, j11 * s12 + j12 * s22,
                               j12 * s11 + j22 * s12, 1.0 + j12 * s12 + j22 * s22)
    w1 = ci11 * nu1 + ci12 * nu2
    w2 = ci12 * nu1 + ci22 * nu2
    g1 = a11 * w1 + a12 * w2
    g2 = a21 * w1 + a22 * w2
    for i in range(5):
        d[i] += ca[i] * g1 + cb[i] * g2
    # M = A J (symmetric in exact arithmetic)
    m11 = a11 * j11 + a12 * j12
    m12 = 0.5 * ((a11 * j12 + a12 * j22) + (a21 * j11 + a22 * j12))
    m22 = a21 * j12 + a22 * j22
    _sym_update(P, ca, cb, m11, m12, m22)
    t11, t12, _, t22 = _inv2(s11 + c11, s12 + c12, s12 + c12, s22 + c22)
    return nu1 * (t11 * nu1 + t12 * nu2) + nu2 * (t12 * nu1 + t22 * nu2)
