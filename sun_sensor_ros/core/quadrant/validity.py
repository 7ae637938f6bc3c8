# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Trust checks of a decoded spot: in the fine region, and do the signals agree.

Outside the fine region (spot centre beyond ``r - g/2`` of a gap line) the elements on
one side of that gap are dark: their signal is noise, the ratio saturates near +-1, the
polynomial extrapolates and a fit slides to the region's edge, so a wrong answer looks
"inside". The decoded spot alone cannot tell: near the edge the signals of a spot at the
edge and of one far beyond it differ only in that noise. So every decoder's result
(polynomial, polynomial_gaps, forward; any saturation method) is tested against the
physics at the decoded spot ``p`` with the point-source unit model ``m`` (N, 4)
(element areas x cosine x gains / (pi r^2), :func:`unit_model`):

1. **Fine region**: ``|p_x|, |p_y| <= r - g/2``.
2. **Dark side** (per axis): the two elements on the dimmer side of the gap (for
   ``p_x >= 0``: A and D) must be lit significantly. The matched statistic, the measured
   signals projected on the model's pattern, ``t = (m_i u_i + m_j u_j) / (sigma
   sqrt(m_i^2 + m_j^2))``, must reach ``thresholds.dark_side_sigma`` (5: a dark side
   passes with probability 3e-7; at 0.2 % FS noise a spot at 4.5 deg still passes in
   ~60 % and the +-4.5 deg square in > 99 %).
3. **Residual**: with the intensity fitted linearly, ``I = m.u / m.m``, the chi-square
   ``|u - I m|^2 / (sigma^2 + (tol I)^2)`` must stay below ``thresholds.max_chi2``;
   ``tol`` (:data:`MODEL_TOLERANCE`) is the decoder's systematic signal error (its spot
   bias, and the point source standing in for the disc).
4. **Intensity**: ``|I / I_umax - 1| <= thresholds.intensity_tolerance`` with ``I_umax``
   from ``saturation.u_max_v`` (catches a spot partly off the detector or stray light).
5. **Sigma**: ``sigma_deg <= thresholds.max_sigma_deg``.

Rows decoded by the censored fit use the intensity from U_max and the clip-and-crosstalk
chain in the model (3), and the dark side is judged after removing the crosstalk leak
that the model predicts from the clipped neighbours (2). Paper-compensated rows are
checked as unsaturated rows on their compensated signals.

6. **Beyond the edge** (rows with a clipped channel, on the signals as read, before any
   compensation): with a clipped element the dim side's signal may
   be crosstalk leak alone, from a spot beyond the fine region whose clipped excess is
   unknown. Per axis, the alternative "the spot lies beyond the edge on the bright side"
   explains every dim element next to a clipped bright one as leak (excess
   ``e = 2 u_dim / k``), needs the other dim elements dark (below ``dark_side_sigma``
   sigma), and then implies a total light ``T = sum(U_sat + e) + sum(u_b - k e_n / 2)``
   over the bright elements. A spot beyond the edge cannot hold more light than one just
   beyond it, ``T_max = I_umax sum(m(spot at +-(r + g/2)))``; the decode is trusted only
   where the alternative is excluded: a lit opposite element or
   ``T > T_max (1 + FAR_TOTAL_TOLERANCE) + dark_side_sigma sigma_T``. The corner case
   (one clipped element holding the whole spot, beyond the edge on both axes, so no gap
   crosses it) is tested alike: both neighbours carry the same leak ``k e / 2``, the
   opposite element is dark, and ``U_sat + e`` fits under the light of a whole spot.
Every sum runs in a fixed order so that a sample's result never depends on its batch; the
plain-Python twin is :func:`sun_sensor_ros.core.quadrant.scalar.fit_checks_row`.
"""

import math
from typing import Optional

import numpy as np

from sun_sensor_ros.core.quadrant.config import QuadrantConfig
from sun_sensor_ros.core.quadrant.forward import intensity_from_u_max
from sun_sensor_ros.core.quadrant.geometry import _inner_areas, fine_fov_half_width_mm

__all__ = ['CORNER_SIGNS', 'FAR_SIDES', 'FAR_TOTAL_TOLERANCE', 'LEAK_UNCERTAINTY',
           'MODEL_TOLERANCE', 'fit_checks', 'unit_model']

# A crosstalk leak removed from a dim channel (predicted by the censored model or taken
# out by the paper's compensation) is trusted to this fraction: the calibration error of
# k. (With one element clipped, leak alone from a spot beyond the fine region and leak
# plus a little light near its edge look alike; check 6 tells them apart by the light a
# spot can hold, instead of distrusting every leak by half as before: that still let
# wrong vectors through under heavy clipping and rejected good ones.)
LEAK_UNCERTAINTY = 0.1
_PREV = [3, 0, 1, 2]
_NEXT = [1, 2, 3, 0]
# Detector-plane signs (x, y) of a spot lying wholly on element A, B, C, D.
CORNER_SIGNS = ((-1.0, 1.0), (1.0, 1.0), (1.0, -1.0), (-1.0, -1.0))
#: Relative error of the total light of a spot allowed by the beyond-the-edge test (check
#: 6): U_max calibration, the disc against the point source, and the +-3.4 % yearly change
#: of the solar irradiance. A U_max more than about 4 % low lets wrong vectors through
#: (measured: bench_quadrant's heavy-clipping cones); rescale U_max with the sun distance.
FAR_TOTAL_TOLERANCE = 0.04
# Per (axis, decoded side >= 0): the dim pair, the bright pair, and the dim neighbour of
# each bright element (elements A..D = 0..3 in the cycle A-B-C-D).
FAR_SIDES = {(0, True): ((0, 3), (1, 2), (0, 3)), (0, False): ((1, 2), (0, 3), (1, 2)),
             (1, True): ((2, 3), (0, 1), (3, 2)), (1, False): ((0, 1), (2, 3), (1, 0))}

# Systematic signal error of each decoder as a fraction of the intensity (measured on the
# nominal simulator: noise-free chi-square p99.9 below 1 with these allowances).
MODEL_TOLERANCE = {'forward': 0.002, 'polynomial_gaps': 0.004, 'polynomial': 0.01}


def _sum4(a0: np.ndarray, a1: np.ndarray, a2: np.ndarray, a3: np.ndarray) -> np.ndarray:
    return ((a0 + a1) + a2) + a3


def unit_model(spot_mm: np.ndarray, cfg: QuadrantConfig) -> np.ndarray:
    """Return the unsaturated point-source signals (N, 4) at unit intensity.

    For spots (N, 2) mm inside the fine region: ``gain_i * area_i * cos(theta) / (pi r^2)``
    (V per V of intensity).
    """
    r = cfg.radius_mm
    a, _, _ = _inner_areas(spot_mm, r, cfg.gap_mm, False)
    h = cfg.pinhole_height_mm
    px = spot_mm[:, 0] - cfg.pinhole_offset_x_mm
    py = spot_mm[:, 1] - cfg.pinhole_offset_y_mm
    cos = h / np.sqrt(h * h + px * px + py * py)
    gain = np.asarray(cfg.channel_gain, dtype=np.float64)[None, :] * (1.0 / (math.pi * r * r))
    return (gain * a) * cos[:, None]


def _side_ok(m: np.ndarray, u: np.ndarray, leak: np.ndarray, pos: np.ndarray, i: int,
             j: int, k: int, l_: int, t2: float, s2: float) -> np.ndarray:
    """Dark-side test on channels (i, j) where ``pos`` else (k, l_).

    ``num^2 >= T^2 (sigma^2 den + c^2 (m_i^2 L_i^2 + m_j^2 L_j^2))``: the noise of the
    projection plus the uncertainty of a removed crosstalk leak ``L``.
    """
    mi = np.where(pos, m[:, i], m[:, k])
    mj = np.where(pos, m[:, j], m[:, l_])
    ui = np.where(pos, u[:, i], u[:, k])
    uj = np.where(pos, u[:, j], u[:, l_])
    li = np.where(pos, leak[:, i], leak[:, k]) * (LEAK_UNCERTAINTY * mi)
    lj = np.where(pos, leak[:, j], leak[:, l_]) * (LEAK_UNCERTAINTY * mj)
    num = mi * ui + mj * uj
    den = mi * mi + mj * mj
    return (num > 0.0) & (num * num >= t2 * (s2 * den + (li * li + lj * lj)))


def _spot_light(spot_mm: np.ndarray, cfg: QuadrantConfig, i_ref: float) -> np.ndarray:
    """(N,) light (V) of point-source spots (N, 2) mm on the four elements."""
    m = unit_model(spot_mm, cfg)
    return i_ref * _sum4(m[:, 0], m[:, 1], m[:, 2], m[:, 3])


def _whole_spot_fits(cfg: QuadrantConfig) -> bool:
    """Return True when a spot clear of the gaps fits on one element (``2 r <= E``).

    Check 6 bounds the light of a spot beyond the edge by the inner-area model at
    ``+-(r + g/2)``; with a smaller element no such spot exists and the bound is not
    computed: rows with a clipped channel are then not trusted.
    """
    return 2.0 * cfg.radius_mm <= cfg.element_size_mm


def _beyond_excluded(u: np.ndarray, clipped: np.ndarray, sp: np.ndarray, axis: int,
                     cfg: QuadrantConfig, i_ref: float, t2: float, s2: float) -> np.ndarray:
    """(N,) True where "the spot lies beyond the edge along ``axis``" is excluded (check 6).

    For ``crosstalk_k > 0`` and a whole spot fitting on one element (the caller checks).
    """
    k = cfg.crosstalk_k
    out = np.ones(u.shape[0], dtype=bool)
    inv = 2.0 / k
    u_sat = cfg.u_sat_v
    edge = cfg.radius_mm + 0.5 * cfg.gap_mm
    pos = sp[:, axis] >= 0.0
    for side in (True, False):
        rows = np.flatnonzero(pos == side)
        if not rows.size:
            continue
        (_, _), (b0, b1), (n0, n1) = FAR_SIDES[(axis, side)]
        far = sp[rows]
        far[:, axis] = edge if side else -edge
        t_max = _spot_light(far, cfg, i_ref)
        ur, cl = u[rows], clipped[rows]
        c0, c1 = cl[:, b0], cl[:, b1]
        v0, v1 = ur[:, n0], ur[:, n1]
        e0 = np.where(c0, np.maximum(v0, 0.0) * inv, 0.0)
        e1 = np.where(c1, np.maximum(v1, 0.0) * inv, 0.0)
        # a dim element next to an unclipped bright one gets no leak: lit means light
        dark0 = c0 | ~((v0 > 0.0) & (v0 * v0 >= t2 * s2))
        dark1 = c1 | ~((v1 > 0.0) & (v1 * v1 >= t2 * s2))
        t0 = np.where(c0, u_sat + e0, ur[:, b0] - (0.5 * k) * e1)
        t1 = np.where(c1, u_sat + e1, ur[:, b1] - (0.5 * k) * e0)
        var = s2 * ((c0.astype(np.float64) + c1) * (inv * inv) + 2.0)
        fits = (t0 + t1) <= t_max * (1.0 + FAR_TOTAL_TOLERANCE) + np.sqrt(t2 * var)
        out[rows] = ~((c0 | c1) & dark0 & dark1 & fits)
    return out


def _corner_excluded(u: np.ndarray, clipped: np.ndarray, cfg: QuadrantConfig, i_ref: float,
                     t2: float, s2: float) -> np.ndarray:
    """(N,) True where "the whole spot lies on the one clipped element" is excluded.

    For ``crosstalk_k > 0`` and a whole spot fitting on one element (the caller checks).
    """
    k = cfg.crosstalk_k
    out = np.ones(u.shape[0], dtype=bool)
    edge = cfg.radius_mm + 0.5 * cfg.gap_mm
    n_clip = (clipped[:, 0].astype(np.int64) + clipped[:, 1]) + (clipped[:, 2].astype(np.int64)
                                                                 + clipped[:, 3])
    for c in range(4):
        one = clipped[:, c] & (n_clip == 1)
        if not one.any():
            continue
        sx, sy = CORNER_SIGNS[c]
        t_max = float(_spot_light(np.array([[sx * edge, sy * edge]]), cfg, i_ref)[0])
        va, vb, vo = u[:, _PREV[c]], u[:, _NEXT[c]], u[:, (c + 2) % 4]
        e = (np.maximum(va, 0.0) + np.maximum(vb, 0.0)) * (1.0 / k)
        d = va - vb
        equal = d * d <= t2 * (2.0 * s2)
        dark = ~((vo > 0.0) & (vo * vo >= t2 * s2))
        fits = (cfg.u_sat_v + e) <= t_max * (1.0 + FAR_TOTAL_TOLERANCE) + np.sqrt(
            t2 * (s2 * (2.0 / (k * k))))
        out &= ~(one & equal & dark & fits)
    return out


def fit_checks(u: np.ndarray, spot_mm: np.ndarray, sigma_deg: np.ndarray,
               censored: np.ndarray, cfg: QuadrantConfig, leak_v: Optional[np.ndarray] = None,
               clipped: Optional[np.ndarray] = None, u_read: Optional[np.ndarray] = None
               ) -> np.ndarray:
    """Return (N,) bool: True where the decoded spot passes every check (module doc).

    ``u`` (N, 4) V are the signals the decoder used (dark-subtracted; paper-compensated
    rows compensated), ``spot_mm`` (N, 2) the decoded spots (NaN allowed: fails),
    ``sigma_deg`` (N,) their 1-sigma, ``censored`` (N,) bool rows decoded with clipped
    channels in the model (the censored fit); ``leak_v`` (N, 4) the crosstalk a
    compensation already removed (paper method), None for none; ``clipped`` (N, 4) bool the
    channels detected as clipped and ``u_read`` (N, 4) the signals as read, before any
    compensation (check 6 of every row with a clipped channel; None: skipped / ``u``).
    """
    half = fine_fov_half_width_mm(cfg.radius_mm, cfg.gap_mm)
    x, y = spot_mm[:, 0], spot_mm[:, 1]
    inside = (np.abs(x) <= half) & (np.abs(y) <= half)
    sp = np.where(inside[:, None], spot_mm, 0.0)
    m = unit_model(sp, cfg)
    sig = cfg.effective_sigma_v
    i_ref = intensity_from_u_max(cfg)
    mu = _sum4(m[:, 0] * u[:, 0], m[:, 1] * u[:, 1], m[:, 2] * u[:, 2], m[:, 3] * u[:, 3])
    mm = _sum4(m[:, 0] * m[:, 0], m[:, 1] * m[:, 1], m[:, 2] * m[:, 2], m[:, 3] * m[:, 3])
    inten = mu / mm                       # mm > 0: the spot is on the detector
    pred = inten[:, None] * m
    u_side = u
    leak_all = np.zeros_like(u) if leak_v is None else leak_v
    if censored.any():
        # Clipped rows: intensity from U_max, the clip-and-crosstalk chain in the model;
        # the dark side is judged with the predicted crosstalk leak removed (a leak from
        # a clipped neighbour must not pass for light).
        inten = np.where(censored, i_ref, inten)
        raw = inten[:, None] * m
        u_sat = cfg.u_sat_v
        over = raw > u_sat
        excess = np.where(over, raw - u_sat, 0.0)
        leak = 0.5 * cfg.crosstalk_k * (excess[:, _PREV] + excess[:, _NEXT])
        chain = np.minimum(np.where(over, u_sat, raw) + leak, u_sat)
        pred = np.where(censored[:, None], chain, pred)
        u_side = np.where(censored[:, None], u - leak, u)
        leak_all = np.where(censored[:, None], leak, leak_all)
    t2, s2 = cfg.dark_side_sigma ** 2, sig * sig
    ok = inside & _side_ok(m, u_side, leak_all, sp[:, 0] >= 0.0, 0, 3, 1, 2, t2, s2)
    ok &= _side_ok(m, u_side, leak_all, sp[:, 1] >= 0.0, 2, 3, 0, 1, t2, s2)
    res = u - pred
    chi = _sum4(res[:, 0] * res[:, 0], res[:, 1] * res[:, 1], res[:, 2] * res[:, 2],
                res[:, 3] * res[:, 3])
    tol = MODEL_TOLERANCE[cfg.decoder_method] * inten
    ok &= chi <= cfg.max_chi2 * (sig * sig + tol * tol)
    if math.isfinite(i_ref) and i_ref > 0.0:
        ok &= np.abs(inten / i_ref - 1.0) <= cfg.intensity_tolerance
    ok &= sigma_deg <= cfg.max_sigma_deg
    # Check 6, on the rows with a clipped channel only; without crosstalk a lit dim side
    # is light, which check 2 tests.
    if clipped is not None and math.isfinite(i_ref) and cfg.crosstalk_k > 0.0:
        rows = np.flatnonzero(clipped[:, 0] | clipped[:, 1] | clipped[:, 2] | clipped[:, 3])
        if rows.size and not _whole_spot_fits(cfg):
            ok[rows] = False
        elif rows.size:
            ur = (u if u_read is None else u_read)[rows]
            cl, sr = clipped[rows], sp[rows]
            ok[rows] &= (_beyond_excluded(ur, cl, sr, 0, cfg, i_ref, t2, s2)
                         & _beyond_excluded(ur, cl, sr, 1, cfg, i_ref, t2, s2)
                         & _corner_excluded(ur, cl, cfg, i_ref, t2, s2))
    return ok
