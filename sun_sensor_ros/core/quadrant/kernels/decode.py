# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The quadrant decoder for one sample, and the batch entry point that loops over rows.

The steps are those of :mod:`sun_sensor_ros.core.quadrant.decode`. A row's result depends
on that row and the packed configuration only (IEEE arithmetic, no state), so a sample
decodes to the same bits alone and in any batch.
"""

import math

import numpy as np

from sun_sensor_ros.core.kernels.frontend import input_ok, light4
from sun_sensor_ros.core.kernels.regression import angles_to_vector, regression_decode
from sun_sensor_ros.core.quadrant.kernels.checks import fit_checks
from sun_sensor_ros.core.quadrant.kernels.jit import entry, kernel
from sun_sensor_ros.core.quadrant.kernels.layout import (BAD_INPUT, F_CROSSTALK_K, F_DARK4_V,
                                                         F_GAIN4, F_HEIGHT_MM, F_HIGH_LIMIT_V,
                                                         F_I_REF_V, F_LIT_FRACTION, F_MAP4,
                                                         F_MAX_SIGMA_DEG, F_NEG_LIMIT_V,
                                                         F_OFFSET_X_MM, F_OFFSET_Y_MM,
                                                         F_PLAIN_U_SAT_V, F_POLARITY4, F_POLY_X4,
                                                         F_POLY_Y4, F_REGRESSION, F_SAT_LEVEL_V,
                                                         F_SIGMA_V, F_START_HALF_MM,
                                                         F_SUN_PRESENCE_V, F_U_MAX_V, F_U_SAT_V,
                                                         I_GAP_ITERATIONS, I_ITER_CENSORED,
                                                         I_ITER_PLAIN, I_MAX_CLIPPED, I_METHOD,
                                                         I_MIN_LIT, I_NOT_CALIBRATED,
                                                         I_POINT_CENSORED, I_POINT_PLAIN,
                                                         I_SATURATION, INVALID_BITS,
                                                         METHOD_FORWARD, METHOD_POLYNOMIAL_GAPS,
                                                         METHOD_REGRESSION, NO_SUN, NOT_CALIBRATED,
                                                         OUT_OF_FINE_FOV, SAT_CENSORED, SAT_PAPER,
                                                         SATURATED_COMPENSATED,
                                                         SATURATED_UNCORRECTABLE, TOO_FEW_LIT)
from sun_sensor_ros.core.quadrant.kernels.model import fit, unit_model
from sun_sensor_ros.core.quadrant.kernels.poly import (odd_poly_slope, polynomial_spot,
                                                       ratio_sigma, ratios, row4, sum4)
from sun_sensor_ros.core.quadrant.kernels.saturation import clipped, paper_compensation

_RAD_TO_DEG = 180.0 / math.pi


@kernel
def angle_sigma(x, y, cxx, cxy, cyy, fp):
    """1-sigma angle error (deg) of the sun vector for a spot (x, y) mm and its covariance.

    With ``v = (-p_x, -p_y, h)`` (p relative to the pinhole) and ``s = v / |v|``: the
    variance ``(C_xx + C_yy - s_xy^T C s_xy) / |v|^2``.
    """
    h = fp[F_HEIGHT_MM]
    px = x - fp[F_OFFSET_X_MM]
    py = y - fp[F_OFFSET_Y_MM]
    n2 = px * px + py * py + h * h
    sx, sy = -px / math.sqrt(n2), -py / math.sqrt(n2)
    var = (cxx + cyy - (sx * sx * cxx + 2.0 * sx * sy * cxy + sy * sy * cyy)) / n2
    return _RAD_TO_DEG * math.sqrt(max(var, 0.0))


@kernel
def _gain_corrected(u, fp):
    """Signals divided by the channel gains."""
    return (u[0] / fp[F_GAIN4], u[1] / fp[F_GAIN4 + 1], u[2] / fp[F_GAIN4 + 2],
            u[3] / fp[F_GAIN4 + 3])


@kernel
def _gap_spot_sigma(s, x, y, fp, ip):
    """1-sigma angle (deg) of the gap-corrected spot (x, y) of signals ``s`` for channel noise.

    The spot is the gap iteration's fixed point, ``x = P(x_c(s, x))``: the corrected ratio
    moves with the spot it is computed at, so the plain ratio's noise times the slope of P
    misses the feedback (it over-stated the error by about 1.15x). The derivative of the
    spot with respect to each channel's reading is taken as it is computed (a forward
    difference of one part in 10^6 of the sum), and its covariance propagated.
    """
    h = 1e-6 * sum4(s)
    cxx = 0.0
    cxy = 0.0
    cyy = 0.0
    for k in range(4):
        step = h / fp[F_GAIN4 + k]          # a reading's step h, in gain-corrected signal
        sp = (s[0] + (step if k == 0 else 0.0), s[1] + (step if k == 1 else 0.0),
              s[2] + (step if k == 2 else 0.0), s[3] + (step if k == 3 else 0.0))
        xp, yp = polynomial_spot(sp, fp, F_POLY_X4, F_POLY_Y4, 4, True, ip[I_GAP_ITERATIONS],
                                 fp)
        dx = (xp - x) / h
        dy = (yp - y) / h
        cxx += dx * dx
        cxy += dx * dy
        cyy += dy * dy
    var = fp[F_SIGMA_V] * fp[F_SIGMA_V]
    return angle_sigma(x, y, cxx * var, cxy * var, cyy * var, fp)


@kernel
def _poly_decode(u, fp, ip):
    """Polynomial decode (eq. 1-14): (x mm, y mm, sigma deg) from the ratio noise."""
    s = _gain_corrected(u, fp)
    gaps = ip[I_METHOD] == METHOD_POLYNOMIAL_GAPS
    x, y = polynomial_spot(s, fp, F_POLY_X4, F_POLY_Y4, 4, gaps, ip[I_GAP_ITERATIONS], fp)
    if gaps:
        return x, y, _gap_spot_sigma(s, x, y, fp, ip)
    x0, y0 = ratios(s)
    rx, ry = ratio_sigma(x0, y0, sum4(s), fp[F_SIGMA_V])
    sx = odd_poly_slope(x0, fp, F_POLY_X4, 4) * rx
    sy = odd_poly_slope(y0, fp, F_POLY_Y4, 4) * ry
    return x, y, angle_sigma(x, y, sx * sx, 0.0, sy * sy, fp)


@kernel
def _clamp(v, half):
    """``v`` clamped to [-half, half]; NaN gives 0."""
    if v != v:
        return 0.0
    return min(max(v, -half), half)


@kernel
def _forward_decode(u, fixed, n_iter, n_point, u_sat, fp, src):
    """Forward fit (x mm, y mm, sigma deg), started from the plain-ratio polynomial.

    The start is clamped inside the fine region, where all four model derivatives exist;
    its intensity comes from the unsaturated point model there (a start a few per cent off
    would make the clipped model wrongly predict clipping near U_sat), or from U_max when
    ``fixed``.
    """
    half = fp[F_START_HALF_MM]
    px, py = polynomial_spot(_gain_corrected(u, fp), fp, F_POLY_X4, F_POLY_Y4, 4, False, 0,
                             fp)
    x0, y0 = _clamp(px, half), _clamp(py, half)
    if fixed:
        i0 = fp[F_I_REF_V]
    else:
        total = sum4(unit_model(x0, y0, fp))
        i0 = sum4(u) / total if total > 0.0 else 1.0
    x, y, _, cov, _ = fit(u, x0, y0, i0, fixed, n_iter, n_point, u_sat, fp, src)
    var = fp[F_SIGMA_V] * fp[F_SIGMA_V]
    return x, y, angle_sigma(x, y, cov[0] * var, cov[1] * var, cov[3] * var, fp)


@kernel
def _regression_row(u, flags, lit, code, n_clip, fp, ip):
    """Finish :func:`decode_row` for the regression decoder.

    A geometry-free model cannot compensate a clipped channel (SATURATED_UNCORRECTABLE);
    a ratio beyond the calibrated range or a noise sigma above ``max_sigma_deg`` is
    OUT_OF_FINE_FOV (the calibrated residual is in ``sigma_deg``, not in the check).
    """
    nan3 = (math.nan, math.nan, math.nan)
    if n_clip > 0:
        flags = (flags & ~SATURATED_COMPENSATED) | SATURATED_UNCORRECTABLE
        return nan3, flags, math.nan, lit, code, math.nan, math.nan
    ax, ay, sigma, noise, ok = regression_decode(_gain_corrected(u, fp), fp, F_REGRESSION,
                                                 fp[F_SIGMA_V])
    if ip[I_NOT_CALIBRATED]:
        flags |= NOT_CALIBRATED
    if not (ok and noise <= fp[F_MAX_SIGMA_DEG]):
        flags |= OUT_OF_FINE_FOV
    if flags & INVALID_BITS:
        return nan3, flags, math.nan, lit, code, math.nan, math.nan
    return angles_to_vector(ax, ay), flags, sigma, lit, code, math.nan, math.nan


@kernel
def decode_row(raw, fp, ip, src):
    """Decode one raw row (4-tuple, V as read).

    Returns (vector (3), flags, sigma_deg, lit count, saturated code, spot x mm, spot y mm);
    NaN where not valid / not decoded.
    """
    u = light4(raw, fp, F_MAP4, F_DARK4_V, F_POLARITY4)
    flags = 0
    bad = not input_ok(raw, u, fp[F_NEG_LIMIT_V], fp[F_HIGH_LIMIT_V])
    if bad:
        flags |= BAD_INPUT
        u = (0.0, 0.0, 0.0, 0.0)
    total = sum4(u)
    if not bad and total < fp[F_SUN_PRESENCE_V]:
        flags |= NO_SUN
    thr = max(fp[F_LIT_FRACTION] * total, 0.0)
    lit = int(u[0] > thr) + int(u[1] > thr) + int(u[2] > thr) + int(u[3] > thr)
    if lit < ip[I_MIN_LIT]:
        flags |= TOO_FEW_LIT
    clip, n_clip, code = clipped(u, fp[F_SAT_LEVEL_V])
    if n_clip > ip[I_MAX_CLIPPED]:
        flags |= SATURATED_UNCORRECTABLE
    elif n_clip > 0:
        flags |= SATURATED_COMPENSATED
    nan3 = (math.nan, math.nan, math.nan)
    if flags & INVALID_BITS:
        return nan3, flags, math.nan, lit, code, math.nan, math.nan
    if ip[I_METHOD] == METHOD_REGRESSION:
        return _regression_row(u, flags, lit, code, n_clip, fp, ip)
    u_read = u
    leak = (0.0, 0.0, 0.0, 0.0)
    sat = ip[I_SATURATION]
    if sat == SAT_PAPER and n_clip > 0:
        comp = paper_compensation(u, code, fp[F_CROSSTALK_K], fp[F_U_MAX_V])
        # the crosstalk taken out of the neighbours, for the dark-side check
        leak = (max(u[0] - comp[0], 0.0), max(u[1] - comp[1], 0.0),
                max(u[2] - comp[2], 0.0), max(u[3] - comp[3], 0.0))
        u = comp
    censored = sat == SAT_CENSORED and n_clip > 0
    if censored or ip[I_METHOD] == METHOD_FORWARD:
        # (one call site: the fit is the bulk of the compiled code)
        if censored:
            n_iter, n_point, u_sat = ip[I_ITER_CENSORED], ip[I_POINT_CENSORED], fp[F_U_SAT_V]
        else:
            n_iter, n_point, u_sat = ip[I_ITER_PLAIN], ip[I_POINT_PLAIN], fp[F_PLAIN_U_SAT_V]
        x, y, sigma = _forward_decode(u, censored, n_iter, n_point, u_sat, fp, src)
    else:
        x, y, sigma = _poly_decode(u, fp, ip)
        if ip[I_NOT_CALIBRATED]:
            flags |= NOT_CALIBRATED
    # OUT_OF_FINE_FOV, or INTENSITY_MISMATCH when only the light is implausible.
    flags |= fit_checks(u, x, y, sigma, censored, leak, clip, n_clip, u_read, fp, ip, src)
    if flags & INVALID_BITS:
        return nan3, flags, math.nan, lit, code, x, y
    h = fp[F_HEIGHT_MM]
    px = x - fp[F_OFFSET_X_MM]
    py = y - fp[F_OFFSET_Y_MM]
    inv = 1.0 / math.sqrt(px * px + py * py + h * h)
    return (-px * inv, -py * inv, h * inv), flags, sigma, lit, code, x, y


@entry
def decode_batch(raw, fp, ip, src):
    """Decode raw rows (N, 4) V.

    Returns vectors (N, 3), flags (N,) uint32, sigma_deg (N,) and the extras in the order
    of ``decode.EXTRAS``: lit_quadrants, saturated_channel (N,) int64, spot_x_mm, spot_y_mm.
    """
    n = raw.shape[0]
    vec = np.empty((n, 3))
    flags = np.empty(n, np.uint32)
    sigma = np.empty(n)
    lit = np.empty(n, np.int64)
    code = np.empty(n, np.int64)
    sx = np.empty(n)
    sy = np.empty(n)
    for i in range(n):
        v, f, sigma[i], lit[i], code[i], sx[i], sy[i] = decode_row(row4(raw, i), fp, ip, src)
        vec[i, 0], vec[i, 1], vec[i, 2] = v
        flags[i] = f
    return vec, flags, sigma, lit, code, sx, sy
