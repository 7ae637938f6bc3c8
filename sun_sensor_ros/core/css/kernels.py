# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The CSS decoder for one sample, and the batch entry point that loops over rows.

Per row (:mod:`sun_sensor_ros.core.css.decode` says why each step is there):

1. Front end per diode: ``u_k = polarity_k (raw[map_k] - dark_k) / (gain_k full_sun)``,
   the light as a fraction of the sun; the input checks of the four-channel kinds
   (non-finite, below the noise, above the ADC range: BAD_INPUT); a reading at the ADC
   code where light saturates is censored (left out of the fit).
2. With an Earth direction: the albedo pattern ``p_k = sum_m w_m max(n_k . d_m, 0)`` over
   the Earth disc's quadrature directions ``d_m`` (the albedo model of
   :mod:`sun_sensor_ros.core.albedo`), removed as ``A phase(s) p_k`` once a first fit
   gives the sun, ``phase = (1 - s . e) / 2``.
3. Weighted least squares of the cosine law ``y_k = n_k . v`` (``v`` the sun vector times
   its intensity) over an active set: first the diodes lit above the noise, then the
   diodes the fit lights (``n_k . v >= 0``: the least squares of ``max(n_k . v, 0)``; a
   diode at its terminator reads about zero and pins that component, so two lit faces of
   a cube still give a vector, and a dark diode lit by noise drops out). At most
   ``decoder.iterations`` steps, until the set repeats; a 3 x 3 solve by cofactors.
4. Near a terminator the cosine law's least squares has two answers (the sun 1 % past
   the +Z face reads about like the sun 1 % short of it): the diodes within 5 sigma of
   their terminator are tried in and out of the set, the fit of the lowest chi-square
   kept, and the others' spread weighted by their likelihood added to its covariance.
5. A dark diode bounds the sun one way only (``n_k . s <= 0``): a direction the lit
   diodes leave free must have dark diodes on both sides (the opposite faces of a cube
   do; the back of a pyramid does not), else TOO_FEW_LIT.
6. ``sigma_deg`` from the covariance of ``v`` carried onto the sphere; the chi-square of
   every uncensored diode against ``max(n_k . v, 0)`` against its quantile.

A row's result depends on that row, its Earth direction and ``fp`` only (IEEE arithmetic,
fixed iteration counts), so a sample decodes to the same bits alone and in any batch. The
parameter layout (``F_*``) is spelled here once; the decode module packs it.
"""

import math
import os

import numpy as np

from sun_sensor_ros.core.flags import Flag
from sun_sensor_ros.core.jit import entry_decorator, kernel, source_stamp

SOURCE_STAMP = source_stamp([os.path.abspath(__file__)])
entry = entry_decorator(SOURCE_STAMP, 'css')

# ---- the float parameters fp: a header, then blocks at the offsets it holds ---------------
F_N = 0                    # number of diodes N
F_M = 1                    # number of Earth-disc quadrature points M
F_FULL_SUN_V = 2
F_SIGMA_V = 3              # per-channel 1-sigma (raw unit), ADC rounding included
F_NEG_LIMIT_V = 4          # light below this (raw unit) is impossible: BAD_INPUT
F_HIGH_LIMIT_V = 5         # raw above this is outside the ADC range: BAD_INPUT
F_CLIP_HI_V = 6            # raw at or above: the ADC's top code
F_CLIP_LO_V = 7            # raw at or below: the ADC's bottom code
F_LIT_SIGMA = 8
F_SUN_PRESENCE = 9
F_ALBEDO = 10              # Earth albedo A (fraction of the sun)
F_MODEL_ERROR = 11         # albedo correction error, fraction of the correction
F_UNMODELLED = 12          # albedo 1-sigma without an Earth direction (fraction of the sun)
F_MAX_SIGMA_DEG = 13
F_ITERATIONS = 14
F_NOT_CALIBRATED = 15
F_OFF_CHI2 = 16            # N + 1 chi-square quantiles, by degrees of freedom 0 .. N
F_OFF_NORMALS = 17         # 3 N
F_OFF_MAP = 18             # N
F_OFF_DARK = 19            # N
F_OFF_POL = 20             # N
F_OFF_GAIN = 21            # N
F_OFF_QUAD = 22            # 3 M: offsets a, b (rad) and weight of each disc point
N_F_HEAD = 23

NO_SUN = int(Flag.NO_SUN)
TOO_FEW_LIT = int(Flag.TOO_FEW_LIT)
BAD_INPUT = int(Flag.BAD_INPUT)
OUTLIER_REJECTED = int(Flag.OUTLIER_REJECTED)
NOT_CALIBRATED = int(Flag.NOT_CALIBRATED)
SATURATED_COMPENSATED = int(Flag.SATURATED_COMPENSATED)
SATURATED_UNCORRECTABLE = int(Flag.SATURATED_UNCORRECTABLE)

_RAD_TO_DEG = 180.0 / math.pi
# Relative ridge of the solve (a rank-deficient first active set: the minimum-norm answer)
# and the tie of a diode at its terminator (n . v = 0 within rounding counts as lit).
_RIDGE = 1e-9
_TIE = 1e-9
# det(H) below this times (trace / 3)^3: the active diodes do not span 3-D.
_SINGULAR = 1e-9
# A diode within this many sigma of its terminator may be lit or not; at most this many
# of them (the nearest) are tried both ways.
_NEAR = 5.0
_MAX_NEAR = 4
# A lit normal is independent of the others beyond this (sine of the angle to their span);
# a dark diode holds a free direction when its normal has this component along it.
_INDEPENDENT = 0.05
_HOLDS = 0.1


@kernel
def inverse3(h00, h01, h02, h11, h12, h22):
    """Return the inverse of a symmetric 3 x 3 matrix as 6 entries, and its determinant."""
    c00 = h11 * h22 - h12 * h12
    c01 = h02 * h12 - h01 * h22
    c02 = h01 * h12 - h02 * h11
    c11 = h00 * h22 - h02 * h02
    c12 = h01 * h02 - h00 * h12
    c22 = h00 * h11 - h01 * h01
    det = (h00 * c00 + h01 * c01) + h02 * c02
    return (c00 / det, c01 / det, c02 / det, c11 / det, c12 / det, c22 / det), det


@kernel
def earth_pattern(e, fp, out):
    """Write ``p_k = sum_m w_m max(n_k . d_m, 0)`` (N,) of the Earth disc about ``e`` to out.

    ``e`` a unit 3-vector; the disc directions are built as
    :func:`sun_sensor_ros.core.source.source_directions` builds them (the same tangent
    basis, :func:`sun_sensor_ros.core.frames.tangent_basis`).
    """
    n, m = int(fp[F_N]), int(fp[F_M])
    o_n, o_q = int(fp[F_OFF_NORMALS]), int(fp[F_OFF_QUAD])
    rx, ry = (0.0, 1.0) if abs(e[1]) < 0.9 else (1.0, 0.0)
    # e1 = ref x e, e2 = e x e1
    ax, ay, az = ry * e[2], -rx * e[2], rx * e[1] - ry * e[0]
    inv = 1.0 / math.sqrt((ax * ax + ay * ay) + az * az)
    ax, ay, az = ax * inv, ay * inv, az * inv
    bx, by, bz = e[1] * az - e[2] * ay, e[2] * ax - e[0] * az, e[0] * ay - e[1] * ax
    for k in range(n):
        out[k] = 0.0
    for j in range(m):
        a, b, w = fp[o_q + 3 * j], fp[o_q + 3 * j + 1], fp[o_q + 3 * j + 2]
        ang = math.sqrt(a * a + b * b)
        ca, cb = (a / ang, b / ang) if ang > 0.0 else (0.0, 0.0)
        c, s = math.cos(ang), math.sin(ang)
        dx = c * e[0] + s * (ca * ax + cb * bx)
        dy = c * e[1] + s * (ca * ay + cb * by)
        dz = c * e[2] + s * (ca * az + cb * bz)
        for k in range(n):
            cosine = (fp[o_n + 3 * k] * dx + fp[o_n + 3 * k + 1] * dy) + fp[o_n + 3 * k + 2] * dz
            if cosine > 0.0:
                out[k] += w * cosine


@kernel
def _front_end(raw, fp, u, s0, censored):
    """Fill the light ``u`` (N,), its 1-sigma ``s0`` and the censored diodes; False: bad row."""
    o_map, o_dark = int(fp[F_OFF_MAP]), int(fp[F_OFF_DARK])
    o_pol, o_gain = int(fp[F_OFF_POL]), int(fp[F_OFF_GAIN])
    for k in range(int(fp[F_N])):
        r = raw[int(fp[o_map + k])]
        if not math.isfinite(r) or r > fp[F_HIGH_LIMIT_V]:
            return False
        pol = fp[o_pol + k]
        light = (r - fp[o_dark + k]) * pol
        if light < fp[F_NEG_LIMIT_V]:
            return False
        censored[k] = (r >= fp[F_CLIP_HI_V]) if pol > 0.0 else (r <= fp[F_CLIP_LO_V])
        scale = fp[o_gain + k] * fp[F_FULL_SUN_V]
        u[k] = light / scale
        s0[k] = fp[F_SIGMA_V] / scale
    return True


@kernel
def _dot_n(fp, k, vx, vy, vz):
    o = int(fp[F_OFF_NORMALS]) + 3 * k
    return (fp[o] * vx + fp[o + 1] * vy) + fp[o + 2] * vz


@kernel
def _solve(fp, y, var, member, ridge):
    """Weighted least squares of ``y_k = n_k . v`` over the member diodes.

    Returns (vx, vy, vz, the inverse normal matrix (6 entries), det, trace); with
    ``ridge`` > 0 the minimum-norm answer of a set that does not span 3-D.
    """
    o = int(fp[F_OFF_NORMALS])
    h00 = h01 = h02 = h11 = h12 = h22 = 0.0
    b0 = b1 = b2 = 0.0
    for k in range(int(fp[F_N])):
        if member[k]:
            w = 1.0 / var[k]
            nx, ny, nz = fp[o + 3 * k], fp[o + 3 * k + 1], fp[o + 3 * k + 2]
            h00 += w * nx * nx
            h01 += w * nx * ny
            h02 += w * nx * nz
            h11 += w * ny * ny
            h12 += w * ny * nz
            h22 += w * nz * nz
            b0 += w * nx * y[k]
            b1 += w * ny * y[k]
            b2 += w * nz * y[k]
    trace = (h00 + h11) + h22
    r = ridge * trace
    g, det = inverse3(h00 + r, h01, h02, h11 + r, h12, h22 + r)
    vx = (g[0] * b0 + g[1] * b1) + g[2] * b2
    vy = (g[1] * b0 + g[3] * b1) + g[4] * b2
    vz = (g[2] * b0 + g[4] * b1) + g[5] * b2
    return vx, vy, vz, g, det, trace


@kernel
def _cost(fp, y, var, censored, vx, vy, vz):
    """Return the chi-square of every uncensored diode against ``max(n_k . v, 0)``."""
    c = 0.0
    for k in range(int(fp[F_N])):
        if not censored[k]:
            c += (y[k] - max(_dot_n(fp, k, vx, vy, vz), 0.0)) ** 2 / var[k]
    return c


@kernel
def _spans(det, trace):
    return trace > 0.0 and det > _SINGULAR * (trace / 3.0) ** 3


@kernel
def _fit(u, s0, censored, pattern, use_earth, ex, ey, ez, fp, y, var, active):
    """Iterate albedo phase and active set (module docstring, step 3); return v."""
    n = int(fp[F_N])
    unmod2 = 0.0 if use_earth else fp[F_UNMODELLED] * fp[F_UNMODELLED]
    before = np.zeros(n, np.bool_)
    vx, vy, vz = 0.0, 0.0, 0.0
    have_v = False
    for it in range(int(fp[F_ITERATIONS])):
        vn = math.sqrt((vx * vx + vy * vy) + vz * vz)
        phase = 0.0
        if use_earth and have_v and vn > 0.0:
            phase = 0.5 * (1.0 - ((vx * ex + vy * ey) + vz * ez) / vn)
        count = 0
        for k in range(n):
            alb = fp[F_ALBEDO] * phase * pattern[k]
            y[k] = u[k] - alb
            var[k] = (s0[k] * s0[k] + unmod2) + (fp[F_MODEL_ERROR] * alb) ** 2
            # The first fit (and the first with the albedo removed) on the diodes lit above
            # the noise, then the cosine law's own active set: the diodes the fit lights.
            if have_v and not (use_earth and it == 1):
                on = _dot_n(fp, k, vx, vy, vz) >= -_TIE * vn
            else:
                on = y[k] > fp[F_LIT_SIGMA] * math.sqrt(var[k])
            active[k] = on and not censored[k]
            count += int(active[k])
        if count == 0:
            break
        vx, vy, vz, _, _, _ = _solve(fp, y, var, active, _RIDGE)
        same = have_v
        for k in range(n):
            same = same and active[k] == before[k]
            before[k] = active[k]
        have_v = True
        if same and not use_earth:
            break
    return vx, vy, vz


@kernel
def _branches(fp, y, var, censored, active, vx, vy, vz):
    """Choose among the active sets of the diodes at their terminators (step 4).

    A diode within :data:`_NEAR` sigma of its terminator reads about zero lit or not, and
    a diode lit above the noise that the fit darkens may be lit: each in or out of the set
    (the :data:`_MAX_NEAR` of them, those lit first, then the nearest) is a candidate fit.
    Returns the one of the lowest chi-square, its covariance (6 entries: the solve's, plus
    the spread of the candidates weighted by ``exp(-chi2 / 2)``), det and trace of its
    normal matrix, and its chi-square. ``active`` ends as the chosen set.
    """
    n = int(fp[F_N])
    near = np.empty(_MAX_NEAR, np.int64)
    score = np.empty(_MAX_NEAR)
    m = 0
    for k in range(n):
        if censored[k]:
            continue
        sd = math.sqrt(var[k])
        z = abs(_dot_n(fp, k, vx, vy, vz)) / sd
        if not active[k] and y[k] > fp[F_LIT_SIGMA] * sd:
            z = 0.0        # lit, but the fit darkens it: first to try the other way
        elif z >= _NEAR:
            continue
        if m < _MAX_NEAR:
            near[m], score[m] = k, z
            m += 1
            continue
        worst = 0
        for j in range(1, m):
            if score[j] > score[worst]:
                worst = j
        if z < score[worst]:
            near[worst], score[worst] = k, z
    member = active.copy()
    nc = 1 << m
    cand = np.empty((nc, 3))
    cost = np.full(nc, math.inf)
    best = -1
    bg = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    bdet, btrace = 0.0, 0.0
    for mask in range(nc):
        for j in range(m):
            member[near[j]] = (mask >> j) & 1 == 1
        cx, cy, cz, g, det, trace = _solve(fp, y, var, member, 0.0)
        if not _spans(det, trace):
            continue
        cand[mask, 0], cand[mask, 1], cand[mask, 2] = cx, cy, cz
        cost[mask] = _cost(fp, y, var, censored, cx, cy, cz)
        if best < 0 or cost[mask] < cost[best]:
            best, bg, bdet, btrace = mask, g, det, trace
    if best < 0:
        return vx, vy, vz, bg, 0.0, 0.0, math.inf
    for j in range(m):
        active[near[j]] = (best >> j) & 1 == 1
    bx, by, bz = cand[best, 0], cand[best, 1], cand[best, 2]
    total = 0.0
    c00 = c01 = c02 = c11 = c12 = c22 = 0.0
    for mask in range(nc):
        if mask == best or not math.isfinite(cost[mask]):
            continue
        p = math.exp(-0.5 * (cost[mask] - cost[best]))
        dx, dy, dz = cand[mask, 0] - bx, cand[mask, 1] - by, cand[mask, 2] - bz
        total += p
        c00 += p * dx * dx
        c01 += p * dx * dy
        c02 += p * dx * dz
        c11 += p * dy * dy
        c12 += p * dy * dz
        c22 += p * dz * dz
    f = 1.0 / (1.0 + total)      # the weights normalised with the chosen one's (1)
    g = (bg[0] + f * c00, bg[1] + f * c01, bg[2] + f * c02, bg[3] + f * c11,
         bg[4] + f * c12, bg[5] + f * c22)
    return bx, by, bz, g, bdet, btrace, cost[best]


@kernel
def _bounded(fp, y, var, active, censored):
    """Return True when the fit is pinned in every direction (module docstring, step 5).

    The surely lit diodes (:data:`_NEAR` sigma) fix the vector within their span; along
    what they leave free only the others hold it, and each holds one way only
    (``n_k . s <= 0``, active at its terminator or not): each free direction must have
    such diodes on both sides. (A dark diode lit by noise must not fix a direction.)
    """
    n = int(fp[F_N])
    o = int(fp[F_OFF_NORMALS])
    basis = np.zeros((3, 3))
    rank = 0
    for k in range(n):
        if not (active[k] and y[k] > _NEAR * math.sqrt(var[k])) or rank == 3:
            continue
        wx, wy, wz = fp[o + 3 * k], fp[o + 3 * k + 1], fp[o + 3 * k + 2]
        for j in range(rank):
            d = (wx * basis[j, 0] + wy * basis[j, 1]) + wz * basis[j, 2]
            wx, wy, wz = wx - d * basis[j, 0], wy - d * basis[j, 1], wz - d * basis[j, 2]
        length = math.sqrt((wx * wx + wy * wy) + wz * wz)
        if length > _INDEPENDENT:
            basis[rank, 0], basis[rank, 1], basis[rank, 2] = wx / length, wy / length, \
                wz / length
            rank += 1
    if rank == 3:
        return True
    if rank == 0:
        return False
    # An orthonormal basis (p, q) of the free directions (q only for rank 1).
    b0, b1, b2 = basis[0, 0], basis[0, 1], basis[0, 2]
    if rank == 2:
        px = b1 * basis[1, 2] - b2 * basis[1, 1]
        py = b2 * basis[1, 0] - b0 * basis[1, 2]
        pz = b0 * basis[1, 1] - b1 * basis[1, 0]
        qx = qy = qz = 0.0
    else:
        rx, ry, rz = (1.0, 0.0, 0.0) if abs(b0) < 0.9 else (0.0, 1.0, 0.0)
        px, py, pz = ry * b2 - rz * b1, rz * b0 - rx * b2, rx * b1 - ry * b0
        inv = 1.0 / math.sqrt((px * px + py * py) + pz * pz)
        px, py, pz = px * inv, py * inv, pz * inv
        qx, qy, qz = b1 * pz - b2 * py, b2 * px - b0 * pz, b0 * py - b1 * px
    angles = np.empty(n)
    m = 0
    plus = minus = False
    for k in range(n):
        if censored[k] or y[k] > _NEAR * math.sqrt(var[k]):
            continue
        a = (fp[o + 3 * k] * px + fp[o + 3 * k + 1] * py) + fp[o + 3 * k + 2] * pz
        if rank == 2:
            plus = plus or a > _HOLDS
            minus = minus or a < -_HOLDS
            continue
        c = (fp[o + 3 * k] * qx + fp[o + 3 * k + 1] * qy) + fp[o + 3 * k + 2] * qz
        if math.sqrt(a * a + c * c) > _HOLDS:
            angles[m] = math.atan2(c, a)
            m += 1
    if rank == 2:
        return plus and minus
    if m < 3:
        return False
    srt = np.sort(angles[:m])
    gap = srt[0] + 2.0 * math.pi - srt[m - 1]
    for j in range(1, m):
        gap = max(gap, srt[j] - srt[j - 1])
    return gap < math.pi - 1e-6


@kernel
def decode_row(raw, e, fp):
    """Decode one raw row (N,) with its Earth direction ``e`` (3,; NaN: none given).

    Returns (vector 3-tuple, flags, sigma_deg, lit diodes, chi-square, intensity,
    Earth corrected 0/1); NaN where not valid.
    """
    n = int(fp[F_N])
    nan3 = (math.nan, math.nan, math.nan)
    flags = NOT_CALIBRATED if fp[F_NOT_CALIBRATED] != 0.0 else 0
    u, s0 = np.empty(n), np.empty(n)
    censored = np.zeros(n, np.bool_)
    if not _front_end(raw, fp, u, s0, censored):
        return nan3, BAD_INPUT, math.nan, -1, math.nan, math.nan, 0
    en = math.sqrt((e[0] * e[0] + e[1] * e[1]) + e[2] * e[2])
    use_earth = math.isfinite(en) and en > 0.0 and fp[F_ALBEDO] > 0.0
    pattern = np.zeros(n)
    ex, ey, ez = 0.0, 0.0, 0.0
    if use_earth:
        ex, ey, ez = e[0] / en, e[1] / en, e[2] / en
        earth_pattern(np.array([ex, ey, ez]), fp, pattern)
    y, var = np.empty(n), np.empty(n)
    active = np.zeros(n, np.bool_)
    vx, vy, vz = _fit(u, s0, censored, pattern, use_earth, ex, ey, ez, fp, y, var, active)
    any_censored = False
    brightest = -math.inf
    for k in range(n):
        any_censored = any_censored or censored[k]
        brightest = max(brightest, y[k])
    if brightest < fp[F_SUN_PRESENCE] and not any_censored:
        return nan3, flags | NO_SUN, math.nan, 0, math.nan, math.nan, int(use_earth)
    vx, vy, vz, g, det, trace, chi2 = _branches(fp, y, var, censored, active, vx, vy, vz)
    vn = math.sqrt((vx * vx + vy * vy) + vz * vz)
    if not (_spans(det, trace) and vn > 0.0 and _bounded(fp, y, var, active, censored)):
        bad = SATURATED_UNCORRECTABLE if any_censored else TOO_FEW_LIT
        return nan3, flags | bad, math.nan, 0, math.nan, math.nan, int(use_earth)
    sx, sy, sz = vx / vn, vy / vn, vz / vn
    # trace of (I - s s') G (I - s s') = trace G - s' G s
    sgs = ((g[0] * sx * sx + g[3] * sy * sy) + g[5] * sz * sz) \
        + 2.0 * ((g[1] * sx * sy + g[2] * sx * sz) + g[4] * sy * sz)
    var_t = max(((g[0] + g[3]) + g[5]) - sgs, 0.0) / (vn * vn)
    sigma_deg = _RAD_TO_DEG * math.sqrt(var_t)
    used = 0
    lit_count = 0
    for k in range(n):
        if censored[k]:
            continue
        used += 1
        if active[k] and y[k] > fp[F_LIT_SIGMA] * math.sqrt(var[k]):
            lit_count += 1
    dof = used - 3
    if any_censored:
        flags |= SATURATED_COMPENSATED
    if dof > 0 and chi2 > fp[int(fp[F_OFF_CHI2]) + dof]:
        flags |= OUTLIER_REJECTED
    if not sigma_deg <= fp[F_MAX_SIGMA_DEG]:
        flags |= TOO_FEW_LIT
    if flags & (OUTLIER_REJECTED | TOO_FEW_LIT):
        return nan3, flags, math.nan, lit_count, chi2, vn, int(use_earth)
    return (sx, sy, sz), flags, sigma_deg, lit_count, chi2, vn, int(use_earth)


@entry
def decode_batch(raw, earth, fp):
    """Decode raw rows (n, N) with Earth directions (n, 3) (NaN rows: none given).

    Returns vectors (n, 3), flags (n,) uint32, sigma_deg (n,) and the extras of
    ``decode.EXTRAS``: lit_diodes, fit_chi2, intensity, earth_corrected (n,).
    """
    n = raw.shape[0]
    vec = np.empty((n, 3))
    flags = np.empty(n, np.uint32)
    sigma = np.empty(n)
    lit = np.empty(n, np.int64)
    chi2 = np.empty(n)
    inten = np.empty(n)
    used = np.empty(n, np.int64)
    for i in range(n):
        v, f, sigma[i], lit[i], chi2[i], inten[i], used[i] = decode_row(raw[i], earth[i], fp)
        vec[i, 0], vec[i, 1], vec[i, 2] = v
        flags[i] = f
    return vec, flags, sigma, lit, chi2, inten, used
