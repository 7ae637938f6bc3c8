# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Calibrate the regression decoder of a four-channel kind from a measurement set.

The light signals come from the raw samples through the base front end (dark offsets,
polarity, channel map, gains: :func:`sun_sensor_ros.core.frontend.light_signals`); the
samples used are those with the sun present and no channel at the saturation level. The
channel noise comes from the samples' neighbours in time
(:func:`sun_sensor_ros.core.series_noise.channel_noise`), never from a residual.
:func:`~sun_sensor_ros.core.regression.fit.fit_regression` chooses patterns, form and degrees
by cross-validation; the values written select ``decoder.method: regression``. A set
whose references are not truth (``sun_sigma_deg``, :mod:`sun_sensor_ros.core.reference`) is
fitted by weighted least squares that weigh each reference's error (errors in variables).
"""

import math
from typing import Any, List, Mapping

import numpy as np

from sun_sensor_ros.core import frontend as fe
from sun_sensor_ros.core.errors import CalibrationError
from sun_sensor_ros.core.fitting import CalibrationFit, FitParam
from sun_sensor_ros.core.kernels.regression import regression_decode
from sun_sensor_ros.core.measurements import MeasurementSet, require_angle_span
from sun_sensor_ros.core.params import CALIBRATION_STATUS, DECODER_METHOD
from sun_sensor_ros.core.reference import reference_sigma_rad, SIGMA_COLUMN
from sun_sensor_ros.core.regression.fit import fit_regression, RegressionFit
from sun_sensor_ros.core.regression.pack import pack_regression
from sun_sensor_ros.core.regression.params import METHOD, PREFIX
from sun_sensor_ros.core.series_noise import channel_noise

__all__ = ['SATURATION_LEVEL', 'SUN_PRESENCE', 'fit_regression_calibration', 'light_of',
           'model_residual_deg']

#: The parameters of the four-channel kinds the sample selection reads.
SUN_PRESENCE = 'thresholds.sun_presence_v'
SATURATION_LEVEL = 'saturation.u_sat_v'
_MIN_SAMPLES = 30
# Truth angles spanning less than this on both axes constrain no polynomial.
_MIN_SPAN_DEG = 1.0


def light_of(raw: np.ndarray, values: Mapping[str, Any]) -> np.ndarray:
    """Return the light signals (N, 4) of raw samples (N, 4) with the front end of ``values``."""
    return fe.light_signals(raw, values[fe.DARK_OFFSET], values[fe.POLARITY],
                            values[fe.GAIN], values[fe.CHANNEL_MAP])


def _usable(light: np.ndarray, values: Mapping[str, Any]) -> np.ndarray:
    """(N,) bool: sun present (sum above the threshold), no channel at saturation, finite.

    A kind without a saturation level among its parameters (the PSD) clips nothing.
    """
    total = light.sum(axis=1)
    ok = np.isfinite(light).all(axis=1) & (total > float(values[SUN_PRESENCE]))
    u_sat = float(values.get(SATURATION_LEVEL, math.inf))
    if math.isfinite(u_sat) and u_sat < float(values[fe.FULL_SCALE]):
        ok &= light.max(axis=1) < u_sat
    return ok


def model_residual_deg(fit: RegressionFit, light: np.ndarray, sigma_v: float
                       ) -> List[float]:
    """Return the per-axis residual (deg) the channel noise does not explain.

    The decoder's sigma adds the propagated channel noise ``sigma_v`` to this residual, so
    the residual must hold only the model error: the cross-validated RMS holds the noise
    too (counting it twice under-states z by about 1/sqrt(2)). The total model variance is
    the CV variance less the mean propagated noise variance of the light (N, 4), shared
    between the axes as their CV variances are.
    """
    fp = pack_regression(fit.form, fit.degrees, fit.patterns, fit.center, fit.scale, 1e9,
                         (0.0, 0.0), fit.coefs)
    noise = np.array([regression_decode((float(a), float(b), float(c), float(d)), fp, 0,
                                        float(sigma_v))[3] for a, b, c, d in light])
    cv2 = float(fit.cv_rms_deg[0] ** 2 + fit.cv_rms_deg[1] ** 2)
    ok = np.isfinite(noise)
    if cv2 <= 0.0 or not ok.any():
        return [float(v) for v in fit.cv_rms_deg]
    f = math.sqrt(max(cv2 - float(np.mean(noise[ok] ** 2)), 0.0) / cv2)
    return [f * float(v) for v in fit.cv_rms_deg]


def fit_regression_calibration(ms: MeasurementSet, base: Mapping[str, Any]
                               ) -> CalibrationFit:
    """Fit the regression model to ``ms`` with resolved ``base`` values (a four-channel kind).

    Returns the values (base plus ``regression.*``, ``decoder.method`` regression,
    ``calibration.status`` fitted), every coefficient with its 1-sigma uncertainty, the
    cross-validation choice in the notes and one stage. Raises CalibrationError when fewer
    than 30 samples are usable.
    """
    require_angle_span(ms, _MIN_SPAN_DEG, 'the regression coefficients')
    values, polarity_finding = fe.fix_polarity(ms.raw, base)
    light = light_of(ms.raw, values)
    ok = _usable(light, values)
    if int(ok.sum()) < _MIN_SAMPLES:
        raise CalibrationError(f'regression: {int(ok.sum())} usable samples (sun present, '
                               f'unsaturated), at least {_MIN_SAMPLES} needed')
    sigma_rad = reference_sigma_rad(ms)
    fit = fit_regression(light[ok], ms.angles_deg()[ok], sigma_ref_deg=None
                         if sigma_rad is None else np.degrees(sigma_rad)[ok])
    values.update(fit.params())
    notes: List[str] = [polarity_finding] if polarity_finding else []
    if sigma_rad is not None:
        notes.append(f'references weighed by their stated error ({SIGMA_COLUMN}, median '
                     f'{np.degrees(np.median(sigma_rad[ok])):.3g} deg per axis): errors in '
                     'variables')
    params: List[FitParam] = []
    noise, noise_se, how = channel_noise(ms.raw[ok], ms.sun[ok], ms.t[ok],
                                         fe.lsb(float(values[fe.FULL_SCALE]),
                                                int(values[fe.ADC_BITS])))
    if noise is not None and noise > 0.0:
        params.append(FitParam(fe.NOISE, noise, noise_se, float(base[fe.NOISE]), True, how,
                               'regression'))
        values[fe.NOISE] = noise
    else:
        notes.append(f'{fe.NOISE} kept at its base value: {how}')
    values[PREFIX + 'residual_deg'] = model_residual_deg(fit, light[ok], fe.effective_sigma(
        float(values[fe.NOISE]), float(values[fe.FULL_SCALE]), int(values[fe.ADC_BITS])))
    values[DECODER_METHOD] = METHOD
    values[CALIBRATION_STATUS] = 'fitted'
    for axis, coefs, sigmas in zip('xy', fit.coefs, fit.coef_sigma):
        for i, (c, s) in enumerate(zip(coefs, sigmas)):
            params.append(FitParam(f'{PREFIX}coef_{axis}[{i}]', c, s, math.nan, True,
                                   'normalised ratio' if i else 'constant term', 'regression'))
    notes += [f'regression: {fit.form} form, degrees {fit.degrees[0]} (x) / {fit.degrees[1]} '
              f'(y), ratio patterns {list(fit.patterns[0])} / {list(fit.patterns[1])}, chosen '
              f'by 5-fold cross-validation (CV RMS {fit.cv_rms_deg[0]:.4g} / '
              f'{fit.cv_rms_deg[1]:.4g} deg)']
    stage = {'name': f'regression ({fit.form}, cross-validated)', 'n_used': int(ok.sum()),
             'n_rejected': int((~ok).sum()), 'rms': float(np.hypot(*fit.cv_rms_deg)),
             'unit': 'deg (CV)'}
    return CalibrationFit(values, params, notes, [stage], int((~ok).sum()),
                          'sun absent or a channel at the saturation level' if (~ok).any()
                          else '')
