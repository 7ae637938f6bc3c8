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
Every sum runs in a fixed order so that a sample's result never depends on its batch; the
plain-Python twin is :func:`sun_sensor_ros.core.quadrant.scalar.fit_checks_row`.
"""

import math
from typing import Optional

import numpy as np

from sun_sensor_ros.core.quadrant.config import QuadrantConfig
from sun_sensor_ros.core.quadrant.forward import intensity_from_u_max
from sun_sensor_ros.core.quadrant.geometry import _inner_areas, fine_fov_half_width_mm

__all__ = ['LEAK_UNCERTAINTY', 'MODEL_TOLERANCE', 'fit_checks', 'unit_model']

# A crosstalk leak removed from a dim channel (predicted by the censored model or taken
# out by the paper's compensation) is trusted to this fraction: with one element clipped,
# leak + a little light near the fine region's edge and leak alone far beyond it look
# alike, and only k and U_max tell them apart.
LEAK_UNCERTAINTY = 0.5
_PREV = [3, 0, 1, 2]
_NEXT = [1, 2, 3, 0]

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


def fit_checks(u: np.ndarray, spot_mm: np.ndarray, sigma_deg: np.ndarray,
               censored: np.ndarray, cfg: QuadrantConfig, leak_v: Optional[np.ndarray] = None
               ) -> np.ndarray:
    """Return (N,) bool: True where the decoded spot passes every check (module doc).

    ``u`` (N, 4) V are the signals the decoder used (dark-subtracted; paper-compensated
    rows compensated), ``spot_mm`` (N, 2) the decoded spots (NaN allowed: fails),
    ``sigma_deg`` (N,) their 1-sigma, ``censored`` (N,) bool rows decoded with clipped
    channels in the model (the censored fit); ``leak_v`` (N, 4) the crosstalk a
    compensation already removed (paper method), None for none.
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
        clipped = np.minimum(np.where(over, u_sat, raw) + leak, u_sat)
        pred = np.where(censored[:, None], clipped, pred)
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
    return ok
