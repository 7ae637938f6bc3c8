# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Identification of the observed edges of the array sun sensor (which mask edge is which).

Each of two anchor edges (the first and, if needed, the last seen) is assumed in turn to be
each mask edge of its kind; the anchor then fixes ``T = tan(alpha)`` (eq. 1-2 with the wall
of :func:`~sun_sensor_ros.core.array.mask.edge_tan`) and the mask predicts every edge. The
hypothesis with the fewest unexplained observed edges plus missing predicted edges (within
the match tolerance) wins; two winners that label the edges differently are ambiguous.
Vectorised over the batch: the loops below run over the few mask edges, never over frames.
"""

from typing import Optional, Tuple

import numpy as np

from sun_sensor_ros.core.array.mask import AxisGeometry, edge_tan, predicted_edges_mm

__all__ = ['identify_edges']

# Batches of at most this many frames x hypotheses take the broadcast path in _hypotheses.
_SMALL = 64


def _hypotheses(geom: AxisGeometry, kind: np.ndarray, pos: np.ndarray, anchor: np.ndarray,
                tol: float, cand: Optional[np.ndarray] = None
                ) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Score the K hypotheses "observed edge ``anchor`` is mask edge ``cand[:, k]``".

    ``cand`` (N, K) defaults to all S mask edges of the anchor's kind (K = S). Returns
    ``score`` (N, K) (cost + residual / tol / 2), ``cost`` (N, K) int (unmatched observed
    + missing required predicted edges), ``labels`` (N, K, E) (mask edge of each observed
    edge, -1 unmatched) and ``dist`` (N, K, E) (mm, its match distance). Transitions of a
    binary row alternate, so the rising edges are every other observed edge: each kind is
    matched only against the mask edges of that kind.
    """
    n, e = kind.shape
    s = geom.n_slits
    rows = np.arange(n)
    used = kind != 0
    a_pos = pos[rows, anchor]
    if cand is None:
        a_fall = (kind[rows, anchor] < 0).astype(np.int64)
        cand = np.arange(s)[None, :] * 2 + a_fall[:, None]                # (N, S)
    nh = cand.shape[1]
    tan_h = edge_tan(geom, cand, a_pos[:, None])                          # (N, K)
    pred = predicted_edges_mm(geom, tan_h)                                # (N, K, 2S)
    width = pred[..., 1::2] - pred[..., 0::2]                             # (N, K, S)
    pitch = geom.pixel_pitch_mm
    half = geom.half_span_mm
    big = 1e3
    open_any = width > 0.25 * pitch
    open_req = width >= 3.0 * pitch
    first_fall = (kind[:, 0] < 0).astype(np.int64)
    half_e = (e + 1) // 2
    lab = np.full((n, nh, e + 1), -1, np.int64)
    dist_out = np.full((n, nh, e + 1), big)
    cost = np.zeros((n, nh), np.int64)
    resid = np.zeros((n, nh))
    n_ok = np.zeros((n, nh), np.int64)
    for off, sl in ((0, slice(0, None, 2)), (1, slice(1, None, 2))):
        p_k = pred[..., sl]                                               # (N, K, S)
        # disallowed predicted edges are moved far away instead of masking the big tensor
        allow = open_any & (np.abs(p_k) <= half + tol)
        req = open_req & (np.abs(p_k) <= half - tol)
        p_k = np.where(allow, p_k, big).astype(np.float32)
        idx = (first_fall if off == 0 else 1 - first_fall)[:, None] + 2 * np.arange(half_e)
        idx = np.where(idx < e, idx, e)
        valid = np.zeros((n, half_e), bool)
        inside = idx < e
        valid[inside] = used[np.nonzero(inside)[0], idx[inside]]
        idx = np.where(valid, idx, e)
        pk = np.where(valid, pos[rows[:, None], np.minimum(idx, e - 1)], -big)
        pk = pk.astype(np.float32)[:, None, :]                           # (N, 1, Ek)
        if n * nh <= _SMALL:
            # small batches (a node's frame): one broadcast tensor (N, K, S, Ek), few calls;
            # the minima are exact and argmin keeps the first minimum like the loop below
            d4 = np.abs(pk[:, :, None, :] - p_k[:, :, :, None])          # (N, K, S, Ek)
            od = d4.min(axis=2)
            oi = d4.argmin(axis=2)
            rd = d4.min(axis=3)
        else:
            # explicit loops over the few mask edges: numpy reductions over short trailing
            # axes are slow, element-wise minimum over (N, S, Ek) slabs is not
            od = np.full((n, nh, half_e), np.float32(big))
            oi = np.zeros((n, nh, half_e), np.int64)
            rd = np.empty((n, nh, s), np.float32)
            for j in range(s):
                dj = np.abs(pk - p_k[:, :, j:j + 1])                     # (N, K, Ek)
                better = dj < od
                od = np.where(better, dj, od)
                oi = np.where(better, j, oi)
                rj = dj[:, :, 0]
                for q in range(1, half_e):
                    rj = np.minimum(rj, dj[:, :, q])
                rd[:, :, j] = rj
        od = od.astype(np.float64)
        ok = (od <= tol) & valid[:, None, :]
        bad_obs = valid[:, None, :] & ~ok
        miss = req & (rd > tol)
        od_ok = np.where(ok, od, 0.0)
        # integer counts are exact in any order; the residual sum keeps its fixed order
        # (resid + d_0) + d_1 + ...: accumulate is sequential, unlike sum (pairwise)
        cost += bad_obs.sum(axis=2) + miss.sum(axis=2)
        n_ok += ok.sum(axis=2)
        resid = np.add.accumulate(np.concatenate([resid[:, :, None], od_ok], axis=2),
                                  axis=2)[:, :, -1]
        r3 = rows[:, None, None]
        h3 = np.arange(nh)[None, :, None]
        lab[r3, h3, idx[:, None, :]] = np.where(ok, 2 * oi + off, -1)
        dist_out[r3, h3, idx[:, None, :]] = np.where(ok, od, big)
    score = cost + 0.5 * resid / np.maximum(n_ok, 1) / tol
    return score, cost, lab[:, :, :e], dist_out[:, :, :e]


def _identify_full(geom: AxisGeometry, kind: np.ndarray, pos: np.ndarray, count: np.ndarray,
                   tol: float) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Full hypothesis search; returns labels (N, E), cost (N,), ambiguous (N,), dist (N, E)."""
    n, e = kind.shape
    rows = np.arange(n)
    score, cost, lab, dist = _hypotheses(geom, kind, pos, np.zeros(n, np.int64), tol)
    retry = np.nonzero(cost.min(axis=1) > 0)[0]
    if retry.size:
        last = np.clip(count[retry] - 1, 0, e - 1)
        s2, c2, l2, d2 = _hypotheses(geom, kind[retry], pos[retry], last, tol)
        score_all = np.concatenate([score, np.full_like(score, np.inf)], axis=1)
        cost_all = np.concatenate([cost, np.full_like(cost, 1 << 20)], axis=1)
        lab_all = np.concatenate([lab, lab], axis=1)
        dist_all = np.concatenate([dist, dist], axis=1)
        k = score.shape[1]
        score_all[retry, k:] = s2
        cost_all[retry, k:] = c2
        lab_all[retry, k:] = l2
        dist_all[retry, k:] = d2
        score, cost, lab, dist = score_all, cost_all, lab_all, dist_all
    best = np.argmin(score, axis=1)
    best_cost = cost[rows, best]
    best_lab = lab[rows, best]                                            # (N, E)
    tie = cost == best_cost[:, None]
    differs = (lab != best_lab[:, None, :]).any(axis=-1)
    ambiguous = (tie & differs).any(axis=1)
    return best_lab, best_cost, ambiguous, dist[rows, best]


def _fast_labels(geom: AxisGeometry, kind: np.ndarray, pos: np.ndarray, count: np.ndarray,
                 tol: float) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fast path: frames whose first two edges leave exactly one consistent hypothesis.

    Under hypothesis "edge 0 is mask edge l" the next observed edges must be mask edges
    l + 1 and l + 2 (transitions alternate and slits never overlap), so hypotheses that
    miss them cost at least one. If exactly one passes and explains every edge (cost 0), it is what
    the full search would choose and no tie is possible. Returns ``ok`` (N,) and, for the
    ok frames, ``labels`` (n_ok, E) and ``dist`` (n_ok, E).
    """
    n, e = kind.shape
    s = geom.n_slits
    ok = np.zeros(n, bool)
    if e < 2:
        return ok, np.zeros((0, e), np.int64), np.zeros((0, e))
    fall = (kind[:, 0] < 0).astype(np.int64)
    cand = np.arange(s)[None, :] * 2 + fall[:, None]                      # (N, S)
    tan_h = edge_tan(geom, cand, pos[:, :1])
    h = geom.mask_height_mm
    passing = np.ones(cand.shape, bool)
    for q in (1, 2):
        # edges 1 and 2 (where seen) must be mask edges l + 1 and l + 2
        nxt = np.minimum(cand + q, 2 * s - 1)
        wall = np.where((tan_h >= 0) == (nxt % 2 == 0), h, h + geom.mask_thickness_mm)
        dq = np.abs(geom.edges_mm[nxt] - wall * tan_h - pos[:, q:q + 1]) if q < e else 0.0
        seen = (count > q)[:, None]
        passing &= ~seen | ((dq <= tol) & (cand + q < 2 * s))
    n_pass = passing.sum(axis=1)
    sel = np.nonzero((n_pass == 1) & (count >= 2))[0]
    if sel.size == 0:
        return ok, np.zeros((0, e), np.int64), np.zeros((0, e))
    best = cand[sel, np.argmax(passing[sel], axis=1)][:, None]
    _, c1, l1, d1h = _hypotheses(geom, kind[sel], pos[sel], np.zeros(sel.size, np.int64),
                                 tol, best)
    good = c1[:, 0] == 0
    ok[sel[good]] = True
    return ok, l1[good, 0], d1h[good, 0]


def identify_edges(geom: AxisGeometry, kind: np.ndarray, pos: np.ndarray, count: np.ndarray,
                   tol: float) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Label each observed edge (N, E) with a mask edge (see the module docstring).

    Hypotheses anchored on the first edge are scored for every frame; frames that none of
    them explains fully are scored again anchored on the last edge (a spurious first edge
    then costs one rejected edge instead of the frame). Returns ``labels`` (N, E) int (-1
    unmatched), ``cost`` (N,) of the best hypothesis and ``ambiguous`` (N,) bool (another
    hypothesis as good labels the edges differently). Frames settled by
    :func:`_fast_labels` skip the full search (same answer, a fraction of the work).
    ``kind`` (N, E) +1 / -1 / 0, ``pos`` (N, E) mm, ``count`` (N,), ``tol`` mm.
    """
    n, e = kind.shape
    fast, f_lab, f_dist = _fast_labels(geom, kind, pos, count, tol)
    best_lab = np.full((n, e), -1, np.int64)
    d_best = np.full((n, e), 1e3)
    best_cost = np.zeros(n, np.int64)
    ambiguous = np.zeros(n, bool)
    best_lab[fast] = f_lab
    d_best[fast] = f_dist
    rest = np.nonzero(~fast)[0]
    if rest.size:
        lab_r, cost_r, amb_r, dist_r = _identify_full(geom, kind[rest], pos[rest],
                                                      count[rest], tol)
        best_lab[rest] = lab_r
        d_best[rest] = dist_r
        best_cost[rest] = cost_r
        ambiguous[rest] = amb_r
    # one mask edge per observed edge: keep the closest of duplicates
    dup = ((best_lab[:, :, None] == best_lab[:, None, :]) & (best_lab[:, :, None] >= 0)
           & (d_best[:, None, :] < d_best[:, :, None]))
    best_lab = np.where(dup.any(axis=-1), -1, best_lab)
    return best_lab, best_cost, ambiguous
