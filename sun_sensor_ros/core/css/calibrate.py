# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Calibration of the CSS: each diode's normal, gain and dark level from a measurement set.

Each diode is its own cosine law, ``raw = dark + polarity full_sun gain max(n . s, 0)``,
so the diodes are fitted one at a time (:func:`~sun_sensor_ros.core.fitting.
robust_least_squares`: outliers clipped, a sandwich covariance). The normal moves by two
small angles about its start (the tangent basis of :func:`~sun_sensor_ros.core.frames.
tangent_basis`, no pole); the start is the linear least squares of ``gain n`` and the dark
level over the samples the current estimate lights, iterated. Inverted channels are found
and fixed first (:func:`~sun_sensor_ros.core.frontend_n.fix_polarity_n`). The set's
reference vectors are in the CSS frame; it should be free of albedo (a lab, or an orbit's
samples with the Earth behind the diodes).
"""

from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from sun_sensor_ros.core.css.columns import diode_names
from sun_sensor_ros.core.css.config import CssConfig, NORMALS, normals_param
from sun_sensor_ros.core.errors import CalibrationError
from sun_sensor_ros.core.fitting import CalibrationFit, FitParam, robust_least_squares
from sun_sensor_ros.core.frames import tangent_basis
from sun_sensor_ros.core.frontend import CHANNEL_MAP, DARK_OFFSET, GAIN, POLARITY
from sun_sensor_ros.core.frontend_n import fix_polarity_n
from sun_sensor_ros.core.measurements import MeasurementSet
from sun_sensor_ros.core.params import CALIBRATION_STATUS

__all__ = ['Calibration', 'FIT_GROUPS', 'MIN_SAMPLES', 'fit_css']

#: What a calibration can fit (``--fit`` names), all by default.
FIT_GROUPS = (NORMALS, GAIN, DARK_OFFSET)
#: Fewest samples of a calibration, and of lit samples per diode.
MIN_SAMPLES = 30
_MIN_LIT = 10
# A diode counts as lit in a sample whose cosine is above this (the fit's own samples).
_LIT_COSINE = 0.05


def _start(sun: np.ndarray, y: np.ndarray, m0: np.ndarray, c0: float, full_sun: float
           ) -> Tuple[np.ndarray, float]:
    """Return ``(gain n, light offset)`` by linear least squares over the lit samples."""
    m, c = np.array(m0, dtype=np.float64), float(c0)
    lit = None
    for _ in range(20):
        now = sun @ m > _LIT_COSINE * np.linalg.norm(m)
        if lit is not None and np.array_equal(now, lit):
            break
        lit = now
        design = np.zeros((len(y), 4))
        design[lit, :3] = full_sun * sun[lit]
        design[:, 3] = 1.0
        x, *_ = np.linalg.lstsq(design, y, rcond=None)
        m, c = x[:3], float(x[3])
    return m, c


def _fit_diode(sun: np.ndarray, y: np.ndarray, n0: np.ndarray, g0: float, c0: float,
               full_sun: float, sigma: float, groups: Sequence[str], clip_sigma: float,
               label: str) -> Dict[str, Any]:
    """Fit one diode; return its normal, gain, light offset and their 1-sigma."""
    if 'normals' in groups and 'gain' in groups:
        m, c = _start(sun, y, g0 * n0, c0, full_sun)
        if not np.linalg.norm(m) > 0:
            raise CalibrationError(f'diode {label}: no light in any sample')
        g0, n0 = float(np.linalg.norm(m)), m / np.linalg.norm(m)
        c0 = c if 'dark' in groups else c0
    lit = sun @ n0 > _LIT_COSINE
    if lit.sum() < _MIN_LIT:
        raise CalibrationError(f'diode {label}: lit in {int(lit.sum())} samples, at least '
                               f'{_MIN_LIT} needed (the set does not cover its face)')
    if 'normals' in groups and np.linalg.matrix_rank(sun[lit], tol=0.05) < 3:
        raise CalibrationError(f'diode {label}: its lit samples do not span 3-D (one sun '
                               'direction or one plane): its normal cannot be fitted')
    tb = tangent_basis(n0[None, :])[0]
    names = [g for g in ('normals', 'gain', 'dark') if g in groups]
    slices = {'normals': 2, 'gain': 1, 'dark': 1}

    def unpack(th: np.ndarray) -> Tuple[np.ndarray, float, float]:
        i, n, g, c = 0, n0, g0, c0
        for name in names:
            if name == 'normals':
                n = n0 + th[i] * tb[0] + th[i + 1] * tb[1]
                n = n / np.linalg.norm(n)
            elif name == 'gain':
                g = th[i]
            else:
                c = th[i]
            i += slices[name]
        return n, g, c

    def residual(th: np.ndarray, idx: np.ndarray) -> np.ndarray:
        n, g, c = unpack(th)
        pred = c + full_sun * g * np.maximum(sun[idx] @ n, 0.0)
        return ((y[idx] - pred) / sigma)[:, None]

    theta0 = np.concatenate([{'normals': [0.0, 0.0], 'gain': [g0], 'dark': [c0]}[g]
                             for g in names])
    scale = np.concatenate([{'normals': [1e-3, 1e-3], 'gain': [1e-3 * max(g0, 1e-3)],
                             'dark': [1e-3 * full_sun]}[g] for g in names])
    lsq = robust_least_squares(residual, theta0, len(y), x_scale=scale, clip_sigma=clip_sigma)
    n, g, c = unpack(lsq.theta)
    out = {'normal': n, 'gain': g, 'offset': c, 'kept': int(lsq.kept.sum()),
           'rejected': lsq.n_rejected, 'reason': lsq.rejected_reason,
           'rms': float(np.sqrt(np.mean(lsq.residuals[lsq.kept] ** 2))) * sigma}
    i = 0
    for name in names:
        if name == 'normals':
            cov = lsq.cov[i:i + 2, i:i + 2]
            jac = tb.T             # d n / d (a, b) at the solution's start: the tangents
            ncov = jac @ cov @ jac.T
            out['normal_sigma'] = np.sqrt(np.maximum(np.diag(ncov), 0.0))
            out['normal_sigma_deg'] = float(np.degrees(np.sqrt(max(np.trace(cov), 0.0))))
        else:
            out[f'{name}_sigma'] = float(lsq.sigma[i])
        i += slices[name]
    return out


def fit_css(ms: MeasurementSet, base: Mapping[str, Any], fit: Optional[Sequence[str]] = None,
            clip_sigma: float = 4.0, progress: Optional[Callable[[int], Any]] = None,
            **options: Any) -> CalibrationFit:
    """Fit normals, gains and dark levels (``fit``: a subset of :data:`FIT_GROUPS`) to ``ms``.

    ``ms.raw`` (n, N) in raw columns, ``ms.sun`` (n, 3) in the CSS frame; ``base`` the
    resolved values. Returns the values to write (``calibration.status`` 'fitted') with
    each element's 1-sigma; CalibrationError for an unknown option or group, too few
    samples or a diode whose face the set does not cover.
    """
    if options:
        raise CalibrationError(f"unknown css calibration option(s): {', '.join(options)}")
    groups = list(fit) if fit is not None else list(FIT_GROUPS)
    unknown = [g for g in groups if g not in FIT_GROUPS]
    if unknown:
        raise CalibrationError(f'--fit {unknown[0]}: the css calibration fits '
                               + ', '.join(FIT_GROUPS))
    ms.require_truth('a css calibration')
    if len(ms) < MIN_SAMPLES:
        raise CalibrationError(f'css: {len(ms)} samples, at least {MIN_SAMPLES} needed')
    cfg = CssConfig.from_params(base)
    raw = np.asarray(ms.raw, dtype=np.float64)
    if raw.shape[1] != cfg.n_diodes:
        raise CalibrationError(f'css: the set has {raw.shape[1]} diode columns, the '
                               f'parameters {cfg.n_diodes} normals ({NORMALS})')
    names = diode_names(cfg.n_diodes)
    values, finding = fix_polarity_n(raw, base, names)
    cfg = CssConfig.from_params(values)
    sun = np.asarray(ms.sun, dtype=np.float64)
    sun = sun / np.linalg.norm(sun, axis=1, keepdims=True)
    short = {NORMALS: 'normals', GAIN: 'gain', DARK_OFFSET: 'dark'}
    todo = [short[g] for g in groups]
    sigma = max(cfg.effective_sigma_v, 1e-12)
    nrm, gains, darks = cfg.unit_normals.copy(), list(cfg.channel_gain), \
        list(cfg.dark_offset_v)
    params: List[FitParam] = []
    rms, kept, rejected, reasons = [], [], 0, []
    for k in range(cfg.n_diodes):
        pol = float(cfg.polarity[k])
        y = pol * raw[:, cfg.channel_map[k]]            # rises with light
        res = _fit_diode(sun, y, nrm[k], float(gains[k]), pol * float(darks[k]),
                         cfg.full_sun_v, sigma, todo, clip_sigma, names[k])
        if 'normals' in todo:
            for j, axis in enumerate('xyz'):
                params.append(FitParam(f'{NORMALS}[{3 * k + j}]', float(res['normal'][j]),
                                       float(res['normal_sigma'][j]), float(nrm[k, j]), True,
                                       f'diode {names[k]} normal {axis} (1-sigma '
                                       f'{res["normal_sigma_deg"]:.3g} deg)', 'css'))
            nrm[k] = res['normal']
        if 'gain' in todo:
            params.append(FitParam(f'{GAIN}[{k}]', float(res['gain']), res['gain_sigma'],
                                   float(gains[k]), True, f'diode {names[k]}', 'css'))
            gains[k] = float(res['gain'])
        if 'dark' in todo:
            params.append(FitParam(f'{DARK_OFFSET}[{k}]', pol * float(res['offset']),
                                   res['dark_sigma'], float(darks[k]), True,
                                   f'diode {names[k]}', 'css'))
            darks[k] = pol * float(res['offset'])
        rms.append(res['rms'])
        kept.append(res['kept'])
        rejected += res['rejected']
        if res['reason']:
            reasons.append(f"{names[k]}: {res['reason']}")
        if progress is not None:
            progress(1)
    values[NORMALS] = normals_param(nrm)
    values[GAIN] = [float(g) for g in gains]
    values[DARK_OFFSET] = [float(d) for d in darks]
    values[CALIBRATION_STATUS] = 'fitted'
    values.setdefault(CHANNEL_MAP, list(cfg.channel_map))
    values.setdefault(POLARITY, list(cfg.polarity))
    CssConfig.from_params(values)        # the written values must form a valid configuration
    stage = {'name': 'css (per-diode cosine law)', 'n_used': int(min(kept)),
             'n_rejected': rejected, 'rms': float(np.sqrt(np.mean(np.square(rms)))),
             'unit': cfg.signal_unit}
    notes = [finding] if finding else []
    return CalibrationFit(values, params, notes, [stage], rejected, '; '.join(reasons))


class Calibration:
    """The CSS's calibration part (:mod:`sun_sensor_ros.core.parts`): :func:`fit_css`."""

    calibration_options: Tuple[str, ...] = ()
    # One model class, the cosine law: no choice between models.
    calibration_models = ('cosine',)
    shared_models: Tuple[str, ...] = ()

    def __init__(self, kind: Any) -> None:
        """Calibrate the css kind."""
        self.kind = kind

    def calibrate(self, ms: MeasurementSet, base: Mapping[str, Any],
                  fit: Optional[Sequence[str]] = None, clip_sigma: float = 4.0,
                  progress: Optional[Callable[[int], Any]] = None,
                  **options: Any) -> CalibrationFit:
        """Fit normals, gains and dark levels (:func:`fit_css`)."""
        model = options.pop('model', self.calibration_models[0])
        if model not in self.calibration_models:
            raise CalibrationError(f"model '{model}' is not one of "
                                   + ', '.join(self.calibration_models))
        return fit_css(ms, base, fit, clip_sigma, progress, **options)

    def nominal_params(self, **options: Any) -> Tuple[Dict[str, Any], str]:
        """Return :func:`~sun_sensor_ros.core.css.nominal.nominal_params` (six faces)."""
        from sun_sensor_ros.core.css.nominal import nominal_params
        return nominal_params(**options)
