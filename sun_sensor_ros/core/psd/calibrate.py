# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Calibration of the physical PSD model: geometry fitted to a measurement set.

The parameters (:data:`FIT_PARAMS`: the pinhole height and offset, the tetra-lateral
pincushion coefficient) are fitted by robust least squares
(:func:`~sun_sensor_ros.core.fitting.robust_least_squares`) on the per-axis angle errors
of the node's own decoder (:func:`~sun_sensor_ros.core.psd.decode.decode_psd`), so the
values written decode the set as well as the data allow. Inverted channels are detected
and fixed first (:func:`~sun_sensor_ros.core.frontend.fix_polarity`).
"""

from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from sun_sensor_ros.core.errors import CalibrationError
from sun_sensor_ros.core.fitting import CalibrationFit, FitParam, robust_least_squares
from sun_sensor_ros.core.four_channel.parts import FourChannelCalibration
from sun_sensor_ros.core.frames import vector_to_angles
from sun_sensor_ros.core.frontend import fix_polarity
from sun_sensor_ros.core.measurements import MeasurementSet, require_angle_span
from sun_sensor_ros.core.psd.config import PsdConfig
from sun_sensor_ros.core.psd.decode import decode_psd
from sun_sensor_ros.core.psd.nominal import nominal_params

__all__ = ['Calibration', 'FIT_PARAMS', 'MIN_SAMPLES', 'fit_psd']

#: Fitted parameter -> typical scale (finite-difference steps and x_scale).
FIT_PARAMS: Dict[str, float] = {
    'geometry.pinhole_height_mm': 0.1,
    'geometry.pinhole_offset_x_mm': 0.05,
    'geometry.pinhole_offset_y_mm': 0.05,
    'geometry.pincushion_k': 0.02,
}
#: Fewest samples of a calibration.
MIN_SAMPLES = 20
_MIN_SPAN_DEG = 1.0


def _default_fit(base: Mapping[str, Any]) -> List[str]:
    """Return what the data constrain: everything, without k for a duo-lateral PSD."""
    names = list(FIT_PARAMS)
    if base.get('geometry.lateral', 'tetra') != 'tetra':
        names.remove('geometry.pincushion_k')
    return names


def fit_psd(ms: MeasurementSet, base: Mapping[str, Any], fit: Optional[Sequence[str]] = None,
            clip_sigma: float = 4.0, progress: Optional[Callable[[int], Any]] = None,
            **options: Any) -> CalibrationFit:
    """Fit the PSD geometry to ``ms`` (raw (N, 4)) from resolved ``base`` values.

    ``fit`` names parameters of :data:`FIT_PARAMS` (default: all the type constrains).
    Returns the values (base plus the fit, ``decoder.method`` ratio, ``calibration.status``
    fitted) with 1-sigma uncertainties; CalibrationError for an unknown option or
    parameter, too few samples or too little angular coverage.
    """
    if options:
        raise CalibrationError(f"unknown psd calibration option(s): {', '.join(options)}")
    names = list(fit) if fit is not None else _default_fit(base)
    unknown = [n for n in names if n not in FIT_PARAMS]
    if unknown:
        raise CalibrationError(f'--fit {unknown[0]}: the physical psd model fits '
                               + ', '.join(FIT_PARAMS))
    if len(ms) < MIN_SAMPLES:
        raise CalibrationError(f'psd: {len(ms)} samples, at least {MIN_SAMPLES} needed')
    require_angle_span(ms, _MIN_SPAN_DEG, ', '.join(names))
    values, finding = fix_polarity(ms.raw, base)
    values['decoder.method'] = 'ratio'
    values['calibration.status'] = 'fitted'
    truth_deg = ms.angles_deg()
    raw = np.asarray(ms.raw, dtype=np.float64)

    def config(theta: np.ndarray) -> PsdConfig:
        trial = dict(values)
        trial.update({n: float(v) for n, v in zip(names, theta)})
        return PsdConfig.from_params(trial)

    def residual(theta: np.ndarray, idx: np.ndarray) -> np.ndarray:
        try:
            cfg = config(theta)
        except Exception:   # a trial outside the parameter ranges: no model there
            return np.full((len(idx), 2), np.nan)
        res = decode_psd(raw[idx], cfg)
        ang = np.degrees(vector_to_angles(res.vector))
        return np.where(res.valid[:, None], ang - truth_deg[idx], np.nan)

    theta0 = np.array([float(values[n]) for n in names])
    scale = np.array([FIT_PARAMS[n] for n in names])
    lsq = robust_least_squares(residual, theta0, len(ms), x_scale=scale,
                               clip_sigma=clip_sigma, progress=progress)
    params = [FitParam(n, float(v), float(s), float(values[n]), True, 'angle residuals',
                       'physical') for n, v, s in zip(names, lsq.theta, lsq.sigma)]
    values.update({n: float(v) for n, v in zip(names, lsq.theta)})
    config(lsq.theta)     # the written values must form a valid configuration
    r = lsq.residuals[lsq.kept]
    rms = float(np.sqrt(np.nanmean(np.sum(r * r, axis=1)))) if r.size else float('nan')
    stage = {'name': 'physical (geometry)', 'n_used': int(lsq.kept.sum()),
             'n_rejected': lsq.n_rejected, 'rms': rms, 'unit': 'deg'}
    notes = [finding] if finding else []
    return CalibrationFit(values, params, notes, [stage], lsq.n_rejected, lsq.rejected_reason)


class Calibration(FourChannelCalibration):
    """The PSD's calibration part (:mod:`sun_sensor_ros.core.parts`)."""

    def calibrate_physical(self, ms: Any, base: Mapping[str, Any],
                           fit: Optional[Sequence[str]], clip_sigma: float,
                           progress: Optional[Callable[[int], Any]], **options: Any) -> Any:
        """Fit the PSD model (:func:`fit_psd`)."""
        return fit_psd(ms, base, fit, clip_sigma, progress, **options)

    def nominal_params(self, **options: Any) -> Tuple[Dict[str, Any], str]:
        """Return :func:`~sun_sensor_ros.core.psd.nominal.nominal_params` (nominal geometry)."""
        return nominal_params(**options)
