# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The regression (geometry-free) decoder per sample (:mod:`sun_sensor_ros.core.regression`).

A kind appends the regression block (offsets ``R_*`` below, :data:`N_R` values, packed by
:func:`sun_sensor_ros.core.regression.pack.pack_regression`) to its float parameters ``fp``
and passes the block's start ``base``. Signals are 4-tuples of light, dark-subtracted and
gain-corrected. Every sum runs in a fixed order, so a row decodes to the same bits alone
and in any batch.
"""

import math

from sun_sensor_ros.core.jit import kernel

# ---- offsets inside the block -------------------------------------------------------------
R_FORM = 0                # 0: odd polynomial per axis plus constant, 1: 2-D polynomial
R_DEGREE_X = 1
R_DEGREE_Y = 2
R_PATTERN_X4 = 3          # channel weights of the x ratio
R_PATTERN_Y4 = 7
R_CENTER2 = 11            # ratio normalisation t = (r - center) / scale
R_SCALE2 = 13
R_LIMIT = 15              # |t| above this: outside the calibrated range
R_RESIDUAL2 = 17          # cross-validated RMS residual per axis (deg)
R_COEF_X = 19
N_COEF = 36               # coefficient slots per axis (2-D polynomial of degree 7)
R_COEF_Y = R_COEF_X + N_COEF
N_R = R_COEF_Y + N_COEF
FORM_ODD = 0
FORM_POLY2D = 1

_RAD_TO_DEG = 180.0 / math.pi


@kernel
def weighted_ratio(s, fp, i_pat):
    """Return ``(w . s) / sum(s)`` and ``sum(s)`` for the weights ``fp[i_pat:i_pat + 4]``."""
    total = ((s[0] + s[1]) + s[2]) + s[3]
    num = ((fp[i_pat] * s[0] + fp[i_pat + 1] * s[1]) + fp[i_pat + 2] * s[2]) \
        + fp[i_pat + 3] * s[3]
    return num / total, total


@kernel
def odd_value(t, fp, i0, degree):
    """Return ``c0 + sum_k p_k t^(2k-1)`` and its slope; coefficients ``[c0, p1, p3, ...]``."""
    n = (degree + 1) // 2
    t2 = t * t
    acc = 0.0
    slope = 0.0
    for k in range(n - 1, -1, -1):
        acc = acc * t2 + fp[i0 + 1 + k]
        slope = slope * t2 + fp[i0 + 1 + k] * (2 * k + 1)
    return fp[i0] + acc * t, slope


@kernel
def poly2d_value(tx, ty, fp, i0, degree):
    """Return the 2-D polynomial and its two partial derivatives at ``(tx, ty)``.

    Coefficients of ``tx^i ty^j`` by total degree ``d``, then ``i`` falling (the order of
    :func:`sun_sensor_ros.core.regression.params.poly2d_exponents`).
    """
    value = 0.0
    dx = 0.0
    dy = 0.0
    k = 0
    for d in range(degree + 1):
        for j in range(d + 1):
            i = d - j
            c = fp[i0 + k]
            value += c * tx ** i * ty ** j
            if i > 0:
                dx += c * i * tx ** (i - 1) * ty ** j
            if j > 0:
                dy += c * j * tx ** i * ty ** (j - 1)
            k += 1
    return value, dx, dy


@kernel
def _axis(tx, ty, fp, base, i_coef, i_degree, own_x):
    """Angle (deg) of one axis and its slopes w.r.t. (tx, ty)."""
    degree = int(fp[base + i_degree])
    if int(fp[base + R_FORM]) == FORM_ODD:
        if own_x:
            v, s = odd_value(tx, fp, base + i_coef, degree)
            return v, s, 0.0
        v, s = odd_value(ty, fp, base + i_coef, degree)
        return v, 0.0, s
    return poly2d_value(tx, ty, fp, base + i_coef, degree)


@kernel
def _variance(g, total, rx, ry, wx, wy, fp, base, sigma_v):
    """First-order variance of an angle with slopes ``g`` (d/dt_x, d/dt_y) for channel noise.

    ``d r / d s_k = (w_k - r) / sum(s)``, so ``dA / ds_k`` sums both ratios' terms.
    """
    kx = g[0] / (fp[base + R_SCALE2] * total)
    ky = g[1] / (fp[base + R_SCALE2 + 1] * total)
    acc = 0.0
    for k in range(4):
        d = kx * (fp[base + wx + k] - rx) + ky * (fp[base + wy + k] - ry)
        acc += d * d
    return acc * sigma_v * sigma_v


@kernel
def regression_decode(s, fp, base, sigma_v):
    """Decode one row of light signals ``s`` (4-tuple) with the block at ``base``.

    Returns (x angle deg, y angle deg, 1-sigma deg, noise 1-sigma deg, in range): the
    projection angles ``atan(v_x / v_z)``, ``atan(v_y / v_z)`` of the sun vector; the
    1-sigma combines the propagated channel noise ``sigma_v`` (the noise 1-sigma) with the
    calibrated residual (conservative: that residual holds the calibration set's noise);
    ``in range`` is False where a normalised ratio lies beyond the calibrated range
    (extrapolation).
    """
    rx, total = weighted_ratio(s, fp, base + R_PATTERN_X4)
    ry, _ = weighted_ratio(s, fp, base + R_PATTERN_Y4)
    tx = (rx - fp[base + R_CENTER2]) / fp[base + R_SCALE2]
    ty = (ry - fp[base + R_CENTER2 + 1]) / fp[base + R_SCALE2 + 1]
    ax, gxx, gxy = _axis(tx, ty, fp, base, R_COEF_X, R_DEGREE_X, True)
    ay, gyx, gyy = _axis(tx, ty, fp, base, R_COEF_Y, R_DEGREE_Y, False)
    var = _variance((gxx, gxy), total, rx, ry, R_PATTERN_X4, R_PATTERN_Y4, fp, base,
                    sigma_v) \
        + _variance((gyx, gyy), total, rx, ry, R_PATTERN_X4, R_PATTERN_Y4, fp, base,
                    sigma_v)
    res_x = fp[base + R_RESIDUAL2]
    res_y = fp[base + R_RESIDUAL2 + 1]
    sigma = math.sqrt(var + (res_x * res_x + res_y * res_y))
    # every ratio is checked, the one no polynomial uses too (odd form, degree 0: a
    # single-axis sweep): beyond its calibrated spread the sun left the swept line, and
    # decoding that axis as its constant would be an unflagged error
    limit = fp[base + R_LIMIT]
    ok = math.isfinite(ax) and math.isfinite(ay) and abs(tx) <= limit and abs(ty) <= limit
    return ax, ay, sigma, math.sqrt(var), ok


@kernel
def angles_to_vector(ax_deg, ay_deg):
    """Return the unit sun vector (3-tuple) of the projection angles (deg)."""
    tx = math.tan(ax_deg / _RAD_TO_DEG)
    ty = math.tan(ay_deg / _RAD_TO_DEG)
    inv = 1.0 / math.sqrt((tx * tx + ty * ty) + 1.0)
    return tx * inv, ty * inv, inv
