# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Robust nonlinear least squares with parameter uncertainties, shared by both sensors.

The residual function maps a parameter vector to per-sample residuals (M, K) (K components
per sample: two angle axes, four channels, ...). Outlying samples are removed by iterative
sigma clipping on the per-sample residual norm (threshold ``clip_sigma`` times a MAD-based
robust scale), after a first round with a soft-L1 loss, the fit repeated until the kept
set is stable. Uncertainties are a cluster-robust (per sample), leverage-corrected (HC3)
sandwich covariance, never smaller than the classic ``s^2 (J'J)^-1``; the reported sigma is
its square root (1 sigma) and the reports quote intervals with :data:`COVERAGE_FACTOR`
(+-2 sigma, about 95 %).
"""

from dataclasses import dataclass, field
import math
from typing import Any, Callable, Dict, List, Optional, Sequence

import numpy as np
from scipy.optimize import least_squares

from sun_sensor_ros.core.errors import CalibrationError

__all__ = [
    'COVERAGE_FACTOR',
    'CalibrationFit',
    'FitParam',
    'LsqResult',
    'find_unconstrained',
    'jackknife_sigma',
    'robust_least_squares',
]

#: Reported uncertainties are quoted as +- COVERAGE_FACTOR * sigma (about 95 %).
COVERAGE_FACTOR = 2.0

ResidualFn = Callable[[np.ndarray, np.ndarray], np.ndarray]


@dataclass
class FitParam:
    """One scalar parameter of a calibration.

    ``name`` is the full parameter name, with ``[i]`` for an array element
    (``calibration.poly_x[0]``). ``fitted`` False means the data did not constrain it and the
    base value was kept; ``note`` says why. ``sigma`` is 1 sigma (NaN if not fitted).
    """

    name: str
    value: float
    sigma: float
    base: float
    fitted: bool = True
    note: str = ''
    stage: str = ''

    def as_dict(self) -> Dict[str, object]:
        """Return a JSON-friendly dict."""
        return {'name': self.name, 'value': float(self.value),
                'sigma': None if not np.isfinite(self.sigma) else float(self.sigma),
                'base': float(self.base), 'fitted': self.fitted, 'note': self.note,
                'stage': self.stage}


@dataclass
class CalibrationFit:
    """A kind's calibration: the values to write, the fitted parameters, bookkeeping."""

    values: Dict[str, Any]
    params: List[FitParam]
    notes: List[str] = field(default_factory=list)
    stages: List[Dict[str, Any]] = field(default_factory=list)
    rejected: int = 0
    reject_reason: str = ''
    #: a fit of the raw signals: its residual RMS over the noise estimated from the data
    #: (nan: not such a fit, or no noise estimate)
    raw_gof: float = math.nan


@dataclass
class LsqResult:
    """Outcome of :func:`robust_least_squares`."""

    theta: np.ndarray
    sigma: np.ndarray
    cov: np.ndarray
    kept: np.ndarray            # (N,) bool: samples used in the final fit
    residuals: np.ndarray       # (N, K) residuals of every sample at the final theta
    rejected_reason: str = ''
    iterations: int = 0
    extra: Dict[str, object] = field(default_factory=dict)

    @property
    def n_rejected(self) -> int:
        """Return the number of samples removed as outliers."""
        return int((~self.kept).sum())


def _robust_scale(norms: np.ndarray) -> float:
    """Robust RMS of per-sample residual norms (MAD based, consistent for Gaussians)."""
    med = float(np.median(norms))
    mad = float(np.median(np.abs(norms - med)))
    # For a chi distribution the MAD rule is rough; combine with the median as a floor.
    return max(1.4826 * mad + med, 1e-300)


def _covariance(jac: np.ndarray, res: np.ndarray, k: int = 1) -> np.ndarray:
    """Cluster-robust sandwich covariance from J (M, P) and r (M,), floored by the classic one.

    The M = N * k residuals come in clusters of ``k`` per sample (for example the x and y
    angle errors of one sample, which share its noise). Each residual is inflated by
    ``1 / (1 - h)`` with ``h`` its leverage (the HC3 / jackknife correction, which keeps
    the intervals honest for a few hundred samples), then the meat sums per sample:
    ``(J'J)^-1 [sum_s (J_s' r_s)(J_s' r_s)'] (J'J)^-1``. The result is never below the
    classic ``s^2 (J'J)^-1`` on the diagonal.
    """
    m, p = jac.shape
    dof = max(m - p, 1)
    jtj_inv = np.linalg.pinv(jac.T @ jac)
    s2 = float(res @ res) / dof
    classic = s2 * jtj_inv
    lev = np.clip(np.sum((jac @ jtj_inv) * jac, axis=1), 0.0, 0.99)
    r_adj = res / (1.0 - lev)
    score = (jac * r_adj[:, None]).reshape(m // k, k, p).sum(axis=1)  # (N, P)
    sandwich = jtj_inv @ (score.T @ score) @ jtj_inv
    d = np.sqrt(np.maximum(np.diag(sandwich), np.diag(classic))
                / np.maximum(np.diag(sandwich), 1e-300))
    return sandwich * np.outer(d, d)


def robust_least_squares(residual_fn: ResidualFn, theta0: Sequence[float], n_samples: int,
                         x_scale: Optional[Sequence[float]] = None,
                         clip_sigma: float = 4.0, max_clip_iter: int = 6,
                         diff_step: Optional[Sequence[float]] = None,
                         progress: Optional[Callable[[int], None]] = None,
                         penalty: float = 10.0) -> LsqResult:
    """Fit ``theta`` minimising the residuals of the kept samples, clipping outliers.

    Args:
        residual_fn: ``f(theta, idx) -> (len(idx), K)`` residuals of samples ``idx``; NaN
            for a sample the model cannot evaluate at ``theta`` (for example one the
            decoder flags invalid there).
        theta0: (P,) start values.
        n_samples: N, the number of samples.
        x_scale: (P,) typical parameter scales (finite-difference steps are relative to them).
        clip_sigma: samples whose residual norm exceeds ``clip_sigma`` robust sigmas are
            rejected (0 disables clipping and the robust first round).
        max_clip_iter: clipping rounds at most.
        diff_step: (P,) absolute finite-difference steps (default 1e-4 * x_scale).
        progress: called with 1 after every clipping round (progress bars).
        penalty: residual given to NaN entries while iterating (discourages losing samples).

    Returns:
        :class:`LsqResult`; ``sigma`` is the 1-sigma uncertainty of each parameter. Samples
        whose residual is NaN at the solution or within one finite-difference step of it
        are excluded from the covariance and counted as rejected (reason stated).

    """
    theta = np.asarray(theta0, dtype=np.float64).copy()
    p = theta.size
    scale = np.ones(p) if x_scale is None else np.asarray(x_scale, dtype=np.float64)
    steps = (1e-4 * scale) if diff_step is None else np.asarray(diff_step, dtype=np.float64)
    all_idx = np.arange(n_samples)
    kept = np.ones(n_samples, dtype=bool)
    reasons = []
    it = 0
    res_all = None

    def raw_res(th: np.ndarray, idx: np.ndarray) -> np.ndarray:
        r = np.asarray(residual_fn(th, idx), dtype=np.float64)
        return r[:, None] if r.ndim == 1 else r

    for it in range(1, max_clip_iter + 1):
        idx = all_idx[kept]
        if idx.size < p + 1:
            raise CalibrationError(f'too few samples left after outlier rejection: {idx.size} '
                                   f'for {p} parameters')

        def fun(th: np.ndarray, idx=idx) -> np.ndarray:
            r = raw_res(th, idx).ravel()
            return np.where(np.isfinite(r), r, penalty)

        def jac(th: np.ndarray, idx=idx) -> np.ndarray:
            # Forward differences while iterating (half the cost); central ones at the end.
            f0 = fun(th, idx)
            cols = []
            for i in range(th.size):
                tp = th.copy()
                tp[i] += steps[i]
                cols.append((fun(tp, idx) - f0) / steps[i])
            return np.stack(cols, axis=1)

        if it == 1 and clip_sigma > 0:
            # First round: a robust (soft L1) loss so that gross outliers cannot drag the
            # start; its scale is the robust spread of the start residuals.
            r0 = fun(theta, idx)
            f_scale = max(1.4826 * float(np.median(np.abs(r0))), 1e-12) * 2.0
            sol = least_squares(fun, theta, jac=jac, x_scale=scale, method='trf',
                                loss='soft_l1', f_scale=f_scale, xtol=1e-6, ftol=1e-6,
                                gtol=1e-8, max_nfev=30)
            theta = sol.x
        sol = least_squares(fun, theta, jac=jac, x_scale=scale,
                            method='lm' if idx.size * 1 >= p else 'trf', xtol=1e-12,
                            ftol=1e-12, gtol=1e-12, max_nfev=200)
        theta = sol.x
        res_all = raw_res(theta, all_idx)
        if progress is not None:
            progress(1)
        if clip_sigma <= 0:
            break
        norms = np.sqrt(np.sum(res_all ** 2, axis=1))
        finite = np.isfinite(norms)
        if not (kept & finite).any():
            # (no spread to clip by: the model decodes none of the samples it was fitted to)
            raise CalibrationError('too few samples left after outlier rejection: 0 of the '
                                   f'{int(kept.sum())} fitted decode with the fitted values')
        thr = clip_sigma * _robust_scale(norms[kept & finite])
        new_kept = finite & (norms <= thr)
        if np.array_equal(new_kept, kept):
            break
        kept = new_kept
        reasons = []
        if (finite & ~new_kept).any():
            reasons.append(f'{int((finite & ~new_kept).sum())} with residual norm above '
                           f'{clip_sigma:g} robust sigmas ({thr:.4g}), iterative sigma '
                           'clipping')
        if (~finite).any():
            reasons.append(f'{int((~finite).sum())} undefined (decoded invalid) at the '
                           'solution')
    n_clipped = int((~kept).sum())
    # Covariance: central differences over the kept samples; drop samples whose residual is
    # undefined at or next to the solution (a validity flip would fake a huge derivative).
    idx = all_idx[kept]
    r0 = raw_res(theta, idx)
    cols = []
    unstable = ~np.isfinite(r0).all(axis=1)
    for i in range(p):
        tp, tm = theta.copy(), theta.copy()
        tp[i] += steps[i]
        tm[i] -= steps[i]
        rp, rm = raw_res(tp, idx), raw_res(tm, idx)
        unstable |= ~np.isfinite(rp).all(axis=1) | ~np.isfinite(rm).all(axis=1)
        cols.append((rp - rm) / (2.0 * steps[i]))
    if unstable.any():
        kept[idx[unstable]] = False
        reasons.append(f'{int(unstable.sum())} sample(s) undefined (decoded invalid) at or next '
                       'to the solution')
    good = ~unstable
    j = np.stack([c[good].ravel() for c in cols], axis=1)
    r = r0[good].ravel()
    if r.size <= p:
        raise CalibrationError(f'too few usable samples for {p} parameters: {good.sum()}')
    cov = _covariance(j, r, r0.shape[1])
    sigma = np.sqrt(np.maximum(np.diag(cov), 0.0))
    reason = '; '.join(reasons) if not kept.all() else ''
    return LsqResult(theta, sigma, cov, kept, res_all, reason, it,
                     {'jacobian': j, 'n_clipped': n_clipped})


def _fd_jacobian(fun: Callable[[np.ndarray], np.ndarray], theta: np.ndarray,
                 steps: np.ndarray) -> np.ndarray:
    """Central finite-difference Jacobian (M, P)."""
    cols = []
    for i in range(theta.size):
        tp = theta.copy()
        tm = theta.copy()
        tp[i] += steps[i]
        tm[i] -= steps[i]
        cols.append((fun(tp) - fun(tm)) / (2.0 * steps[i]))
    return np.stack(cols, axis=1)


def find_unconstrained(jac: np.ndarray, names: Sequence[str], scale: Sequence[float],
                       rel_tol: float = 1e-7) -> List[str]:
    """Return the parameters the data cannot constrain, worst first (greedy).

    Columns of ``jac`` (M, P) are scaled by ``scale``; a zero column is unconstrained; while
    the scaled matrix is rank deficient (singular value below ``rel_tol`` of the largest),
    the parameter with the largest weight in the weakest singular vector is removed.
    """
    j = np.asarray(jac, dtype=np.float64) * np.asarray(scale, dtype=np.float64)[None, :]
    names = list(names)
    out: List[str] = []
    active = list(range(len(names)))
    norms = np.linalg.norm(j, axis=0)
    ref = max(float(norms.max()) if norms.size else 0.0, 1e-300)
    for i in list(active):
        if norms[i] <= rel_tol * ref or not np.isfinite(norms[i]):
            out.append(names[i])
            active.remove(i)
    while len(active) > 1:
        sub = j[:, active]
        sub = sub / np.linalg.norm(sub, axis=0)[None, :]
        _, s, vt = np.linalg.svd(sub, full_matrices=False)
        if s[-1] > np.sqrt(rel_tol) * s[0]:
            break
        worst = active[int(np.argmax(np.abs(vt[-1])))]
        out.append(names[worst])
        active.remove(worst)
    return out


def jackknife_sigma(residual_fn: ResidualFn, lsq: LsqResult, x_scale: Sequence[float],
                    groups: int = 10, seed: int = 0,
                    diff_step: Optional[Sequence[float]] = None,
                    progress: Optional[Callable[[int], None]] = None) -> np.ndarray:
    """Delete-a-group jackknife 1-sigma of the parameters of a finished fit.

    The kept samples are split at random into ``groups`` groups; the fit is repeated
    without each group (starting from the solution, no further clipping) and
    ``var = (G - 1) / G * sum_g (theta_g - mean)^2``. Slower than the sandwich but it
    makes no smoothness or independence assumption beyond exchangeable groups; it is used
    where the decoder's quantisation makes the linearised covariance optimistic.
    """
    kept = np.flatnonzero(lsq.kept)
    rng = np.random.default_rng(seed)
    labels = rng.permutation(kept.size) % groups
    p = lsq.theta.size
    scale = np.asarray(x_scale, dtype=np.float64)
    steps = (1e-4 * scale) if diff_step is None else np.asarray(diff_step, dtype=np.float64)
    est = []
    for g in range(groups):
        idx = kept[labels != g]

        def fun(th: np.ndarray, idx=idx) -> np.ndarray:
            r = np.asarray(residual_fn(th, idx), dtype=np.float64).ravel()
            return np.where(np.isfinite(r), r, 10.0)

        def jac(th: np.ndarray, idx=idx) -> np.ndarray:
            f0 = fun(th, idx)
            cols = []
            for i in range(p):
                tp = th.copy()
                tp[i] += steps[i]
                cols.append((fun(tp, idx) - f0) / steps[i])
            return np.stack(cols, axis=1)
        sol = least_squares(fun, lsq.theta, jac=jac, x_scale=scale, method='lm', xtol=1e-10,
                            ftol=1e-10, gtol=1e-10, max_nfev=50)
        est.append(sol.x)
        if progress is not None:
            progress(1)
    est = np.asarray(est)
    return np.sqrt((groups - 1) / groups * np.sum((est - est.mean(axis=0)) ** 2, axis=0))
