# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The gap model of every four-channel kind: nominal simulation, residuals, losses, metrics.

A gap model holds one measurement set and the nominal simulator parameters derived from the
sensor's parameter file exactly as the node derives its decoder configuration
(``Config.from_params`` on the resolved values). Simulations are noise-free means (the
noise is a nuisance of the likelihood), so each effect is compared on the same footing.

:class:`FourChannelGapModel`: Gaussian residuals of the four channels, in units of the
noise estimated from the data itself (nearest-neighbour differences, see
:func:`nn_noise_sigma`); nuisance: the source intensity (log scale). A set whose references
are not truth (column ``sun_sigma_deg``) has each sample's residual whitened by the noise
plus the reference error carried through the nominal model (errors in variables,
:mod:`sun_sensor_ros.core.reference`). A kind's subclass
(:class:`~sun_sensor_ros.core.quadrant.gap_model.QuadrantGapModel`,
:class:`~sun_sensor_ros.core.psd.gap_model.PsdGapModel`) supplies its configuration,
simulator and decoder through three hooks. (The array's is a probit likelihood of each
1-bit pixel code, :class:`sun_sensor_ros.core.array.gap_model.ArrayGapModel`.)
"""

from dataclasses import replace
from typing import Any, Dict, Mapping, Optional, Sequence, Tuple

import numpy as np
from scipy.special import ndtr

from sun_sensor_ros.core.frames import compare_decoded, vector_to_angles
from sun_sensor_ros.core.frontend import light_signals
from sun_sensor_ros.core.measurements import MeasurementSet
from sun_sensor_ros.core.noise import nn_noise_sigma, nn_noise_with_extra
from sun_sensor_ros.core.reference import (eiv_covariance, reference_jacobian,
                                           reference_sigma_rad, whiten, whitener)

__all__ = ['FourChannelGapModel']


class FourChannelGapModel:
    """Gap model of a four-channel kind (raw = four channel readings; see the module)."""

    #: The kind's name and its raw channel names (a subclass sets both).
    sensor = ''
    nuisance_names = ('log_intensity',)
    raw_unit = 'V'
    #: Training samples the least squares use (the held-out scores use every sample).
    fit_subsample = 1500
    #: Held-out samples scored (a random subsample of the held-out part beyond this).
    eval_subsample = 100000
    #: The held-out quantity whose reduction the validation compares with the oracle's.
    shrink_metric = 'raw_rms'
    #: Predictions read :attr:`sun` at every call, so a truthless diagnosis may replace it
    #: (:mod:`sun_sensor_ros.gap.truthless`: the sun vectors are nuisances).
    sun_settable = True
    #: The frame of an Earth albedo's azimuth per sample (N, 3), None for the sensor's
    #: (:func:`sun_sensor_ros.core.albedo.earth_centres`); set with the sun vectors by a
    #: truthless diagnosis, whose spins carry the Earth round with the sun.
    earth_ref: Optional[np.ndarray] = None

    def __init__(self, ms: MeasurementSet, values: Mapping[str, Any],
                 sigma_v: Optional[float] = None) -> None:
        """Build the nominal model from resolved parameter ``values`` (full dotted names)."""
        self.ms = ms
        self.cfg, nominal = self._nominal(values)
        # Noise-free mean model without ADC steps (they would break the least squares).
        self.base = replace(nominal, noise_sigma_v=0.0, adc_bits=0)
        self._adc_range = float(nominal.full_scale_v) if nominal.adc_bits > 0 else None
        self.sun = np.asarray(ms.sun, dtype=np.float64)
        self.raw = np.asarray(ms.raw, dtype=np.float64)
        self.n_samples = len(ms)
        self.angles_deg = np.degrees(vector_to_angles(self.sun))
        pred0 = self.predict(self.base)
        self.sigma_ref_rad = reference_sigma_rad(ms)
        self._jac = self._ref_var = None
        if self.sigma_ref_rad is not None:
            # The reference error through the nominal model at the data's intensity (the
            # Jacobian hardly changes with an effect; computed once).
            scaled = self.with_nuisance(self.base, self.nuisance_start())
            self._jac = reference_jacobian(
                lambda sun: self._predict_at(scaled, sun, self.earth_ref), self.sun)
            self._ref_var = self.sigma_ref_rad[:, None] ** 2 * np.sum(self._jac ** 2, axis=2)
        self.ref_scale, self._ref_rel_var = 1.0, 0.0
        if self._ref_var is None:
            s = nn_noise_sigma(self.raw, pred0, self.angles_deg)
        else:
            # Dark channels: an ADC clips their noise at 0 V (3 sigma of the plain estimate,
            # which the reference error inflates: it errs on the safe side).
            usable = None if self._adc_range is None else pred0 > 3.0 * nn_noise_sigma(
                self.raw, pred0, self.angles_deg)
            ref_cov = eiv_covariance(0.0, self._jac, self.sigma_ref_rad)
            s, self.ref_scale, self._ref_rel_var = nn_noise_with_extra(
                self.raw, pred0, self.angles_deg, ref_cov, usable=usable)
            self._ref_var = self._ref_var * self.ref_scale
        self.sigma_nn_v = s
        self.sigma_param_v = float(self.cfg.noise_sigma_v)
        if sigma_v is not None:
            self.sigma_v = float(sigma_v)
        elif np.isfinite(s) and s > 0:
            self.sigma_v = s
        else:
            self.sigma_v = max(self.sigma_param_v, 1e-6)
        self._w = None if self._jac is None else whitener(
            eiv_covariance(self.sigma_v, self._jac,
                           self.sigma_ref_rad * np.sqrt(self.ref_scale)))
        self._decoded_meas = None

    # ------------------------------------------------------------ the kind's hooks
    # A four-channel kind whose simulator has the intensity, noise, ADC and source fields
    # implements these three and sets ``sensor`` and ``channel_labels``.
    def _nominal(self, values: Mapping[str, Any]) -> Tuple[Any, Any]:
        """Return (decoder configuration, nominal simulator parameters) of ``values``."""
        raise NotImplementedError

    def _simulate(self, sun: np.ndarray, params: Any,
                  earth_ref: Optional[np.ndarray] = None) -> np.ndarray:
        """Return the noise-free raw values (n, 4) of the simulator for suns (n, 3)."""
        raise NotImplementedError

    def _decode(self, raw: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Decode raw values (n, 4) as the node does: (vectors (n, 3), valid (n,))."""
        raise NotImplementedError

    def _earth_peak_v(self, params: Any) -> float:
        """Return the largest extended-albedo channel at the boresight sun (that effect)."""
        raise NotImplementedError(f'{self.sensor}: no extended albedo')

    # ------------------------------------------------------------ model
    def nuisance_start(self) -> np.ndarray:
        """Start of the log-intensity nuisance from the ratio of channel sums."""
        pred = self.predict(self.base)
        sp, sm = pred.sum(axis=1), self.raw.sum(axis=1)
        ok = (sp > 0.2 * np.median(sp)) & np.isfinite(sm)
        ratio = np.median(sm[ok] / sp[ok]) if ok.any() else 1.0
        return np.array([float(np.log(np.clip(ratio, 0.05, 20.0)))])

    def nuisance_bounds(self) -> Tuple[np.ndarray, np.ndarray]:
        """Intensity between 1/20 and 20 times nominal."""
        return np.array([-3.0]), np.array([3.0])

    def with_nuisance(self, params: Any, nu: np.ndarray) -> Any:
        """Scale the source intensity by ``exp(nu[0])``."""
        return replace(params, intensity_v=float(self.base.intensity_v) * float(np.exp(nu[0])))

    def effect_starts(self, effect: Any) -> list:
        """Data-driven start values (the saturation level from the largest channel)."""
        if effect.name == 'saturation_crosstalk':
            top = float(np.max(self.raw))
            return [np.array([top, 0.15]), np.array([top, 0.05]), np.array([0.95 * top, 0.25])]
        if effect.name == 'albedo':
            return [np.array([max(0.0, float(np.percentile(self.raw.min(axis=1), 5)))])]
        if effect.name == 'extended_albedo':
            # Discs whose limb is 8 or 14 deg from the sun, in four azimuths, each as bright
            # as makes 5 % of the largest channel at the boresight sun.
            from sun_sensor_ros.core.effects import earth_albedo_starts
            return earth_albedo_starts(effect, self.base, self._earth_peak_v,
                                       0.05 * float(np.max(self.raw)))
        return []

    def predict(self, params: Any, idx: Optional[np.ndarray] = None) -> np.ndarray:
        """Noise-free channel voltages (n, 4) [A, B, C, D] for samples ``idx``."""
        ref = self.earth_ref
        if idx is None:
            return self._predict_at(params, self.sun, ref)
        return self._predict_at(params, self.sun[idx], None if ref is None else ref[idx])

    def _predict_at(self, params: Any, sun: np.ndarray,
                    earth_ref: Optional[np.ndarray] = None) -> np.ndarray:
        """Noise-free channel voltages (n, 4) for sun vectors (n, 3) (Earth frame (n, 3))."""
        if tuple(params.source_order) == (0, 0):
            # A coarser disc quadrature than the simulator's default: its error (< 1e-4 V
            # RMS up to a 3 deg lamp) is far below the noise, and the fits run 3x faster.
            d = float(params.source_diameter_deg)
            order = (1, 1) if d <= 0 else ((2, 4) if d <= 1.0 else (3, 8))
            params = replace(params, source_order=order)
        v = np.asarray(self._simulate(sun, params, earth_ref), dtype=np.float64)
        if self._adc_range is not None:
            # The ADC clips to its range; its steps are left out (they are noise-like). Near
            # zero the mean of the clipped noisy signal is above the clipped mean:
            # E[max(x, 0)] = mu Phi(mu / s) + s phi(mu / s) for x ~ N(mu, s^2).
            s = getattr(self, 'sigma_v', 0.0)
            if s > 0:
                z = v / s
                v = v * ndtr(z) + s * np.exp(-0.5 * z * z) / np.sqrt(2.0 * np.pi)
            v = np.clip(v, 0.0, self._adc_range)
        return v

    def residuals(self, params: Any, nu: np.ndarray, idx: np.ndarray) -> np.ndarray:
        """Channel residuals in noise units, flattened (4 n,)."""
        return self.raw_whitened(self.predict(params, idx), idx)

    def sample_loss(self, params: Any, nu: np.ndarray, idx: np.ndarray) -> np.ndarray:
        """Per-sample chi-square (n,): sum over channels of squared noise-unit residuals."""
        return self.raw_loss(self.predict(params, idx), idx)

    def raw_whitened(self, pred: np.ndarray, idx: np.ndarray) -> np.ndarray:
        """Residuals (4 n,) of any prediction (n, 4) of samples ``idx``, in noise units.

        (Also the least-squares residual of the alternative model classes.) With reference
        errors each sample's residual is whitened by its errors-in-variables covariance.
        """
        if self._w is not None:
            return whiten(self._w[idx], self.raw[idx] - pred).ravel()
        return ((self.raw[idx] - pred) / self.sigma_v).ravel()

    def raw_loss(self, pred: np.ndarray, idx: np.ndarray) -> np.ndarray:
        """Per-sample loss (n,) of any prediction (n, 4): the chi-square of its residuals."""
        r = self.raw_whitened(pred, idx).reshape(-1, 4)
        return np.sum(r * r, axis=1)

    def fit_discrete(self, effect: Any, params: Any, nu: np.ndarray, idx: np.ndarray) -> Any:
        """Find the theta of one of the catalogue's discrete effects on samples ``idx``.

        'mirrored_mounting': :meth:`_fit_mirror`; 'front_end': :meth:`_fit_front_end`.
        """
        fits = {'mirrored_mounting': self._fit_mirror, 'front_end': self._fit_front_end}
        if effect.name not in fits:
            raise ValueError(f"effect '{effect.name}' has no discrete fit")
        return fits[effect.name](effect, params, nu, idx)

    def _cost(self, params: Any, nu: np.ndarray, idx: np.ndarray) -> float:
        r = self.residuals(params, nu, idx)
        return float(np.sum(r * r))

    def _fit_mirror(self, effect: Any, params: Any, nu: np.ndarray, idx: np.ndarray) -> Any:
        """Find the mirror axis of a mirrored mounting: ``theta`` is ``(axis_deg,)``.

        The axis (period 180 deg) is scanned in 10 deg steps, then refined by a bounded
        scalar search around the best step.
        """
        from scipy.optimize import minimize_scalar

        def cost(axis_deg: float) -> float:
            return self._cost(effect.apply(params, (float(axis_deg),)), nu, idx)
        grid = np.arange(0.0, 180.0, 10.0)
        best = float(grid[int(np.argmin([cost(a) for a in grid]))])
        sol = minimize_scalar(cost, bounds=(best - 10.0, best + 10.0), method='bounded',
                              options={'xatol': 0.05})
        return (float(np.mod(sol.x, 180.0)),)

    def _fit_front_end(self, effect: Any, params: Any, nu: np.ndarray, idx: np.ndarray
                       ) -> Any:
        """Find the inverted channels and their reference levels: the lowest-cost subset.

        Every subset of the four channels is tried (16). Given the subset, the readings
        are linear in the inverted channels' levels and the light's scale (the intensity
        the nominal model had to fit while it misread them), solved together by linear
        least squares; the levels are returned as fractions of the full scale.
        """
        import itertools
        cmap = list(params.channel_map)
        raw = np.asarray(self.raw[idx], dtype=np.float64)[:, cmap]      # model order
        pol = np.asarray(params.polarity, dtype=np.float64)
        dark = np.asarray(params.dark_offset_v, dtype=np.float64)
        light = light_signals(self.predict(params, idx), dark, pol, None, cmap)
        fs = float(params.full_scale_v)
        best, best_cost = effect.null(), self._cost(params, nu, idx)
        for n in range(1, 5):
            for channels in itertools.combinations(range(4), n):
                levels = _inverted_levels(raw, light, pol, dark, channels)
                theta = (channels, tuple(float(v) / fs for v in levels))
                c = self._cost(effect.apply(params, theta), nu, idx)
                if c < best_cost:
                    best, best_cost = theta, c
        return best

    def expected_loss(self) -> float:
        """Return the expected per-sample loss under the noise model (4 channels)."""
        return 4.0

    # ------------------------------------------------------------ metrics
    def raw_residual(self, params: Any, idx: np.ndarray) -> np.ndarray:
        """Raw residual (n, 4) in V, measured minus simulated."""
        return self.raw[idx] - self.predict(params, idx)

    def decoded_measured(self) -> Tuple[np.ndarray, np.ndarray]:
        """Decode the measured raw data exactly as the node (vector (N,3), valid (N,))."""
        if self._decoded_meas is None:
            self._decoded_meas = self._decode(self.raw)
        return self._decoded_meas

    def angle_residual(self, params: Any, idx: np.ndarray) -> Dict[str, np.ndarray]:
        """Decoded-angle gap on ``idx``: measured decode against simulated decode.

        Returns 'err_deg' (n,) total angle between the two decoded vectors (NaN where either
        is invalid), 'd_deg' (n, 2) per-axis differences, 'valid_meas', 'valid_sim'.
        """
        vm, okm = self.decoded_measured()
        vs, oks = self._decode(self.predict(params, idx))
        return compare_decoded(vm[idx], okm[idx], vs, oks)

    def signal_level(self) -> np.ndarray:
        """Per-sample signal level (N,): the four-channel sum in V."""
        return self.raw.sum(axis=1)

    #: Raw channel names.
    channel_labels: Tuple[str, ...] = ()

    def channel_names(self) -> Tuple[str, ...]:
        """Raw channel names."""
        return self.channel_labels

    def gap_power(self, params: Any, nu: np.ndarray, idx: np.ndarray
                  ) -> Tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """Return the per-sample power for the maps.

        That is the mean squared channel residual (V^2), its noise expectation, the
        per-channel power (n, 4) and the per-channel expectation.
        """
        r = self.raw_residual(params, idx)
        var = np.full(r.shape, self.sigma_v ** 2)
        if self._ref_var is not None:
            var = var + self._ref_var[idx]
        return np.mean(r * r, axis=1), np.mean(var, axis=1), r * r, float(np.mean(var))

    def noise_summary(self) -> Dict[str, Any]:
        """Noise figures: estimated from the data, from the params file, and the one used."""
        out = {'estimated_from_data': float(self.sigma_nn_v),
               'params_file': self.sigma_param_v, 'used': float(self.sigma_v),
               'unit': 'V', 'method': 'local-plane residuals over the 8 nearest neighbours'}
        if self.sigma_ref_rad is not None:
            out['reference_sigma_deg_median'] = float(np.degrees(np.median(self.sigma_ref_rad)))
            out['reference_rms_v'] = float(np.sqrt(np.mean(self._ref_var)))
            # The data's scale of the stated reference variance (1: as stated).
            out['reference_variance_scale'] = float(self.ref_scale)
            out['method'] += ('; the reference error carried through the nominal model is '
                              'removed from it and weighs each residual (errors in variables)')
        return out

    def oracle(self, true_params: Any) -> Any:
        """Return the noise-free model of true simulator parameters (validation oracle)."""
        return replace(true_params, noise_sigma_v=0.0, adc_bits=0)

    def oracle_nuisance(self, true_params: Any) -> np.ndarray:
        """Nuisance vector matching a true sim-params set (validation oracle)."""
        return np.array([float(np.log(true_params.intensity_v / self.base.intensity_v))])

    def expected_loss_stats(self, params: Any, nu: np.ndarray, idx: np.ndarray
                            ) -> Tuple[np.ndarray, np.ndarray]:
        """Return the expectation (4) and variance (8) per sample of the chi-square loss."""
        n = len(idx)
        return np.full(n, 4.0), np.full(n, 8.0)

    @property
    def noise_rel_var(self) -> float:
        """Relative variance of the noise-variance estimate (median of local residuals).

        With reference errors: that of the estimated noise plus reference variance.
        """
        if self.sigma_v == self.sigma_nn_v:
            return max(4.0 / (4.0 * self.n_samples), self._ref_rel_var)
        return 0.0


def _inverted_levels(raw: np.ndarray, light: np.ndarray, polarity: np.ndarray,
                     dark: np.ndarray, channels: Sequence[int]) -> np.ndarray:
    """Return the reference levels (len(channels),) of ``channels`` read inverted.

    ``raw`` and ``light`` (n, 4) in model-channel order; each channel reads its level plus
    its sign times a common scale of ``light``: ``raw_k = ref_k + s_k c light_k`` (``ref_k``
    ``dark_k`` and ``s_k`` ``polarity_k`` for the others, ``-polarity_k`` for ``channels``),
    solved for ``c`` and the levels by linear least squares.
    """
    inverted = list(channels)
    sign = np.array(polarity, dtype=np.float64)
    sign[inverted] = -sign[inverted]
    n = raw.shape[0]
    a = np.zeros((n, 4, 1 + len(inverted)))
    a[:, :, 0] = sign[None, :] * light
    for j, k in enumerate(inverted):
        a[:, k, 1 + j] = 1.0
    b = raw - np.where(np.isin(np.arange(4), inverted), 0.0, dark)[None, :]
    x, *_ = np.linalg.lstsq(a.reshape(4 * n, -1), b.ravel(), rcond=None)
    return x[1:]
