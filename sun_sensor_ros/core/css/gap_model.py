# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The CSS's gap model: Gaussian residuals of its N diode channels.

The likelihood of the four-channel kinds for N channels: the residual of each diode in
units of the noise estimated from the data itself (local planes over the nearest
neighbours in the sun direction, :func:`~sun_sensor_ros.core.noise.nn_noise_sigma`; the
CSS sees the whole sphere, so the neighbours are found on it, not in per-axis angles);
the sun's intensity a nuisance (log scale); a set whose references are not truth
(``sun_sigma_deg``) has each sample's residual whitened by the noise plus the reference
error carried through the nominal model (errors in variables,
:mod:`sun_sensor_ros.core.reference`). The catalogue has no discrete effect.

(Note for the lead: the quadrant's model is this one for N = 4 with the ADC's mean
correction and its discrete effects; once the four-channel kinds share a package, one
channel model can serve all.)
"""

from dataclasses import replace
from typing import Any, Dict, List, Mapping, Optional, Tuple

import numpy as np

from sun_sensor_ros.core.css.columns import diode_names
from sun_sensor_ros.core.css.config import CssConfig
from sun_sensor_ros.core.css.decode import decode_css
from sun_sensor_ros.core.css.sim import CssSimParams, simulate_css
from sun_sensor_ros.core.frames import compare_decoded, vector_to_angles
from sun_sensor_ros.core.measurements import MeasurementSet
from sun_sensor_ros.core.noise import nn_noise_sigma, nn_noise_with_extra
from sun_sensor_ros.core.reference import (eiv_covariance, reference_jacobian,
                                           reference_sigma_rad, whiten, whitener)

__all__ = ['CssGapModel']

# The Earth disc of the fits: a coarser quadrature than the simulator's (its error, a few
# 1e-4 of the sun, is far below a diode's noise; the fits run 4x faster).
_FIT_EARTH_ORDER = (3, 8)


class CssGapModel:
    """Gap model of the coarse sun sensor (raw = N diode readings)."""

    sensor = 'css'
    nuisance_names = ('log_intensity',)
    raw_unit = 'V'
    fit_subsample = 1500
    eval_subsample = 100000
    shrink_metric = 'raw_rms'
    sun_settable = True
    earth_ref: Optional[np.ndarray] = None

    def __init__(self, ms: MeasurementSet, values: Mapping[str, Any],
                 sigma_v: Optional[float] = None) -> None:
        """Build the nominal model from resolved parameter ``values`` (full dotted names)."""
        self.ms = ms
        self.cfg = CssConfig.from_params(values)
        nominal = CssSimParams.from_config(self.cfg)
        self.base = replace(nominal, noise_sigma_v=0.0, adc_bits=0)
        self.sun = np.asarray(ms.sun, dtype=np.float64)
        self.raw = np.asarray(ms.raw, dtype=np.float64)
        self.n_samples = len(ms)
        self.n_channels = self.raw.shape[1]
        self.angles_deg = np.degrees(vector_to_angles(self.sun))
        pred0 = self.predict(self.base)
        self.sigma_ref_rad = reference_sigma_rad(ms)
        self._jac = self._ref_var = None
        self.ref_scale, self._ref_rel_var = 1.0, 0.0
        if self.sigma_ref_rad is None:
            s = nn_noise_sigma(self.raw, pred0, self.sun)
        else:
            scaled = self.with_nuisance(self.base, self.nuisance_start())
            self._jac = reference_jacobian(
                lambda sun: self._predict_at(scaled, sun, self.earth_ref), self.sun)
            self._ref_var = self.sigma_ref_rad[:, None] ** 2 * np.sum(self._jac ** 2, axis=2)
            ref_cov = eiv_covariance(0.0, self._jac, self.sigma_ref_rad)
            s, self.ref_scale, self._ref_rel_var = nn_noise_with_extra(
                self.raw, pred0, self.sun, ref_cov)
            self._ref_var = self._ref_var * self.ref_scale
        self.sigma_nn_v = s
        self.sigma_param_v = float(self.cfg.noise_sigma_v)
        if sigma_v is not None:
            self.sigma_v = float(sigma_v)
        elif np.isfinite(s) and s > 0:
            self.sigma_v = float(s)
        else:
            self.sigma_v = max(self.sigma_param_v, 1e-6)
        self._w = None if self._jac is None else whitener(
            eiv_covariance(self.sigma_v, self._jac,
                           self.sigma_ref_rad * np.sqrt(self.ref_scale)))
        self._decoded_meas = None

    # ------------------------------------------------------------ model
    def nuisance_start(self) -> np.ndarray:
        """Start of the log-intensity nuisance from the ratio of the light sums."""
        dark = np.asarray(self.base.dark_offset_v, dtype=np.float64)
        pred = self.predict(self.base).sum(axis=1) - dark.sum()
        meas = self.raw.sum(axis=1) - dark.sum()
        ok = (np.abs(pred) > 0.2 * np.median(np.abs(pred))) & np.isfinite(meas)
        ratio = np.median(meas[ok] / pred[ok]) if ok.any() else 1.0
        return np.array([float(np.log(np.clip(ratio, 0.05, 20.0)))])

    def nuisance_bounds(self) -> Tuple[np.ndarray, np.ndarray]:
        """Intensity between 1/20 and 20 times nominal."""
        return np.array([-3.0]), np.array([3.0])

    def with_nuisance(self, params: Any, nu: np.ndarray) -> Any:
        """Scale the sun's intensity by ``exp(nu[0])``."""
        return replace(params, intensity=float(self.base.intensity) * float(np.exp(nu[0])))

    def effect_starts(self, effect: Any) -> List[np.ndarray]:
        """Data-driven start values (the diffuse light from the darkest readings)."""
        if effect.name == 'albedo':
            dark = np.asarray(self.base.dark_offset_v, dtype=np.float64)
            floor = np.percentile(self.raw.min(axis=1) - dark.min(), 5)
            return [np.array([max(0.0, float(floor))])]
        if effect.name == 'extended_albedo':
            from sun_sensor_ros.core.css.effects import earth_peak
            from sun_sensor_ros.core.effects import earth_albedo_starts
            return earth_albedo_starts(effect, self.base, earth_peak,
                                       0.05 * float(np.max(self.raw)))
        return []

    def predict(self, params: Any, idx: Optional[np.ndarray] = None) -> np.ndarray:
        """Noise-free diode readings (n, N) for samples ``idx``."""
        ref = self.earth_ref
        if idx is None:
            return self._predict_at(params, self.sun, ref)
        return self._predict_at(params, self.sun[idx], None if ref is None else ref[idx])

    def _predict_at(self, params: Any, sun: np.ndarray,
                    earth_ref: Optional[np.ndarray] = None) -> np.ndarray:
        return simulate_css(sun, replace(params, earth_order=_FIT_EARTH_ORDER), None,
                            earth_ref)

    def residuals(self, params: Any, nu: np.ndarray, idx: np.ndarray) -> np.ndarray:
        """Diode residuals in noise units, flattened (N n,)."""
        return self.raw_whitened(self.predict(params, idx), idx)

    def sample_loss(self, params: Any, nu: np.ndarray, idx: np.ndarray) -> np.ndarray:
        """Per-sample chi-square (n,) of the diode residuals."""
        return self.raw_loss(self.predict(params, idx), idx)

    def raw_whitened(self, pred: np.ndarray, idx: np.ndarray) -> np.ndarray:
        """Residuals (N n,) of any prediction (n, N) of samples ``idx``, in noise units."""
        if self._w is not None:
            return whiten(self._w[idx], self.raw[idx] - pred).ravel()
        return ((self.raw[idx] - pred) / self.sigma_v).ravel()

    def raw_loss(self, pred: np.ndarray, idx: np.ndarray) -> np.ndarray:
        """Per-sample loss (n,) of any prediction (n, N): the chi-square of its residuals."""
        r = self.raw_whitened(pred, idx).reshape(-1, self.n_channels)
        return np.sum(r * r, axis=1)

    def fit_discrete(self, effect: Any, params: Any, nu: np.ndarray, idx: np.ndarray) -> Any:
        """Raise ValueError: the CSS catalogue has no discrete effect."""
        raise ValueError(f"effect '{effect.name}' has no discrete fit")

    def expected_loss(self) -> float:
        """Return the expected per-sample loss under the noise model (N channels)."""
        return float(self.n_channels)

    def expected_loss_stats(self, params: Any, nu: np.ndarray, idx: np.ndarray
                            ) -> Tuple[np.ndarray, np.ndarray]:
        """Return the expectation (N) and variance (2 N) per sample of the chi-square loss."""
        n = len(idx)
        return np.full(n, float(self.n_channels)), np.full(n, 2.0 * self.n_channels)

    @property
    def noise_rel_var(self) -> float:
        """Relative variance of the noise-variance estimate (median of local residuals)."""
        if self.sigma_v == self.sigma_nn_v:
            return max(4.0 / (self.n_channels * self.n_samples), self._ref_rel_var)
        return 0.0

    # ------------------------------------------------------------ metrics
    def raw_residual(self, params: Any, idx: np.ndarray) -> np.ndarray:
        """Raw residual (n, N) in the raw unit, measured minus simulated."""
        return self.raw[idx] - self.predict(params, idx)

    def decoded_measured(self) -> Tuple[np.ndarray, np.ndarray]:
        """Decode the measured readings as the node does (vector (n, 3), valid (n,))."""
        if self._decoded_meas is None:
            res = decode_css(self.raw, self.cfg)
            self._decoded_meas = (np.asarray(res.vector), np.asarray(res.valid, dtype=bool))
        return self._decoded_meas

    def angle_residual(self, params: Any, idx: np.ndarray) -> Dict[str, np.ndarray]:
        """Decoded-angle gap on ``idx``: measured decode against simulated decode."""
        vm, okm = self.decoded_measured()
        res = decode_css(self.predict(params, idx), self.cfg)
        return compare_decoded(vm[idx], okm[idx], np.asarray(res.vector),
                               np.asarray(res.valid, dtype=bool))

    def signal_level(self) -> np.ndarray:
        """Per-sample signal level (n,): the sum of the readings."""
        return self.raw.sum(axis=1)

    def channel_names(self) -> Tuple[str, ...]:
        """Raw channel names d0 .. d{N-1}."""
        return tuple(diode_names(self.n_channels))

    def gap_power(self, params: Any, nu: np.ndarray, idx: np.ndarray
                  ) -> Tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """Return the per-sample mean squared residual, its expectation, per channel, mean."""
        r = self.raw_residual(params, idx)
        var = np.full(r.shape, self.sigma_v ** 2)
        if self._ref_var is not None:
            var = var + self._ref_var[idx]
        return np.mean(r * r, axis=1), np.mean(var, axis=1), r * r, float(np.mean(var))

    def noise_summary(self) -> Dict[str, Any]:
        """Noise figures: estimated from the data, from the params file, and the one used."""
        out = {'estimated_from_data': float(self.sigma_nn_v),
               'params_file': self.sigma_param_v, 'used': float(self.sigma_v),
               'unit': self.cfg.signal_unit,
               'method': 'local-plane residuals over the 8 nearest neighbours on the sphere'}
        if self.sigma_ref_rad is not None:
            out['reference_sigma_deg_median'] = float(np.degrees(np.median(self.sigma_ref_rad)))
            out['reference_variance_scale'] = float(self.ref_scale)
        return out

    def oracle(self, true_params: Any) -> Any:
        """Return the noise-free model of true simulator parameters (validation oracle)."""
        return replace(true_params, noise_sigma_v=0.0, adc_bits=0)

    def oracle_nuisance(self, true_params: Any) -> np.ndarray:
        """Nuisance vector matching a true sim-params set (validation oracle)."""
        return np.array([float(np.log(true_params.intensity / self.base.intensity))])
