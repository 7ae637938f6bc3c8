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

import math
from typing import List, Optional, Sequence, Tuple

__all__ = ['fit_row', 'unit_sum_row']

_SX = (1.0, -1.0, -1.0, 1.0)
_SY = (-1.0, -1.0, 1.0, 1.0)
_IX = (0, 1, 1, 0)
_IY = (0, 0, 1, 1)
_PREV = (3, 0, 1, 2)
_NEXT = (1, 2, 3, 0)


def _dot4(t0: float, t1: float, t2: float, t3: float) -> float:
    """Sum of four terms in the fixed order ((t0 + t1) + t2) + t3 (as the array code)."""
    return ((t0 + t1) + t2) + t3


def _line(u: float, r: float, rr: float) -> Tuple[float, float, float, float]:
    a = min(abs(u), r)
    q = math.sqrt(max(rr - a * a, 0.0))
    s = 0.5 * (a * q + rr * math.asin(a / r))
    return a, q, s, (1.0 if u > 0 else (-1.0 if u < 0 else 0.0))


def _areas(cx: float, cy: float, r: float, half_gap: float, lim: float, grad: bool
           ) -> Optional[Tuple[List[float], List[float], List[float]]]:
    """Element areas and d/dcx, d/dcy for a spot clear of the outer edges, else None."""
    if abs(cx) > lim or abs(cy) > lim:
        return None
    rr = r * r
    quarter = 0.25 * math.pi * rr
    lx = (_line(half_gap + cx, r, rr), _line(half_gap - cx, r, rr))
    ly = (_line(half_gap - cy, r, rr), _line(half_gap + cy, r, rr))
    areas = [0.0] * 4
    dx = [0.0] * 4
    dy = [0.0] * 4
    for k in range(4):
        a, qa, su, gu = lx[_IX[k]]
        b, qb, sv, gv = ly[_IY[k]]
        corner = a * b if a <= qb else su + sv - quarter
        areas[k] = quarter - gu * su - gv * sv + gu * gv * corner
        if grad:
            dx[k] = (-qa + gv * min(b, qa)) * _SX[k]
            dy[k] = (-qb + gu * min(a, qb)) * _SY[k]
    return areas, dx, dy


class _Geom:
    """Constants of one configuration used by the scalar model."""

    def __init__(self, cfg) -> None:
        self.r = cfg.radius_mm
        self.half_gap = 0.5 * cfg.gap_mm
        self.lim = self.half_gap + cfg.element_size_mm - self.r
        self.h = cfg.pinhole_height_mm
        self.ox, self.oy = cfg.pinhole_offset_x_mm, cfg.pinhole_offset_y_mm
        norm = 1.0 / (math.pi * self.r * self.r)
        self.gain = [float(g) * norm for g in cfg.channel_gain]
        self.k = cfg.crosstalk_k


def _model(x: float, y: float, inten: float, g: _Geom, pts: Sequence[Tuple[float, float]],
           wts: Sequence[float], u_sat: float):
    """Return (pred[4], jac[4][3]) or None outside the inner region."""
    a_s = [0.0] * 4
    ax_s = [0.0] * 4
    ay_s = [0.0] * 4
    for (qx, qy), w in zip(pts, wts):
        res = _areas(x + qx, y + qy, g.r, g.half_gap, g.lim, True)
        if res is None:
            return None
        a, dx, dy = res
        for k in range(4):
            a_s[k] += w * a[k]
            ax_s[k] += w * dx[k]
            ay_s[k] += w * dy[k]
    px, py = x - g.ox, y - g.oy
    rho2 = g.h * g.h + px * px + py * py
    cos = g.h / math.sqrt(rho2)
    dcx, dcy = -cos * px / rho2, -cos * py / rho2
    ic = inten * cos
    idx, idy = inten * dcx, inten * dcy
    pred = [0.0] * 4
    jac = [[0.0, 0.0, 0.0] for _ in range(4)]
    for k in range(4):
        base = g.gain[k] * a_s[k]
        pred[k] = base * ic
        jac[k][0] = g.gain[k] * ax_s[k] * ic + base * idx
        jac[k][1] = g.gain[k] * ay_s[k] * ic + base * idy
        jac[k][2] = base * cos
    if not math.isfinite(u_sat) or max(pred) <= u_sat:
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
    g = _Geom(cfg)
    res = _model(x, y, 1.0, g, ((0.0, 0.0),), (1.0,), math.inf)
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
    g = _Geom(cfg)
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
        for k in range(4):
            jac[k][2] *= keep
        res = [u[k] - pred[k] for k in range(4)]
        m = [[_dot4(jac[0][i] * jac[0][j], jac[1][i] * jac[1][j], jac[2][i] * jac[2][j],
                    jac[3][i] * jac[3][j]) for j in range(3)] for i in range(3)]
        if fix:
            m[2][2] += 1.0
        for i in range(3):
            m[i][i] += 1e-12
        rhs = [_dot4(jac[0][i] * res[0], jac[1][i] * res[1], jac[2][i] * res[2],
                     jac[3][i] * res[3]) for i in range(3)]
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
