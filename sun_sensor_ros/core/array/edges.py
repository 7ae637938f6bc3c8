# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Readout preprocessing and edge detection for the array sun sensor (vectorised).

Pipeline per axis, over a batch of N frames (paper, section 4.2):

1. :func:`codes_to_values`: check the raw codes (shape, finite, integer, in range for the
   readout bits) and average the R reads of each frame into values in [0, 1] of full scale.
2. :func:`threshold_lit`: dead pixels take the value of their nearest live neighbour, the
   mean is thresholded (0.5 by default) and single-pixel anomalies (a pixel unlike both
   neighbours) are removed.
3. :func:`find_edges`: transitions between neighbouring pixels via ``np.diff``. Each edge
   gets the interval its true position must lie in for a 1-bit read (between the two pixel
   centres: with threshold 0.5 a pixel reads lit when its centre is lit), widened by one
   pixel next to a dead pixel, and, for multi-bit reads, a sub-pixel position from the
   area of the transition (:func:`subpixel_positions`).
"""

from dataclasses import dataclass
from typing import List, Sequence, Tuple

import numpy as np

from sun_sensor_ros.core.array.mask import AxisGeometry

__all__ = [
    'EdgeSet',
    'codes_to_values',
    'dead_pixel_sources',
    'find_edges',
    'subpixel_positions',
    'threshold_lit',
]


def codes_to_values(codes: object, pixel_count: int, max_code: int
                    ) -> Tuple[np.ndarray, np.ndarray, int]:
    """Check raw codes (N, P) or (N, R, P) and return ``(values (N, P), bad (N,), R)``.

    ``values`` is the mean over the R reads of ``code / max_code`` (fraction of full
    scale); rows with a non-finite, non-integer or out-of-range code (outside
    ``0..max_code``) are ``bad`` and their values are 0. A wrong width or number of
    dimensions makes every row bad (N taken from axis 0, or 1 for a scalar).
    """
    arr = np.asarray(codes)
    if arr.dtype == object or not (np.issubdtype(arr.dtype, np.number)
                                   or arr.dtype == np.bool_):
        try:
            arr = arr.astype(np.float64)
        except (TypeError, ValueError):
            n = arr.shape[0] if arr.ndim else 1
            return np.zeros((n, pixel_count)), np.ones(n, bool), 1
    if arr.ndim not in (2, 3) or arr.shape[-1] != pixel_count or 0 in arr.shape[1:]:
        n = arr.shape[0] if arr.ndim else 1
        return np.zeros((n, pixel_count)), np.ones(n, bool), 1
    if arr.ndim == 2:
        arr = arr[:, None, :]
    n, r, _ = arr.shape
    if arr.dtype == np.uint8 or arr.dtype == np.bool_:
        # the usual case (mono8 image rows): no negative codes, cheap range check
        bad = ((arr > max_code).any(axis=(1, 2)) if max_code < 255
               else np.zeros(n, bool))
        if r == 1:
            values = arr[:, 0, :] * (1.0 / max_code)
        else:
            values = arr.sum(axis=1, dtype=np.float64) / float(r * max_code)
    elif np.issubdtype(arr.dtype, np.integer):
        a = arr.astype(np.int64, copy=False)
        bad = ((a < 0) | (a > max_code)).any(axis=(1, 2))
        values = a.sum(axis=1, dtype=np.int64) / float(r * max_code)
    else:
        f = arr.astype(np.float64, copy=False)
        with np.errstate(invalid='ignore'):
            bad = (~np.isfinite(f) | (f < 0) | (f > max_code) | (f != np.round(f))).any(
                axis=(1, 2))
        values = np.where(np.isfinite(f), f, 0.0).sum(axis=1) / float(r * max_code)
    if bad.any():
        values[bad] = 0.0
    return values, bad, r


def dead_pixel_sources(dead: Sequence[int], pixel_count: int) -> List[Tuple[int, int]]:
    """Return ``(dead_index, source_index)`` pairs, dead pixels in increasing order.

    Each dead pixel takes the value of its nearest live left neighbour (the nearest live
    right one when none is left of it); a dead pixel with no live pixel at all is omitted.
    """
    dead_set = {int(i) for i in dead}
    pairs = []
    for i in sorted(dead_set):
        j = i - 1
        while j >= 0 and j in dead_set:
            j -= 1
        if j < 0:
            j = i + 1
            while j < pixel_count and j in dead_set:
                j += 1
        if 0 <= j < pixel_count:
            pairs.append((i, j))
    return pairs


def _fill_dead(values: np.ndarray, dead: Sequence[int]) -> np.ndarray:
    """Replace dead pixels by their nearest live left neighbour (right one at index 0)."""
    if not len(dead):
        return values
    out = values.copy()
    for i, j in dead_pixel_sources(dead, values.shape[1]):
        out[:, i] = values[:, j]
    return out


def threshold_lit(values: np.ndarray, threshold: float, dead: Sequence[int] = (),
                  remove_single: bool = True) -> np.ndarray:
    """Lit mask (N, P) bool from the mean values (paper: threshold 0.5, anomaly removal).

    Dead pixels copy their nearest live neighbour first. A pixel unlike both of its
    neighbours is read-out noise and takes their state (the end pixels: unlike the next
    two). Anomalies are judged on the thresholded frame before any change.
    """
    lit = _fill_dead(values, dead) >= threshold
    if remove_single and lit.shape[1] >= 3:
        mid = lit[:, 1:-1]
        anomaly = (lit[:, :-2] == lit[:, 2:]) & (mid != lit[:, :-2])
        first = (lit[:, 0] != lit[:, 1]) & (lit[:, 1] == lit[:, 2])
        last = (lit[:, -1] != lit[:, -2]) & (lit[:, -2] == lit[:, -3])
        lit = lit.copy()
        lit[:, 1:-1] ^= anomaly
        lit[:, 0] ^= first
        lit[:, -1] ^= last
    return lit


@dataclass
class EdgeSet:
    """Edges of N frames, padded to E per frame (entries beyond ``count`` are unused).

    Attributes:
        count: (N,) number of edges found (before padding; may exceed E).
        kind: (N, E) int8, +1 rising (dark -> lit with increasing u), -1 falling, 0 unused.
        col: (N, E) int, the edge lies between pixels ``col`` and ``col + 1``.
        lo_mm, hi_mm: (N, E) interval the true edge position must lie in (mm).
        est_mm: (N, E) point estimate (mm): sub-pixel where available, else the midpoint.
        subpix: (N, E) bool, True where ``est_mm`` is a sub-pixel estimate.
        near_dead: (N, E) bool, True where a masked dead pixel touches the edge.

    """

    count: np.ndarray
    kind: np.ndarray
    col: np.ndarray
    lo_mm: np.ndarray
    hi_mm: np.ndarray
    est_mm: np.ndarray
    subpix: np.ndarray
    near_dead: np.ndarray

    @property
    def valid(self) -> np.ndarray:
        """(N, E) bool, True for used entries."""
        return self.kind != 0


def find_edges(lit: np.ndarray, geom: AxisGeometry, max_edges: int,
               dead: Sequence[int] = (), values: np.ndarray = None,
               fixed_width: bool = False) -> EdgeSet:
    """Detect the edges of a lit mask (N, P) and place each on the pixel plane (mm).

    ``max_edges`` bounds E (frames with more edges keep their first ``max_edges``; the
    caller flags them from ``count``). ``values`` (N, P), if given, are the multi-bit mean
    values used for the sub-pixel estimate; edges with a dead pixel within their four-pixel
    window keep the 1-bit interval midpoint instead. ``fixed_width``: E = ``max_edges``
    whatever the batch holds (else the most edges seen), so every reduction over the edges
    of a frame runs over the same length in a batch as alone: the decoder's results are
    then bit for bit independent of the batch a frame is decoded in.
    """
    n, p = lit.shape
    x = geom.pixel_centres_mm()
    trans = lit[:, 1:] != lit[:, :-1]
    rows, cols = np.nonzero(trans)
    count = np.bincount(rows, minlength=n)
    e = int(max_edges if fixed_width else min(max(count.max(initial=0), 1), max_edges))
    start = np.cumsum(count) - count
    rank = np.arange(rows.size) - start[rows]
    keep = rank < e
    rows, cols, rank = rows[keep], cols[keep], rank[keep]
    kind = np.zeros((n, e), np.int8)
    col = np.zeros((n, e), np.int64)
    kind[rows, rank] = np.where(lit[rows, cols + 1], 1, -1)
    col[rows, rank] = cols
    used = kind != 0
    lo_i = col.copy()
    hi_i = col + 1
    near_dead = np.zeros((n, e), bool)
    in_window = np.zeros((n, e), bool)
    if len(dead):
        # the true edge lies anywhere between the live pixels around a run of dead ones
        is_dead = np.zeros(p, bool)
        is_dead[np.asarray(dead, int)] = True
        live = np.where(~is_dead, np.arange(p), -1)
        live_left = np.maximum.accumulate(live)
        live_left = np.where(live_left < 0, 0, live_left)
        live_r = np.where(~is_dead, np.arange(p), p)
        live_right = np.minimum.accumulate(live_r[::-1])[::-1]
        live_right = np.where(live_right >= p, p - 1, live_right)
        lo_i = live_left[col]
        hi_i = live_right[np.minimum(col + 1, p - 1)]
        near_dead = used & ((lo_i != col) | (hi_i != col + 1))
        # a dead pixel inside the sub-pixel window (col - 1 .. col + 2) spoils the area
        for q in (-1, 0, 1, 2):
            in_window |= is_dead[np.clip(col + q, 0, p - 1)]
    lo_mm = x[lo_i]
    hi_mm = x[hi_i]
    est = 0.5 * (lo_mm + hi_mm)
    subpix = np.zeros((n, e), bool)
    if values is not None:
        sp, ok = subpixel_positions(values, kind, col, count, geom)
        ok &= used & ~near_dead & ~in_window
        est = np.where(ok, sp, est)
        subpix = ok
    return EdgeSet(count=count, kind=kind, col=col, lo_mm=lo_mm, hi_mm=hi_mm, est_mm=est,
                   subpix=subpix, near_dead=near_dead)


def _levels(values: np.ndarray, lit: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Per-frame lit and dark levels (N,): means of pixels whose neighbours agree."""
    inner_lit = lit[:, 1:-1] & lit[:, :-2] & lit[:, 2:]
    inner_dark = ~(lit[:, 1:-1] | lit[:, :-2] | lit[:, 2:])
    v = values[:, 1:-1]
    n_l = inner_lit.sum(axis=1)
    n_d = inner_dark.sum(axis=1)
    with np.errstate(invalid='ignore', divide='ignore'):
        lit_level = np.where(n_l > 0, (v * inner_lit).sum(axis=1) / n_l, 1.0)
        dark_level = np.where(n_d > 0, (v * inner_dark).sum(axis=1) / n_d, 0.0)
    return lit_level, dark_level


def subpixel_positions(values: np.ndarray, kind: np.ndarray, col: np.ndarray,
                       count: np.ndarray, geom: AxisGeometry
                       ) -> Tuple[np.ndarray, np.ndarray]:
    """Sub-pixel edge positions (N, E) in mm from multi-bit values, and a validity mask.

    The frame is normalised to its own dark and lit levels; over a window of up to four
    pixels around the transition (never reaching the neighbouring edges' pixels) the dark
    area left of a rising edge, or the lit area left of a falling edge, gives the edge
    position on a gap-free pixel tiling; the fraction inside the tile is then mapped onto
    the pixel's active width (pixel width < pitch). Blur by the source disc is symmetric and
    cancels in the area; the threshold level does not matter.
    """
    n, p = values.shape
    e = kind.shape[1]
    pitch = geom.pixel_pitch_mm
    x0 = -geom.half_span_mm
    mid = 0.5 * (values.max(axis=1, keepdims=True) + values.min(axis=1, keepdims=True))
    lit = values >= mid
    lit_level, dark_level = _levels(values, lit)
    span = lit_level - dark_level
    ok_frame = span > 0.2
    with np.errstate(invalid='ignore', divide='ignore'):
        v = (values - dark_level[:, None]) / np.where(ok_frame, span, 1.0)[:, None]
    cs = np.concatenate([np.zeros((n, 1)), np.cumsum(v, axis=1)], axis=1)
    used = kind != 0
    big = p + 10
    prev = np.concatenate([np.full((n, 1), -big), col[:, :-1]], axis=1)
    nxt = np.concatenate([col[:, 1:], np.full((n, 1), big)], axis=1)
    nxt = np.where(np.arange(e)[None, :] + 1 < count[:, None], nxt, big)
    lo = np.minimum(col, np.maximum(col - 1, prev + 2))
    hi = np.maximum(col + 1, np.minimum(col + 2, nxt - 1))
    lo = np.clip(lo, 0, p - 1)
    hi = np.clip(hi, 0, p - 1)
    rows = np.arange(n)[:, None]
    area = cs[rows, hi + 1] - cs[rows, lo]                 # lit amount in the window
    width_px = (hi - lo + 1).astype(np.float64)
    left = np.where(kind > 0, width_px - area, area)       # dark (rising) / lit (falling)
    tile = lo + left                                       # position in pixel tiles
    k = np.floor(tile)
    frac = tile - k
    pos = x0 + k * pitch + (frac - 0.5) * geom.pixel_width_mm
    ok = used & ok_frame[:, None] & np.isfinite(pos)
    ok &= (tile > col - 0.5) & (tile < col + 2.5)
    return pos, ok
