# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Plain-Python twin of the array decoder for the node's few frames per call.

A single frame through the vectorised decoder (:mod:`sun_sensor_ros.core.array.decode`)
costs ~1 ms of numpy per-call overhead. For batches of at most :data:`ROW_MAX` frames
:class:`FastPath` decodes the common case in plain Python floats instead: 1-bit readout,
``decoder.method`` 'auto' / 'intersect', uint8 codes (N, P) or (N, R, P), dead pixels.
Per frame it runs exactly the batch path's steps with the same IEEE operations in the
same order: dead-pixel fill, threshold, single-pixel removal and edge detection on the
bytes of the rows (a few numpy calls for multi-read frames); identification as
:func:`~sun_sensor_ros.core.array.identify.identify_edges` (the first-edge fast hypothesis,
else the full search anchored on the first and then the last edge, with the batch path's
float32 match distances and residual sum order); the interval intersection of eq. 1-2 in
Python floats; the calibration of eq. 3-4; the jump rejection; the vector as
:func:`~sun_sensor_ros.core.frames.angles_to_vector`. A frame therefore decodes to the same
bits as in any batch (test/core/array/test_array_batch_invariance.py). Anything else
(other configurations or dtypes, more than ``2S + 4`` edges, edges whose intervals
disagree, non-finite results) returns ``None`` and the caller runs the batch path on the
whole call.
"""

from array import array
import math
from typing import List, Optional, Tuple

import numpy as np

from sun_sensor_ros.core.array.config import ArrayConfig, SideCalibration
from sun_sensor_ros.core.array.edges import dead_pixel_sources
from sun_sensor_ros.core.array.mask import AxisGeometry
from sun_sensor_ros.core.flags import Flag, INVALID
from sun_sensor_ros.core.result import DecodeResult

__all__ = ['FastPath', 'ROW_MAX']

ROW_MAX = 4
_BIG = 1e3
_SIGMA_FLOOR_DEG = 0.003                       # as decode._SIGMA_FLOOR_DEG
_SQRT12 = math.sqrt(12.0)
_INV = int(INVALID)
_READOUT = int(Flag.READOUT_ERROR)
_OUT_OF_FOV = int(Flag.OUT_OF_FOV)
_AMBIGUOUS = int(Flag.AMBIGUOUS)
_REJECTED = int(Flag.EDGES_REJECTED)
_DEAD_MASKED = int(Flag.DEAD_PIXELS_MASKED)
_BAD_INPUT = int(Flag.BAD_INPUT)
_NO_SUN = int(Flag.NO_SUN)
_NOT_CAL = int(Flag.NOT_CALIBRATED)
_OUTLIER = int(Flag.OUTLIER_REJECTED)

# (angle_deg, raw_angle_deg, sigma_deg, flags, n_edges, lit) of one axis of one frame
AxisRow = Tuple[float, float, float, int, int, int]


def _f32(values: List[float]) -> List[float]:
    """Round to float32 and back (C casts, like numpy's ``astype(np.float32)``)."""
    return array('f', values).tolist()


def _npmax(a: float, b: float) -> float:
    """``np.maximum`` for two floats (keeps ``a`` on ties, NaN wins)."""
    return a if (a >= b or a != a) else b


def _values(codes: np.ndarray, max_code: int) -> Tuple[np.ndarray, List[bool]]:
    """edges.codes_to_values for uint8 codes (N, P) / (N, R, P) of a 1-bit readout."""
    if codes.ndim == 2:
        return codes * (1.0 / max_code), (codes > max_code).any(axis=1).tolist()
    r = codes.shape[1]
    bad = (codes > max_code).any(axis=(1, 2)).tolist()
    if r == 1:
        return codes[:, 0, :] * (1.0 / max_code), bad
    return codes.sum(axis=1, dtype=np.float64) / float(r * max_code), bad


class _Axis:
    """Per-geometry tables of one array (Python floats), computed once."""

    def __init__(self, geom: AxisGeometry, cfg: ArrayConfig,
                 cal: Optional[SideCalibration], dead: Tuple[int, ...]) -> None:
        self.edges = [float(v) for v in geom.edges_mm.tolist()]
        self.n_edges = len(self.edges)
        self.s = geom.n_slits
        self.h = float(geom.mask_height_mm)
        self.ht = self.h + geom.mask_thickness_mm
        self.x = geom.pixel_centres_mm().tolist()
        self.pitch = float(geom.pixel_pitch_mm)
        self.half = geom.half_span_mm
        self.max_e = 2 * geom.n_slits + 4
        self.tol = float(cfg.match_tolerance_mm)
        self.open_any = 0.25 * self.pitch
        self.open_req = 3.0 * self.pitch
        self.allow_lim = self.half + self.tol
        self.req_lim = self.half - self.tol
        self.cal = None if (cal is None or cal.is_identity) else cal
        # wall of each edge for T >= 0 and T < 0 (mask.edge_walls_mm)
        self.walls_pos = [self.h if i % 2 == 0 else self.ht for i in range(self.n_edges)]
        self.walls_neg = [self.ht if i % 2 == 0 else self.h for i in range(self.n_edges)]
        # dead pixels (edges._fill_dead, find_edges): source of each filled pixel, and
        # the live pixels left / right of each pixel that bound an edge's interval
        p = geom.pixel_count
        dead_set = {int(i) for i in dead}
        self.fill = dead_pixel_sources(dead, p)
        left = []
        cur = -1
        for i in range(p):
            cur = max(cur, -1 if i in dead_set else i)
            left.append(max(cur, 0))
        right = [0] * p
        cur = p
        for i in range(p - 1, -1, -1):
            cur = min(cur, p if i in dead_set else i)
            right[i] = min(cur, p - 1)
        self.live_left = left
        self.live_right = right
        self.has_dead = bool(dead_set)

    def tan(self, i: int, u: float) -> float:
        """:func:`~sun_sensor_ros.core.array.mask.edge_tan` for one edge."""
        d = self.edges[i] - u
        return d / (self.h if (d >= 0.0) == (i % 2 == 0) else self.ht)


class FastPath:
    """Plain-Python decoder of <= :data:`ROW_MAX` frames for the supported configurations.

    :meth:`decode` returns ``(DecodeResult, (last_deg, pending))`` equal bit for bit to
    :func:`~sun_sensor_ros.core.array.decode.decode_array`, or ``None`` to fall back.
    """

    def __init__(self, cfg: ArrayConfig) -> None:
        """Precompute the tables of ``cfg`` (see :meth:`supported`)."""
        self.cfg = cfg
        self.ax = _Axis(cfg.x, cfg, cfg.calibration_x, tuple(cfg.dead_pixels_x))
        self.ay = _Axis(cfg.y, cfg, cfg.calibration_y, tuple(cfg.dead_pixels_y))
        self.thr_deg = float(cfg.edge_disagreement_deg)
        scale = 1.0 / cfg.max_code
        lit0 = 1 if 0 * scale >= cfg.threshold else 0
        lit1 = 1 if 1 * scale >= cfg.threshold else 0
        self._table = bytes([lit0, lit1] + [0] * 254)

    @staticmethod
    def supported(cfg: ArrayConfig) -> bool:
        """Return True when ``cfg`` is a configuration the fast path reproduces exactly."""
        return (cfg.readout_bits == 1 and cfg.method in ('auto', 'intersect')
                and all(0 <= int(i) < cfg.x.pixel_count for i in cfg.dead_pixels_x)
                and all(0 <= int(i) < cfg.y.pixel_count for i in cfg.dead_pixels_y)
                and cfg.x.pixel_count == cfg.y.pixel_count and cfg.x.pixel_count >= 3
                and 0.0 <= cfg.match_tolerance_mm < 100.0)

    def decode(self, codes_x: object, codes_y: object, last: Optional[Tuple[float, float]],
               pending: Tuple[Tuple[float, float], ...]):
        """Decode (N, P) / (N, 1, P) uint8 frames, N <= ROW_MAX; None = use the batch path."""
        if not (isinstance(codes_x, np.ndarray) and isinstance(codes_y, np.ndarray)):
            return None
        if codes_x.dtype != np.uint8 or codes_y.dtype != np.uint8:
            return None
        p = self.cfg.x.pixel_count
        n = codes_x.shape[0] if codes_x.ndim else 0
        if (codes_x.ndim not in (2, 3) or codes_y.ndim not in (2, 3) or n == 0
                or n > ROW_MAX or codes_y.shape[0] != n or codes_x.shape[-1] != p
                or codes_y.shape[-1] != p or 0 in codes_x.shape or 0 in codes_y.shape):
            return None
        cfg = self.cfg
        if codes_x.ndim == 3 and codes_x.shape[1] == 1:
            codes_x = codes_x[:, 0, :]
        if codes_y.ndim == 3 and codes_y.shape[1] == 1:
            codes_y = codes_y[:, 0, :]
        if codes_x.ndim == 2 and codes_y.ndim == 2:
            rows = self._rows_bytes(codes_x, codes_y, n, p)
        else:
            rows = self._rows_numpy(codes_x, codes_y, n)
        if rows is None:
            return None
        bad, n_lit, per_row = rows
        axes = []
        for r in range(2 * n):
            ax = self.ax if r < n else self.ay
            if bad[r]:
                row = (math.nan, math.nan, math.nan, _BAD_INPUT, 0, 0)
            elif n_lit[r] < cfg.min_lit_pixels:
                row = (math.nan, math.nan, math.nan, 0, 0, n_lit[r])
            else:
                row = self._axis(ax, per_row[r], n_lit[r])
                if row is None:
                    return None
            axes.append(row)
        return self._assemble(axes[:n], axes[n:], last, pending)

    def _rows_numpy(self, codes_x: np.ndarray, codes_y: np.ndarray, n: int):
        """Bad rows, lit counts and edges ``[(col, kind)]`` of the 2N rows (multi-read)."""
        cfg = self.cfg
        vx, bx = _values(codes_x, cfg.max_code)
        vy, by = _values(codes_y, cfg.max_code)
        bad = bx + by
        for v, ax in ((vx, self.ax), (vy, self.ay)):
            if ax.fill:
                orig = v.copy()
                for i, j in ax.fill:
                    v[:, i] = orig[:, j]
        lit = np.concatenate([vx, vy]) >= cfg.threshold                  # (2N, P)
        if cfg.remove_single_pixel:
            # as edges.threshold_lit: anomalies judged on the thresholded frame
            mid = lit[:, 1:-1]
            anomaly = (lit[:, :-2] == lit[:, 2:]) & (mid != lit[:, :-2])
            first = (lit[:, 0] != lit[:, 1]) & (lit[:, 1] == lit[:, 2])
            lastp = (lit[:, -1] != lit[:, -2]) & (lit[:, -2] == lit[:, -3])
            lit[:, 1:-1] ^= anomaly
            lit[:, 0] ^= first
            lit[:, -1] ^= lastp
        n_lit = lit.sum(axis=1).tolist()
        rows, cols = np.nonzero(lit[:, 1:] != lit[:, :-1])
        rising = lit[rows, cols + 1].tolist()
        per_row: List[List[Tuple[int, int]]] = [[] for _ in range(2 * n)]
        for r, c, k in zip(rows.tolist(), cols.tolist(), rising):
            per_row[r].append((c, 1 if k else -1))
        return bad, n_lit, per_row

    def _rows_bytes(self, codes_x: np.ndarray, codes_y: np.ndarray, n: int, p: int):
        """:meth:`_rows_numpy` for single reads, on bytes (1-bit codes are 0 / 1)."""
        cfg = self.cfg
        raw = codes_x.tobytes() + codes_y.tobytes()
        # code * (1 / max_code) >= threshold for the two valid codes (max_code = 1)
        table = self._table
        max_e = self.ax.max_e
        bad = []
        n_lit = []
        per_row = []
        for r in range(2 * n):
            row = raw[r * p:(r + 1) * p]
            if row.translate(None, b'\x00\x01'):
                bad.append(True)
                n_lit.append(0)
                per_row.append([])
                continue
            bad.append(False)
            lit = row.translate(table)
            fill = (self.ax if r < n else self.ay).fill
            if fill:
                buf = bytearray(lit)
                for i, j in fill:
                    buf[i] = lit[j]
                lit = bytes(buf)
            if cfg.remove_single_pixel:
                # edges.threshold_lit: pixels unlike both neighbours flip, judged on the
                # thresholded row before any change; the ends against the next two
                flips = []
                for pat in (b'\x00\x01\x00', b'\x01\x00\x01'):
                    j = lit.find(pat)
                    while j >= 0:
                        flips.append(j + 1)
                        j = lit.find(pat, j + 1)
                if lit[0] != lit[1] and lit[1] == lit[2]:
                    flips.append(0)
                if lit[p - 1] != lit[p - 2] and lit[p - 2] == lit[p - 3]:
                    flips.append(p - 1)
                if flips:
                    buf = bytearray(lit)
                    for j in flips:
                        buf[j] ^= 1
                    lit = bytes(buf)
            n_lit.append(lit.count(1))
            edges = []
            cur = lit[0]
            j = 0
            while True:
                j = lit.find(b'\x00' if cur else b'\x01', j + 1)
                if j < 0:
                    break
                cur = lit[j]
                edges.append((j - 1, 1 if cur else -1))
                if len(edges) > max_e:
                    return None                       # READOUT_ERROR: batch path
            per_row.append(edges)
        return bad, n_lit, per_row

    def _axis(self, ax: _Axis, edges: List[Tuple[int, int]],
              n_lit: int) -> Optional[AxisRow]:
        """One lit axis of one frame (decode._decode_uncalibrated + _calibrated)."""
        cfg = self.cfg
        count = len(edges)
        if count < 1 or count > ax.max_e:
            return None
        x = ax.x
        if ax.has_dead:
            left = ax.live_left
            right = ax.live_right
            lo_mm = [x[left[c]] for c, _ in edges]
            hi_mm = [x[right[c + 1]] for c, _ in edges]
            near = [left[c] != c or right[c + 1] != c + 1 for c, _ in edges]
        else:
            lo_mm = [x[c] for c, _ in edges]
            hi_mm = [x[c + 1] for c, _ in edges]
            near = None
        pos = [0.5 * (a + b) for a, b in zip(lo_mm, hi_mm)]
        kind = [k for _, k in edges]
        labels, cost, amb = self._identify(ax, kind, pos, count)
        n_match = sum(1 for v in labels if v >= 0)
        if n_match == 0:
            return None
        f = _AMBIGUOUS if amb else 0
        if cost > 2 or n_match < cfg.min_edges:
            f |= _READOUT
        if cost > 0:
            f |= _REJECTED
        if near is not None and any(nd and lab >= 0 for nd, lab in zip(near, labels)):
            f |= _DEAD_MASKED
        # interval intersection (decode._intersect): max / min are order-free
        lo = -math.inf
        hi = math.inf
        edges_mm = ax.edges
        h = ax.h
        ht = ax.ht
        for i in range(count):
            lab = labels[i]
            if lab < 0:
                continue
            # mask.edge_tan, inlined
            e = edges_mm[lab]
            rise = lab % 2 == 0
            d = e - hi_mm[i]
            t_lo = d / (h if (d >= 0.0) == rise else ht)
            d = e - lo_mm[i]
            t_hi = d / (h if (d >= 0.0) == rise else ht)
            if t_lo > lo:
                lo = t_lo
            if t_hi < hi:
                hi = t_hi
        a_lo = math.degrees(math.atan(lo))
        a_hi = math.degrees(math.atan(hi))
        tan = math.tan(math.radians(0.5 * (a_lo + a_hi)))
        width = a_hi - a_lo
        if math.isfinite(width):
            neg = -width
            deficit = neg if neg >= 0.0 else 0.0
        else:
            deficit = 0.0
        if deficit > self.thr_deg or not math.isfinite(tan):
            return None                      # edge rejection / retry: batch path
        sigma = _npmax(_npmax(width, 0.0) / _SQRT12, 0.5 * deficit)
        sigma = _npmax(sigma, _SIGMA_FLOOR_DEG)
        a = math.degrees(math.atan(tan))
        if not math.isfinite(a):
            return None
        if abs(a) > cfg.fov_deg:
            f |= _OUT_OF_FOV
        if f & _INV:
            angle, sig, used = math.nan, math.nan, 0
        else:
            angle, sig, used = a, sigma, n_match
        raw = angle
        cal = ax.cal
        if cal is not None:
            angle = (cal.alpha_neg * angle + cal.beta_neg_deg if angle < 0.0
                     else cal.alpha_pos * angle + cal.beta_pos_deg)
            sig = sig * (cal.alpha_neg if angle < 0 else cal.alpha_pos)
        return (angle, raw, sig, f, used, n_lit)

    def _identify(self, ax: _Axis, kind: List[int], pos: List[float],
                  count: int) -> Optional[Tuple[List[int], int, bool]]:
        """identify.identify_edges for one frame: ``(labels, cost, ambiguous)``."""
        s = ax.s
        n_e = ax.n_edges
        tol = ax.tol
        pos32 = _f32(pos)
        fall = 1 if kind[0] < 0 else 0
        best = -1
        n_pass = 0
        if count >= 2:
            # identify._fast_labels: edges 1 and 2 must be mask edges l + 1 and l + 2
            for j in range(s):
                c = 2 * j + fall
                th = ax.tan(c, pos[0])
                ok = True
                for q in (1, 2):
                    if count > q:
                        nxt = min(c + q, n_e - 1)
                        wall = ax.h if (th >= 0) == (nxt % 2 == 0) else ax.ht
                        dq = abs(ax.edges[nxt] - wall * th - pos[q])
                        ok = ok and dq <= tol and c + q < n_e
                if ok:
                    n_pass += 1
                    best = c
        hyp = None
        if n_pass == 1:
            hyp = self._score(ax, kind, pos, pos32, count, 0, best)
            if hyp[1] != 0:
                hyp = None
        if hyp is not None:
            labels, dist, cost, amb = hyp[2], hyp[3], 0, False
        else:
            # identify._identify_full: every hypothesis anchored on the first edge, then
            # (if none explains every edge) on the last one
            a_fall = 1 if kind[0] < 0 else 0
            hyps = [self._score(ax, kind, pos, pos32, count, 0, 2 * j + a_fall)
                    for j in range(s)]
            if min(h[1] for h in hyps) > 0:
                last = count - 1
                l_fall = 1 if kind[last] < 0 else 0
                hyps += [self._score(ax, kind, pos, pos32, count, last, 2 * j + l_fall)
                         for j in range(s)]
            k_best = 0
            for k in range(1, len(hyps)):
                if hyps[k][0] < hyps[k_best][0]:
                    k_best = k
            _, cost, labels, dist = hyps[k_best]
            amb = any(h[1] == cost and h[2] != labels for h in hyps)
        # one mask edge per observed edge: keep the closest of duplicates
        out = list(labels)
        used = [v for v in labels if v >= 0]
        if len(set(used)) != len(used):
            for i in range(count):
                li = labels[i]
                if li >= 0 and any(labels[k] == li and dist[k] < dist[i]
                                   for k in range(count)):
                    out[i] = -1
        return out, cost, amb

    def _score(self, ax: _Axis, kind: List[int], pos: List[float], pos32: List[float],
               count: int, anchor: int, cand: int
               ) -> Tuple[float, int, List[int], List[float]]:
        """identify._hypotheses for one frame and one hypothesis "anchor is mask edge cand".

        Returns ``(score, cost, labels, dist)`` with the batch path's float32 match
        distances and its residual sum order.
        """
        s = ax.s
        tol = ax.tol
        th = ax.tan(cand, pos[anchor])
        # mask.predicted_edges_mm: e_i - H_i(T) * T
        pred = [e - w * th for e, w in zip(ax.edges, ax.walls_pos if th >= 0.0
                                           else ax.walls_neg)]
        labels = [-1] * count
        dist = [_BIG] * count
        cost = 0
        n_ok = 0
        resid = 0.0
        first_fall = 1 if kind[0] < 0 else 0
        widths = [pred[2 * j + 1] - pred[2 * j] for j in range(s)]
        open_any = [w > ax.open_any for w in widths]
        open_req = [w >= ax.open_req for w in widths]
        allow_lim = ax.allow_lim
        req_lim = ax.req_lim
        for off in (0, 1):
            p_k = pred[off::2]
            p32 = _f32([v if (o and abs(v) <= allow_lim) else _BIG
                        for v, o in zip(p_k, open_any)])
            req = [o and abs(v) <= req_lim for v, o in zip(p_k, open_req)]
            start = first_fall if off == 0 else 1 - first_fall
            obs = range(start, count, 2)
            # every match distance of this parity in one float32 rounding
            flat = _f32([abs(pos32[i] - v) for i in obs for v in p32])
            for k, i in enumerate(obs):
                d = flat[k * s:(k + 1) * s]
                od = min(d)
                if od <= tol:
                    labels[i] = 2 * d.index(od) + off
                    dist[i] = od
                    n_ok += 1
                    resid = resid + od
                else:
                    cost += 1
            for j in range(s):
                # no observed edge of this kind: the batch path's padding is ~1e3 away
                if req[j] and (min(flat[j::s]) if flat else _BIG) > tol:
                    cost += 1
        score = cost + 0.5 * resid / max(n_ok, 1) / tol
        return score, cost, labels, dist

    def _assemble(self, rx: List[AxisRow], ry: List[AxisRow],
                  last: Optional[Tuple[float, float]],
                  pending: Tuple[Tuple[float, float], ...]):
        """decode.decode_array after the per-axis decoding, frame by frame in order."""
        cfg = self.cfg
        limit = cfg.jump_limit_deg
        confirm = cfg.jump_confirm
        pend = list(pending)
        flags = []
        valid = []
        for a, b in zip(rx, ry):
            f = a[3] | b[3]
            dark_x = a[5] < cfg.min_lit_pixels
            dark_y = b[5] < cfg.min_lit_pixels
            if not f & _BAD_INPUT:
                if dark_x and dark_y:
                    f |= _NO_SUN
                if dark_x != dark_y:
                    f |= _OUT_OF_FOV
            if cfg.calibration_status == 'uncalibrated':
                f |= _NOT_CAL
            ok = (f & _INV) == 0
            if ok:
                # decode._reject_jumps, one readout at a time
                cur = (float(a[0]), float(b[0]))
                if limit <= 0:
                    last, pend = cur, []
                elif last is None or max(abs(cur[0] - last[0]),
                                         abs(cur[1] - last[1])) <= limit:
                    last, pend = cur, []
                else:
                    if pend and max(abs(cur[0] - pend[-1][0]),
                                    abs(cur[1] - pend[-1][1])) > limit:
                        pend = []
                    pend.append(cur)
                    if len(pend) >= confirm:
                        last, pend = cur, []
                    else:
                        f |= _OUTLIER
                        ok = False
            flags.append(f)
            valid.append(ok)
        vecs = []
        sigma = []
        for a, b, ok in zip(rx, ry, valid):
            if ok:
                # frames.angles_to_vector: (tx, ty, 1) / norm, the norm summed in order
                tx = math.tan(math.radians(a[0]))
                ty = math.tan(math.radians(b[0]))
                nrm = math.sqrt((tx * tx + ty * ty) + 1.0)
                vecs.append((tx / nrm, ty / nrm, 1.0 / nrm))
                sigma.append(float(np.hypot(a[2], b[2])))      # libm hypot, as numpy's
            else:
                vecs.append((math.nan, math.nan, math.nan))
                sigma.append(math.nan)
        vec = np.array(vecs)
        # one array for the float extras (rows are contiguous, independent of each other)
        cols = np.array([[a[0] for a in rx], [b[0] for b in ry], [a[1] for a in rx],
                         [b[1] for b in ry], [a[2] for a in rx], [b[2] for b in ry], sigma])
        edges = np.array([[a[4] if ok else 0 for a, ok in zip(rx, valid)],
                          [b[4] if ok else 0 for b, ok in zip(ry, valid)]], np.int64)
        extras = {
            'edges_x': edges[0], 'edges_y': edges[1],
            'angle_x_deg': cols[0], 'angle_y_deg': cols[1],
            'raw_angle_x_deg': cols[2], 'raw_angle_y_deg': cols[3],
            'sigma_x_deg': cols[4], 'sigma_y_deg': cols[5],
        }
        sigma = cols[6]
        result = DecodeResult(vector=vec, flags=np.array(flags, np.uint32), sigma_deg=sigma,
                              extras=extras)
        return result, (last, tuple(pend))


def _bench(n: int = 2000) -> None:
    """Print the CPU time per single-frame call, fast path vs batch path, and batch rate."""
    import time

    from sun_sensor_ros.core.array.config import ARRAY_PARAMS
    from sun_sensor_ros.core.array.decode import ArrayDecoder, decode_array
    from sun_sensor_ros.core.frames import angles_to_vector
    from sun_sensor_ros.io.params import resolve_params
    from sun_sensor_ros.sim.array import ArraySimParams, simulate_array

    for overrides in ({}, {'dead_pixels.x': [30, 31, 90]}, {'readout.bits': 8}):
        cfg = ArrayConfig.from_params(resolve_params(ARRAY_PARAMS, overrides)[0])
        t = np.linspace(-50.0, 50.0, n)
        sun = angles_to_vector(np.radians(t), np.radians(0.6 * t[::-1]))
        cx, cy = simulate_array(sun, ArraySimParams.from_config(cfg),
                                np.random.default_rng(1))
        line = [str(overrides or 'default 1-bit')]
        for fast in (False, True):
            dec = ArrayDecoder(cfg)
            if not fast:
                dec._fast = None
            t0 = time.process_time()
            for i in range(n):
                dec.decode(cx[i:i + 1], cy[i:i + 1])
            ms = (time.process_time() - t0) / n * 1e3
            line.append(f'{"fast" if fast else "batch"} path {ms:.3f} ms/call')
        t0 = time.process_time()
        decode_array(cx, cy, cfg)
        line.append(f'batch {n / (time.process_time() - t0):.0f} frames/s')
        print(', '.join(line))
