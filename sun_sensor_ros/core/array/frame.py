# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Compiled array decoder: one frame of one array, and the batch loop over frames.

Per axis and frame (:func:`_axis_frame`): codes -> mean of the reads -> dead-pixel fill ->
threshold -> single-pixel anomaly removal -> edges (:mod:`.edges`) -> sub-pixel positions
(multi-bit) -> identification (:mod:`.identify`) -> combination (:mod:`.combine`) ->
per-side calibration (eq. 3-4). Per frame (:data:`decode_frames`): both axes, NO_SUN /
OUT_OF_FOV from dark arrays, NOT_CALIBRATED, the jump rejection (:mod:`.jumps`, only with
stamps), the sun vector and its sigma. One message and a whole bag run the same loop, so
a frame decodes to the same bits alone and in any batch.

The entry point is a closure over the kernel fingerprint (see
:mod:`~sun_sensor_ros.core.array.fingerprint`); nothing compiles at import.
"""

import math
from typing import Callable, Tuple

from numba import njit
import numpy as np

from sun_sensor_ros.core.array.combine import combine_edges, edge_constraints
from sun_sensor_ros.core.array.edges import frame_edges, frame_lit, frame_subpixel, frame_values
from sun_sensor_ros.core.array.fingerprint import KERNEL_FINGERPRINT
from sun_sensor_ros.core.array.identify import identify_frame
from sun_sensor_ros.core.array.jumps import jump_step
from sun_sensor_ros.core.array.layout import (AF_ALPHA_NEG, AF_ALPHA_POS, AF_BETA_NEG, AF_BETA_POS,
                                              AF_H, AF_HALF, AF_HT, AF_PITCH, AF_WIDTH, AF_X0,
                                              AI_CALIBRATED, AI_CENTRE, AI_EDGES, AI_HAS_DEAD,
                                              CF_DISAGREE_DEG, CF_FOV_DEG, CF_GAP_S,
                                              CF_JUMP_LIMIT_DEG, CF_MAX_RATE_DEG_S, CF_THRESHOLD,
                                              CF_TOL_MM, CI_BITS, CI_CONFIRM, CI_MAX_CODE,
                                              CI_METHOD, CI_MIN_EDGES, CI_MIN_LIT,
                                              CI_NOT_CALIBRATED, CI_REMOVE_SINGLE, EXTRA_EDGES,
                                              METHOD_CENTER, OUT_ANGLE, OUT_EDGES, OUT_RAW,
                                              OUT_SIGMA)
from sun_sensor_ros.core.flags import Flag, INVALID

__all__ = ['AXIS_ROWS', 'calibrate_kernel', 'calibrated_deg', 'decode_frames']

_INVALID = int(INVALID)
_BAD_INPUT = int(Flag.BAD_INPUT)
_READOUT = int(Flag.READOUT_ERROR)
_AMBIGUOUS = int(Flag.AMBIGUOUS)
_REJECTED = int(Flag.EDGES_REJECTED)
_DISAGREE = int(Flag.EDGES_DISAGREE)
_OUT_OF_FOV = int(Flag.OUT_OF_FOV)
_DEAD_MASKED = int(Flag.DEAD_PIXELS_MASKED)
_NO_SUN = int(Flag.NO_SUN)
_NOT_CAL = int(Flag.NOT_CALIBRATED)
_OUTLIER = int(Flag.OUTLIER_REJECTED)

# Rows of the per-edge scratch arrays (float, int, bool), E = 2S + EXTRA_EDGES wide.
_F_LO, _F_HI, _F_EST, _F_TLO, _F_THI, _F_TMID, _F_ANG, _F_W, _F_BUF = range(9)
_I_KIND, _I_COL, _I_LAB = range(3)
_B_NEAR, _B_WIN, _B_SUB, _B_USE, _B_KEEP = range(5)

AxisOut = Tuple[float, float, float, int, int, int]
# Rows of the per-axis output ``axis_i`` (6, N): flags, matched edges used and lit pixels
# of each array, whatever the frame's validity (decode_axis reports them).
AXIS_ROWS = ('flags_x', 'flags_y', 'used_x', 'used_y', 'lit_x', 'lit_y')
_A_FLAGS, _A_USED, _A_LIT = (AXIS_ROWS.index(f'{k}_x') for k in ('flags', 'used', 'lit'))


@njit
def calibrated_deg(theta_deg: float, alpha_neg: float, beta_neg_deg: float,
                   alpha_pos: float, beta_pos_deg: float) -> float:
    """Per-side linear calibration (eq. 3-4): ``alpha * theta + beta``, side by sign."""
    if theta_deg < 0.0:
        return alpha_neg * theta_deg + beta_neg_deg
    return alpha_pos * theta_deg + beta_pos_deg


@njit(cache=True)
def calibrate_kernel(theta_deg: np.ndarray, cal: np.ndarray, out: np.ndarray) -> None:
    """:func:`calibrated_deg` of every ``theta_deg`` (M,) with ``cal`` = (a-, b-, a+, b+)."""
    for m in range(theta_deg.shape[0]):
        out[m] = calibrated_deg(theta_deg[m], cal[0], cal[1], cal[2], cal[3])


Scratch = Tuple[np.ndarray, ...]


@njit
def _scratch(p: int, n_mask: int) -> Scratch:
    """Work arrays of one frame, allocated once per call: pixels, per edge, per hypothesis."""
    e = n_mask + EXTRA_EDGES
    return (np.empty(p), np.empty(p, np.uint8), np.empty(p, np.uint8), np.empty(p + 1),
            np.empty((9, e)), np.zeros((3, e), np.int64), np.zeros((5, e), np.bool_),
            np.empty(n_mask), np.empty(n_mask), np.empty(n_mask, np.int64),
            np.empty((n_mask, e), np.int64), np.empty((n_mask, e)))


@njit
def _axis_frame(codes: np.ndarray, i: int, k: int, cf: np.ndarray, ci: np.ndarray,
                af: np.ndarray, ai: np.ndarray, edges: np.ndarray, x_mm: np.ndarray,
                source: np.ndarray, live_left: np.ndarray, live_right: np.ndarray,
                dead: np.ndarray, scratch: Scratch) -> Tuple[float, float, int, int, int]:
    """Decode array ``k`` (0 = X, 1 = Y) of frame ``i``, before the calibration.

    Returns ``(angle_deg, sigma_deg, flags, n_used, n_lit)``; angle and sigma are NaN and
    ``n_used`` 0 where an invalid flag is set. A dark array (fewer than
    ``thresholds.min_lit_pixels`` lit) gets no flag here (the frame decides).
    """
    values, raw, lit, cum, ef, ei, eb, pred, hyp_score, hyp_cost, hyp_lab, hyp_dist = scratch
    if frame_values(codes, i, ci[CI_MAX_CODE], values):
        return math.nan, math.nan, _BAD_INPUT, 0, 0
    n_lit = frame_lit(values, source[k], cf[CF_THRESHOLD], ci[CI_REMOVE_SINGLE] != 0, raw,
                      lit)
    if n_lit < ci[CI_MIN_LIT]:
        return math.nan, math.nan, 0, 0, n_lit
    n_mask = ai[k, AI_EDGES]
    e_mm = edges[k, :n_mask]
    e_max = n_mask + EXTRA_EDGES
    n = frame_edges(lit, x_mm[k], live_left[k], live_right[k], dead[k],
                    ai[k, AI_HAS_DEAD] != 0, e_max, ei[_I_KIND], ei[_I_COL], ef[_F_LO],
                    ef[_F_HI], ef[_F_EST], eb[_B_NEAR], eb[_B_WIN])
    if n == 0 or n > e_max:
        return math.nan, math.nan, _READOUT, 0, n_lit
    h, ht = af[k, AF_H], af[k, AF_HT]
    bits = ci[CI_BITS]
    eb[_B_SUB, :n] = False
    if bits > 1:
        frame_subpixel(values, ei[_I_KIND], ei[_I_COL], n, af[k, AF_X0], af[k, AF_PITCH],
                       af[k, AF_WIDTH], cum, ef[_F_EST], eb[_B_SUB], eb[_B_NEAR], eb[_B_WIN])
    labels = ei[_I_LAB]
    cost, ambiguous = identify_frame(e_mm, h, ht, af[k, AF_PITCH], af[k, AF_HALF],
                                     cf[CF_TOL_MM], ei[_I_KIND], ef[_F_EST], n, hyp_score,
                                     hyp_cost, hyp_lab, hyp_dist, pred, labels)
    min_edges = ci[CI_MIN_EDGES]
    f = _AMBIGUOUS if ambiguous else 0
    n_match = 0
    dead_used = False
    for q in range(n):
        if labels[q] >= 0:
            n_match += 1
            dead_used = dead_used or eb[_B_NEAR, q]
    if cost > 2 or n_match < min_edges:
        f |= _READOUT
    edge_constraints(e_mm, h, ht, labels, n, ef[_F_LO], ef[_F_HI], ef[_F_EST], ef[_F_TLO],
                     ef[_F_THI], ef[_F_TMID], eb[_B_USE])
    method = ci[CI_METHOD]
    tan, sigma, used, rejected, disagree = combine_edges(
        method, bits, ai[k, AI_CENTRE], labels, n, ef[_F_TLO], ef[_F_THI], ef[_F_TMID],
        eb[_B_SUB], eb[_B_USE], eb[_B_KEEP], h, ht, cf[CF_DISAGREE_DEG], min_edges,
        ef[_F_ANG], ef[_F_W], ef[_F_BUF])
    if cost > 0 or rejected:
        f |= _REJECTED
    if disagree:
        f |= _DISAGREE
    a = math.degrees(math.atan(tan))
    if (math.isfinite(a) and abs(a) > cf[CF_FOV_DEG]) or (method == METHOD_CENTER
                                                          and used == 0):
        f |= _OUT_OF_FOV
    if dead_used:
        f |= _DEAD_MASKED
    if not math.isfinite(a):
        f |= _READOUT
    if f & _INVALID:
        return math.nan, math.nan, f, 0, n_lit
    return a, sigma, f, used, n_lit


@njit
def _axis_calibrated(codes: np.ndarray, bad: bool, i: int, k: int, cf: np.ndarray,
                     ci: np.ndarray, af: np.ndarray, ai: np.ndarray, edges: np.ndarray,
                     x_mm: np.ndarray, source: np.ndarray, live_left: np.ndarray,
                     live_right: np.ndarray, dead: np.ndarray, scratch: Scratch) -> AxisOut:
    """:func:`_axis_frame` plus eq. 3-4: ``(angle, raw_angle, sigma, flags, n_used, n_lit)``.

    ``bad`` marks an array whose codes have a wrong shape (every frame BAD_INPUT).
    """
    if bad:
        return math.nan, math.nan, math.nan, _BAD_INPUT, 0, 0
    raw, sigma, f, used, n_lit = _axis_frame(codes, i, k, cf, ci, af, ai, edges, x_mm,
                                             source, live_left, live_right, dead, scratch)
    angle = raw
    if ai[k, AI_CALIBRATED]:
        angle = calibrated_deg(raw, af[k, AF_ALPHA_NEG], af[k, AF_BETA_NEG],
                               af[k, AF_ALPHA_POS], af[k, AF_BETA_POS])
        sigma *= af[k, AF_ALPHA_NEG] if angle < 0.0 else af[k, AF_ALPHA_POS]
    return angle, raw, sigma, f, used, n_lit


def _make_decode_frames(fingerprint: str) -> Callable[..., None]:
    """Build the batch entry point, a closure over ``fingerprint`` (its cache key)."""
    @njit(cache=True)
    def decode_frames(codes_x: np.ndarray, codes_y: np.ndarray, bad_x: bool, bad_y: bool,
                      stamps_ns: np.ndarray, use_stamps: bool, cf: np.ndarray,
                      ci: np.ndarray, af: np.ndarray, ai: np.ndarray, edges: np.ndarray,
                      x_mm: np.ndarray, source: np.ndarray, live_left: np.ndarray,
                      live_right: np.ndarray, dead: np.ndarray, int_fill: np.ndarray,
                      float_fill: np.ndarray, hist_f: np.ndarray, hist_i: np.ndarray,
                      vec: np.ndarray, flags: np.ndarray, sigma: np.ndarray,
                      out_i: np.ndarray, out_f: np.ndarray, axis_i: np.ndarray) -> None:
        """Decode N frames of both arrays, in order, into the output arrays.

        ``codes_x`` / ``codes_y`` (N, R, P) of one dtype; ``stamps_ns`` (N,) int64 used
        when ``use_stamps``; the tables of :class:`~.layout.KernelTables`; the jump
        history ``hist_f`` / ``hist_i`` (updated in place). Outputs: ``vec`` (N, 3),
        ``flags`` (N,) uint32, ``sigma`` (N,), ``out_i`` / ``out_f`` (rows of the status
        extras, :data:`~.layout.STATUS_EXTRAS`), ``axis_i`` (:data:`AXIS_ROWS`, N).
        """
        assert len(fingerprint) > 0       # keeps the fingerprint in the cache key
        scratch = _scratch(x_mm.shape[1], edges.shape[1])
        min_lit = ci[CI_MIN_LIT]
        for i in range(flags.shape[0]):
            ax, rx, sx, fx, nx, lx = _axis_calibrated(codes_x, bad_x, i, 0, cf, ci, af, ai,
                                                      edges, x_mm, source, live_left,
                                                      live_right, dead, scratch)
            ay, ry, sy, fy, ny, ly = _axis_calibrated(codes_y, bad_y, i, 1, cf, ci, af, ai,
                                                      edges, x_mm, source, live_left,
                                                      live_right, dead, scratch)
            for r, v in ((_A_FLAGS, fx), (_A_FLAGS + 1, fy), (_A_USED, nx),
                         (_A_USED + 1, ny), (_A_LIT, lx), (_A_LIT + 1, ly)):
                axis_i[r, i] = v
            f = fx | fy
            if not f & _BAD_INPUT:
                if lx < min_lit and ly < min_lit:
                    f |= _NO_SUN
                elif lx < min_lit or ly < min_lit:
                    f |= _OUT_OF_FOV
            if ci[CI_NOT_CALIBRATED]:
                f |= _NOT_CAL
            valid = (f & _INVALID) == 0
            if use_stamps and jump_step(valid, ax, ay, stamps_ns[i], cf[CF_JUMP_LIMIT_DEG],
                                        cf[CF_MAX_RATE_DEG_S], cf[CF_GAP_S], ci[CI_CONFIRM],
                                        hist_f, hist_i):
                f |= _OUTLIER
                valid = False
            flags[i] = f
            for r, v in ((OUT_ANGLE[0], ax), (OUT_ANGLE[1], ay), (OUT_RAW[0], rx),
                         (OUT_RAW[1], ry), (OUT_SIGMA[0], sx), (OUT_SIGMA[1], sy)):
                out_f[r, i] = v
            out_i[OUT_EDGES[0], i] = nx if valid else int_fill[OUT_EDGES[0]]
            out_i[OUT_EDGES[1], i] = ny if valid else int_fill[OUT_EDGES[1]]
            if f & _BAD_INPUT:
                out_f[:, i] = float_fill
            if valid:
                tx = math.tan(math.radians(ax))
                ty = math.tan(math.radians(ay))
                norm = math.sqrt(tx * tx + ty * ty + 1.0)
                vec[i, 0] = tx / norm
                vec[i, 1] = ty / norm
                vec[i, 2] = 1.0 / norm
                # the per-axis sigmas through the direction's Jacobian: a step d(alpha_x)
                # turns the vector by sec^2(alpha_x) sqrt(1 + ty^2) / norm^2 d(alpha_x)
                # (half of it at alpha_x = 0, alpha_y = 60 deg), so the plain hypot
                # over-stated the error off the axes
                n2 = norm * norm
                sigma[i] = math.hypot(sx * (1.0 + tx * tx) * math.sqrt(1.0 + ty * ty) / n2,
                                      sy * (1.0 + ty * ty) * math.sqrt(1.0 + tx * tx) / n2)
            else:
                vec[i, :] = math.nan
                sigma[i] = math.nan
    return decode_frames


decode_frames = _make_decode_frames(KERNEL_FINGERPRINT)
