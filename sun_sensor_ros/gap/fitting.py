# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Fitting catalogue effects to a measurement set: splits, least squares, held-out scores.

The sensor-specific part lives in the kind's *gap model* (for example
:mod:`sun_sensor_ros.core.quadrant.gap_model`): it holds the data and the nominal
simulator parameters and turns a parameter set into per-sample residuals (for least
squares), per-sample held-out losses (twice the negative log-likelihood, in chi-square
units) and raw / decoded-angle metrics. This module is
sensor-agnostic: it fits a combination of effects plus the model's nuisance parameters
(source intensity, noise) with :func:`scipy.optimize.least_squares`, starting from the null
and from each effect's start values, and it scores the fit on held-out samples.
"""

from dataclasses import dataclass, field
import itertools
from typing import Any, Dict, List, Optional, Protocol, Sequence, Tuple

import numpy as np
from scipy.optimize import least_squares

from sun_sensor_ros.core.effects import apply_effects, Effect
from sun_sensor_ros.core.errors import CalibrationError

__all__ = [
    'FitResult',
    'GapModel',
    'SPLITS',
    'fit_combination',
    'make_split',
]

SPLITS = ('random', 'fov', 'time')


class GapModel(Protocol):
    """What the fitting needs from a sensor-specific gap model."""

    sensor: str
    base: Any              # noise-free nominal sim params (frozen dataclass)
    n_samples: int
    nuisance_names: Tuple[str, ...]

    def nuisance_start(self) -> np.ndarray:
        """Start values of the nuisance parameters."""

    def nuisance_bounds(self) -> Tuple[np.ndarray, np.ndarray]:
        """Bounds of the nuisance parameters."""

    def with_nuisance(self, params: Any, nu: np.ndarray) -> Any:
        """Apply nuisance values to a sim-params set."""

    def residuals(self, params: Any, nu: np.ndarray, idx: np.ndarray) -> np.ndarray:
        """Least-squares residual vector for samples ``idx``."""

    def sample_loss(self, params: Any, nu: np.ndarray, idx: np.ndarray) -> np.ndarray:
        """Per-sample loss (n,) on samples ``idx`` (twice the NLL, chi-square units)."""

    def fit_discrete(self, effect: Effect, params: Any, nu: np.ndarray,
                     idx: np.ndarray) -> Any:
        """Find the theta of a discrete effect (dead pixels) from samples ``idx``."""


@dataclass
class FitResult:
    """A fitted combination of effects."""

    effects: List[Effect]
    thetas: List[Any]
    nuisance: np.ndarray
    params: Any                      # sim params with effects and nuisance applied
    train_cost: float
    n_free: int
    success: bool = True
    message: str = ''
    extra: Dict[str, Any] = field(default_factory=dict)

    @property
    def names(self) -> List[str]:
        """Effect names of the combination."""
        return [e.name for e in self.effects]

    def described(self) -> Dict[str, Dict[str, Any]]:
        """Fitted parameters per effect (JSON-friendly)."""
        return {e.name: e.describe(t) for e, t in zip(self.effects, self.thetas)}

    def at_bound(self) -> Dict[str, List[str]]:
        """Return, per effect, the names of its parameters that ended at a bound."""
        return {e.name: e.at_bound(t) for e, t in zip(self.effects, self.thetas)}

    def absent(self) -> List[str]:
        """Return the discrete effects of the fit that found nothing (no free values)."""
        return [e.name for e, t in zip(self.effects, self.thetas)
                if e.discrete and e.n_free(t) == 0]

    def as_baseline(self, base: 'FitResult') -> 'FitResult':
        """Return this fit's effects at the baseline's values (an effect that is absent).

        Its refit can still lower the loss, but only by finishing the baseline's own
        optimisation, which is no evidence of the effect.
        """
        return FitResult(self.effects, self.thetas, base.nuisance.copy(), base.params,
                         base.train_cost, base.n_free, base.success,
                         'nothing found: the baseline model')


def make_split(kind: str, t: np.ndarray, angles_deg: np.ndarray, seed: int,
               test_fraction: float = 0.3) -> Tuple[np.ndarray, np.ndarray]:
    """Split sample indices into training and held-out parts.

    ``random``: a seeded random permutation. ``fov``: the field of view (the two angles,
    ``angles_deg`` (N, 2)) is cut into 5 x 5 tiles over the data's range and whole tiles are
    held out (random tiles until ``test_fraction`` is reached), so the held-out samples lie in
    FOV regions the fit never saw. ``time``: the last ``test_fraction`` of the samples in time
    order are held out. Returns sorted (train_idx, test_idx); raises CalibrationError if a
    part would hold fewer than 10 samples.
    """
    n = int(len(t))
    rng = np.random.default_rng(seed)
    if kind == 'random':
        perm = rng.permutation(n)
        k = int(round(test_fraction * n))
        test = perm[:k]
    elif kind == 'time':
        order = np.argsort(t, kind='stable')
        k = int(round(test_fraction * n))
        test = order[n - k:]
    elif kind == 'fov':
        a = np.asarray(angles_deg, dtype=np.float64)
        tiles = np.zeros(n, dtype=np.int64)
        for j in range(2):
            lo, hi = float(a[:, j].min()), float(a[:, j].max())
            width = (hi - lo) / 5.0 if hi > lo else 1.0
            tiles = tiles * 5 + np.clip(((a[:, j] - lo) / width).astype(np.int64), 0, 4)
        uniq = rng.permutation(np.unique(tiles))
        chosen: List[int] = []
        count = 0
        for u in uniq:
            if count >= test_fraction * n:
                break
            chosen.append(int(u))
            count += int(np.sum(tiles == u))
        test = np.flatnonzero(np.isin(tiles, chosen))
        if len(test) > 0.6 * n:  # one tile held most of the data: fall back to random
            test = rng.permutation(n)[:int(round(test_fraction * n))]
    else:
        raise CalibrationError(f"split: '{kind}' is not one of {', '.join(SPLITS)}")
    mask = np.zeros(n, dtype=bool)
    mask[test] = True
    train, test = np.flatnonzero(~mask), np.flatnonzero(mask)
    if len(train) < 10 or len(test) < 10:
        raise CalibrationError(f"split '{kind}': {len(train)} training and {len(test)} "
                               'held-out samples; at least 10 of each are needed')
    return train, test


def _pack(effects: Sequence[Effect]) -> Tuple[List[slice], int]:
    slices, k = [], 0
    for e in effects:
        n = 0 if e.discrete else e.n_params
        slices.append(slice(k, k + n))
        k += n
    return slices, k


def fit_combination(model: GapModel, effects: Sequence[Effect], train_idx: np.ndarray,
                    warm: Optional[Dict[str, Any]] = None, max_nfev: int = 60,
                    max_starts: int = 12, nu_start: Optional[np.ndarray] = None) -> FitResult:
    """Fit ``effects`` (and the nuisance parameters) to the training samples.

    ``nu_start``: the nuisances' start (default the model's ``nuisance_start``).

    Continuous parameters are fitted by bounded least squares (``trf``) from the best of a
    few start vectors (null, each parameter's ``starts``, the ``warm`` values of a previous
    fit keyed by effect name); discrete effects are found first by ``model.fit_discrete``
    given the continuous part, then the continuous part is refitted once.
    """
    effects = list(effects)
    warm = dict(warm or {})
    max_nfev = int(getattr(model, 'max_nfev', max_nfev))
    slices, k = _pack(effects)
    nu0 = model.nuisance_start() if nu_start is None else np.asarray(nu_start, dtype=float)
    nlo, nhi = model.nuisance_bounds()
    lo = np.concatenate([effects[i].lower() if not e.discrete else np.zeros(0)
                         for i, e in enumerate(effects)] + [nlo])
    hi = np.concatenate([effects[i].upper() if not e.discrete else np.zeros(0)
                         for i, e in enumerate(effects)] + [nhi])
    nu_scale = getattr(model, 'nuisance_scale', None)
    scale = np.concatenate([e.scale() if not e.discrete else np.zeros(0) for e in effects]
                           + [np.full(len(nu0), 0.05) if nu_scale is None
                              else np.asarray(nu_scale(), dtype=np.float64)])
    discrete: Dict[int, Any] = {i: warm.get(e.name, e.null()) for i, e in enumerate(effects)
                                if e.discrete}

    def build(x: np.ndarray) -> Tuple[Any, List[Any]]:
        thetas = []
        for i, e in enumerate(effects):
            thetas.append(discrete[i] if e.discrete else e.wrap(x[slices[i]]))
        p = apply_effects(model.base, zip(effects, thetas))
        return model.with_nuisance(p, x[k:]), thetas

    def fun(x: np.ndarray) -> np.ndarray:
        p, _ = build(x)
        r = model.residuals(p, x[k:], train_idx)
        return np.where(np.isfinite(r), r, 1e3)

    # Start vectors: per effect the null, its warm value and its per-parameter starts.
    per_effect: List[List[np.ndarray]] = []
    for e in effects:
        if e.discrete:
            per_effect.append([np.zeros(0)])
            continue
        cands = [e.null()]
        if e.name in warm:
            cands.insert(0, np.asarray(warm[e.name], dtype=np.float64))
        for j, prm in enumerate(e.params):
            for s in prm.starts:
                v = (warm[e.name].copy() if e.name in warm else e.null()).astype(np.float64)
                v[j] = s
                cands.append(v)
        extra = getattr(model, 'effect_starts', None)
        if extra is not None:
            cands.extend(np.asarray(c, dtype=np.float64) for c in extra(e))
        per_effect.append(cands)
    starts = []
    for combo in itertools.product(*per_effect):
        starts.append(np.concatenate(list(combo) + [nu0]))
        if len(starts) >= max_starts:
            break
    starts = [np.clip(s, lo, hi) for s in starts]

    def run_lsq(x0s: List[np.ndarray]) -> Tuple[np.ndarray, float, bool, str]:
        costs = []
        for s in x0s:
            r = fun(s)
            costs.append(0.5 * float(r @ r))
        order = np.argsort(costs)
        best = (x0s[int(order[0])], costs[int(order[0])], True, 'start')
        if k + len(nu0) == 0:
            return best
        for j in order[:2]:
            try:
                sol = least_squares(fun, x0s[int(j)], bounds=(lo, hi), x_scale=scale,
                                    method='trf', max_nfev=max_nfev, diff_step=1e-3)
            except (ValueError, np.linalg.LinAlgError) as exc:
                best_msg = f'least squares failed: {exc}'
                if best[2]:
                    best = (best[0], best[1], False, best_msg)
                continue
            if sol.cost < best[1]:
                best = (sol.x, float(sol.cost), bool(sol.success), str(sol.message))
        return best

    expensive = np.zeros(len(lo), dtype=bool)
    grids: Dict[int, np.ndarray] = {}
    is_exp = getattr(model, 'is_expensive', None)
    if is_exp is not None:
        for i, e in enumerate(effects):
            if e.discrete or not is_exp(e):
                continue
            for j, prm in enumerate(e.params):
                col = slices[i].start + j
                expensive[col] = True
                # A warm (previously fitted) parameter is only refined, not rescanned.
                grids[col] = (np.array([float(warm[e.name][j]) - prm.sample_high / 4,
                                        float(warm[e.name][j]) + prm.sample_high / 4])
                              if e.name in warm else _grid(prm, lo[col], hi[col], None))

    coupled = bool(getattr(model, 'coupled_nuisances', False))

    def run(x0s: List[np.ndarray]) -> Tuple[np.ndarray, float, bool, str]:
        if expensive.any():
            return _profiled(fun, x0s, lo, hi, scale, expensive, grids, coupled)
        return run_lsq(x0s)

    x, cost, ok, msg = run(starts)
    if discrete:
        p_cont, _ = build(x)
        for i in discrete:
            discrete[i] = model.fit_discrete(effects[i], p_cont, x[k:], train_idx)
        if expensive.any():
            x, cost = _inner(fun, x, lo, hi, scale, ~expensive)
        else:
            x, cost, ok, msg = run([x])
    params, thetas = build(x)
    n_free = k + sum(effects[i].n_free(discrete[i]) for i in discrete)
    return FitResult(effects, thetas, x[k:].copy(), params, cost, n_free, ok, msg)


def _grid(prm: Any, lo: float, hi: float, warm: Optional[float]) -> np.ndarray:
    """Return coarse scan values of one expensive parameter (over its sampling range)."""
    if prm.signed:
        g = prm.null + np.linspace(-1.2 * prm.sample_high, 1.2 * prm.sample_high, 7)
    else:
        g = prm.null + np.linspace(0.0, 1.2 * prm.sample_high, 5)
    g = list(np.clip(g, lo, hi))
    if warm is not None:
        g.append(float(warm))
    return np.unique(np.asarray(g, dtype=np.float64))


def _inner(fun: Any, x: np.ndarray, lo: np.ndarray, hi: np.ndarray, scale: np.ndarray,
           free: np.ndarray, max_nfev: int = 15) -> Tuple[np.ndarray, float]:
    """Least squares over the cheap coordinates ``free`` with the others held fixed."""
    if not free.any():
        r = fun(x)
        return x, 0.5 * float(r @ r)

    def f2(c: np.ndarray) -> np.ndarray:
        y = x.copy()
        y[free] = c
        return fun(y)
    try:
        sol = least_squares(f2, np.clip(x[free], lo[free], hi[free]),
                            bounds=(lo[free], hi[free]), x_scale=scale[free], method='trf',
                            max_nfev=max_nfev, diff_step=1e-3)
    except (ValueError, np.linalg.LinAlgError):
        r = fun(x)
        return x, 0.5 * float(r @ r)
    y = x.copy()
    y[free] = sol.x
    return y, float(sol.cost)


def _valley(fun: Any, x: np.ndarray, j: int, step: float, lo: np.ndarray, hi: np.ndarray,
            scale: np.ndarray, free: np.ndarray) -> np.ndarray:
    """Return the search direction of coordinate ``j`` with the ``free`` ones following it.

    The free coordinates are re-optimised once with ``j`` moved by ``step``; the direction
    is the secant from ``x`` to that point, so a scan along it follows the valley of the
    cost rather than crossing it. (Finite differences at the free coordinates' own scales
    do not do: the likelihood of 1-bit codes is flat between pixel crossings.)
    """
    v = x[j] + step if x[j] + step <= hi[j] else x[j] - step
    y = x.copy()
    y[j] = float(np.clip(v, lo[j], hi[j]))
    if abs(y[j] - x[j]) < 1e-12:
        return np.eye(len(x))[j]
    y, _ = _inner(fun, y, lo, hi, scale, free)
    d = (y - x) / (y[j] - x[j])
    d[j] = 1.0
    return d


def _along(x: np.ndarray, j: int, v: float, d: np.ndarray, lo: np.ndarray, hi: np.ndarray
           ) -> np.ndarray:
    """Return ``x`` with coordinate ``j`` at ``v`` (within its bounds), the others along ``d``."""
    return np.clip(x + (float(np.clip(v, lo[j], hi[j])) - x[j]) * d, lo, hi)


def _profiled(fun: Any, x0s: List[np.ndarray], lo: np.ndarray, hi: np.ndarray,
              scale: np.ndarray, expensive: np.ndarray, grids: Dict[int, np.ndarray],
              coupled: bool = False) -> Tuple[np.ndarray, float, bool, str]:
    """Fit with a coordinate search over the expensive (geometry) parameters.

    The likelihood of 1-bit codes is rough at the micrometre scale, and every change of the
    geometry costs a ray trace, so the geometry parameters are scanned on a coarse grid and
    refined by halving steps (the cheap parameters - nuisances, readout effects - held, or
    with ``coupled`` following the geometry along :func:`_valley`, and then refined in a
    second sweep), and the cheap parameters are re-optimised by least squares after each
    coordinate.
    """
    free = ~expensive
    costs = []
    for s in x0s:
        r = fun(s)
        costs.append(0.5 * float(r @ r))
    x = x0s[int(np.argmin(costs))].copy()
    x, cost = _inner(fun, x, lo, hi, scale, free)
    cols = list(np.flatnonzero(expensive))

    def cost_at(y: np.ndarray) -> float:
        r = fun(y)
        return 0.5 * float(r @ r)

    # Scan and refine each geometry coordinate with the cheap parameters held at their
    # current values or along the valley (one ray trace per point), then re-optimise the
    # cheap parameters.
    for sweep in range(2 if len(cols) > 1 or coupled else 1):
        for j in cols:
            g = grids[j]
            step = float(np.median(np.diff(g))) / 2.0 if len(g) > 1 else scale[j]
            if sweep:
                step /= 4.0
            d = _valley(fun, x, j, 2.0 * step, lo, hi, scale, free) if coupled \
                else np.eye(len(x))[j]
            cands = g if (sweep == 0 and len(g) > 2) else np.array([])
            for v in cands:
                if abs(v - x[j]) < 1e-12:
                    continue
                y = _along(x, j, v, d, lo, hi)
                c = cost_at(y)
                if c < cost:
                    x, cost = y, c
            for _ in range(4):
                for v in (x[j] - step, x[j] + step):
                    y = _along(x, j, v, d, lo, hi)
                    c = cost_at(y)
                    if c < cost:
                        x, cost = y, c
                step /= 2.0
            x, cost = _inner(fun, x, lo, hi, scale, free, max_nfev=8)
    x, cost = _inner(fun, x, lo, hi, scale, free)
    return x, cost, True, 'profile search'
