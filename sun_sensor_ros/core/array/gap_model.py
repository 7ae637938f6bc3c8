# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Gap model of the DESCENT array sensor: a likelihood of the raw codes, and edge metrics.

Raw array data are 1-bit codes (or 2..8-bit codes), so a Gaussian residual does not fit.
The likelihood used here is the readout model of :mod:`sun_sensor_ros.core.array.sim` written
as probabilities, on top of the simulator's own analog irradiance
(:func:`sun_sensor_ros.core.array.sim.array_irradiance`, never reimplemented):

* 1 bit: ``P(lit) = Phi((a - threshold - threshold_offset) / sigma)`` (a probit model of
  the comparator with Gaussian noise ``sigma``);
* b bits: ``P(code = k) = Phi((k + 1/2) / M - a) / sigma) - Phi((k - 1/2) / M - a) / sigma)``
  with ``M = 2^b - 1`` (open at both ends);
* dead pixels read 0, hot pixels full scale;
* readout errors: with probability ``readout_error_rate`` a read has one burst of 1 .. B
  neighbouring flipped pixels (uniform start and length), a per-read mixture.

Every log-probability is floored at ``LOG_FLOOR`` so an unmodelled outlier costs a bounded
amount. The per-frame loss is twice the negative log-likelihood of both arrays. Nuisance
parameters: the log source intensity (bounded to +-25 %: in 1-bit data the intensity only
moves the threshold crossing, exactly like a threshold offset, so it must carry a prior)
and the log noise sigma.

Decoded angles (the measured codes, and the simulated ones of the same samples) go through
the node's decoder; a set that is a time series is decoded with its stamps (jump rejection
on), any other sample by sample (:func:`sun_sensor_ros.core.measurements.set_decoding`;
:attr:`ArrayGapModel.decoding` says which, and the report shows it).

A set whose references are not truth (column ``sun_sigma_deg``, 1-bit codes) has the
reference error integrated out of each frame's likelihood (a per-frame turn of the sun,
:mod:`sun_sensor_ros.core.array.reference`: the codes have no residual to whiten, their
edges move together with the sun).

The raw-space gap is also measured as *edge positions*: the pixel boundaries where the
measured (thresholded) code changes, against those of the noise-free simulated codes, in
pixels, matched to the nearest simulated edge of the same polarity (capped at
``EDGE_CAP_PX``), symmetric over measured and simulated edges.
"""

from dataclasses import replace
from typing import Any, Dict, Mapping, Optional, Tuple

import numpy as np
from scipy.special import log_ndtr

from sun_sensor_ros.core.array.edge_metrics import EDGE_CAP_PX, edge_distances
from sun_sensor_ros.core.array.reference import weigh_frames
from sun_sensor_ros.core.frames import compare_decoded, vector_to_angles
from sun_sensor_ros.core.measurements import MeasurementSet, set_decoding, set_stamps_ns
from sun_sensor_ros.core.reference import reference_jacobian, reference_sigma_rad

__all__ = ['ArrayGapModel', 'EDGE_CAP_PX', 'LOG_FLOOR', 'edge_distances', 'model_source_order']

LOG_FLOOR = -20.0
_INTENSITY_PRIOR = np.log(1.25)
_GEOMETRY_EFFECTS = ('source_angular_size', 'mask_offset', 'mask_height_error', 'mask_rotation')


def _log_ndtr_pair(z: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """``(log Phi(z), log Phi(-z))`` floored at LOG_FLOOR, exact only where it matters.

    Beyond ``|z| > 6.5`` one side is below the floor and the other is 0 to 1e-10, so only
    the few pixels near the threshold (the edges) need the exact, costly ``log_ndtr``.
    """
    l_on = np.where(z > 0, 0.0, LOG_FLOOR)
    l_off = np.where(z > 0, LOG_FLOOR, 0.0)
    mid = np.abs(z) < 6.5
    if mid.any():
        zm = z[mid]
        l_on[mid] = np.maximum(log_ndtr(zm), LOG_FLOOR)
        l_off[mid] = np.maximum(log_ndtr(-zm), LOG_FLOOR)
    return l_on, l_off


def model_source_order(params: Any) -> Tuple[int, int]:
    """Disc quadrature of the fitting model: 12 points up to 1 deg, 24 beyond, 1 for 0.

    An explicit ``source_order`` in the params is kept.
    """
    if tuple(params.source_order) != (0, 0):
        return tuple(params.source_order)
    d = float(params.source_diameter_deg)
    if d <= 0.0:
        return (1, 1)
    return (2, 6) if d <= 1.0 else (3, 8)


class ArrayGapModel:
    """Gap model of the DESCENT two-array sensor (raw = per-pixel codes)."""

    sensor = 'array'
    #: The sun vectors (:attr:`sun`) may be set from nuisances (truthless diagnosis).
    sun_settable = True
    #: The frame of an Earth albedo's azimuth per frame (N, 3), None for the sensor's
    #: (:func:`sun_sensor_ros.core.albedo.earth_centres`); set with the sun vectors by a
    #: truthless diagnosis, whose spins carry the Earth round with the sun.
    earth_ref: Optional[np.ndarray] = None
    nuisance_names = ('log_intensity', 'log_noise_sigma')
    raw_unit = 'px'
    #: Training samples the least squares use (the held-out scores use every sample).
    fit_subsample = 200
    #: Held-out samples scored (a random subsample of the held-out part beyond this).
    eval_subsample = 1200
    #: The held-out quantity whose reduction the validation compares with the oracle's: the
    #: loss (deviance of the codes), since random readout errors cannot show in the edge
    #: RMS of any noise-free model.
    shrink_metric = 'loss_mean'
    max_nfev = 25   # least-squares budget per start (the likelihood is costly)
    #: How a stated reference error is weighed (the report's ``reference.note``).
    reference_method = ('errors in variables: the reference error is integrated out of each '
                        "frame's likelihood (a per-frame turn of the sun)")
    # The expected deviance of 1-bit codes rests on the few pixels within a noise sigma of
    # the threshold, so it is sensitive to the fitted sigma and to the quadrature; a
    # higher bar keeps effect-free data at "no significant gap" (catalogue effects are
    # caught by the held-out tests).
    z_gof = 8.0

    def __init__(self, ms: MeasurementSet, values: Mapping[str, Any]) -> None:
        """Build the nominal model from resolved parameter ``values`` (full dotted names)."""
        from sun_sensor_ros.core.array import ArrayConfig
        from sun_sensor_ros.core.array.sim import ArraySimParams
        from sun_sensor_ros.core.errors import MeasurementSetError
        self.ms = ms
        self.cfg = ArrayConfig.from_params(values)
        nominal = ArraySimParams.from_config(self.cfg)
        if ms.sample_shape[-1] != nominal.pixel_count:
            raise MeasurementSetError(
                f'array set has {ms.sample_shape[-1]} pixels per array but the params file '
                f'declares geometry.pixel_count = {nominal.pixel_count}')
        self.base = replace(nominal, readout_error_rate=0.0, n_reads=1)
        self.sigma0 = float(nominal.noise_sigma) if nominal.noise_sigma > 0 else 0.01
        self.bits = int(nominal.readout_bits)
        self.max_code = (1 << self.bits) - 1
        if int(max(ms.raw[:, 0].max(), ms.raw[:, 1].max())) > self.max_code:
            raise MeasurementSetError(
                f'array codes up to {int(max(ms.raw[:, 0].max(), ms.raw[:, 1].max()))} but '
                f'readout.bits = {self.bits} allows 0..{self.max_code}')
        self.sun = np.asarray(ms.sun, dtype=np.float64)
        self.codes = (np.asarray(ms.raw[:, 0], dtype=np.int64),
                      np.asarray(ms.raw[:, 1], dtype=np.int64))
        self.n_samples = len(ms)
        self.angles_deg = np.degrees(vector_to_angles(self.sun))
        self._decoding = set_decoding(ms, self.cfg)
        self._stamps_ns = set_stamps_ns(ms) if self._decoding.time_series else None
        self._decoded_meas = None
        self._cache: Dict[Any, Any] = {}
        # Multi-bit codes keep the references as truth (their likelihood is not the
        # probit the reference profile integrates).
        self.sigma_ref_rad = reference_sigma_rad(ms) if self.bits == 1 else None

    # ------------------------------------------------------------ nuisance
    def nuisance_start(self) -> np.ndarray:
        """Nominal intensity, noise sigma of the simulator default, boosted for smoothness."""
        return np.array([0.0, float(np.log(max(self.sigma0, 0.02)))])

    def nuisance_bounds(self) -> Tuple[np.ndarray, np.ndarray]:
        """Intensity within +-25 % of nominal, sigma in [0.002, 0.4] of full scale."""
        return (np.array([-_INTENSITY_PRIOR, np.log(0.002)]),
                np.array([_INTENSITY_PRIOR, np.log(0.4)]))

    def with_nuisance(self, params: Any, nu: np.ndarray) -> Any:
        """Set intensity and noise sigma from the nuisance vector."""
        return replace(params, intensity=float(self.base.intensity) * float(np.exp(nu[0])),
                       noise_sigma=float(np.exp(nu[1])))

    def oracle(self, true_params: Any) -> Any:
        """Return the true simulator parameters (the likelihood keeps their noise)."""
        return true_params

    def oracle_nuisance(self, true_params: Any) -> np.ndarray:
        """Nuisance vector of a true sim-params set (validation oracle)."""
        return np.array([float(np.log(true_params.intensity / self.base.intensity)),
                         float(np.log(max(true_params.noise_sigma, 1e-4)))])

    def effect_starts(self, effect: Any) -> list:
        """Coarse start grids (the likelihood of 1-bit data is rough at the um scale)."""
        if effect.discrete or effect.n_params == 0:
            return []
        if effect.name == 'extended_albedo':
            # Discs lighting their brightest pixel at 12 % of full scale (boresight sun).
            from sun_sensor_ros.core.array.effects import earth_peak
            from sun_sensor_ros.core.effects import earth_albedo_starts
            return earth_albedo_starts(effect, self.base, earth_peak, 0.12)
        if effect.n_params == 1:
            p = effect.params[0]
            vals = np.linspace(p.null - p.sample_high if p.signed else p.null,
                               p.null + p.sample_high, 7)
            return [np.array([v]) for v in vals if abs(v - p.null) > 1e-12]
        if effect.n_params == 2:
            p0, p1 = effect.params
            g0 = np.linspace(-p0.sample_high, p0.sample_high, 5)
            g1 = np.linspace(-p1.sample_high, p1.sample_high, 5)
            return [np.array([a, b]) for a in g0 for b in g1 if abs(a) + abs(b) > 0]
        return []

    def is_expensive(self, effect: Any) -> bool:
        """Return True for effects that change the ray-traced pattern (geometry, source)."""
        return effect.name in _GEOMETRY_EFFECTS

    # ------------------------------------------------------------ likelihood
    def analog(self, params: Any, idx: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Return the simulated analog irradiance (n, P) of both arrays for samples ``idx``.

        The simulator's signal is linear in ``intensity``, in ``stray_light`` and in
        ``earth_albedo`` (core/array/sim.py), so the sun pattern
        (:func:`sun_sensor_ros.core.array.sim.array_irradiance` at intensity 1, no stray
        light, no albedo), the unit stray-light pattern
        (:func:`sun_sensor_ros.core.array.sim.diffuse_irradiance`) and the unit Earth
        pattern (:func:`sun_sensor_ros.core.array.sim.earth_albedo_irradiance`) are computed
        once per geometry, cached, and combined: fits of the nuisances, of the stray light,
        of the albedo's brightness and of the readout effects then cost no new ray tracing.
        The disc quadrature is chosen for fitting speed (:func:`model_source_order`); its
        error is below the pixel noise.
        """
        a = self._combine(self._parts(params, idx), params)
        p = a.shape[1] // 2
        return a[:, :p], a[:, p:]

    def _parts(self, params: Any, idx: np.ndarray, jacobian: bool = False) -> Dict[str, Any]:
        """Return the cached unit patterns 'sun', 'stray', 'earth' (n, 2P) [X | Y] or None.

        With ``jacobian`` also 'd_sun', ... (n, 2P, 2): the derivatives with respect to the
        two tangent angles of the reference (rad).
        """
        from sun_sensor_ros.core.array.sim import (array_irradiance, ArraySimParams,
                                                   diffuse_irradiance,
                                                   earth_albedo_irradiance)
        nominal = ArraySimParams()
        geo = replace(params, intensity=1.0, stray_light=0.0, noise_sigma=0.0,
                      threshold_offset=0.0, readout_error_rate=0.0, dead_pixels_x=(),
                      dead_pixels_y=(), hot_pixels_x=(), hot_pixels_y=(),
                      source_order=model_source_order(params), earth_albedo=0.0,
                      earth_direction_deg=nominal.earth_direction_deg,
                      earth_diameter_deg=nominal.earth_diameter_deg)
        earth = (replace(geo, earth_albedo=1.0, earth_direction_deg=params.earth_direction_deg,
                         earth_diameter_deg=params.earth_diameter_deg)
                 if params.earth_albedo else None)
        ref = None if self.earth_ref is None else self.earth_ref[idx]
        fns = {'sun': (geo, lambda s: array_irradiance(s, geo)),
               'stray': (geo, lambda s: diffuse_irradiance(s, geo)),
               'earth': (earth, None if earth is None
                         else lambda s: earth_albedo_irradiance(s, earth, ref))}
        # Keyed by the sun vectors and the Earth's frame too: a truthless diagnosis sets
        # them as nuisances.
        sun = self.sun[idx]
        where = (len(idx), hash(np.asarray(idx).tobytes()), hash(sun.tobytes()),
                 None if ref is None else hash(ref.tobytes()))
        out: Dict[str, Any] = {}
        for name, (cfg, fn) in fns.items():
            # Each part is cached under its own configuration: a new Earth disc reuses the
            # sun's pattern and the other way round.
            key = (name, cfg) + where
            if key not in self._cache and len(self._cache) >= 48:
                self._cache.pop(next(iter(self._cache)))
            hit = self._cache.setdefault(key, {})
            if 'v' not in hit:
                hit['v'] = None if fn is None else np.hstack(fn(sun))
            if jacobian and 'd' not in hit:
                hit['d'] = None if fn is None else reference_jacobian(
                    lambda s, f=fn: np.hstack(f(s)), sun)
            out[name], out['d_' + name] = hit['v'], hit.get('d')
        return out

    @staticmethod
    def _combine(parts: Dict[str, Any], params: Any, prefix: str = '') -> np.ndarray:
        """Return ``intensity sun + stray_light stray + intensity earth_albedo earth``."""
        i0, s0 = float(params.intensity), float(params.stray_light)
        out = parts[prefix + 'sun'] * i0
        if s0 != 0.0:
            out = out + s0 * parts[prefix + 'stray']
        if parts[prefix + 'earth'] is not None:
            out = out + (i0 * float(params.earth_albedo)) * parts[prefix + 'earth']
        return out

    def _logp(self, codes: np.ndarray, a: np.ndarray, params: Any, dead: Tuple[int, ...],
              hot: Tuple[int, ...]) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per-pixel log P(code), log P(flipped code) and P(lit) (n, P)."""
        a = a.copy()
        if len(dead):
            a[:, np.asarray(dead, int)] = 0.0
        if len(hot):
            a[:, np.asarray(hot, int)] = 1.0
        sig = max(float(params.noise_sigma), 1e-4)
        if self.bits == 1:
            z = (a - (params.threshold + params.threshold_offset)) / sig
            if len(dead):
                z[:, np.asarray(dead, int)] = -np.inf
            lit = codes > 0
            l_on, l_off = _log_ndtr_pair(z)
            lp = np.where(lit, l_on, l_off)
            lf = np.where(lit, l_off, l_on)
            q = np.exp(l_on)
        else:
            m = float(self.max_code)
            lp = self._logp_code(codes, a, sig, m)
            lf = self._logp_code(self.max_code - codes, a, sig, m)
            q = np.exp(log_ndtr((a - params.threshold) / sig))
        return np.maximum(lp, LOG_FLOOR), np.maximum(lf, LOG_FLOOR), q

    @staticmethod
    def _logp_code(k: np.ndarray, a: np.ndarray, sig: float, m: float) -> np.ndarray:
        hi = np.where(k >= m, np.inf, (k + 0.5) / m)
        lo = np.where(k <= 0, -np.inf, (k - 0.5) / m)
        with np.errstate(divide='ignore', invalid='ignore'):
            p = np.exp(log_ndtr((hi - a) / sig)) - np.exp(log_ndtr((lo - a) / sig))
            return np.log(np.clip(p, 1e-300, 1.0))

    def _array_nll(self, codes: np.ndarray, a: np.ndarray, params: Any, axis: str
                   ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return the NLL (n,), P(lit) (n, P) and per-pixel log P(code) (n, P) of one array."""
        dead = tuple(getattr(params, f'dead_pixels_{axis}'))
        hot = tuple(getattr(params, f'hot_pixels_{axis}'))
        lp, lf, q = self._logp(codes, a, params, dead, hot)
        nll = -lp.sum(axis=1)
        eps = float(params.readout_error_rate)
        if eps > 0:
            n, p = lp.shape
            burst = max(int(params.readout_error_burst), 1)
            lr = np.concatenate([lf - lp, np.zeros((n, burst))], axis=1)
            c = np.concatenate([np.zeros((n, 1)), np.cumsum(lr, axis=1)], axis=1)
            terms = np.stack([c[:, 1 + ln - 1:p + ln] - c[:, :p] for ln in range(1, burst + 1)],
                             axis=2).reshape(n, -1)
            mx = terms.max(axis=1)
            mix = mx + np.log(np.mean(np.exp(terms - mx[:, None]), axis=1))
            eps = min(eps, 0.999)
            nll = nll - np.logaddexp(np.log1p(-eps), np.log(eps) + mix)
        return nll, q, lp

    def _frame_stats(self, params: Any, idx: np.ndarray, expected: bool = False
                     ) -> Dict[str, Any]:
        weigh = self.sigma_ref_rad is not None
        parts = self._parts(params, idx, jacobian=weigh)
        a = self._combine(parts, params)
        marg = None
        if weigh:
            a, marg = weigh_frames(a, self._combine(parts, params, 'd_'),
                                   (self.codes[0][idx], self.codes[1][idx]), params,
                                   self.sigma_ref_rad[idx], LOG_FLOOR, expected)
        p = a.shape[1] // 2
        ax, ay = a[:, :p], a[:, p:]
        nx, qx, lx = self._array_nll(self.codes[0][idx], ax, params, 'x')
        ny, qy, ly = self._array_nll(self.codes[1][idx], ay, params, 'y')
        loss = 2.0 * (nx + ny)
        if marg is not None:
            # The active pixels' codes count through their marginal, not at the mean shift.
            loss = loss + 2.0 * np.sum(np.hstack([lx, ly]) * marg.active, axis=1) \
                + marg.deviance
        return {'loss': loss, 'qx': qx, 'qy': qy, 'ax': ax, 'ay': ay, 'marginal': marg}

    def residuals(self, params: Any, nu: np.ndarray, idx: np.ndarray) -> np.ndarray:
        """Per-frame ``sqrt(loss)`` (n,): its sum of squares is twice the NLL."""
        return np.sqrt(np.maximum(self._frame_stats(params, idx)['loss'], 0.0))

    def sample_loss(self, params: Any, nu: np.ndarray, idx: np.ndarray) -> np.ndarray:
        """Per-frame loss (n,): twice the negative log-likelihood of both arrays."""
        return self._frame_stats(params, idx)['loss']

    def expected_loss_stats(self, params: Any, nu: np.ndarray, idx: np.ndarray
                            ) -> Tuple[np.ndarray, np.ndarray]:
        """Return the expectation and variance (n,) of the per-frame loss under the model.

        Bernoulli pixels (1 bit): E = 2 H(q), Var = 4 q (1 - q) logit(q)^2 per pixel, summed.
        For multi-bit codes a Gaussian approximation (1 dof per pixel) is used.
        """
        st = self._frame_stats(params, idx, expected=True)
        if self.bits > 1:
            p = st['qx'].shape[1] * 2
            return np.full(len(idx), float(p)), np.full(len(idx), 2.0 * p)
        # With the reference integrated out the active pixels' part is the marginal's.
        marg = st['marginal']
        e = np.zeros(len(idx)) if marg is None else np.array(marg.expected)
        v = np.zeros(len(idx))
        q = np.clip(np.hstack([st['qx'], st['qy']]), np.exp(LOG_FLOOR), 1 - np.exp(LOG_FLOOR))
        lq, l1 = np.log(q), np.log1p(-q)
        h = -2.0 * (q * lq + (1 - q) * l1)
        e += np.sum(h if marg is None else h * ~marg.active, axis=1)
        v += np.sum(4.0 * q * (1 - q) * (lq - l1) ** 2, axis=1)
        return e, v

    def fit_discrete(self, effect: Any, params: Any, nu: np.ndarray, idx: np.ndarray) -> Any:
        """Find the dead pixels from the training frames.

        A pixel is dead when it reads dark in >= 95 % of >= 8 frames where it lies deep in a
        lit region (predicted lit, and so are both neighbours), so that an edge a slightly
        wrong geometry misplaces is never taken for a dead pixel.
        """
        if effect.name != 'dead_pixels':
            raise ValueError(f"effect '{effect.name}' has no discrete fit")
        st = self._frame_stats(params, idx)
        out = []
        for k, q in enumerate((st['qx'], st['qy'])):
            codes = self.codes[k][idx]
            lit = q > 0.95
            deep = lit.copy()
            deep[:, 1:] &= lit[:, :-1]
            deep[:, :-1] &= lit[:, 1:]
            n_lit = deep.sum(axis=0)
            n_dark = (deep & (codes == 0)).sum(axis=0)
            frac = np.where(n_lit > 0, n_dark / np.maximum(n_lit, 1), 0.0)
            out.append(tuple(int(i) for i in np.flatnonzero((n_lit >= 8) & (frac >= 0.95))))
        return (out[0], out[1])

    # ------------------------------------------------------------ metrics
    def _lit(self, codes: np.ndarray) -> np.ndarray:
        if self.bits == 1:
            return codes > 0
        return codes >= self.cfg.threshold * self.max_code

    def sim_lit(self, params: Any, idx: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Noise-free simulated lit patterns (n, P) of both arrays."""
        ax, ay = self.analog(params, idx)
        thr = params.threshold + (params.threshold_offset if self.bits == 1 else 0.0)
        out = []
        for a, axis in ((ax, 'x'), (ay, 'y')):
            lit = a >= thr
            dead = list(getattr(params, f'dead_pixels_{axis}'))
            hot = list(getattr(params, f'hot_pixels_{axis}'))
            if dead:
                lit[:, dead] = False
            if hot:
                lit[:, hot] = True
            out.append(lit)
        return out[0], out[1]

    def raw_residual(self, params: Any, idx: np.ndarray) -> np.ndarray:
        """Edge-position residuals (K,) in px over both arrays (see :func:`edge_distances`)."""
        sx, sy = self.sim_lit(params, idx)
        dx, _ = edge_distances(self._lit(self.codes[0][idx]), sx)
        dy, _ = edge_distances(self._lit(self.codes[1][idx]), sy)
        return np.concatenate([dx, dy])

    @property
    def decoding(self) -> str:
        """How the set's codes are decoded: as a time series or sample by sample (why)."""
        return self._decoding.text

    def _decode(self, cx: np.ndarray, cy: np.ndarray, idx: np.ndarray) -> Any:
        """Decode samples ``idx`` (sorted) as the node would, with their stamps if a series."""
        from sun_sensor_ros.core.array import decode_array
        stamps = None if self._stamps_ns is None else self._stamps_ns[idx]
        return decode_array(cx, cy, self.cfg, stamps_ns=stamps)[0]

    def decoded_measured(self) -> Tuple[np.ndarray, np.ndarray]:
        """Decode the measured codes in time order exactly as the node (ArrayDecoder)."""
        if self._decoded_meas is None:
            res = self._decode(self.ms.raw[:, 0], self.ms.raw[:, 1], np.arange(self.n_samples))
            self._decoded_meas = (np.asarray(res.vector), np.asarray(res.valid, dtype=bool))
        return self._decoded_meas

    def angle_residual(self, params: Any, idx: np.ndarray) -> Dict[str, np.ndarray]:
        """Decoded-angle gap on ``idx`` (in time order): measured vs simulated decode."""
        sx, sy = self.sim_lit(params, idx)
        cx = (sx * self.max_code).astype(np.uint8) if self.bits == 1 else \
            np.clip(np.rint(self.analog(params, idx)[0] * self.max_code), 0,
                    self.max_code).astype(np.uint8)
        cy = (sy * self.max_code).astype(np.uint8) if self.bits == 1 else \
            np.clip(np.rint(self.analog(params, idx)[1] * self.max_code), 0,
                    self.max_code).astype(np.uint8)
        res = self._decode(cx, cy, idx)
        vm, okm = self.decoded_measured()
        return compare_decoded(vm[idx], okm[idx], np.asarray(res.vector),
                               np.asarray(res.valid, dtype=bool))

    def gap_power(self, params: Any, nu: np.ndarray, idx: np.ndarray
                  ) -> Tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """Per-frame mean squared edge residual (px^2), zero expectation, per-pixel mismatch.

        The per-pixel power (n, 2P) is 1 where the measured lit state differs from the
        noise-free simulation (X pixels then Y pixels).
        """
        sx, sy = self.sim_lit(params, idx)
        mx, my = self._lit(self.codes[0][idx]), self._lit(self.codes[1][idx])
        dx, fx = edge_distances(mx, sx)
        dy, fy = edge_distances(my, sy)
        d = np.concatenate([dx, dy])
        f = np.concatenate([fx, fy])
        n = len(idx)
        cnt = np.bincount(f, minlength=n).astype(float)
        s = np.bincount(f, weights=d * d, minlength=n)
        power = np.where(cnt > 0, s / np.maximum(cnt, 1), 0.0)
        mism = np.concatenate([mx != sx, my != sy], axis=1).astype(float)
        return power, np.zeros(n), mism, 0.0

    def noise_summary(self) -> Dict[str, Any]:
        """Noise figures (fraction of full scale)."""
        out = {'simulator_default': self.sigma0, 'unit': 'fraction of full scale',
               'method': 'fitted as a nuisance of the probit likelihood'}
        if self.sigma_ref_rad is not None:
            out['reference_sigma_deg_median'] = float(np.degrees(np.median(self.sigma_ref_rad)))
            out['method'] += ('; the reference error is integrated out of each frame (a '
                              'per-frame turn of the sun, errors in variables)')
        return out

    def signal_level(self) -> np.ndarray:
        """Per-frame signal level: the number of lit pixels of both arrays."""
        return (self._lit(self.codes[0]).sum(axis=1)
                + self._lit(self.codes[1]).sum(axis=1)).astype(float)

    def channel_names(self) -> Tuple[str, ...]:
        """Pixel names x0.., y0.. (per-pixel maps)."""
        p = self.ms.sample_shape[-1]
        return tuple([f'x{i}' for i in range(p)] + [f'y{i}' for i in range(p)])
