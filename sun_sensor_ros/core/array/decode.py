# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Decoder of the DESCENT array sun sensor: raw codes of both arrays -> sun vectors.

Per axis (vectorised over the batch, :func:`decode_axis`):

1. codes -> mean of the reads -> dead-pixel fill -> 0.5 threshold -> single-pixel anomaly
   removal -> edges (:mod:`sun_sensor_ros.core.array.edges`).
2. Identification: each of two anchor edges (the first and the last seen) is assumed in
   turn to be each mask edge of its type; the anchor then fixes ``T = tan(alpha)`` (eq. 1-2
   with the wall of :func:`~sun_sensor_ros.core.array.mask.edge_tan`) and the mask predicts
   every edge. The hypothesis with the fewest unexplained observed edges plus missing
   predicted edges (within ``decoder.match_tolerance_mm``) wins; two winners that label the
   edges differently are AMBIGUOUS. The default mask keeps every alias at least 0.47 mm
   away (docs/array_mask_design.md), far above the tolerance.
3. Combination of all matched edges: ``intersect`` (1-bit: each edge confines ``T`` to an
   interval one pixel pitch wide; the intersection's midpoint), weighted sub-pixel mean
   (multi-bit), ``average`` (plain mean of per-edge angles) or ``center_slit`` (the paper).
   Edges whose constraints disagree are dropped (EDGES_REJECTED) or the readout is
   flagged EDGES_DISAGREE.
4. Per-side linear calibration ``theta_cal = alpha * theta + beta`` (eq. 3-4).

Both axes then form the sun vector (:func:`~sun_sensor_ros.core.frames.angles_to_vector`)
and readouts jumping more than ``decoder.jump_limit_deg`` against the previous accepted
one are rejected (OUTLIER_REJECTED, the paper's 10 deg rule) in :class:`ArrayDecoder`.
"""

from dataclasses import dataclass
import math
from typing import Dict, Optional, Tuple

import numpy as np

from sun_sensor_ros.core.array.config import ArrayConfig, SideCalibration
from sun_sensor_ros.core.array.edges import codes_to_values, find_edges, threshold_lit
from sun_sensor_ros.core.array.identify import identify_edges
from sun_sensor_ros.core.array.mask import AxisGeometry, edge_tan
from sun_sensor_ros.core.array.single import FastPath
from sun_sensor_ros.core.flags import Flag, INVALID
from sun_sensor_ros.core.frames import angles_to_vector
from sun_sensor_ros.core.result import DecodeResult
from sun_sensor_ros.errors import InputError

__all__ = [
    'ArrayDecoder',
    'AxisResult',
    'JumpHistory',
    'apply_calibration',
    'decode_array',
    'decode_axis',
]

_CHUNK = 2048
_SIGMA_FLOOR_DEG = 0.003
_INV = np.uint32(int(INVALID))
_READOUT = np.uint32(Flag.READOUT_ERROR)
_AMBIGUOUS = np.uint32(Flag.AMBIGUOUS)
_REJECTED = np.uint32(Flag.EDGES_REJECTED)
_DISAGREE = np.uint32(Flag.EDGES_DISAGREE)
_OUT_OF_FOV = np.uint32(Flag.OUT_OF_FOV)
_DEAD_MASKED = np.uint32(Flag.DEAD_PIXELS_MASKED)


@dataclass
class AxisResult:
    """Decoded angles of one axis for N frames (deg; NaN where invalid).

    ``flags`` (N,) uint32, ``n_edges`` (N,) matched edges used, ``lit`` (N,) lit pixels.
    """

    angle_deg: np.ndarray
    raw_angle_deg: np.ndarray
    sigma_deg: np.ndarray
    flags: np.ndarray
    n_edges: np.ndarray
    lit: np.ndarray


def apply_calibration(theta_deg: np.ndarray, cal: SideCalibration) -> np.ndarray:
    """Per-side linear calibration (eq. 3-4): ``alpha * theta + beta``, side by sign."""
    th = np.asarray(theta_deg, dtype=np.float64)
    return np.where(th < 0.0, cal.alpha_neg * th + cal.beta_neg_deg,
                    cal.alpha_pos * th + cal.beta_pos_deg)


def _centre_slit(geom: AxisGeometry) -> int:
    e = geom.edges_mm
    return int(np.argmin(np.abs(0.5 * (e[0::2] + e[1::2]))))


def _combine(geom: AxisGeometry, cfg: ArrayConfig, labels: np.ndarray, lo_mm: np.ndarray,
             hi_mm: np.ndarray, est_mm: np.ndarray, subpix: np.ndarray
             ) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Combine the matched edges of each frame into ``T``.

    Returns ``(tan, sigma_deg, n_used, rejected, disagree)``, each (N,).
    """
    n, e = labels.shape
    m = labels >= 0
    lab = np.where(m, labels, 0)
    t_lo = edge_tan(geom, lab, hi_mm)
    t_hi = edge_tan(geom, lab, lo_mm)
    t_mid = edge_tan(geom, lab, est_mm)
    thr_deg = cfg.edge_disagreement_deg
    method = cfg.method
    multi = cfg.readout_bits > 1 and method in ('auto', 'intersect')
    rejected = np.zeros(n, bool)
    if method == 'center_slit':
        c = _centre_slit(geom)
        m = m & ((labels == 2 * c) | (labels == 2 * c + 1))
    if method in ('average', 'center_slit'):
        ang = np.degrees(np.arctan(t_mid))
        k = m.sum(axis=1)
        with np.errstate(invalid='ignore', divide='ignore'):
            mean = np.where(m, ang, 0.0).sum(axis=1) / k
            spread = np.sqrt(np.where(m, (ang - mean[:, None]) ** 2, 0.0).sum(axis=1)
                             / np.maximum(k - 1, 1))
            q = np.degrees(np.arctan(t_hi) - np.arctan(t_lo))
            qm = np.where(m, q, 0.0).sum(axis=1) / k
        sigma = np.maximum(qm / math.sqrt(12.0) / np.sqrt(np.maximum(k, 1)),
                           _SIGMA_FLOOR_DEG)
        disagree = (k > 1) & (spread > max(thr_deg, 0.0) + 2.0 * np.nan_to_num(qm))
        return np.tan(np.radians(mean)), sigma, k, rejected, disagree
    if multi:
        return _combine_weighted(geom, cfg, m, lab, t_mid, t_lo, t_hi, subpix)
    tan, width, deficit = _intersect(m, t_lo, t_hi)
    bad = deficit > thr_deg
    disagree = np.zeros(n, bool)
    if bad.any():
        # drop the edges whose interval misses the median edge angle, then retry
        idx = np.nonzero(bad)[0]
        med = np.nanmedian(np.where(m[idx], t_mid[idx], np.nan), axis=1)
        tol_t = np.radians(thr_deg) * (1.0 + med ** 2)
        keep = m[idx] & (t_lo[idx] - tol_t[:, None] <= med[:, None]) & (
            t_hi[idx] + tol_t[:, None] >= med[:, None])
        t2, w2, d2 = _intersect(keep, t_lo[idx], t_hi[idx])
        ok = (d2 <= thr_deg) & (keep.sum(axis=1) >= cfg.min_edges)
        m[idx] = np.where(ok[:, None], keep, m[idx])
        tan[idx] = np.where(ok, t2, tan[idx])
        width[idx] = np.where(ok, w2, width[idx])
        deficit[idx] = np.where(ok, d2, deficit[idx])
        rejected[idx] = ok
        disagree[idx] = ~ok
    sigma = np.maximum(np.maximum(width, 0.0) / math.sqrt(12.0), 0.5 * deficit)
    return tan, np.maximum(sigma, _SIGMA_FLOOR_DEG), m.sum(axis=1), rejected, disagree


def _intersect(m: np.ndarray, t_lo: np.ndarray, t_hi: np.ndarray
               ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Midpoint tan, width (deg) and deficit (deg, > 0 when empty) of interval intersections."""
    lo = np.where(m, t_lo, -np.inf).max(axis=1)
    hi = np.where(m, t_hi, np.inf).min(axis=1)
    with np.errstate(invalid='ignore'):
        a_lo = np.degrees(np.arctan(lo))
        a_hi = np.degrees(np.arctan(hi))
        tan = np.tan(np.radians(0.5 * (a_lo + a_hi)))
    width = a_hi - a_lo
    deficit = np.where(np.isfinite(width), np.maximum(-width, 0.0), 0.0)
    return tan, width, deficit


def _combine_weighted(geom: AxisGeometry, cfg: ArrayConfig, m: np.ndarray, lab: np.ndarray,
                      t_mid: np.ndarray, t_lo: np.ndarray, t_hi: np.ndarray,
                      subpix: np.ndarray
                      ) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Weighted mean of sub-pixel edge tangents (weight ~ H^2 / sigma_u^2).

    Edges without a sub-pixel estimate (next to dead pixels, array ends) keep their 1-bit
    interval midpoint with a small weight. Outliers (more than the disagreement threshold
    from the weighted median) are dropped.
    """
    h = geom.mask_height_mm
    ht = h + geom.mask_thickness_mm
    wall = np.where((t_mid >= 0) == ((lab % 2) == 0), h, ht)
    w = wall ** 2 * np.where(subpix, 1.0, 0.02)
    ang = np.degrees(np.arctan(t_mid))
    thr = max(cfg.edge_disagreement_deg, 0.05)

    def mean_of(mask: np.ndarray) -> np.ndarray:
        ww = np.where(mask, w, 0.0)
        with np.errstate(invalid='ignore', divide='ignore'):
            return (ww * np.where(mask, ang, 0.0)).sum(axis=1) / ww.sum(axis=1)

    mean = mean_of(m)
    dev = np.abs(ang - mean[:, None])
    out = m & (dev > thr)
    rejected = np.zeros(m.shape[0], bool)
    if out.any():
        rows = np.nonzero(out.any(axis=1))[0]
        med = np.nanmedian(np.where(m[rows], ang[rows], np.nan), axis=1)
        keep = m[rows] & (np.abs(ang[rows] - med[:, None]) <= thr)
        m = m.copy()
        m[rows] = keep
        mean = mean_of(m)
        rejected[rows] = True
    k = m.sum(axis=1)
    ww = np.where(m, w, 0.0)
    with np.errstate(invalid='ignore', divide='ignore'):
        var = (ww * np.where(m, (ang - mean[:, None]) ** 2, 0.0)).sum(axis=1) / ww.sum(axis=1)
    sigma = np.maximum(np.sqrt(var / np.maximum(k - 1, 1)), _SIGMA_FLOOR_DEG)
    disagree = (k < cfg.min_edges) & rejected
    rejected &= ~disagree
    return np.tan(np.radians(mean)), sigma, k, rejected, disagree


def decode_axis(codes: object, geom: AxisGeometry, cfg: ArrayConfig,
                dead: Tuple[int, ...] = (), cal: Optional[SideCalibration] = None
                ) -> AxisResult:
    """Decode one array: codes (N, P) or (N, R, P) -> per-axis angles (N,) in deg.

    Flags set here: BAD_INPUT, READOUT_ERROR (no edges although lit, too many edges, or a
    pattern no hypothesis explains), AMBIGUOUS, EDGES_REJECTED, EDGES_DISAGREE,
    DEAD_PIXELS_MASKED (a dead pixel touched a used edge), OUT_OF_FOV (|angle| beyond
    ``decoder.fov_deg``). Dark arrays (fewer than ``thresholds.min_lit_pixels`` lit) get
    no flag but ``lit`` below the threshold; :func:`decode_array` turns them into NO_SUN /
    OUT_OF_FOV.
    """
    res = _decode_uncalibrated(codes, geom, cfg, dead)
    return _calibrated(res, cal)


def _calibrated(res: AxisResult, cal: Optional[SideCalibration]) -> AxisResult:
    """Apply the per-side calibration (eq. 3-4) to the angles and sigmas of ``res``."""
    angle, sigma = res.angle_deg, res.sigma_deg
    raw = angle.copy()
    if cal is not None and not cal.is_identity:
        angle = apply_calibration(angle, cal)
        sigma = sigma * np.where(angle < 0, cal.alpha_neg, cal.alpha_pos)
    return AxisResult(angle_deg=angle, raw_angle_deg=raw, sigma_deg=sigma, flags=res.flags,
                      n_edges=res.n_edges, lit=res.lit)


def _decode_uncalibrated(codes: object, geom: AxisGeometry, cfg: ArrayConfig,
                         dead: Tuple[int, ...]) -> AxisResult:
    """:func:`decode_axis` before the calibration (``raw_angle_deg`` unset)."""
    values, bad, _ = codes_to_values(codes, geom.pixel_count, cfg.max_code)
    n = values.shape[0]
    flags = np.where(bad, np.uint32(Flag.BAD_INPUT), np.uint32(0)).astype(np.uint32)
    angle = np.full(n, np.nan)
    sigma = np.full(n, np.nan)
    n_edges = np.zeros(n, np.int64)
    lit = threshold_lit(values, cfg.threshold, dead, cfg.remove_single_pixel)
    n_lit = np.where(bad, 0, lit.sum(axis=1))
    work = np.nonzero(~bad & (n_lit >= cfg.min_lit_pixels))[0]
    max_e = 2 * geom.n_slits + 4
    # Sums over a frame's edges (weighted, average, centre-slit combinations) round
    # differently with the padded width, so those pad to a fixed width: a frame then
    # decodes to the same bits alone as in any batch. The 1-bit intersection uses only
    # minima, maxima and counts, which padding cannot change: it keeps the narrower width.
    fixed = cfg.readout_bits > 1 or cfg.method not in ('auto', 'intersect')
    for s in range(0, work.size, _CHUNK):
        idx = work[s:s + _CHUNK]
        vals = values[idx] if cfg.readout_bits > 1 else None
        es = find_edges(lit[idx], geom, max_e, dead, vals, fixed_width=fixed)
        # flags as sums of condition * bit (one operation per condition)
        f = ((es.count == 0) | (es.count > max_e)) * _READOUT
        labels, cost, amb = identify_edges(geom, es.kind, es.est_mm, es.count,
                                           cfg.match_tolerance_mm)
        matched = labels >= 0
        n_match = matched.sum(axis=1)
        f |= amb * _AMBIGUOUS
        f |= ((cost > 2) | (n_match < cfg.min_edges)) * _READOUT
        tan, sig, used, rejected, disagree = _combine(geom, cfg, labels, es.lo_mm, es.hi_mm,
                                                      es.est_mm, es.subpix)
        f |= ((cost > 0) | rejected) * _REJECTED
        f |= disagree * _DISAGREE
        a = np.degrees(np.arctan(tan))
        finite = np.isfinite(a)
        out_fov = finite & (np.abs(a) > cfg.fov_deg)
        if cfg.method == 'center_slit':
            out_fov |= used == 0
        f |= out_fov * _OUT_OF_FOV
        f |= (es.near_dead & matched).any(axis=1) * _DEAD_MASKED
        f |= ~finite * _READOUT
        good = (f & _INV) == 0
        angle[idx] = np.where(good, a, np.nan)
        sigma[idx] = np.where(good, sig, np.nan)
        n_edges[idx] = np.where(good, used, 0)
        flags[idx] |= f
    return AxisResult(angle_deg=angle, raw_angle_deg=angle, sigma_deg=sigma, flags=flags,
                      n_edges=n_edges, lit=n_lit)


def _decode_both(codes_x: object, codes_y: object, cfg: ArrayConfig
                 ) -> Tuple[AxisResult, AxisResult]:
    """Decode both arrays; in one stacked batch when they share geometry and dead pixels.

    Every step is per frame (fixed edge width, see :func:`find_edges`), so stacking only
    halves the per-call overhead that dominates small batches (a node's single frame).
    """
    if (cfg.x == cfg.y and tuple(cfg.dead_pixels_x) == tuple(cfg.dead_pixels_y)
            and isinstance(codes_x, np.ndarray) and isinstance(codes_y, np.ndarray)
            and codes_x.shape == codes_y.shape and codes_x.dtype == codes_y.dtype
            and codes_x.ndim in (2, 3)):
        n = codes_x.shape[0]
        both = _decode_uncalibrated(np.concatenate([codes_x, codes_y]), cfg.x, cfg,
                                    cfg.dead_pixels_x)
        halves = [AxisResult(*(getattr(both, f)[sl] for f in _AXIS_FIELDS))
                  for sl in (slice(0, n), slice(n, 2 * n))]
        return (_calibrated(halves[0], cfg.calibration_x),
                _calibrated(halves[1], cfg.calibration_y))
    return (decode_axis(codes_x, cfg.x, cfg, cfg.dead_pixels_x, cfg.calibration_x),
            decode_axis(codes_y, cfg.y, cfg, cfg.dead_pixels_y, cfg.calibration_y))


_AXIS_FIELDS = ('angle_deg', 'raw_angle_deg', 'sigma_deg', 'flags', 'n_edges', 'lit')


@dataclass
class JumpHistory:
    """State of the jump rejection: last accepted angles (deg) and pending jumps."""

    last_deg: Optional[Tuple[float, float]] = None
    pending: Tuple[Tuple[float, float], ...] = ()


def _reject_jumps(ax: np.ndarray, ay: np.ndarray, valid: np.ndarray, limit: float,
                  confirm: int, hist: JumpHistory) -> Tuple[np.ndarray, JumpHistory]:
    """Return (N,) bool rejected and the new history (paper: > 10 deg jump = outlier).

    A readout is rejected when either axis differs from the last accepted readout by more
    than ``limit``; ``confirm`` consecutive rejected readouts that agree with each other
    within ``limit`` are taken as a real attitude change and re-seed the history.
    """
    n = ax.size
    rejected = np.zeros(n, bool)
    vi = np.nonzero(valid)[0]
    if limit <= 0 or vi.size == 0:
        if limit <= 0 and vi.size:
            return rejected, JumpHistory((float(ax[vi[-1]]), float(ay[vi[-1]])), ())
        return rejected, hist
    # fast path: no jump anywhere in the chain of valid readouts
    px = np.concatenate([[np.nan if hist.last_deg is None else hist.last_deg[0]], ax[vi]])
    py = np.concatenate([[np.nan if hist.last_deg is None else hist.last_deg[1]], ay[vi]])
    with np.errstate(invalid='ignore'):
        jump = np.maximum(np.abs(np.diff(px)), np.abs(np.diff(py))) > limit
    if not hist.pending and not jump.any():
        return rejected, JumpHistory((float(ax[vi[-1]]), float(ay[vi[-1]])), ())
    last = hist.last_deg
    pending = list(hist.pending)
    for i in vi:
        cur = (float(ax[i]), float(ay[i]))
        if last is None or max(abs(cur[0] - last[0]), abs(cur[1] - last[1])) <= limit:
            last = cur
            pending = []
            continue
        if pending and max(abs(cur[0] - pending[-1][0]),
                           abs(cur[1] - pending[-1][1])) > limit:
            pending = []
        pending.append(cur)
        if len(pending) >= confirm:
            last = cur
            pending = []
            continue
        rejected[i] = True
    return rejected, JumpHistory(last, tuple(pending))


def _check_batch(codes_x: object, codes_y: object) -> None:
    nx = np.shape(codes_x)[0] if np.ndim(codes_x) else 1
    ny = np.shape(codes_y)[0] if np.ndim(codes_y) else 1
    if nx != ny:
        raise InputError('codes_y', f'{ny} frames for {nx} frames of codes_x')


def decode_array(codes_x: object, codes_y: object, cfg: ArrayConfig,
                 history: Optional[JumpHistory] = None
                 ) -> Tuple[DecodeResult, JumpHistory]:
    """Decode N frames of both arrays (in time order) into sun vectors.

    ``codes_x`` / ``codes_y``: (N, P) or (N, R, P) raw codes ``0 .. 2^bits - 1``. Returns the
    :class:`DecodeResult` (vector (N, 3), flags, sigma_deg = 1-sigma angle error of the
    vector, extras ``edges_x``, ``edges_y`` (N,) matched edges used, ``angle_x_deg``,
    ``angle_y_deg`` (calibrated), ``raw_angle_x_deg``, ``raw_angle_y_deg`` (before eq.
    3-4), ``sigma_x_deg``, ``sigma_y_deg``) and the updated jump history. Raises
    :class:`InputError` only when the two arrays hold different numbers of frames; every
    other bad input is flagged per frame.
    """
    _check_batch(codes_x, codes_y)
    hist = history if history is not None else JumpHistory()
    rx, ry = _decode_both(codes_x, codes_y, cfg)
    flags = rx.flags | ry.flags
    dark_x = rx.lit < cfg.min_lit_pixels
    dark_y = ry.lit < cfg.min_lit_pixels
    bad = (flags & np.uint32(Flag.BAD_INPUT)) != 0
    flags[dark_x & dark_y & ~bad] |= np.uint32(Flag.NO_SUN)
    flags[(dark_x ^ dark_y) & ~bad] |= np.uint32(Flag.OUT_OF_FOV)
    if cfg.calibration_status == 'uncalibrated':
        flags |= np.uint32(Flag.NOT_CALIBRATED)
    valid = (flags & _INV) == 0
    rejected, hist = _reject_jumps(rx.angle_deg, ry.angle_deg, valid, cfg.jump_limit_deg,
                                   cfg.jump_confirm, hist)
    flags[rejected] |= np.uint32(Flag.OUTLIER_REJECTED)
    valid &= ~rejected
    vec = angles_to_vector(np.radians(rx.angle_deg), np.radians(ry.angle_deg))
    vec[~valid] = np.nan
    sigma = np.where(valid, np.hypot(rx.sigma_deg, ry.sigma_deg), np.nan)
    extras: Dict[str, np.ndarray] = {
        'edges_x': np.where(valid, rx.n_edges, 0),
        'edges_y': np.where(valid, ry.n_edges, 0),
        'angle_x_deg': rx.angle_deg, 'angle_y_deg': ry.angle_deg,
        'raw_angle_x_deg': rx.raw_angle_deg, 'raw_angle_y_deg': ry.raw_angle_deg,
        'sigma_x_deg': rx.sigma_deg, 'sigma_y_deg': ry.sigma_deg,
    }
    return DecodeResult(vector=vec, flags=flags, sigma_deg=sigma, extras=extras), hist


class ArrayDecoder:
    """Stateful decoder: holds the jump-rejection history between calls (frames in order)."""

    def __init__(self, cfg: ArrayConfig) -> None:
        """Create a decoder for ``cfg`` with an empty history."""
        self.cfg = cfg
        self.history = JumpHistory()
        self._fast = FastPath(cfg) if FastPath.supported(cfg) else None

    def decode(self, codes_x: object, codes_y: object) -> DecodeResult:
        """Decode N frames (see :func:`decode_array`) and keep the history.

        Calls of at most ``single.ROW_MAX`` frames in a configuration the plain-Python
        twin supports run through it (same bits, a fraction of the per-call cost); it
        hands anything else back to the batch path.
        """
        if self._fast is not None:
            out = self._fast.decode(codes_x, codes_y, self.history.last_deg,
                                    self.history.pending)
            if out is not None:
                result, (last, pending) = out
                self.history = JumpHistory(last, pending)
                return result
        result, self.history = decode_array(codes_x, codes_y, self.cfg, self.history)
        return result

    def reset(self) -> None:
        """Forget the jump-rejection history (for example after a gap in the data)."""
        self.history = JumpHistory()
