# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Fit the regression model: ratio patterns, form and degree by k-fold cross-validation.

The input is the light signals (N, 4) of the calibration samples (dark-subtracted, in model
channel order) and their true projection angles (N, 2) deg
(:func:`sun_sensor_ros.core.frames.vector_to_angles`, in deg).
For each axis every balanced channel pattern (:data:`PATTERNS`: the quadrant sums and
differences, the lateral pairs of a PSD, the diagonals) and every odd degree is scored by
its k-fold cross-validated RMS; the 2-D form then uses the two best patterns. The form of
the lower combined CV error wins, and within it the lowest degree whose CV error is within
:data:`DEGREE_TOLERANCE` of the best (a simpler polynomial extrapolates better). The chosen
model is refitted on all samples; coefficient uncertainties come from its residual and
the normal matrix.

References that are not truth (errors in variables): with a per-sample 1-sigma error of the
reference angles (``sigma_ref_deg``, the measurement set's ``sun_sigma_deg``), each sample's
squared residual is expected to be ``s_model^2 + sigma_ref^2`` (the sensor's own scatter
through the model plus the reference's), so every fit, CV score and uncertainty is weighted
least squares with ``w = 1 / (s_model^2 + sigma_ref^2)`` per axis; ``s_model^2`` is what of
the unweighted CV residual the reference errors do not explain. CV errors stay in deg
(weighted RMS, weights of mean 1).
"""

from dataclasses import dataclass, field
import math
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from sun_sensor_ros.core.reference import reference_weights
from sun_sensor_ros.core.regression.params import (check_regression, FORMS, MAX_DEGREE,
                                                   poly2d_exponents, PREFIX)

__all__ = ['DEGREE_TOLERANCE', 'PATTERNS', 'RegressionFit', 'design', 'fit_regression',
           'normalise', 'ratio_of']

#: Balanced channel weights [A, B, C, D] (up to sign): two against two, one against one.
PATTERNS: Tuple[Tuple[int, int, int, int], ...] = (
    (-1, 1, 1, -1), (1, 1, -1, -1), (1, -1, 1, -1),
    (-1, 1, 0, 0), (0, 0, -1, 1), (-1, 0, 1, 0), (0, -1, 0, 1), (-1, 0, 0, 1), (0, -1, 1, 0))
#: A degree whose CV error is within this fraction of the best is preferred if lower.
DEGREE_TOLERANCE = 0.02
_K_FOLDS = 5
_MIN_SAMPLES = 30


def ratio_of(light: np.ndarray, pattern: Sequence[int]) -> np.ndarray:
    """Return the ratios (N,) ``(w . s) / sum(s)`` of light signals (N, 4)."""
    s = np.asarray(light, dtype=np.float64)
    w = np.asarray(pattern, dtype=np.float64)
    num = ((w[0] * s[:, 0] + w[1] * s[:, 1]) + w[2] * s[:, 2]) + w[3] * s[:, 3]
    return num / (((s[:, 0] + s[:, 1]) + s[:, 2]) + s[:, 3])


def normalise(r: np.ndarray, centred: bool) -> Tuple[float, float]:
    """Return (center, scale) mapping the ratios ``r`` (N,) into [-1, 1].

    ``centred``: onto [-1, 1] (the 2-D form); else the center stays 0 and the scale is
    ``max |r|``, so an odd polynomial of ``t`` stays odd in ``r`` (the odd form: an offset
    goes into its constant term).
    """
    lo, hi = float(np.min(r)), float(np.max(r))
    if centred:
        return 0.5 * (lo + hi), max(0.5 * (hi - lo), 1e-9)
    return 0.0, max(abs(lo), abs(hi), 1e-9)


def design(form: str, degree: int, t_own: np.ndarray, t_other: np.ndarray) -> np.ndarray:
    """Return the design matrix (N, m) of one axis in the coefficient order of the kernel.

    ``odd``: ``[1, t, t^3, ...]`` of the axis' own normalised ratio; ``poly2d``: the
    monomials ``t_x^i t_y^j`` (``t_own`` is t_x, ``t_other`` t_y).
    """
    if form == 'odd':
        cols = [np.ones_like(t_own)] + [t_own ** p for p in range(1, int(degree) + 1, 2)]
    else:
        cols = [t_own ** i * t_other ** j for i, j in poly2d_exponents(degree)]
    return np.stack(cols, axis=1)


def _folds(n: int, k: int) -> np.ndarray:
    """Return fold labels (n,): a fixed permutation, so the choice is reproducible."""
    return np.random.default_rng(0).permutation(n) % k


def _cv_rms(a: np.ndarray, y: np.ndarray, folds: np.ndarray, k: int, w: np.ndarray) -> float:
    """Return the k-fold cross-validated weighted RMS residual of the fit y ~ a.

    ``w`` (N,): least-squares weights of mean 1 (all ones: ordinary least squares).
    """
    sw = np.sqrt(w)
    aw, yw = a * sw[:, None], y * sw
    # (each fold's normal equations once: a training set's are the total less its fold's,
    # a small solve instead of a least squares over every training row)
    parts = [(aw[folds == f], yw[folds == f]) for f in range(k)]
    grams = [(af.T @ af, af.T @ yf) for af, yf in parts]
    g_all = sum(g for g, _ in grams)
    b_all = sum(b for _, b in grams)
    sq = 0.0
    for (af, yf), (g, b) in zip(parts, grams):
        coef = np.linalg.lstsq(g_all - g, b_all - b, rcond=None)[0]
        sq += float(np.sum((af @ coef - yf) ** 2))
    return math.sqrt(sq / y.shape[0])


@dataclass(frozen=True)
class RegressionFit:
    """A fitted regression model (the ``regression.*`` parameters) and how it was chosen.

    ``table`` lists every scored candidate (form, axis, pattern, degree, cv_rms_deg).
    """

    form: str
    degrees: Tuple[int, int]
    patterns: Tuple[Tuple[int, ...], Tuple[int, ...]]
    center: Tuple[float, float]
    scale: Tuple[float, float]
    coefs: Tuple[Tuple[float, ...], Tuple[float, ...]]
    coef_sigma: Tuple[Tuple[float, ...], Tuple[float, ...]]
    cv_rms_deg: Tuple[float, float]
    table: Tuple[Dict[str, Any], ...] = field(default=(), repr=False)

    def params(self, range_margin: float = 0.05) -> Dict[str, Any]:
        """Return the ``regression.*`` parameter values (and the cross-validated residual)."""
        return {PREFIX + 'form': self.form,
                PREFIX + 'pattern_x': list(self.patterns[0]),
                PREFIX + 'pattern_y': list(self.patterns[1]),
                PREFIX + 'degree_x': int(self.degrees[0]),
                PREFIX + 'degree_y': int(self.degrees[1]),
                PREFIX + 'center': list(self.center), PREFIX + 'scale': list(self.scale),
                PREFIX + 'coef_x': list(self.coefs[0]), PREFIX + 'coef_y': list(self.coefs[1]),
                PREFIX + 'range_margin': float(range_margin),
                PREFIX + 'residual_deg': [float(v) for v in self.cv_rms_deg]}


def _best_degree(scores: Dict[int, float]) -> int:
    """Return the lowest degree within DEGREE_TOLERANCE of the best CV error."""
    best = min(scores.values())
    return min(d for d, v in scores.items() if v <= best * (1.0 + DEGREE_TOLERANCE) + 1e-12)


def _odd_degrees() -> List[int]:
    return [0] + list(range(1, MAX_DEGREE['odd'] + 1, 2))


def _score_odd(t: Dict[Tuple[int, ...], np.ndarray], y: np.ndarray, folds: np.ndarray,
               table: List[Dict[str, Any]], axis: str, w: np.ndarray
               ) -> List[Tuple[float, Tuple[int, ...], int]]:
    """Score every (pattern, odd degree) of one axis; return (cv, pattern, degree), best first."""
    ranked = []
    for pat, tp in t.items():
        scores = {d: _cv_rms(design('odd', d, tp, tp), y, folds, _K_FOLDS, w)
                  for d in _odd_degrees()}
        for d, v in scores.items():
            table.append({'form': 'odd', 'axis': axis, 'pattern': list(pat), 'degree': d,
                          'cv_rms_deg': v})
        d = _best_degree(scores)
        ranked.append((scores[d], pat, d))
    return sorted(ranked)


def _refit(form: str, degree: int, t_own: np.ndarray, t_other: np.ndarray, y: np.ndarray,
           w: np.ndarray) -> Tuple[Tuple[float, ...], Tuple[float, ...]]:
    """Weighted least-squares coefficients on all samples and their 1-sigma uncertainties."""
    sw = np.sqrt(w)
    a = design(form, degree, t_own, t_other) * sw[:, None]
    y = y * sw
    coef, *_ = np.linalg.lstsq(a, y, rcond=None)
    dof = max(a.shape[0] - a.shape[1], 1)
    res_var = float(np.sum((a @ coef - y) ** 2)) / dof
    cov = res_var * np.linalg.pinv(a.T @ a)
    return (tuple(float(c) for c in coef),
            tuple(float(math.sqrt(max(v, 0.0))) for v in np.diag(cov)))


def fit_regression(light: np.ndarray, angles_deg: np.ndarray,
                   forms: Sequence[str] = FORMS,
                   sigma_ref_deg: Optional[np.ndarray] = None) -> RegressionFit:
    """Fit the regression model to light signals (N, 4) and reference angles (N, 2) deg.

    ``forms`` restricts the candidate forms; ``sigma_ref_deg`` (N,), the reference's
    per-sample 1-sigma error, weighs the samples (errors in variables, module docstring;
    None: the references are truth). Rows with a non-finite ratio or angle are dropped; a
    ValueError says when fewer than 30 rows remain.
    """
    s = np.asarray(light, dtype=np.float64)
    ang = np.asarray(angles_deg, dtype=np.float64)
    t_raw = {p: ratio_of(s, p) for p in PATTERNS}
    ok = np.all(np.isfinite(ang), axis=1)
    for r in t_raw.values():
        ok &= np.isfinite(r)
    if int(ok.sum()) < _MIN_SAMPLES:
        raise ValueError(f'regression fit: {int(ok.sum())} usable samples, at least '
                         f'{_MIN_SAMPLES} are needed')
    s, ang = s[ok], ang[ok]
    fit = _fit(s, ang, forms, (np.ones(ang.shape[0]),) * 2)
    if sigma_ref_deg is None:
        return fit
    sig = np.asarray(sigma_ref_deg, dtype=np.float64)[ok]
    return _fit(s, ang, forms, tuple(reference_weights(sig, cv) for cv in fit.cv_rms_deg))


def _fit(s: np.ndarray, ang: np.ndarray, forms: Sequence[str],
         w: Tuple[np.ndarray, np.ndarray]) -> RegressionFit:
    """Fit usable rows: light (N, 4), angles (N, 2) deg, per-axis weights (N,) of mean 1."""
    t_raw = {p: ratio_of(s, p) for p in PATTERNS}
    norm = {(p, c): normalise(r, c) for p, r in t_raw.items() for c in (False, True)}
    t = {key: (t_raw[key[0]] - n[0]) / n[1] for key, n in norm.items()}
    odd_t = {p: t[(p, False)] for p in PATTERNS}
    folds = _folds(ang.shape[0], _K_FOLDS)
    table: List[Dict[str, Any]] = []
    rank_x = _score_odd(odd_t, ang[:, 0], folds, table, 'x', w[0])
    rank_y = _score_odd(odd_t, ang[:, 1], folds, table, 'y', w[1])
    pat_x = rank_x[0][1]
    pat_y = next(p for _, p, _ in rank_y if p != pat_x)
    cands = []
    if 'odd' in forms:
        (cx, px, dx), (cy, py, dy) = rank_x[0], rank_y[0]
        cands.append((math.hypot(cx, cy), 'odd', (px, py), (dx, dy), (cx, cy)))
    if 'poly2d' in forms:
        tx, ty = t[(pat_x, True)], t[(pat_y, True)]
        best = []
        for axis, y, wa in (('x', ang[:, 0], w[0]), ('y', ang[:, 1], w[1])):
            scores = {d: _cv_rms(design('poly2d', d, tx, ty), y, folds, _K_FOLDS, wa)
                      for d in range(MAX_DEGREE['poly2d'] + 1)}
            for d, v in scores.items():
                table.append({'form': 'poly2d', 'axis': axis,
                              'pattern': [list(pat_x), list(pat_y)], 'degree': d,
                              'cv_rms_deg': v})
            d = _best_degree(scores)
            best.append((d, scores[d]))
        cands.append((math.hypot(best[0][1], best[1][1]), 'poly2d', (pat_x, pat_y),
                      (best[0][0], best[1][0]), (best[0][1], best[1][1])))
    _, form, pats, degs, cv = min(cands, key=lambda c: c[0])
    keys = ((pats[0], form != 'odd'), (pats[1], form != 'odd'))
    own = (t[keys[0]], t[keys[1]]) if form == 'odd' else (t[keys[0]], t[keys[0]])
    other = (t[keys[0]], t[keys[1]]) if form == 'odd' else (t[keys[1]], t[keys[1]])
    fits = [_refit(form, degs[i], own[i], other[i], ang[:, i], w[i]) for i in range(2)]
    check_regression(form, degs, [f[0] for f in fits], pats)
    return RegressionFit(form=form, degrees=(int(degs[0]), int(degs[1])), patterns=pats,
                         center=(norm[keys[0]][0], norm[keys[1]][0]),
                         scale=(norm[keys[0]][1], norm[keys[1]][1]),
                         coefs=(fits[0][0], fits[1][0]), coef_sigma=(fits[0][1], fits[1][1]),
                         cv_rms_deg=(float(cv[0]), float(cv[1])), table=tuple(table))
