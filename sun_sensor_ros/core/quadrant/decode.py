# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Batch decoder of the quadrant sun sensor: raw channel volts -> sun vectors and flags.

Pipeline per sample (vectorised over the batch):

1. Input checks: shape (N, 4) (a single (4,) sample is accepted), finite values, no value
   more negative than the noise allows, none above the ADC full scale -> else BAD_INPUT.
2. Dark offset subtracted. Four-channel sum below ``thresholds.sun_presence_v`` -> NO_SUN.
   Fewer than ``thresholds.min_lit_quadrants`` channels above ``lit_fraction`` of the sum
   -> TOO_FEW_LIT.
3. Saturation: a channel within ``5 sigma + 1 LSB`` of ``saturation.u_sat_v`` is clipped.
   ``none``: flagged SATURATED_UNCORRECTABLE. ``paper``: one clipped channel is
   compensated by eq. 23-26 (SATURATED_COMPENSATED), more -> uncorrectable. ``censored``:
   one or two clipped channels are decoded by the forward-model fit with the clipping and
   crosstalk in the model and the intensity held at the value implied by ``u_max_v``
   (:func:`~sun_sensor_ros.core.quadrant.forward.intensity_from_u_max`)
   (SATURATED_COMPENSATED); three or four -> uncorrectable.
4. Spot centre by the configured decoder: ``polynomial`` (eq. 1-2, 13-14),
   ``polynomial_gaps`` (eq. 3-14), ``forward`` (Gauss-Newton on the exact model,
   initialised by the polynomial). Then the trust checks of
   :mod:`sun_sensor_ros.core.quadrant.validity` (spot inside ``|x|, |y| <= r - g/2``, the
   dimmer side of each gap lit well above the noise, residual chi-square, intensity vs
   U_max, sigma) -> else OUT_OF_FINE_FOV: outside the fine region one side is dark and
   every decoder's answer there is arbitrary.
5. Sun vector from the spot with the pinhole offset removed and the height h
   (:func:`sun_sensor_ros.core.frames.spot_to_vector`); NaN for invalid samples.
   ``sigma_deg``: forward fits from the fit covariance; polynomial methods from the ratio
   noise propagated through the polynomial slope (both with the configured noise and the
   ADC rounding). The polynomial methods add NOT_CALIBRATED while
   ``calibration.status`` is 'uncalibrated' or ``calibration.poly_ratio`` does not match
   the method ('plain' for polynomial, 'gap_corrected' for polynomial_gaps).

Batches of up to :data:`ROW_MAX` rows (the node's one message at a time) run row by row
through the plain-Python twin (:mod:`sun_sensor_ros.core.quadrant.scalar`), larger ones
through numpy; both do the same floating-point operations in the same order, so a
sample's result is bit for bit the same alone or in any batch (live == offline).
"""

import math
from typing import Tuple

import numpy as np

from sun_sensor_ros.core.flags import Flag, INVALID
from sun_sensor_ros.core.quadrant.config import QuadrantConfig
from sun_sensor_ros.core.quadrant.forward import (fit_forward, FULL_MODEL_ITERATIONS,
                                                  intensity_from_u_max, MAX_STEP_MM,
                                                  model_signals, SCALAR_MAX_ROWS,
                                                  source_offsets_mm)
from sun_sensor_ros.core.quadrant.geometry import fine_fov_half_width_mm
from sun_sensor_ros.core.quadrant.polynomial import (eval_odd_polynomial,
                                                     eval_odd_polynomial_derivative,
                                                     GAP_ITERATIONS, GAP_RELAXATION,
                                                     polynomial_spot)
from sun_sensor_ros.core.quadrant.ratios import ratios
from sun_sensor_ros.core.quadrant.saturation import (detect_saturation, NEIGHBOURS,
                                                     paper_compensation,
                                                     saturated_channel_code, SEVERAL)
from sun_sensor_ros.core.quadrant.scalar import (angle_sigma_row, fit_checks_row, fit_row,
                                                 poly_slope_row, polynomial_spot_row,
                                                 ratios_row, unit_sum_row)
from sun_sensor_ros.core.quadrant.validity import (CORNER_SIGNS, FAR_SIDES,
                                                   FAR_TOTAL_TOLERANCE, fit_checks,
                                                   LEAK_UNCERTAINTY, MODEL_TOLERANCE)
from sun_sensor_ros.core.result import DecodeResult
from sun_sensor_ros.errors import InputError

__all__ = ['angle_sigma_deg', 'decode_quadrant', 'saturation_margin_v']

_START_MARGIN_MM = 0.01
# Batches up to this size are decoded row by row in plain Python (core/quadrant/scalar.py),
# bit for bit the same arithmetic as the array code: numpy's per-call overhead would
# dominate (the node decodes one message at a time).
ROW_MAX = 4
_CENSORED_EXTRA_ITERATIONS = 2
_CHUNK = 32768


def saturation_margin_v(cfg: QuadrantConfig) -> float:
    """Return the distance below U_sat (V) from which a channel counts as clipped.

    5 sigma + 1 LSB: a clipped channel read 3 sigma low must not pass for an unclipped
    one (its crosstalk would then look like light); 5 sigma leaves 3e-7.
    """
    return 5.0 * cfg.effective_sigma_v + cfg.lsb_v + 1e-9


def angle_sigma_deg(spot_mm: np.ndarray, cov_spot_mm2: np.ndarray,
                    cfg: QuadrantConfig) -> np.ndarray:
    """1-sigma angular error (N,) in deg of the sun vector for a spot covariance (N, 2, 2).

    With ``v = (-p_x, -p_y, h)`` (p relative to the pinhole) and ``s = v / |v|``, the
    angular variance is ``trace((I - s s^T) C3) / |v|^2`` where ``C3`` embeds the spot
    covariance: ``C_xx + C_yy - s_xy^T C s_xy``, over ``|v|^2``.
    """
    px = spot_mm[:, 0] - cfg.pinhole_offset_x_mm
    py = spot_mm[:, 1] - cfg.pinhole_offset_y_mm
    n2 = px * px + py * py + cfg.pinhole_height_mm ** 2
    sx, sy = -px / np.sqrt(n2), -py / np.sqrt(n2)
    cxx, cxy, cyy = cov_spot_mm2[:, 0, 0], cov_spot_mm2[:, 0, 1], cov_spot_mm2[:, 1, 1]
    var = (cxx + cyy - (sx * sx * cxx + 2 * sx * sy * cxy + sy * sy * cyy)) / n2
    return np.degrees(np.sqrt(np.maximum(var, 0.0)))


def _as_batch(signals_v: np.ndarray) -> Tuple[np.ndarray, bool]:
    """Return (array (N, m) float64, shape_ok)."""
    try:
        arr = np.asarray(signals_v, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError('signals_v', f'not numeric: {exc}') from None
    if arr.ndim == 1:
        arr = arr.reshape(1, -1)
    if arr.ndim != 2:
        raise InputError('signals_v', f'expected shape (N, 4) or (4,), got {arr.shape}')
    return arr, arr.shape[1] == 4


def _empty(n: int, flags: np.ndarray) -> DecodeResult:
    nan = np.full(n, np.nan)
    return DecodeResult(np.full((n, 3), np.nan), flags.astype(np.uint32), nan.copy(),
                        {'lit_quadrants': np.zeros(n, np.int64),
                         'saturated_channel': np.full(n, -1, np.int64),
                         'spot_x_mm': nan.copy(), 'spot_y_mm': nan.copy()})


def _sum4(a: np.ndarray) -> np.ndarray:
    """Row sums of an (N, 4) array; column adds are several times faster than a reduce."""
    return (a[:, 0] + a[:, 1]) + (a[:, 2] + a[:, 3])


def _poly_decode(u: np.ndarray, cfg: QuadrantConfig) -> Tuple[np.ndarray, np.ndarray]:
    """Polynomial decode of rows ``u`` (N, 4): (spot (N, 2) mm, sigma (N,) deg)."""
    if any(g != 1.0 for g in cfg.channel_gain):
        u = u / np.asarray(cfg.channel_gain)[None, :]
    if cfg.decoder_method == 'polynomial_gaps':
        spot = polynomial_spot(u, cfg.poly_x, cfg.poly_y,
                               (cfg.radius_mm, cfg.element_size_mm, cfg.gap_mm), cfg.k_g)
        x0, y0 = ratios(u)
    else:
        x0, y0 = ratios(u)
        spot = np.empty((u.shape[0], 2))
        spot[:, 0] = eval_odd_polynomial(x0, cfg.poly_x)
        spot[:, 1] = eval_odd_polynomial(y0, cfg.poly_y)
    # var(x0) = sigma^2 sum_i (a_i - x0)^2 / S^2 with a = (-1, 1, 1, -1): 4 (1 + x0^2) / S^2
    # (ratio_sigma gives the same for any signals), propagated through the polynomial slope.
    k = 2.0 * cfg.effective_sigma_v / _sum4(u)     # sum > sun_presence_v >= 0 here
    sx = eval_odd_polynomial_derivative(x0, cfg.poly_x) * k * np.sqrt(1.0 + x0 * x0)
    sy = eval_odd_polynomial_derivative(y0, cfg.poly_y) * k * np.sqrt(1.0 + y0 * y0)
    cov = np.zeros((u.shape[0], 2, 2))
    cov[:, 0, 0] = sx * sx
    cov[:, 1, 1] = sy * sy
    return spot, angle_sigma_deg(spot, cov, cfg)


def _calibration_mismatch(cfg: QuadrantConfig) -> bool:
    """Return True when a polynomial decoder runs on coefficients fitted for another ratio."""
    want = 'gap_corrected' if cfg.decoder_method == 'polynomial_gaps' else 'plain'
    return cfg.calibration_status == 'uncalibrated' or cfg.poly_ratio != want


def _forward(u: np.ndarray, cfg: QuadrantConfig, fixed: np.ndarray, u_sat_v: float
             ) -> Tuple[np.ndarray, np.ndarray]:
    """Forward fit of rows ``u``; returns (spot (n, 2), sigma_deg (n,))."""
    gains = np.asarray(cfg.channel_gain)[None, :]
    # Plain ratios through the polynomial: a start within ~0.05 mm even for gap-corrected
    # coefficients. Clamped inside the fine FOV, where all four model derivatives exist.
    half = fine_fov_half_width_mm(cfg.radius_mm, cfg.gap_mm) - _START_MARGIN_MM
    spot0 = np.clip(polynomial_spot(u / gains, cfg.poly_x, cfg.poly_y), -half, half)
    spot0 = np.where(np.isfinite(spot0), spot0, 0.0)
    # Start intensity from the unsaturated model at the start spot: a start a few per cent
    # off would make the clipped model wrongly predict clipping near U_sat (measured worse).
    # (A point source suffices here: the source disc changes the sum only at second order.)
    total = None
    if u.shape[0] <= SCALAR_MAX_ROWS:
        sums = [unit_sum_row(float(x), float(y), cfg) for x, y in spot0]
        if all(v is not None for v in sums):
            total = np.array(sums, dtype=np.float64)
    if total is None:
        unit, _ = model_signals(spot0, np.ones(u.shape[0]), cfg, math.inf, False,
                                (np.zeros((1, 2)), np.ones(1)))
        total = _sum4(unit)
    i0 = np.divide(_sum4(u), total, out=np.ones_like(total), where=total > 0.0)
    i0 = np.where(fixed, intensity_from_u_max(cfg), i0)
    # Clipped samples start further off (the polynomial sees truncated signals): two more
    # iterations bring their noise-free error from ~4e-3 to ~1.5e-3 deg RMS (measured).
    extra = _CENSORED_EXTRA_ITERATIONS if fixed.any() else 0
    fit = fit_forward(u, spot0, i0, cfg, fixed, iterations=cfg.iterations + extra,
                      u_sat_v=u_sat_v)
    var = cfg.effective_sigma_v ** 2
    return fit.spot_mm, angle_sigma_deg(fit.spot_mm, fit.cov[:, :2, :2] * var, cfg)


def decode_quadrant(signals_v: np.ndarray, cfg: QuadrantConfig) -> DecodeResult:
    """Decode raw channel voltages (N, 4) [A, B, C, D] into a :class:`DecodeResult`.

    ``signals_v`` are the raw volts as read (dark offset included). A (4,) array is one
    sample. Rows of a 2-D array with a column count other than 4 are all flagged
    BAD_INPUT; a non-numeric or 0-D / 3-D+ input raises InputError naming ``signals_v``.
    extras: ``lit_quadrants`` (N,) int, ``saturated_channel`` (N,) int (-1 none, 0..3, 4
    several), ``spot_x_mm`` / ``spot_y_mm`` (N,) the decoded spot centre (NaN where not
    decoded).
    """
    raw, shape_ok = _as_batch(signals_v)
    n = raw.shape[0]
    if not shape_ok:
        return _empty(n, np.full(n, np.uint32(Flag.BAD_INPUT), np.uint32))
    # NaN/inf rows are flagged, never used: silence their floating-point warnings once here.
    with np.errstate(all='ignore'):
        if n <= ROW_MAX:
            return _decode_rows(raw, cfg)
        if n <= _CHUNK:
            return _decode_chunk(raw, cfg)
        # Large batches run in cache-sized chunks: ~2x faster than whole-array temporaries.
        parts = [_decode_chunk(raw[i:i + _CHUNK], cfg) for i in range(0, n, _CHUNK)]
    return DecodeResult(np.concatenate([p.vector for p in parts]),
                        np.concatenate([p.flags for p in parts]),
                        np.concatenate([p.sigma_deg for p in parts]),
                        {k: np.concatenate([p.extras[k] for p in parts])
                         for k in parts[0].extras})


def _decode_chunk(raw: np.ndarray, cfg: QuadrantConfig) -> DecodeResult:
    """Decode one (n, 4) float64 chunk (see :func:`decode_quadrant`)."""
    n = raw.shape[0]
    flags = np.zeros(n, np.uint32)
    if n == 0:
        return _empty(0, flags)
    if any(d != 0.0 for d in cfg.dark_offset_v):
        u = raw - np.asarray(cfg.dark_offset_v)[None, :]
    else:
        u = raw
    sig = cfg.effective_sigma_v
    neg_limit = -(5.0 * sig + 2.0 * cfg.lsb_v + 1e-6)
    bad = ~np.isfinite(_sum4(raw))      # any NaN or inf makes the sum non-finite
    low = np.minimum(np.minimum(u[:, 0], u[:, 1]), np.minimum(u[:, 2], u[:, 3]))
    bad |= low < neg_limit
    if cfg.adc_bits > 0:
        high = np.maximum(np.maximum(raw[:, 0], raw[:, 1]), np.maximum(raw[:, 2], raw[:, 3]))
        bad |= high > cfg.full_scale_v + 2.0 * cfg.lsb_v + 1e-6
    if bad.any():
        u = np.where(bad[:, None], 0.0, u)
    flags[bad] |= np.uint32(Flag.BAD_INPUT)
    total = _sum4(u)
    flags[~bad & (total < cfg.sun_presence_v)] |= np.uint32(Flag.NO_SUN)
    thr = np.maximum(cfg.lit_fraction * total, 0.0)
    lit = u > thr[:, None]
    lit_count = (lit[:, 0].astype(np.int64) + lit[:, 1]) + (lit[:, 2].astype(np.int64) + lit[:, 3])
    flags[lit_count < cfg.min_lit_quadrants] |= np.uint32(Flag.TOO_FEW_LIT)

    sat = detect_saturation(u, cfg.u_sat_v, saturation_margin_v(cfg))
    n_sat = (sat[:, 0].astype(np.int64) + sat[:, 1]) + (sat[:, 2].astype(np.int64) + sat[:, 3])
    any_sat = bool(n_sat.any())
    code = saturated_channel_code(sat) if any_sat else np.full(n, -1, np.int64)
    method = cfg.saturation_method
    max_ok = {'none': 0, 'paper': 1, 'censored': 2}[method]
    if any_sat:
        flags[n_sat > max_ok] |= np.uint32(Flag.SATURATED_UNCORRECTABLE)
        flags[(n_sat > 0) & (n_sat <= max_ok)] |= np.uint32(Flag.SATURATED_COMPENSATED)

    todo = (flags & np.uint32(int(INVALID))) == 0
    spot = np.full((n, 2), np.nan)
    sigma = np.full(n, np.nan)
    sat_rows = todo & (n_sat > 0) if any_sat else np.zeros(n, bool)
    leak = None
    u_read = u        # the signals as read (clipped), for validity check 6
    if method == 'paper' and sat_rows.any():
        u = u.copy()
        comp = paper_compensation(u[sat_rows], code[sat_rows], cfg.crosstalk_k, cfg.u_max_v)
        # The crosstalk the compensation took out of the neighbours (for the validity test).
        leak = np.zeros_like(u)
        leak[sat_rows] = np.maximum(u[sat_rows] - comp, 0.0)
        u[sat_rows] = comp
    censored = sat_rows if method == 'censored' else np.zeros(n, bool)
    plain = todo & ~censored
    every = bool(plain.all())
    if every or plain.any():
        rows = u if every else u[plain]
        if cfg.decoder_method == 'forward':
            # Paper-compensated rows are no longer clipped: fit the unsaturated model.
            u_sat = math.inf if method == 'paper' else cfg.u_sat_v
            sp, sg = _forward(rows, cfg, np.zeros(rows.shape[0], bool), u_sat)
        else:
            sp, sg = _poly_decode(rows, cfg)
            if _calibration_mismatch(cfg):
                flags[plain] |= np.uint32(Flag.NOT_CALIBRATED)
        if every:
            spot, sigma = sp, sg
        else:
            spot[plain], sigma[plain] = sp, sg
    if censored.any():
        spot[censored], sigma[censored] = _forward(u[censored], cfg,
                                                   np.ones(censored.sum(), bool), cfg.u_sat_v)

    if todo.any():
        trusted = fit_checks(u, spot, sigma, censored, cfg, leak, sat, u_read)
        flags[todo & ~trusted] |= np.uint32(Flag.OUT_OF_FINE_FOV)
    valid = (flags & np.uint32(int(INVALID))) == 0
    vec = _spot_vectors(spot, cfg)
    if not valid.all():
        vec[~valid] = np.nan
        sigma[~valid] = np.nan
    extras = {'lit_quadrants': lit_count, 'saturated_channel': code,
              'spot_x_mm': spot[:, 0].copy(), 'spot_y_mm': spot[:, 1].copy()}
    return DecodeResult(vec, flags, sigma, extras)


def _spot_vectors(spot: np.ndarray, cfg: QuadrantConfig) -> np.ndarray:
    """Return unit sun vectors (N, 3) from spot centres (frames.spot_to_vector, inlined)."""
    h = cfg.pinhole_height_mm
    px = spot[:, 0] - cfg.pinhole_offset_x_mm
    py = spot[:, 1] - cfg.pinhole_offset_y_mm
    inv = 1.0 / np.sqrt(px * px + py * py + h * h)
    vec = np.empty((spot.shape[0], 3))
    vec[:, 0] = -px * inv
    vec[:, 1] = -py * inv
    vec[:, 2] = h * inv
    return vec


def _decode_rows(raw: np.ndarray, cfg: QuadrantConfig) -> DecodeResult:
    """Decode a few rows with the scalar twin; a row it cannot take goes through arrays."""
    n = raw.shape[0]
    vec = np.empty((n, 3))
    flags = np.empty(n, np.uint32)
    sigma = np.empty(n)
    lit = np.empty(n, np.int64)
    code = np.empty(n, np.int64)
    sx = np.empty(n)
    sy = np.empty(n)
    for i in range(n):
        row = _decode_row(raw[i].tolist(), cfg)
        if row is None:
            one = _decode_chunk(raw[i:i + 1], cfg)
            vec[i], flags[i], sigma[i] = one.vector[0], one.flags[0], one.sigma_deg[0]
            lit[i], code[i] = one.extras['lit_quadrants'][0], one.extras['saturated_channel'][0]
            sx[i], sy[i] = one.extras['spot_x_mm'][0], one.extras['spot_y_mm'][0]
        else:
            vec[i], flags[i], sigma[i], lit[i], code[i], sx[i], sy[i] = row
    return DecodeResult(vec, flags, sigma, {'lit_quadrants': lit, 'saturated_channel': code,
                                            'spot_x_mm': sx, 'spot_y_mm': sy})


def _decode_row(raw: list, cfg: QuadrantConfig):
    """Twin of :func:`_decode_chunk` for one row (list of 4 floats), or None (use arrays).

    Returns (vector (3,), flags, sigma_deg, lit count, saturated code, spot x, spot y).
    """
    if not all(math.isfinite(v) for v in raw):
        return None                               # BAD_INPUT: the array path flags it
    u = [raw[k] - cfg.dark_offset_v[k] for k in range(4)] if any(
        d != 0.0 for d in cfg.dark_offset_v) else raw
    sig = cfg.effective_sigma_v
    neg_limit = -(5.0 * sig + 2.0 * cfg.lsb_v + 1e-6)
    if min(min(u[0], u[1]), min(u[2], u[3])) < neg_limit:
        return None
    if cfg.adc_bits > 0 and (max(max(raw[0], raw[1]), max(raw[2], raw[3]))
                             > cfg.full_scale_v + 2.0 * cfg.lsb_v + 1e-6):
        return None
    total = (u[0] + u[1]) + (u[2] + u[3])
    if not total > 0.0:
        return None
    flags = 0
    if total < cfg.sun_presence_v:
        flags |= int(Flag.NO_SUN)
    thr = max(cfg.lit_fraction * total, 0.0)
    lit = sum(1 for v in u if v > thr)
    if lit < cfg.min_lit_quadrants:
        flags |= int(Flag.TOO_FEW_LIT)
    level = cfg.u_sat_v - saturation_margin_v(cfg)
    sat = [v >= level for v in u]
    n_sat = sum(sat)
    code = -1 if n_sat == 0 else (sat.index(True) if n_sat == 1 else SEVERAL)
    method = cfg.saturation_method
    max_ok = {'none': 0, 'paper': 1, 'censored': 2}[method]
    if n_sat > max_ok:
        flags |= int(Flag.SATURATED_UNCORRECTABLE)
    elif n_sat > 0:
        flags |= int(Flag.SATURATED_COMPENSATED)
    nan3 = (math.nan, math.nan, math.nan)
    if flags & int(INVALID):
        return nan3, flags, math.nan, lit, code, math.nan, math.nan
    if method == 'paper' and n_sat > 0:
        k = cfg.crosstalk_k
        lost = (cfg.u_max_v - (((u[0] + u[1]) + u[2]) + u[3])) / (1.0 - k)
        comp = list(u)
        comp[code] += lost
        for j in NEIGHBOURS[code]:
            comp[j] -= 0.5 * k * lost
        leak = [max(u[j] - comp[j], 0.0) for j in range(4)]
        u_read = u
        u = comp
    else:
        leak = [0.0, 0.0, 0.0, 0.0]
        u_read = u
    censored = method == 'censored' and n_sat > 0
    if cfg.decoder_method == 'forward' or censored:
        u_sat = math.inf if (method == 'paper' and not censored) else cfg.u_sat_v
        out = _forward_row(u, cfg, censored, u_sat)
    else:
        out = _poly_row(u, cfg)
        if _calibration_mismatch(cfg):
            flags |= int(Flag.NOT_CALIBRATED)
    if out is None:
        return None
    x, y, sigma = out
    if not fit_checks_row(u, x, y, sigma, censored, cfg, MODEL_TOLERANCE[cfg.decoder_method],
                          intensity_from_u_max(cfg), leak, LEAK_UNCERTAINTY, sat, FAR_SIDES,
                          FAR_TOTAL_TOLERANCE, CORNER_SIGNS, u_read):
        flags |= int(Flag.OUT_OF_FINE_FOV)
    if flags & int(INVALID):
        return nan3, flags, math.nan, lit, code, x, y
    h = cfg.pinhole_height_mm
    px = x - cfg.pinhole_offset_x_mm
    py = y - cfg.pinhole_offset_y_mm
    inv = 1.0 / math.sqrt(px * px + py * py + h * h)
    return (-px * inv, -py * inv, h * inv), flags, sigma, lit, code, x, y


def _poly_row(u, cfg: QuadrantConfig):
    """Twin of :func:`_poly_decode` for one row: (x, y, sigma_deg) or None."""
    if any(g != 1.0 for g in cfg.channel_gain):
        u = [u[k] / cfg.channel_gain[k] for k in range(4)]
    spot = polynomial_spot_row(u, cfg, cfg.decoder_method == 'polynomial_gaps',
                               GAP_ITERATIONS, GAP_RELAXATION)
    if spot is None:
        return None
    x0, y0 = ratios_row(u)
    k = 2.0 * cfg.effective_sigma_v / ((u[0] + u[1]) + (u[2] + u[3]))
    sx = poly_slope_row(x0, cfg.poly_x) * k * math.sqrt(1.0 + x0 * x0)
    sy = poly_slope_row(y0, cfg.poly_y) * k * math.sqrt(1.0 + y0 * y0)
    return spot[0], spot[1], angle_sigma_row(spot[0], spot[1], sx * sx, 0.0, sy * sy, cfg)


def _forward_row(u, cfg: QuadrantConfig, fixed: bool, u_sat_v: float):
    """Twin of :func:`_forward` for one row: (x, y, sigma_deg) or None."""
    half = fine_fov_half_width_mm(cfg.radius_mm, cfg.gap_mm) - _START_MARGIN_MM
    ug = [u[k] / cfg.channel_gain[k] for k in range(4)]
    start = polynomial_spot_row(ug, cfg, False, 0, 0.0)
    x0, y0 = (min(max(v, -half), half) for v in start)
    x0 = x0 if math.isfinite(x0) else 0.0
    y0 = y0 if math.isfinite(y0) else 0.0
    total = unit_sum_row(x0, y0, cfg)
    if total is None:
        return None
    if fixed:
        i0 = intensity_from_u_max(cfg)
    else:
        i0 = ((u[0] + u[1]) + (u[2] + u[3])) / total if total > 0.0 else 1.0
    source = source_offsets_mm(cfg)
    n_iter = max(1, cfg.iterations + (_CENSORED_EXTRA_ITERATIONS if fixed else 0))
    n_point = max(0, n_iter - FULL_MODEL_ITERATIONS) if source[0].shape[0] > 1 else 0
    row = fit_row(u, x0, y0, i0, cfg, fixed, n_iter, n_point, source, u_sat_v, MAX_STEP_MM)
    if row is None:
        return None
    x, y, _, cov, _ = row
    var = cfg.effective_sigma_v ** 2
    return x, y, angle_sigma_row(x, y, cov[0][0] * var, cov[0][1] * var, cov[1][1] * var, cfg)
