# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Gap diagnosis without truth: the sun direction as a nuisance carried by the gyro rates.

A truthless measurement set has body rates (``w_x, w_y, w_z``, rad/s; in the sensor frame,
or in the body frame turned by the parameters' mounting rotation,
:func:`sun_sensor_ros.core.rates.rates_in_sensor_frame`) but no reference sun vectors.
Per segment (:func:`sun_sensor_ros.core.rates.segment_ids`) the sun is one inertial
direction, carried into the sensor frame by integrating the rates minus a gyro bias
(:func:`sun_sensor_ros.core.rates.rate_attitudes`). :class:`TruthlessGapModel`
wraps the kind's own gap model: its nuisances are the kind's (source intensity) plus two
tangent angles of each segment's sun direction and the three bias components, so the
existing fitting (:func:`sun_sensor_ros.gap.fitting.fit_combination`), scores and
significance rules of :func:`sun_sensor_ros.gap.diagnose.diagnose` apply unchanged with the
nuisances fitted jointly with every effect.

The start of each segment's sun direction is the mean of the decoded measured vectors
carried back to the segment's first sample. A segment the decoder rejects (too few valid
samples, but the sun seen: a gap or offset that pushes the spot out of the decoder's fine
field) starts where the nominal model fits its raw samples best, on a grid over the kind's
field (:func:`_grid_start`). Effects that the nuisances absorb are found
from the residual Jacobian (:meth:`TruthlessGapModel.unobservable`): an effect whose
columns lie in the span of the nuisance columns cannot be told apart from a different sun
direction or bias, and is left out of the verdict with that reason.
"""

from typing import Any, Dict, Mapping, Optional, Sequence, Tuple

import numpy as np

from sun_sensor_ros.core.albedo import carried_y_axis
from sun_sensor_ros.core.effects import apply_effects, Effect
from sun_sensor_ros.core.errors import MeasurementSetError
from sun_sensor_ros.core.flags import Flag
from sun_sensor_ros.core.frames import angles_to_vector, normalize, tangent_basis
from sun_sensor_ros.core.measurements import MeasurementSet
from sun_sensor_ros.core.params import MOUNTING_RPY_DEG
from sun_sensor_ros.core.parts import GAP, part
from sun_sensor_ros.core.rates import (propagate, rate_attitudes, RATE_COLUMNS,
                                       rates_in_sensor_frame, segment_ids)
from sun_sensor_ros.core.registry import get_kind

__all__ = ['BIAS_BOUND_RAD_S', 'OBSERVABLE_FRACTION', 'SUN_BOUND_RAD', 'TruthlessGapModel',
           'truthless_model']

#: Bound of each segment's sun-direction correction (tangent angle, rad) around its start.
SUN_BOUND_RAD = 0.15
#: Bound of each gyro-bias component (rad/s).
BIAS_BOUND_RAD_S = 0.02
#: An effect parameter is observable when at least this fraction of its residual Jacobian
#: column lies outside the span of the nuisance columns.
OBSERVABLE_FRACTION = 0.05
#: Fewest valid decoded samples a segment needs for its start direction (or, for the grid
#: start, samples in which the sun is seen).
MIN_SEGMENT_SAMPLES = 5
#: Grid start: each pass has this many steps per axis across the field (first pass) or
#: across +-2 steps of the last pass around its best point, until a step is at most
#: START_GRID_FINE_DEG (a 5 deg field: 0.5 then 0.1 deg; a 45 deg field: 4.5, 0.9, 0.18).
START_GRID_STEPS = 20
START_GRID_FINE_DEG = 0.2


def grid_steps_deg(fov_deg: float) -> Tuple[float, ...]:
    """Return the steps (deg) of the grid-start passes over a field of +-``fov_deg``."""
    steps = [2.0 * float(fov_deg) / START_GRID_STEPS]
    while steps[-1] > START_GRID_FINE_DEG:
        steps.append(steps[-1] * 4.0 / START_GRID_STEPS)
    return tuple(steps)


def _decoded(ms: MeasurementSet, values: Mapping[str, Any]
             ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Decode the measured raw samples one by one: vectors (N, 3), valid (N,), sun seen (N,)."""
    kind = get_kind(ms.sensor)
    res = kind.decoder(kind.config(values)).decode(np.asarray(ms.raw))
    vec = np.asarray(res.vector, dtype=np.float64)
    seen = (np.asarray(res.flags) & int(Flag.NO_SUN | Flag.BAD_INPUT)) == 0
    return vec, np.asarray(res.valid, dtype=bool) & np.isfinite(vec).all(axis=1), seen


def _start_directions(att: np.ndarray, seg: np.ndarray, vec: np.ndarray, valid: np.ndarray,
                      seen: np.ndarray) -> Tuple[np.ndarray, list]:
    """Return each segment's sun direction (S, 3) and the segments left for the grid start.

    ``att`` (N, 3, 3) attitudes, ``seg`` (N,) segment indices, ``vec`` (N, 3) decoded
    vectors, ``valid`` (N,), ``seen`` (N,) samples with the sun seen. A segment with too few
    valid samples gets the boresight and is listed; raises MeasurementSetError naming a
    segment in which the sun is seen too rarely even for the grid.
    """
    back = np.einsum('nji,nj->ni', att, np.where(valid[:, None], vec, 0.0))
    out, grid = [], []
    for s in range(int(seg.max()) + 1):
        m = (seg == s) & valid
        if int(m.sum()) >= MIN_SEGMENT_SAMPLES:
            out.append(back[m].sum(axis=0))
            continue
        n_seen = int(np.sum((seg == s) & seen))
        if n_seen < MIN_SEGMENT_SAMPLES:
            first = int(np.argmax(seg == s))
            raise MeasurementSetError(
                f'truthless set: segment {s} (from row {first}) has {int(m.sum())} validly '
                f'decoded samples and {n_seen} with the sun seen, at least '
                f'{MIN_SEGMENT_SAMPLES} are needed to start its sun direction')
        out.append(np.array([0.0, 0.0, 1.0]))
        grid.append(s)
    return normalize(np.array(out)), grid


def _grid_start(inner: Any, att: np.ndarray, seg: np.ndarray, s: int, fov_deg: float
                ) -> np.ndarray:
    """Return the start direction (3,) of segment ``s`` that the nominal model fits best.

    Searches tangent angles within +-``fov_deg`` per axis in the steps of
    :func:`grid_steps_deg` (each pass around the best point of the last), scoring the
    squared residuals of the segment's samples with ``inner`` (the kind's gap model, whose
    sun vectors it sets) at its nominal parameters and start intensity.
    """
    idx = np.flatnonzero(seg == s)
    nu = inner.nuisance_start()
    params = inner.with_nuisance(inner.base, nu)
    centre, half = np.zeros(2), float(fov_deg)
    for step in grid_steps_deg(fov_deg):
        axis = np.arange(-half, half + 0.5 * step, step)
        best = (np.inf, centre)
        for ax in centre[0] + axis:
            for ay in centre[1] + axis:
                start = angles_to_vector(np.radians([ax]), np.radians([ay]))[0]
                inner.sun[idx] = att[idx] @ start
                r = inner.residuals(params, nu, idx)
                cost = float(np.sum(np.square(r[np.isfinite(r)])))
                if cost < best[0]:
                    best = (cost, np.array([ax, ay]))
        centre, half = best[1], 2.0 * step
    return angles_to_vector(np.radians([centre[0]]), np.radians([centre[1]]))[0]


class TruthlessGapModel:
    """The kind's gap model with the sun vectors as nuisances (see the module docstring).

    Every method that receives a nuisance vector first sets the inner model's sun vectors
    from it; the metrics that get none (``raw_residual``, ``angle_residual``) use the last
    ones set, which :func:`sun_sensor_ros.gap.diagnose.evaluate` guarantees by scoring the
    loss first. Other attributes are the inner model's.
    """

    #: The sun directions follow any change of geometry (a mask turned about the boresight
    #: turns every decoded sun), so a geometry scan moves them along with it
    #: (:func:`sun_sensor_ros.gap.fitting.fit_combination`).
    coupled_nuisances = True

    def __init__(self, ms: MeasurementSet, values: Mapping[str, Any],
                 segment_gap_s: Optional[float] = None, rates_frame: str = 'sensor') -> None:
        """Build from a truthless set ``ms`` and the resolved parameter ``values``.

        ``rates_frame``: the frame of the set's rates (body-frame rates are turned into
        the sensor frame by the mounting in ``values``; ParameterError without one).
        """
        rates = ms.rates_rad_s()
        if rates is None:
            raise MeasurementSetError(
                'truthless set: body-rate columns ' + ', '.join(RATE_COLUMNS) + ' are missing')
        self.rates_frame = rates_frame
        self.mounting_rpy_deg = list(values.get(MOUNTING_RPY_DEG, []))
        rates = rates_in_sensor_frame(rates, rates_frame, self.mounting_rpy_deg)
        kind = get_kind(ms.sensor)
        self.t = np.asarray(ms.t, dtype=np.float64)
        try:
            self.seg = segment_ids(self.t, segment_gap_s)
        except ValueError as exc:
            raise MeasurementSetError(f'truthless set: {exc}') from None
        self.rates = rates
        self.n_seg = int(self.seg.max()) + 1
        self._att0 = rate_attitudes(self.t, rates, self.seg)
        vec, valid, seen = _decoded(ms, values)
        starts, grid = _start_directions(self._att0, self.seg, vec, valid, seen)
        self.inner = self._inner(kind, ms, values, starts)
        if not getattr(self.inner, 'sun_settable', False):
            raise MeasurementSetError(
                f'truthless sets are not supported for the {ms.sensor} sensor yet: its gap '
                'model cannot predict from nuisance sun vectors (give sun_x, sun_y, sun_z)')
        if grid:
            for s in grid:
                starts[s] = _grid_start(self.inner, self._att0, self.seg, s,
                                        part(kind, GAP).validation_fov_deg)
            # Built again: its noise estimate depends on the sun vectors.
            self.inner = self._inner(kind, ms, values, starts)
        self.grid_segments = grid
        self.sun_start0 = starts
        self._basis = tangent_basis(self.sun_start0)            # (S, 2, 3)
        self.k_inner = len(self.inner.nuisance_names)
        self.nuisance_names = tuple(self.inner.nuisance_names) + tuple(
            f'sun_{a}_seg{s}_rad' for s in range(self.n_seg) for a in ('e1', 'e2')) + tuple(
            f'gyro_bias_{a}_rad_s' for a in 'xyz')
        # The sun and bias bounds are search windows (priors), not ranges no sensor of the
        # class reaches: one at its bound is no reason to doubt the model class.
        self.nuisance_priors = tuple(getattr(self.inner, 'nuisance_priors', ())) + \
            self.nuisance_names[self.k_inner:]
        self._bias_key: Optional[Tuple[float, ...]] = None
        self._att = self._att0
        # The sun corrections and bias every fit starts at (start_at: the baseline's).
        self._sun_bias_start = np.zeros(2 * self.n_seg + 3)

    def _inner(self, kind: Any, ms: MeasurementSet, values: Mapping[str, Any],
               starts: np.ndarray) -> Any:
        """Return the kind's gap model of ``ms`` with the sun carried from ``starts`` (S, 3).

        Also keeps that set (with those sun vectors) as :attr:`ms`.
        """
        self.ms = MeasurementSet(ms.sensor, ms.t, propagate(self._att0, self.seg, starts),
                                 ms.raw, dict(ms.extra), dict(ms.meta))
        inner = part(kind, GAP).gap_model(self.ms, values)
        inner.earth_ref = carried_y_axis(self._att0)
        return inner

    def __getattr__(self, name: str) -> Any:
        """Return the inner gap model's attribute ``name``."""
        if name == 'inner':
            raise AttributeError(name)
        return getattr(self.inner, name)

    # ------------------------------------------------------------ nuisances
    def sun_vectors(self, nu: np.ndarray) -> np.ndarray:
        """Return the sun vectors (N, 3) in the sensor frame of nuisance vector ``nu``."""
        nu = np.asarray(nu, dtype=np.float64)
        k = self.k_inner
        ab = nu[k:k + 2 * self.n_seg].reshape(self.n_seg, 2)
        bias = nu[k + 2 * self.n_seg:k + 2 * self.n_seg + 3]
        key = tuple(float(b) for b in bias)
        if key != self._bias_key:
            self._att = rate_attitudes(self.t, self.rates, self.seg, bias)
            self._bias_key = key
        start = normalize(self.sun_start0 + np.einsum('sk,skj->sj', ab, self._basis))
        return propagate(self._att, self.seg, start)

    def _set(self, nu: np.ndarray) -> np.ndarray:
        self.inner.sun = self.sun_vectors(nu)
        # The Earth turns with the attitude as the sun does (core/albedo.py).
        self.inner.earth_ref = carried_y_axis(self._att)
        return np.asarray(nu)[:self.k_inner]

    def nuisance_start(self) -> np.ndarray:
        """Inner nuisance start, then the suns and bias of :meth:`start_at` (else zeros)."""
        return np.concatenate([self.inner.nuisance_start(), self._sun_bias_start])

    def start_at(self, nu: np.ndarray) -> None:
        """Start every later fit at the suns and bias of nuisances ``nu`` (the baseline's).

        From the decoded start the suns and bias take a fit's whole budget (the baseline
        spends several), so an effect fitted from there would be judged by a worse fit of
        them than the baseline's. The kind's own nuisances start where they do with truth:
        the baseline's intensity absorbs part of an intensity-like effect (the array's
        threshold offset), and a fit started there fell short of it (0.19 of 0.27).
        """
        nu = np.asarray(nu, dtype=np.float64)
        if nu.shape != (len(self.nuisance_names),):
            raise ValueError(f'start_at: {nu.shape} nuisances, expected '
                             f'{len(self.nuisance_names)}')
        self._sun_bias_start = nu[self.k_inner:].copy()

    def nuisance_bounds(self) -> Tuple[np.ndarray, np.ndarray]:
        """Inner bounds, +-SUN_BOUND_RAD per tangent angle, +-BIAS_BOUND_RAD_S per axis."""
        lo, hi = self.inner.nuisance_bounds()
        extra = np.concatenate([np.full(2 * self.n_seg, SUN_BOUND_RAD),
                                np.full(3, BIAS_BOUND_RAD_S)])
        return np.concatenate([lo, -extra]), np.concatenate([hi, extra])

    def nuisance_scale(self) -> np.ndarray:
        """Least-squares scales: the inner ones, 1 mrad, 0.1 mrad/s."""
        f = getattr(self.inner, 'nuisance_scale', None)
        inner = np.full(self.k_inner, 0.05) if f is None else np.asarray(f(), dtype=float)
        return np.concatenate([inner, np.full(2 * self.n_seg, 1e-3), np.full(3, 1e-4)])

    def with_nuisance(self, params: Any, nu: np.ndarray) -> Any:
        """Apply the inner nuisances to ``params`` and set the sun vectors of ``nu``."""
        return self.inner.with_nuisance(params, self._set(nu))

    def residuals(self, params: Any, nu: np.ndarray, idx: np.ndarray) -> np.ndarray:
        """Inner residuals at the sun vectors of ``nu``."""
        return self.inner.residuals(params, self._set(nu), idx)

    def sample_loss(self, params: Any, nu: np.ndarray, idx: np.ndarray) -> np.ndarray:
        """Inner per-sample loss (n,) at the sun vectors of ``nu``."""
        return self.inner.sample_loss(params, self._set(nu), idx)

    def expected_loss_stats(self, params: Any, nu: np.ndarray, idx: np.ndarray
                            ) -> Tuple[np.ndarray, np.ndarray]:
        """Inner loss expectation and variance per sample."""
        return self.inner.expected_loss_stats(params, self._set(nu), idx)

    def fit_discrete(self, effect: Effect, params: Any, nu: np.ndarray, idx: np.ndarray) -> Any:
        """Inner discrete fit at the sun vectors of ``nu``."""
        return self.inner.fit_discrete(effect, params, self._set(nu), idx)

    def gap_power(self, params: Any, nu: np.ndarray, idx: np.ndarray) -> Any:
        """Inner per-sample gap power at the sun vectors of ``nu``."""
        return self.inner.gap_power(params, self._set(nu), idx)

    def oracle_nuisance(self, true_params: Any, sun_start: Optional[np.ndarray] = None,
                        bias_rad_s: Optional[np.ndarray] = None) -> np.ndarray:
        """Nuisance vector of the true parameters, segment sun directions (S, 3) and bias."""
        nu = np.concatenate([self.inner.oracle_nuisance(true_params),
                             np.zeros(2 * self.n_seg + 3)])
        k = self.k_inner
        if sun_start is not None:
            d = np.asarray(sun_start, dtype=np.float64) / np.einsum(
                'sj,sj->s', sun_start, self.sun_start0)[:, None]
            nu[k:k + 2 * self.n_seg] = np.einsum('sj,skj->sk', d, self._basis).ravel()
        if bias_rad_s is not None:
            nu[k + 2 * self.n_seg:] = bias_rad_s
        return nu

    # ------------------------------------------------------------ observability
    def unobservable(self, effects: Sequence[Effect], base_fit: Any, idx: np.ndarray
                     ) -> Dict[str, Dict[str, Any]]:
        """Return the effects the nuisances absorb: name -> parameters and reason.

        At the baseline fit, the residual Jacobian (central differences, samples ``idx``)
        of each continuous effect parameter is projected out of the span of the columns of
        the segments' sun directions and the gyro bias; a parameter whose remaining fraction
        is below :data:`OBSERVABLE_FRACTION` is absorbed. An effect all of whose parameters
        are absorbed is unobservable without truth. Also sets :attr:`observability` (every
        effect's fractions).
        """
        nu0 = np.asarray(base_fit.nuisance, dtype=np.float64)
        scale = self.nuisance_scale()
        base_params = base_fit.params

        def with_nu(x: np.ndarray) -> np.ndarray:
            return self.residuals(self.with_nuisance(base_params, x), x, idx)
        jn = []
        # Only the nuisances truth would fix: the kind's own (the source intensity) are
        # there with truth too, bounded by their priors, and the diagnosis with truth
        # separates them (the array's threshold offset is the intensity but for its prior).
        for j in range(self.k_inner, len(nu0)):
            xp, xm = nu0.copy(), nu0.copy()
            xp[j] += scale[j]
            xm[j] -= scale[j]
            jn.append((with_nu(xp) - with_nu(xm)) / (2.0 * scale[j]))
        q, _ = np.linalg.qr(np.array(jn).T)
        self.observability: Dict[str, Dict[str, float]] = {}
        out: Dict[str, Dict[str, Any]] = {}
        for eff in effects:
            if eff.discrete:
                continue
            null, steps = np.asarray(eff.null(), dtype=np.float64), eff.scale()
            fractions: Dict[str, float] = {}
            for j, prm in enumerate(eff.params):
                cols = []
                for sgn in (1.0, -1.0):
                    th = null.copy()
                    th[j] += sgn * steps[j]
                    p = self.with_nuisance(apply_effects(self.inner.base, [(eff, th)]), nu0)
                    cols.append(self.residuals(p, nu0, idx))
                col = (cols[0] - cols[1]) / (2.0 * steps[j])
                norm = float(np.linalg.norm(col))
                if not np.isfinite(norm) or norm < 1e-9:
                    fractions[prm.name] = float('nan')      # no first-order signal at null
                    continue
                rest = col - q @ (q.T @ col)
                fractions[prm.name] = float(np.linalg.norm(rest) / norm)
            self.observability[eff.name] = fractions
            vals = [v for v in fractions.values() if np.isfinite(v)]
            if vals and max(vals) < OBSERVABLE_FRACTION:
                out[eff.name] = {
                    'observable_fraction': fractions,
                    'reason': 'its residual Jacobian lies in the span of the nuisance sun '
                              'direction and gyro bias (remaining fraction < '
                              f'{OBSERVABLE_FRACTION:g}): without truth it is a different sun '
                              'direction or bias'}
        self._unobservable = out
        return out

    def summary(self) -> Dict[str, Any]:
        """Return the report's ``truthless`` section (segments, nuisances, observability)."""
        sizes = np.bincount(self.seg)
        return {
            'mode': 'truthless: the sun direction of each segment and the gyro bias are '
                    'nuisances, the sun vectors come from the integrated body rates',
            'n_segments': self.n_seg, 'segment_samples': [int(s) for s in sizes],
            'rates_frame': self.rates_frame, 'mounting_rpy_deg': self.mounting_rpy_deg,
            'grid_start_segments': list(self.grid_segments),
            'unobservable': getattr(self, '_unobservable', {}),
            'observable_fraction': getattr(self, 'observability', {}),
        }


def truthless_model(ms: MeasurementSet, values: Mapping[str, Any],
                    rates_frame: str = 'sensor') -> TruthlessGapModel:
    """Return the truthless gap model of ``ms``, rates in ``rates_frame`` (see the class)."""
    return TruthlessGapModel(ms, values, rates_frame=rates_frame)
