# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Batch decoder of the quadrant sun sensor: raw channel volts -> sun vectors and flags.

Pipeline per sample (vectorised over the batch):

1. Input checks: shape (N, 4) (a single (4,) sample is accepted), finite values, no value
   more negative than the noise allows, none above the ADC full scale -> else BAD_INPUT.
2. Dark offset subtracted. Four-channel sum below ``thresholds.sun_presence_v`` -> NO_SUN.
   Fewer than ``thresholds.min_lit_quadrants`` channels above ``lit_fraction`` of the sum
   -> TOO_FEW_LIT.
3. Saturation: a channel within ``3 sigma + 1 LSB`` of ``saturation.u_sat_v`` is clipped.
   ``none``: flagged SATURATED_UNCORRECTABLE. ``paper``: one clipped channel is
   compensated by eq. 23-26 (SATURATED_COMPENSATED), more -> uncorrectable. ``censored``:
   one or two clipped channels are decoded by the forward-model fit with the clipping and
   crosstalk in the model and the intensity held at the value implied by ``u_max_v``
   (SATURATED_COMPENSATED); three or four -> uncorrectable.
4. Spot centre by the configured decoder: ``polynomial`` (eq. 1-2, 13-14),
   ``polynomial_gaps`` (eq. 3-14), ``forward`` (Gauss-Newton on the exact model,
   initialised by the polynomial). Spot outside ``|x|, |y| <= r - g/2`` (fewer than three
   lit elements, the paper's fine mode) -> OUT_OF_FINE_FOV.
5. Sun vector from the spot with the pinhole offset removed and the height h
   (:func:`sun_sensor_ros.core.frames.spot_to_vector`); NaN for invalid samples.
   ``sigma_deg``: forward fits from the fit covariance; polynomial methods from the ratio
   noise propagated through the polynomial slope (both with the configured noise and the
   ADC rounding). The polynomial methods add NOT_CALIBRATED while
   ``calibration.status`` is 'uncalibrated'.
"""

import math
from typing import Tuple

import numpy as np

from sun_sensor_ros.core.flags import Flag, INVALID
from sun_sensor_ros.core.frames import spot_to_vector
from sun_sensor_ros.core.quadrant.config import QuadrantConfig
from sun_sensor_ros.core.quadrant.forward import fit_forward, model_signals
from sun_sensor_ros.core.quadrant.geometry import fine_fov_half_width_mm, quadrant_areas
from sun_sensor_ros.core.quadrant.polynomial import (eval_odd_polynomial_derivative,
                                                     polynomial_spot)
from sun_sensor_ros.core.quadrant.ratios import ratio_sigma, ratios
from sun_sensor_ros.core.quadrant.saturation import (detect_saturation, paper_compensation,
                                                     saturated_channel_code)
from sun_sensor_ros.core.result import DecodeResult
from sun_sensor_ros.errors import InputError

__all__ = ['angle_sigma_deg', 'decode_quadrant', 'nominal_intensity_v', 'saturation_margin_v']


def saturation_margin_v(cfg: QuadrantConfig) -> float:
    """Distance below U_sat (V) from which a channel counts as clipped: 3 sigma + 1 LSB."""
    return 3.0 * cfg.effective_sigma_v + cfg.lsb_v + 1e-9


def nominal_intensity_v(cfg: QuadrantConfig) -> float:
    """Forward-model intensity (V) whose normal-incidence four-channel sum is ``u_max_v``."""
    r = cfg.radius_mm
    a = quadrant_areas(np.array([cfg.pinhole_offset_mm]), r, cfg.element_size_mm, cfg.gap_mm)
    frac = float((a[0] * np.asarray(cfg.channel_gain)).sum() / (math.pi * r * r))
    return cfg.u_max_v / frac if frac > 0 else math.nan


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


def _poly_spot(u: np.ndarray, cfg: QuadrantConfig) -> np.ndarray:
    gains = np.asarray(cfg.channel_gain)[None, :]
    geom = ((cfg.radius_mm, cfg.element_size_mm, cfg.gap_mm)
            if cfg.decoder_method == 'polynomial_gaps' else None)
    return polynomial_spot(u / gains, cfg.poly_x, cfg.poly_y, geom, cfg.k_g)


def _poly_sigma(u: np.ndarray, spot: np.ndarray, cfg: QuadrantConfig) -> np.ndarray:
    x0, y0 = ratios(u)
    rx, ry = ratio_sigma(u, cfg.effective_sigma_v)
    cov = np.zeros((u.shape[0], 2, 2))
    cov[:, 0, 0] = (eval_odd_polynomial_derivative(x0, cfg.poly_x) * rx) ** 2
    cov[:, 1, 1] = (eval_odd_polynomial_derivative(y0, cfg.poly_y) * ry) ** 2
    return angle_sigma_deg(spot, cov, cfg)


def _forward(u: np.ndarray, cfg: QuadrantConfig, fixed: np.ndarray, u_sat_v: float
             ) -> Tuple[np.ndarray, np.ndarray]:
    """Forward fit of rows ``u``; returns (spot (n, 2), sigma_deg (n,))."""
    gains = np.asarray(cfg.channel_gain)[None, :]
    spot0 = polynomial_spot(u / gains, cfg.poly_x, cfg.poly_y)
    unit, _ = model_signals(spot0, np.ones(u.shape[0]), cfg, math.inf, False)
    with np.errstate(invalid='ignore', divide='ignore'):
        i0 = u.sum(axis=1) / unit.sum(axis=1)
    i0 = np.where(fixed, nominal_intensity_v(cfg), i0)
    fit = fit_forward(u, spot0, i0, cfg, fixed, u_sat_v=u_sat_v)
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
    flags = np.zeros(n, np.uint32)
    if not shape_ok:
        return _empty(n, flags | np.uint32(Flag.BAD_INPUT))
    if n == 0:
        return _empty(0, flags)
    u = raw - np.asarray(cfg.dark_offset_v)[None, :]
    sig = cfg.effective_sigma_v
    neg_limit = -(5.0 * sig + 2.0 * cfg.lsb_v + 1e-6)
    bad = ~np.isfinite(raw).all(axis=1)
    with np.errstate(invalid='ignore'):
        bad |= (u < neg_limit).any(axis=1)
        if cfg.adc_bits > 0:
            bad |= (raw > cfg.full_scale_v + 2.0 * cfg.lsb_v + 1e-6).any(axis=1)
    flags[bad] |= np.uint32(Flag.BAD_INPUT)
    u = np.where(np.isfinite(u), u, 0.0)
    total = u.sum(axis=1)
    flags[~bad & (total < cfg.sun_presence_v)] |= np.uint32(Flag.NO_SUN)
    lit = (u > cfg.lit_fraction * np.maximum(total, 0.0)[:, None]) & (u > 0.0)
    lit_count = lit.sum(axis=1).astype(np.int64)
    flags[lit_count < cfg.min_lit_quadrants] |= np.uint32(Flag.TOO_FEW_LIT)

    sat = detect_saturation(u, cfg.u_sat_v, saturation_margin_v(cfg))
    n_sat = sat.sum(axis=1)
    code = saturated_channel_code(sat)
    method = cfg.saturation_method
    max_ok = {'none': 0, 'paper': 1, 'censored': 2}[method]
    flags[n_sat > max_ok] |= np.uint32(Flag.SATURATED_UNCORRECTABLE)
    flags[(n_sat > 0) & (n_sat <= max_ok)] |= np.uint32(Flag.SATURATED_COMPENSATED)

    todo = (flags & np.uint32(int(INVALID))) == 0
    spot = np.full((n, 2), np.nan)
    sigma = np.full(n, np.nan)
    sat_rows = todo & (n_sat > 0)
    if method == 'paper' and sat_rows.any():
        u = u.copy()
        u[sat_rows] = paper_compensation(u[sat_rows], code[sat_rows], cfg.crosstalk_k,
                                         cfg.u_max_v)
    censored = sat_rows if method == 'censored' else np.zeros(n, bool)
    plain = todo & ~censored
    if plain.any():
        if cfg.decoder_method == 'forward':
            # Paper-compensated rows are no longer clipped: fit the unsaturated model.
            u_sat = math.inf if method == 'paper' else cfg.u_sat_v
            spot[plain], sigma[plain] = _forward(u[plain], cfg, np.zeros(plain.sum(), bool),
                                                 u_sat)
        else:
            spot[plain] = _poly_spot(u[plain], cfg)
            sigma[plain] = _poly_sigma(u[plain], spot[plain], cfg)
            if cfg.calibration_status == 'uncalibrated':
                flags[plain] |= np.uint32(Flag.NOT_CALIBRATED)
    if censored.any():
        spot[censored], sigma[censored] = _forward(u[censored], cfg,
                                                   np.ones(censored.sum(), bool), cfg.u_sat_v)

    half = fine_fov_half_width_mm(cfg.radius_mm, cfg.gap_mm)
    with np.errstate(invalid='ignore'):
        outside = todo & ~((np.abs(spot) <= half).all(axis=1))
    flags[outside] |= np.uint32(Flag.OUT_OF_FINE_FOV)
    valid = (flags & np.uint32(int(INVALID))) == 0
    rel = spot - np.asarray(cfg.pinhole_offset_mm)[None, :]
    vec = np.full((n, 3), np.nan)
    vec[valid] = spot_to_vector(rel[valid], cfg.pinhole_height_mm)
    sigma[~valid] = np.nan
    extras = {'lit_quadrants': lit_count, 'saturated_channel': code,
              'spot_x_mm': spot[:, 0].copy(), 'spot_y_mm': spot[:, 1].copy()}
    return DecodeResult(vec, flags, sigma, extras)
