# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Plain-Python forward fit for one sample: the low-latency twin of the batched solver.

The node decodes one message at a time; there numpy's per-call overhead (about a thousand
array calls per forward fit) dominates, so :func:`fit_row` repeats exactly the same model
and Gauss-Newton iteration as :func:`sun_sensor_ros.core.quadrant.forward.fit_forward` in
scalar floats (the inner-region area formula of ``geometry._inner_areas``, the cosine
factor, the gains, the clip-and-crosstalk chain, the 0.1 mm step limit, the point-source
warm-up steps). It returns None when a spot leaves the region where that formula holds,
and the caller then uses the batched path. The tests check that both agree to 1e-12.
"""

from functools import lru_cache
import math
from typing import List, Optional, Sequence, Tuple

__all__ = ['angle_sigma_row', 'fit_checks_row', 'fit_row', 'geom', 'poly_row', 'poly_slope_row',
           'polynomial_spot_row', 'ratios_row', 'unit_sum_row']

_SX = (1.0, -1.0, -1.0, 1.0)
_SY = (-1.0, -1.0, 1.0, 1.0)
_IX = (0, 1, 1, 0)
_IY = (0, 0, 1, 1)
_PREV = (3, 0, 1, 2)
_NEXT = (1, 2, 3, 0)


def _dot4(t0: float, t1: float, t2: float, t3: float) -> float:
    """Return the sum of four terms in the fixed order ((t0 + t1) + t2) + t3 (array code)."""
    return ((t0 + t1) + t2) + t3


def _lines(cx: float, cy: float, r: float, rr: float, half_gap: float) -> Tuple[float, ...]:
    """Return the four gap lines of ``_inner_areas`` (x: h + cx, h - cx; y: h - cy, h + cy).

    For each: ``a = min(|U|, r)``, ``q = sqrt(r^2 - a^2)``, the strip integral ``S`` and
    ``sign(U)``; inlined (one call instead of four: this is the scalar hot spot).
    """
    asin = math.asin
    sqrt = math.sqrt
    out = []
    for v in (half_gap + cx, half_gap - cx, half_gap - cy, half_gap + cy):
        a = -v if v < 0 else v
        if a > r:
            a = r
        q = sqrt(rr - a * a)        # >= 0: a <= r and rounding is monotonic
        out += (a, q, 0.5 * (a * q + rr * asin(a / r)),
                1.0 if v > 0 else (-1.0 if v < 0 else 0.0))
    return tuple(out)


def _areas(cx: float, cy: float, r: float, half_gap: float, lim: float, grad: bool,
           want_lines: bool = False) -> Optional[Tuple[List[float], Sequence, Sequence]]:
    """Element areas and d/dcx, d/dcy for a spot clear of the outer edges, else None.

    Unrolled over the four elements (A: lines x0, y0; B: x1, y0; C: x1, y1; D: x0, y1)
    with the operations of ``geometry._inner_areas`` in its order.
    """
    if abs(cx) > lim or abs(cy) > lim:
        return None
    rr = r * r
    quarter = 0.25 * math.pi * rr
    a0, q0, s0, g0, a1, q1, s1, g1, b0, p0, t0, h0, b1, p1, t1, h1 = _lines(cx, cy, r, rr,
                                                                            half_gap)
    c_a = a0 * b0 if a0 <= p0 else s0 + t0 - quarter
    c_b = a1 * b0 if a1 <= p0 else s1 + t0 - quarter
    c_c = a1 * b1 if a1 <= p1 else s1 + t1 - quarter
    c_d = a0 * b1 if a0 <= p1 else s0 + t1 - quarter
    areas = [quarter - g0 * s0 - h0 * t0 + g0 * h0 * c_a,
             quarter - g1 * s1 - h0 * t0 + g1 * h0 * c_b,
             quarter - g1 * s1 - h1 * t1 + g1 * h1 * c_c,
             quarter - g0 * s0 - h1 * t1 + g0 * h1 * c_d]
    if not grad:
        if want_lines:
            return areas, (a0, q0, s0, g0, a1, q1, s1, g1, b0, p0, t0, h0, b1, p1, t1, h1), ()
        return areas, _ZERO4, _ZERO4
    # d/dcx: (-qa + gv min(b, qa)) * (+1, -1, -1, +1); d/dcy: (-qb + gu min(a, qb)) *
    # (-1, -1, +1, +1); multiplying by -1 is an exact negation.
    dx = [-q0 + h0 * min(b0, q0), -(-q1 + h0 * min(b0, q1)),
          -(-q1 + h1 * min(b1, q1)), -q0 + h1 * min(b1, q0)]
    dy = [-(-p0 + g0 * min(a0, p0)), -(-p0 + g1 * min(a1, p0)),
          -p1 + g1 * min(a1, p1), -p1 + g0 * min(a0, p1)]
    return areas, dx, dy


_ZERO4 = (0.0, 0.0, 0.0, 0.0)


class _Geom:
    """Constants of one configuration used by the scalar model."""

    def __init__(self, cfg) -> None:
        self.r = cfg.radius_mm
        self.half_gap = 0.5 * cfg.gap_mm
        self.lim = self.half_gap + cfg.element_size_mm - self.r
        self.element_mm = cfg.element_size_mm
        self.h = cfg.pinhole_height_mm
        self.ox, self.oy = cfg.pinhole_offset_x_mm, cfg.pinhole_offset_y_mm
        norm = 1.0 / (math.pi * self.r * self.r)
        self.gain = [float(g) * norm for g in cfg.channel_gain]
        self.k = cfg.crosstalk_k


def _model(x: float, y: float, inten: float, g: _Geom, pts: Sequence[Tuple[float, float]],
           wts: Sequence[float], u_sat: float):
    """Return (pred[4], jac[4][3]) or None outside the inner region."""
    a_s = ax_s = ay_s = _ZERO4
    for (qx, qy), w in zip(pts, wts):
        res = _areas(x + qx, y + qy, g.r, g.half_gap, g.lim, True)
        if res is None:
            return None
        a, dx, dy = res
        a_s = [a_s[0] + w * a[0], a_s[1] + w * a[1], a_s[2] + w * a[2], a_s[3] + w * a[3]]
        ax_s = [ax_s[0] + w * dx[0], ax_s[1] + w * dx[1], ax_s[2] + w * dx[2],
                ax_s[3] + w * dx[3]]
        ay_s = [ay_s[0] + w * dy[0], ay_s[1] + w * dy[1], ay_s[2] + w * dy[2],
                ay_s[3] + w * dy[3]]
    px, py = x - g.ox, y - g.oy
    rho2 = g.h * g.h + px * px + py * py
    cos = g.h / math.sqrt(rho2)
    dcx, dcy = -cos * px / rho2, -cos * py / rho2
    ic = inten * cos
    idx, idy = inten * dcx, inten * dcy
    pred = [0.0] * 4
    jac = [None] * 4
    for k in range(4):
        gk = g.gain[k]
        base = gk * a_s[k]
        pred[k] = base * ic
        jac[k] = [gk * ax_s[k] * ic + base * idx, gk * ay_s[k] * ic + base * idy, base * cos]
    if u_sat == math.inf or max(pred) <= u_sat:
        return pred, jac
    over = [p > u_sat for p in pred]
    exc = [(p - u_sat) if o else 0.0 for p, o in zip(pred, over)]
    dex = [jac[k] if over[k] else [0.0, 0.0, 0.0] for k in range(4)]
    out = [0.0] * 4
    jout = [[0.0, 0.0, 0.0] for _ in range(4)]
    for k in range(4):
        i, j = _PREV[k], _NEXT[k]
        pre = (u_sat if over[k] else pred[k]) + 0.5 * g.k * (exc[i] + exc[j])
        out[k] = min(pre, u_sat)
        if pre < u_sat:
            own = [0.0, 0.0, 0.0] if over[k] else jac[k]
            jout[k] = [own[c] + 0.5 * g.k * (dex[i][c] + dex[j][c]) for c in range(3)]
    return out, jout


def unit_sum_row(x: float, y: float, cfg) -> Optional[float]:
    """Four-channel sum of the unsaturated point-source model at unit intensity, or None."""
    res = _model(x, y, 1.0, geom(cfg), ((0.0, 0.0),), (1.0,), math.inf)
    if res is None:
        return None
    p = res[0]
    return (p[0] + p[1]) + (p[2] + p[3])


def _solve(m: List[List[float]], b: List[float]) -> Tuple[List[float], List[List[float]]]:
    a00, a01, a02 = m[0]
    a11, a12, a22 = m[1][1], m[1][2], m[2][2]
    c00 = a11 * a22 - a12 * a12
    c01 = a02 * a12 - a01 * a22
    c02 = a01 * a12 - a02 * a11
    c11 = a00 * a22 - a02 * a02
    c12 = a01 * a02 - a00 * a12
    c22 = a00 * a11 - a01 * a01
    det = a00 * c00 + a01 * c01 + a02 * c02
    d = 1.0 / det if det != 0.0 else math.nan
    inv = [[c00 * d, c01 * d, c02 * d], [c01 * d, c11 * d, c12 * d],
           [c02 * d, c12 * d, c22 * d]]
    return [(inv[i][0] * b[0] + inv[i][1] * b[1]) + inv[i][2] * b[2] for i in range(3)], inv


def fit_row(u: Sequence[float], x: float, y: float, inten: float, cfg, fix: bool,
            n_iter: int, n_point: int, source: Tuple[Sequence, Sequence], u_sat: float,
            max_step_mm: float):
    """Fit one sample; returns (x, y, I, cov 3x3, rms) or None (use the batched path).

    Arguments mirror :func:`sun_sensor_ros.core.quadrant.forward.fit_forward`: ``source``
    is (offsets (M, 2), weights (M,)); the first ``n_point`` of ``n_iter`` steps use a
    point source.
    """
    g = geom(cfg)
    pts_full = [(float(p[0]), float(p[1])) for p in source[0]]
    w_full = [float(v) for v in source[1]]
    u = [float(v) for v in u]
    keep = 0.0 if fix else 1.0
    inv = res = None
    for it in range(n_iter):
        if it < n_point:
            out = _model(x, y, inten, g, ((0.0, 0.0),), (1.0,), u_sat)
        else:
            out = _model(x, y, inten, g, pts_full, w_full, u_sat)
        if out is None:
            return None
        pred, jac = out
        (x0, y0, i0), (x1, y1, i1), (x2, y2, i2), (x3, y3, i3) = jac
        i0, i1, i2, i3 = i0 * keep, i1 * keep, i2 * keep, i3 * keep
        r0, r1, r2, r3 = u[0] - pred[0], u[1] - pred[1], u[2] - pred[2], u[3] - pred[3]
        res = (r0, r1, r2, r3)
        mxy = ((x0 * y0 + x1 * y1) + x2 * y2) + x3 * y3
        mxi = ((x0 * i0 + x1 * i1) + x2 * i2) + x3 * i3
        myi = ((y0 * i0 + y1 * i1) + y2 * i2) + y3 * i3
        mii = ((i0 * i0 + i1 * i1) + i2 * i2) + i3 * i3
        if fix:
            mii += 1.0
        m = [[(((x0 * x0 + x1 * x1) + x2 * x2) + x3 * x3) + 1e-12, mxy, mxi],
             [mxy, (((y0 * y0 + y1 * y1) + y2 * y2) + y3 * y3) + 1e-12, myi],
             [mxi, myi, mii + 1e-12]]
        rhs = [((x0 * r0 + x1 * r1) + x2 * r2) + x3 * r3,
               ((y0 * r0 + y1 * r1) + y2 * r2) + y3 * r3,
               ((i0 * r0 + i1 * r1) + i2 * r2) + i3 * r3]
        step, inv = _solve(m, rhs)
        norm = math.sqrt(step[0] * step[0] + step[1] * step[1])
        shrink = min(1.0, max_step_mm / max(norm, 1e-300))
        if not math.isfinite(shrink):
            return None
        x += step[0] * shrink
        y += step[1] * shrink
        inten += step[2] * shrink
    if fix:
        for i in range(3):
            inv[2][i] = 0.0
            inv[i][2] = 0.0
    rms = math.sqrt(_dot4(res[0] * res[0], res[1] * res[1], res[2] * res[2],
                          res[3] * res[3]) / 4.0)
    return x, y, inten, inv, rms


# ---- the rest of the decoder for one sample (twins of decode.py / polynomial.py /
# ---- ratios.py / validity.py; every operation in the array code's order).

def geom(cfg) -> _Geom:
    """Return the cached scalar constants of ``cfg``."""
    return _geom_cached(cfg)


@lru_cache(maxsize=16)
def _geom_cached(cfg) -> _Geom:
    return _Geom(cfg)


def poly_row(t: float, coeffs: Sequence[float]) -> float:
    """Twin of ``polynomial.eval_odd_polynomial`` for one value."""
    t2 = t * t
    acc = 0.0
    for c in reversed(coeffs):
        acc = acc * t2 + float(c)
    return acc * t


def poly_slope_row(t: float, coeffs: Sequence[float]) -> float:
    """Twin of ``polynomial.eval_odd_polynomial_derivative`` for one value."""
    t2 = t * t
    acc = 0.0
    for k in range(len(coeffs) - 1, -1, -1):
        acc = acc * t2 + float(coeffs[k]) * (2 * k + 1)
    return acc


def ratios_row(s: Sequence[float]) -> Tuple[float, float]:
    """Twin of ``ratios.ratios`` (eq. 1-2) for one sample; NaN for a zero sum."""
    a, b, c, d = s
    total = a + b + c + d
    if total == 0.0 or not math.isfinite(total):
        return math.nan, math.nan
    inv = 1.0 / total
    return ((b + c) - (a + d)) * inv, ((a + b) - (c + d)) * inv


def _areas_gaps(x: float, y: float, g: _Geom) -> Optional[Tuple[List[float], List[float]]]:
    """Twin of ``geometry._inner_areas(..., 'gaps')``: (areas [4], gaps [5]) or None."""
    res = _areas(x, y, g.r, g.half_gap, g.lim, False, True)
    if res is None:
        return None
    areas, lines = res[0], res[1]
    half = 2.0 * (0.25 * math.pi * (g.r * g.r))
    tx = [lines[3] * lines[2], lines[7] * lines[6]]
    ty = [lines[11] * lines[10], lines[15] * lines[14]]
    gaps = [half - 2.0 * ty[0] - areas[0] - areas[1],
            half - 2.0 * tx[1] - areas[1] - areas[2],
            half - 2.0 * ty[1] - areas[2] - areas[3],
            half - 2.0 * tx[0] - areas[0] - areas[3],
            2.0 * half - _dot4(areas[0], areas[1], areas[2], areas[3])]
    return areas, gaps


def polynomial_spot_row(s: Sequence[float], cfg, gaps: bool, iterations: int,
                        relaxation: float) -> Optional[Tuple[float, float]]:
    """Twin of ``polynomial.polynomial_spot`` for one sample, or None (use the arrays)."""
    x0, y0 = ratios_row(s)
    x, y = poly_row(x0, cfg.poly_x), poly_row(y0, cfg.poly_y)
    if not gaps:
        return x, y
    g = geom(cfg)
    a, b, c, d = s
    sig_sum = _dot4(a, b, c, d)
    for _ in range(iterations):
        res = _areas_gaps(x, y, g)
        if res is None:
            return None
        sa, sg = res
        scale = sig_sum / _dot4(sa[0], sa[1], sa[2], sa[3]) / cfg.k_g
        gv = [v * scale for v in sg]
        inv = 1.0 / (a + b + c + d + gv[4])
        xc = ((b + c + gv[1]) - (a + d + gv[3])) * inv
        yc = ((a + b + gv[0]) - (c + d + gv[2])) * inv
        nx, ny = poly_row(xc, cfg.poly_x), poly_row(yc, cfg.poly_y)
        x = x + relaxation * (nx - x)
        y = y + relaxation * (ny - y)
    return x, y


def angle_sigma_row(x: float, y: float, cxx: float, cxy: float, cyy: float, cfg) -> float:
    """Twin of ``decode.angle_sigma_deg`` for one spot (mm) and covariance (mm^2)."""
    px = x - cfg.pinhole_offset_x_mm
    py = y - cfg.pinhole_offset_y_mm
    n2 = px * px + py * py + cfg.pinhole_height_mm ** 2
    sx, sy = -px / math.sqrt(n2), -py / math.sqrt(n2)
    var = (cxx + cyy - (sx * sx * cxx + 2 * sx * sy * cxy + sy * sy * cyy)) / n2
    return math.degrees(math.sqrt(max(var, 0.0)))


def _side_ok(m: List[float], u: Sequence[float], leak: Sequence[float], i: int, j: int,
             t2: float, s2: float, c: float) -> bool:
    li = leak[i] * (c * m[i])
    lj = leak[j] * (c * m[j])
    num = m[i] * u[i] + m[j] * u[j]
    den = m[i] * m[i] + m[j] * m[j]
    return num > 0.0 and num * num >= t2 * (s2 * den + (li * li + lj * lj))


def _unit_row(x: float, y: float, g: _Geom) -> Optional[List[float]]:
    """Twin of ``validity.unit_model`` for one spot (mm): the four signals at unit intensity."""
    res = _areas(x, y, g.r, g.half_gap, g.lim, False)
    if res is None:
        return None
    px, py = x - g.ox, y - g.oy
    cos = g.h / math.sqrt(g.h * g.h + px * px + py * py)
    return [(g.gain[j] * res[0][j]) * cos for j in range(4)]


def _spot_light(fx: float, fy: float, g: _Geom, i_ref: float) -> Optional[float]:
    """Light (V) of a point-source spot at (fx, fy) on the four elements, or None.

    Twin of ``validity._spot_light`` (same operations, same order).
    """
    mf = _unit_row(fx, fy, g)
    if mf is None:
        return None
    return i_ref * _dot4(mf[0], mf[1], mf[2], mf[3])


def _beyond_excluded_row(u: Sequence[float], clipped: Sequence[bool], x: float, y: float,
                         axis: int, g: _Geom, u_sat: float, i_ref: float, t2: float, s2: float,
                         sides, far_tolerance: float) -> bool:
    """Twin of ``validity._beyond_excluded`` for one sample."""
    k = g.k
    side = (x if axis == 0 else y) >= 0.0
    (_, _), (b0, b1), (n0, n1) = sides[(axis, side)]
    c0, c1 = clipped[b0], clipped[b1]
    v0, v1 = u[n0], u[n1]
    if not (c0 or c1):
        return True
    if not c0 and v0 > 0.0 and v0 * v0 >= t2 * s2:
        return True
    if not c1 and v1 > 0.0 and v1 * v1 >= t2 * s2:
        return True
    inv = 2.0 / k
    edge = g.r + g.half_gap
    fx, fy = (edge if side else -edge, y) if axis == 0 else (x, edge if side else -edge)
    t_max = _spot_light(fx, fy, g, i_ref)
    if t_max is None:
        return False
    e0 = max(v0, 0.0) * inv if c0 else 0.0     # max keeps a NaN, as np.maximum does
    e1 = max(v1, 0.0) * inv if c1 else 0.0
    t0 = u_sat + e0 if c0 else u[b0] - (0.5 * k) * e1
    t1 = u_sat + e1 if c1 else u[b1] - (0.5 * k) * e0
    var = s2 * ((float(c0) + float(c1)) * (inv * inv) + 2.0)
    return not (t0 + t1) <= t_max * (1.0 + far_tolerance) + math.sqrt(t2 * var)


def _corner_excluded_row(u: Sequence[float], clipped: Sequence[bool], g: _Geom, u_sat: float,
                         i_ref: float, t2: float, s2: float, corner_signs,
                         far_tolerance: float) -> bool:
    """Twin of ``validity._corner_excluded`` for one sample."""
    k = g.k
    if sum(1 for c in clipped if c) != 1:
        return True
    c = list(clipped).index(True)
    va, vb, vo = u[_PREV[c]], u[_NEXT[c]], u[(c + 2) % 4]
    d = va - vb
    if not d * d <= t2 * (2.0 * s2):
        return True
    if vo > 0.0 and vo * vo >= t2 * s2:
        return True
    edge = g.r + g.half_gap
    sx, sy = corner_signs[c]
    t_max = _spot_light(sx * edge, sy * edge, g, i_ref)
    if t_max is None:
        return False
    e = (max(va, 0.0) + max(vb, 0.0)) * (1.0 / k)
    return not (u_sat + e) <= t_max * (1.0 + far_tolerance) + math.sqrt(
        t2 * (s2 * (2.0 / (k * k))))


def fit_checks_row(u: Sequence[float], x: float, y: float, sigma_deg: float, censored: bool,
                   cfg, tolerance: float, i_ref: float, leak_v: Sequence[float],
                   leak_uncertainty: float, clipped: Optional[Sequence[bool]] = None,
                   far_sides=None, far_tolerance: float = 0.0, corner_signs=None,
                   u_read: Optional[Sequence[float]] = None) -> bool:
    """Twin of ``validity.fit_checks`` for one sample.

    ``tolerance`` = MODEL_TOLERANCE of the method, ``i_ref`` =
    ``forward.intensity_from_u_max(cfg)``, ``leak_v`` the removed crosstalk (4,),
    ``leak_uncertainty`` = ``validity.LEAK_UNCERTAINTY``; ``clipped`` the channels detected
    as clipped, ``far_sides`` = ``validity.FAR_SIDES`` and ``far_tolerance`` =
    ``validity.FAR_TOTAL_TOLERANCE``, ``corner_signs`` = ``validity.CORNER_SIGNS``, ``u_read``
    the signals before any compensation (check 6 of rows with a clipped channel;
    ``clipped`` None: skipped).
    """
    g = geom(cfg)
    half = g.r - g.half_gap
    if not (abs(x) <= half and abs(y) <= half):
        return False
    m = _unit_row(x, y, g)
    if m is None:
        return False
    sig = cfg.effective_sigma_v
    if censored:
        inten = i_ref
        raw = [inten * v for v in m]
        u_sat = cfg.u_sat_v
        exc = [(v - u_sat) if v > u_sat else 0.0 for v in raw]
        leak = [0.5 * g.k * (exc[_PREV[k]] + exc[_NEXT[k]]) for k in range(4)]
        pred = [min((u_sat if raw[k] > u_sat else raw[k]) + leak[k], u_sat) for k in range(4)]
        u_side = [u[k] - leak[k] for k in range(4)]
        leak_v = leak
    else:
        mu = _dot4(m[0] * u[0], m[1] * u[1], m[2] * u[2], m[3] * u[3])
        mm = _dot4(m[0] * m[0], m[1] * m[1], m[2] * m[2], m[3] * m[3])
        inten = mu / mm
        pred = [inten * v for v in m]
        u_side = u
    t2, s2, c = cfg.dark_side_sigma ** 2, sig * sig, leak_uncertainty
    if not _side_ok(m, u_side, leak_v, *((0, 3) if x >= 0.0 else (1, 2)), t2, s2, c):
        return False
    if not _side_ok(m, u_side, leak_v, *((2, 3) if y >= 0.0 else (0, 1)), t2, s2, c):
        return False
    r = [u[k] - pred[k] for k in range(4)]
    chi = _dot4(r[0] * r[0], r[1] * r[1], r[2] * r[2], r[3] * r[3])
    tol = tolerance * inten
    if not chi <= cfg.max_chi2 * (sig * sig + tol * tol):
        return False
    if math.isfinite(i_ref) and i_ref > 0.0:
        if not abs(inten / i_ref - 1.0) <= cfg.intensity_tolerance:
            return False
    if not sigma_deg <= cfg.max_sigma_deg:
        return False
    # Check 6 (validity.fit_checks): rows with a clipped channel, crosstalk present.
    if clipped is not None and any(clipped) and math.isfinite(i_ref) and g.k > 0.0:
        if not 2.0 * g.r <= g.element_mm:     # validity._whole_spot_fits
            return False
        ur = u if u_read is None else u_read
        for axis in (0, 1):
            if not _beyond_excluded_row(ur, clipped, x, y, axis, g, cfg.u_sat_v, i_ref, t2,
                                        s2, far_sides, far_tolerance):
                return False
        return _corner_excluded_row(ur, clipped, g, cfg.u_sat_v, i_ref, t2, s2, corner_signs,
                                    far_tolerance)
    return True
