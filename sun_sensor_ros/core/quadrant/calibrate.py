# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Calibration of the HORYU-IV quadrant sensor from a measurement set.

Two stages, each a robust least-squares fit with sandwich uncertainties
(:mod:`sun_sensor_ros.core.fitting`):

1. ``signal`` (raw space): the physics simulator (:func:`simulate_quadrant`, noise off,
   no ADC) is fitted to the measured channel voltages, residuals in units of
   ``signal.noise_sigma_v`` (whitened by noise plus reference error when the set states
   its references' error, ``sun_sigma_deg``: errors in variables). Free: the source
   intensity (a nuisance parameter; it gives ``saturation.u_max_v``, the four-channel sum
   at normal incidence), the pinhole offset (x, y) and height, the relative channel gains
   of B, C, D (A is the reference, gain 1: an overall gain is indistinguishable from the
   intensity), the four dark offsets and,
   when the set holds clipped samples, ``saturation.u_sat_v`` and ``saturation.crosstalk_k``
   (the paper's eq. 18 crosstalk model, which the simulator implements).
2. ``polynomial`` (angle space): the odd 7th-order polynomials (eq. 13-14) and, for the
   gap-accounting decoder, k_G (eq. 12) are fitted by decoding the unsaturated samples with
   :func:`decode_quadrant` and the stage-1 values, residuals the decoded minus truth angles
   in deg. Start values come from :func:`fit_odd_polynomial` on the eq. 1-2 ratios.

The polynomial coefficients are conditional on the stage-1 geometry (a polynomial and the
height are interchangeable); their reference values in the coverage tests are therefore the
coefficients fitted to noise-free data at the same geometry. An axis the data does not
sweep (single-axis turntable data) keeps its base polynomial, reported as not constrained.
"""

import math
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence

import numpy as np

from sun_sensor_ros.core.errors import CalibrationError, ParameterError
from sun_sensor_ros.core.fitting import (CalibrationFit, find_unconstrained, FitParam,
                                         robust_least_squares)
from sun_sensor_ros.core.frames import vector_to_angles
from sun_sensor_ros.core.frontend import light_signals
from sun_sensor_ros.core.measurements import MeasurementSet, require_angle_span
from sun_sensor_ros.core.quadrant.config import QuadrantConfig
from sun_sensor_ros.core.reference import (reference_sigma_rad, reference_weights, set_whiteners,
                                           SIGMA_COLUMN, whiten)
from sun_sensor_ros.core.series_noise import channel_noise

__all__ = [
    'MIN_AXIS_SPAN_DEG',
    'clip_level',
    'fit_polynomial_stage',
    'fit_quadrant',
    'fit_signal_stage',
    'min_samples_quadrant',
]

#: An axis whose truth angles span less than this is "not swept": its polynomial is kept.
MIN_AXIS_SPAN_DEG = 1.0
_SIGNAL_NAMES = ('intensity_v', 'geometry.pinhole_offset_x_mm', 'geometry.pinhole_offset_y_mm',
                 'geometry.pinhole_height_mm', 'signal.channel_gain[1]',
                 'signal.channel_gain[2]', 'signal.channel_gain[3]',
                 'signal.dark_offset_v[0]', 'signal.dark_offset_v[1]',
                 'signal.dark_offset_v[2]', 'signal.dark_offset_v[3]',
                 'saturation.u_sat_v', 'saturation.crosstalk_k')
_SCALES = {'intensity_v': 0.1, 'geometry.pinhole_offset_x_mm': 0.01,
           'geometry.pinhole_offset_y_mm': 0.01, 'geometry.pinhole_height_mm': 0.05,
           'signal.channel_gain[1]': 0.01, 'signal.channel_gain[2]': 0.01,
           'signal.channel_gain[3]': 0.01, 'signal.dark_offset_v[0]': 0.01,
           'signal.dark_offset_v[1]': 0.01, 'signal.dark_offset_v[2]': 0.01,
           'signal.dark_offset_v[3]': 0.01, 'saturation.u_sat_v': 0.01,
           'saturation.crosstalk_k': 0.01}
Progress = Optional[Callable[[int], None]]


def min_samples_quadrant() -> int:
    """Fewest samples a quadrant fit accepts (several per free parameter)."""
    return 30


def _get(values: Mapping[str, Any], name: str) -> float:
    if '[' in name:
        base, i = name[:-1].split('[')
        return float(values[base][int(i)])
    return float(values[name])


def _set(values: Dict[str, Any], name: str, v: float) -> None:
    if '[' in name:
        base, i = name[:-1].split('[')
        arr = list(values[base])
        arr[int(i)] = float(v)
        values[base] = arr
    else:
        values[name] = float(v)


def _frac(values: Mapping[str, Any]) -> float:
    """Four-channel sum per unit intensity, as the decoder defines U_max.

    The decoder's ``intensity_from_u_max`` is ``u_max_v / frac``; inverting it keeps the
    written U_max consistent with the intensity the forward decoder will assume.
    """
    from sun_sensor_ros.core.quadrant.forward import intensity_from_u_max
    v = dict(_clip_to_spec(dict(values)), **{'saturation.u_max_v': 1.0})
    return 1.0 / intensity_from_u_max(QuadrantConfig.from_params(v))


def _sim_params(values: Mapping[str, Any], names: Sequence[str], theta: np.ndarray,
                sat_on: bool, sim0: Any = None) -> Any:
    """Return the simulator parameters for ``theta`` over ``values``: noise off, analog.

    ``sim0`` is ``QuadrantSimParams.from_config`` of the base values (built once by the
    caller: it is the slow part); only the fitted fields are replaced here.
    """
    from sun_sensor_ros.core.quadrant.sim import QuadrantSimParams
    v = dict(values)
    intensity = None
    for n, x in zip(names, theta):
        if n == 'intensity_v':
            intensity = float(x)
        else:
            _set(v, n, x)
    if intensity is None:
        intensity = v['saturation.u_max_v'] / _frac(v)
    if sim0 is None:
        sim0 = QuadrantSimParams.from_config(QuadrantConfig.from_params(_clip_to_spec(v)))
    return sim0.replace(
        intensity_v=intensity, noise_sigma_v=0.0, adc_bits=0, height_error_mm=0.0,
        pinhole_offset_mm=(v['geometry.pinhole_offset_x_mm'],
                           v['geometry.pinhole_offset_y_mm']),
        pinhole_height_mm=v['geometry.pinhole_height_mm'],
        channel_gain=tuple(v['signal.channel_gain']),
        dark_offset_v=tuple(v['signal.dark_offset_v']),
        saturation_v=v['saturation.u_sat_v'] if sat_on else math.inf,
        crosstalk_k=min(max(v['saturation.crosstalk_k'], 0.0), 0.99))


def _clip_to_spec(v: Dict[str, Any]) -> Dict[str, Any]:
    """Keep trial values inside the spec bounds so a wild LSQ step cannot raise."""
    from sun_sensor_ros.core.quadrant.config import QUADRANT_PARAMS
    out = dict(v)
    for s in QUADRANT_PARAMS:
        if s.name not in out or s.type_name not in ('double', 'double_array'):
            continue
        lo = -math.inf if s.min is None else s.min
        hi = math.inf if s.max is None else s.max
        if s.is_array:
            out[s.name] = [min(max(float(x), lo), hi) for x in out[s.name]]
        else:
            out[s.name] = min(max(float(out[s.name]), lo), hi)
    return out


def clip_level(raw_v: np.ndarray, sigma_v: float) -> Optional[float]:
    """Find a saturation level in (N, 4) channel voltages, or None.

    A clip level shows as a pile-up: a 4-sigma-wide histogram bin holding at least 10
    values (and 0.3 % of the samples) and over 4 times the mean count of the bins 2 to 8
    bin widths below it. The highest such bin wins; the level is the median of the values
    within 3 sigma of it. Isolated outliers above the level form no pile-up, and a pile-up
    where the other channels say no more light arrives (the smooth maximum of unsaturated
    data: :func:`_light_expected_above`) is no ceiling.
    """
    vals = np.asarray(raw_v, dtype=np.float64).ravel()
    w = 4.0 * sigma_v
    if vals.size == 0 or not np.isfinite(vals).all():
        return None
    lo, hi = float(vals.min()), float(vals.max())
    if hi - lo < 12 * w:
        return None
    edges = np.arange(lo, hi + w, w)
    counts, _ = np.histogram(vals, edges)
    need = max(10, int(0.003 * raw_v.shape[0]))
    for b in range(counts.size - 1, 8, -1):
        below = counts[b - 8:b - 1]
        if counts[b] >= need and counts[b] > 4.0 * max(below.mean(), 1.0):
            c = 0.5 * (edges[b] + edges[b + 1])
            near = vals[np.abs(vals - c) <= 3.0 * sigma_v]
            level = float(np.median(near))
            return level if _light_expected_above(np.asarray(raw_v), level, sigma_v) \
                else None
    return None


def _light_expected_above(x: np.ndarray, level: float, sigma_v: float) -> bool:
    """Return False when the channels at ``level`` are a smooth maximum, not a ceiling.

    ``x`` (N, 4) dark-subtracted. Each channel piled up at the level is predicted from the
    other three (a quadratic, fitted where all four are well below the level: four channels
    share two angles and one intensity); a real ceiling hides light, so the prediction
    there exceeds the level. False only when every piled-up channel is predicted well and
    at the level (a smooth peak of unsaturated data) or none is piled up with light on
    the other three; an unpredictable channel keeps the pile-up (inconclusive).
    """
    if x.ndim != 2 or x.shape[1] != 4:
        return True
    low = (x < level - 6.0 * sigma_v).all(axis=1)
    for k in range(4):
        others = np.delete(x, k, axis=1)
        # (rows with the other three unclipped and lit: with them dark, the spot lies
        # wholly on this element, a plateau where no more light can arrive)
        at = (np.abs(x[:, k] - level) <= 3.0 * sigma_v) \
            & (others < level - 6.0 * sigma_v).all(axis=1) \
            & (others.sum(axis=1) > 0.1 * level)
        if at.sum() < 10:
            continue
        if low.sum() < 30:
            return True

        def design(o: np.ndarray) -> np.ndarray:
            cols = [np.ones(len(o))] + [o[:, i] for i in range(3)] + [
                o[:, i] * o[:, j] for i in range(3) for j in range(i, 3)]
            return np.stack(cols, axis=1)
        coef = np.linalg.lstsq(design(others[low]), x[low, k], rcond=None)[0]
        fit_rms = float(np.sqrt(np.mean((design(others[low]) @ coef - x[low, k]) ** 2)))
        if fit_rms > 3.0 * sigma_v:
            return True                       # not predictable: inconclusive
        excess = float(np.median(design(others[at]) @ coef)) - level
        if excess > 3.0 * sigma_v + 2.0 * fit_rms:
            return True
    return False


def _light(ms: MeasurementSet, values: Mapping[str, Any]) -> np.ndarray:
    """Light (N, 4) through the front end (an inverting stage falls as light rises)."""
    return light_signals(ms.raw, values['signal.dark_offset_v'], values['signal.polarity'],
                         None, values['signal.channel_map'])


def _saturated_mask(ms: MeasurementSet, values: Mapping[str, Any], sigma_v: float
                    ) -> np.ndarray:
    """(N, 4) bool: channels within 4 sigma of the detected clip level (none: all False)."""
    x = _light(ms, values)
    level = clip_level(x, sigma_v)
    if level is None:
        return np.zeros(x.shape, dtype=bool)
    return (x >= level - 4.0 * sigma_v) & (x <= level + 4.0 * sigma_v)


def fit_signal_stage(ms: MeasurementSet, base: Mapping[str, Any], fit_names: Optional[
        Sequence[str]] = None, clip_sigma: float = 4.0, progress: Progress = None,
        explicit: bool = False) -> CalibrationFit:
    """Stage 1: fit the simulator's signal chain to the raw voltages (module docstring).

    ``fit_names`` restricts the free parameters (default: all that the data constrains);
    with ``explicit`` an unconstrained requested parameter raises CalibrationError.
    """
    from sun_sensor_ros.core.quadrant.sim import simulate_quadrant
    values = dict(base)
    sigma_v = max(float(values['signal.noise_sigma_v']), 1e-4)
    lit = _light(ms, values).sum(axis=1) > float(values['thresholds.sun_presence_v'])
    idx_all = np.flatnonzero(lit)
    notes: List[str] = []
    if idx_all.size < min_samples_quadrant():
        raise CalibrationError(f'too few lit samples for the signal fit: {idx_all.size} (sum '
                               f'above thresholds.sun_presence_v), at least '
                               f'{min_samples_quadrant()} needed')
    sat = _saturated_mask(ms, values, sigma_v)
    has_sat = bool(sat[idx_all].any())
    names = list(fit_names) if fit_names is not None else list(_SIGNAL_NAMES)
    if not has_sat:
        for n in ('saturation.u_sat_v', 'saturation.crosstalk_k'):
            if n in names:
                if explicit:
                    raise CalibrationError(f"parameter '{n}' cannot be fitted: no saturated "
                                           'samples in the set')
                names.remove(n)
        notes.append('no saturated samples: saturation.u_sat_v and saturation.crosstalk_k '
                     'kept at their base values')
    elif 'saturation.u_sat_v' in names:
        values['saturation.u_sat_v'] = float(clip_level(_light(ms, values), sigma_v))
        if values['saturation.crosstalk_k'] <= 0.0:
            values['saturation.crosstalk_k'] = 0.1
    sun = ms.sun[idx_all]
    raw = ms.raw[idx_all]
    theta0 = np.array([values['saturation.u_max_v'] / _frac(values) if n == 'intensity_v'
                       else _get(values, n) for n in names])
    scale = np.array([_SCALES[n] for n in names])

    # Channels at the ADC floor are censored (clipped at 0 V): a value there, or where the
    # model predicts less than 4 sigma, carries no unbiased information and is left out.
    floor_v = 4.0 * sigma_v
    at_floor = raw <= max(float(QuadrantConfig.from_params(values).lsb_v), 1e-9)

    from sun_sensor_ros.core.quadrant.sim import QuadrantSimParams
    sim0 = QuadrantSimParams.from_config(QuadrantConfig.from_params(values))

    def model_of(theta: np.ndarray, idx: np.ndarray) -> np.ndarray:
        return simulate_quadrant(sun[idx], _sim_params(values, names, theta, has_sat, sim0))

    def weights(theta: np.ndarray) -> np.ndarray:
        # 0 where the predicted signal is under 4 sigma (or the data sit at the ADC floor),
        # 1 elsewhere; frozen during a fit so the optimiser cannot trade fit for weight.
        w = (model_of(theta, np.arange(len(sun))) >= floor_v).astype(np.float64)
        w[at_floor] = 0.0
        return w

    wts = weights(theta0)
    ref_w = set_whiteners(ms, idx_all, sigma_v, lambda s: simulate_quadrant(
        s, _sim_params(values, names, theta0, has_sat, sim0)))
    if ref_w is not None:
        notes.append(f'references weighed by their stated error ({SIGMA_COLUMN}): each '
                     "sample's channel residual whitened by noise + reference error through "
                     'the model (errors in variables)')

    def resid(theta: np.ndarray, idx: np.ndarray) -> np.ndarray:
        r = (model_of(theta, idx) - raw[idx]) * wts[idx]
        return r / sigma_v if ref_w is None else whiten(ref_w[idx], r)

    lsq = robust_least_squares(resid, theta0, len(sun), x_scale=scale,
                               clip_sigma=clip_sigma, progress=progress)
    new_w = weights(lsq.theta)
    if not np.array_equal(new_w, wts):  # refit once with the weights of the solution
        wts = new_w
        lsq = robust_least_squares(resid, lsq.theta, len(sun), x_scale=scale,
                                   clip_sigma=clip_sigma, progress=progress)
    weak = find_unconstrained(lsq.extra['jacobian'], names, scale)
    fixed_params: List[FitParam] = []
    for n in weak:
        if n == 'intensity_v':
            raise CalibrationError('the source intensity is not constrained: no usable lit '
                                   'samples')
        if explicit and fit_names is not None:
            raise CalibrationError(f"parameter '{n}' is not constrained by the data (coverage "
                                   'too narrow, for example all samples at one angle)')
        notes.append(f"'{n}' is not constrained by the data: kept at its base value")
        fixed_params.append(FitParam(n, _get(values, n), math.nan, _get(base, n), False,
                                     'not constrained by the data', 'signal'))
    if weak:  # refit without the unconstrained parameters (kept at their start values)
        keep = [i for i, n in enumerate(names) if n not in weak]
        names = [names[i] for i in keep]
        theta0, scale = lsq.theta[keep], scale[keep]
        lsq = robust_least_squares(resid, theta0, len(sun), x_scale=scale,
                                   clip_sigma=clip_sigma, progress=progress)
    for n, x in zip(names, lsq.theta):
        if n != 'intensity_v':
            _set(values, n, x)
    i_int = names.index('intensity_v')

    def u_max_of(theta: np.ndarray) -> float:
        v = dict(values)
        for n, x in zip(names, theta):
            if n != 'intensity_v':
                _set(v, n, x)
        return float(theta[i_int] * _frac(v))

    values['saturation.u_max_v'] = u_max_of(lsq.theta)
    # U_max depends on the intensity, the gains and the offset: propagate the covariance.
    grad = np.zeros(len(names))
    for i in range(len(names)):
        d = np.zeros(len(names))
        d[i] = 1e-4 * scale[i]
        grad[i] = (u_max_of(lsq.theta + d) - u_max_of(lsq.theta - d)) / (2 * d[i])
    u_max_sigma = float(np.sqrt(max(grad @ lsq.cov @ grad, 0.0)))
    params = []
    for i, n in enumerate(names):
        if n == 'intensity_v':
            params.append(FitParam('saturation.u_max_v', values['saturation.u_max_v'],
                                   u_max_sigma, float(base['saturation.u_max_v']),
                                   True, 'four-channel sum at normal incidence (from the '
                                   'fitted intensity)', 'signal'))
        else:
            params.append(FitParam(n, float(lsq.theta[i]), float(lsq.sigma[i]), _get(base, n),
                                   True, '', 'signal'))
    params += fixed_params
    used = (wts > 0) & lsq.kept[:, None]
    n_used = int(used.sum())
    res_rms = float(np.sqrt(np.sum(lsq.residuals[used] ** 2) / max(n_used - len(names), 1))
                    * sigma_v)
    # The noise sets the node's sigma estimates and validity margins: from the data's
    # neighbours, never from this fit's residual (which holds any model mismatch too).
    lsb = float(QuadrantConfig.from_params(values).lsb_v)
    # (rows kept by the outlier rejection with every channel well above the ADC floor: a
    # floored channel has no noise)
    full = (wts > 0).all(axis=1) & lsq.kept
    noise, noise_se, how = channel_noise(raw[full], sun[full], ms.t[idx_all][full], lsb,
                                         model_of(lsq.theta, np.flatnonzero(full)))
    if noise is not None and noise > 0.0:
        values['signal.noise_sigma_v'] = noise
        params.append(FitParam('signal.noise_sigma_v', noise, noise_se,
                               float(base['signal.noise_sigma_v']), True, how, 'signal'))
    else:
        notes.append(f'signal.noise_sigma_v kept at its base value: {how}')
    if has_sat and values['saturation.method'] == 'none':
        notes.append("saturated samples present but saturation.method is 'none': the "
                     'node flags them invalid')
    stage = {'name': 'signal (raw volts, simulator fit)', 'n_used': int(lsq.kept.sum()),
             'n_rejected': lsq.n_rejected, 'rms': res_rms, 'unit': 'V'}
    fit = CalibrationFit(values, params, notes, [stage], lsq.n_rejected, lsq.rejected_reason,
                         res_rms / noise if noise else math.nan)
    fit.extra_lsq = lsq  # type: ignore[attr-defined]
    fit.lit_index = idx_all  # type: ignore[attr-defined]
    return fit


def _poly_method(values: Mapping[str, Any]) -> str:
    m = values['decoder.method']
    return m if m in ('polynomial', 'polynomial_gaps') else 'polynomial_gaps'


def fit_polynomial_stage(ms: MeasurementSet, values_in: Mapping[str, Any],
                         base: Mapping[str, Any], clip_sigma: float = 4.0,
                         progress: Progress = None, explicit_names: Sequence[str] = ()
                         ) -> CalibrationFit:
    """Stage 2: fit poly_x, poly_y (eq. 13-14) and k_G (eq. 12) through the decoder.

    Uses the unsaturated samples decoded as valid with the start values; an axis spanning
    less than :data:`MIN_AXIS_SPAN_DEG` keeps its base polynomial.
    """
    from sun_sensor_ros.core.quadrant import decode_quadrant
    from sun_sensor_ros.core.quadrant.polynomial import fit_odd_polynomial
    from sun_sensor_ros.core.quadrant.ratios import ratios
    values = dict(values_in)
    method = _poly_method(values)
    notes = []
    if method != values['decoder.method']:
        notes.append(f"polynomials and k_G fitted for decoder.method '{method}' (the YAML keeps "
                     f"'{values['decoder.method']}', which does not use them)")
    values['calibration.poly_ratio'] = 'gap_corrected' if method == 'polynomial_gaps' else 'plain'
    ang = ms.angles_deg()
    span = ang.max(axis=0) - ang.min(axis=0)
    names: List[str] = []
    kept_params: List[FitParam] = []
    # the light through the front end (an inverting stage falls as light rises)
    sig = light_signals(ms.raw, values['signal.dark_offset_v'], values['signal.polarity'],
                        values['signal.channel_gain'], values['signal.channel_map'])
    x0, y0 = ratios(sig)
    h = values['geometry.pinhole_height_mm']
    off = np.array([values['geometry.pinhole_offset_x_mm'],
                    values['geometry.pinhole_offset_y_mm']])
    spot = off[None, :] - h * np.tan(np.radians(ang))
    # Start values from the samples whose true spot lies in the fine FOV (the decoder's own
    # limit, |spot - offset| <= r - g/2), so a poor base polynomial cannot shrink the set.
    half = 0.5 * values['geometry.pinhole_diameter_mm'] - 0.5 * values['geometry.gap_mm']
    start = (np.abs(spot - off[None, :]) <= half).all(axis=1) & np.isfinite(x0) & \
        np.isfinite(y0) & (sig.sum(axis=1) > float(values['thresholds.sun_presence_v']))
    if start.sum() < min_samples_quadrant():
        raise CalibrationError(f'too few unsaturated samples in the fine field of view for the '
                               f'polynomial fit: {int(start.sum())}, at least '
                               f'{min_samples_quadrant()} needed (check the coverage)')
    for axis, (lab, ratio) in enumerate((('x', x0), ('y', y0))):
        pname = f'calibration.poly_{lab}'
        if span[axis] < MIN_AXIS_SPAN_DEG:
            msg = (f'axis {lab} spans only {span[axis]:.3g} deg (< {MIN_AXIS_SPAN_DEG} deg): '
                   f'{pname} is not constrained by the data and keeps its base value')
            if any(n.startswith(pname) for n in explicit_names):
                raise CalibrationError(f"parameter '{pname}': {msg.split(': ', 1)[0]}; "
                                       'cannot fit it')
            notes.append(msg)
            for i in range(4):
                kept_params.append(FitParam(f'{pname}[{i}]', float(values[pname][i]), math.nan,
                                            float(base[pname][i]), False,
                                            'axis not swept', 'polynomial'))
            continue
        coef = fit_odd_polynomial(ratio[start], spot[start, axis], order=7)
        values[pname] = [float(c) for c in coef]
        names += [f'{pname}[{i}]' for i in range(4)]
    if not names:
        raise CalibrationError('calibration.poly_x and calibration.poly_y are not constrained: '
                               f'the truth angles span only {span[0]:.3g} x {span[1]:.3g} deg '
                               '(all samples at one angle?)')
    dec_vals = dict(values, **{'decoder.method': method, 'saturation.method': 'none',
                               'calibration.status': 'fitted'})
    # The fit uses the same fine-FOV samples; those the decoder still flags at the solution
    # are dropped there (and counted) by robust_least_squares.
    use = start
    if method == 'polynomial_gaps':
        names.append('calibration.k_g')
    idx_use = np.flatnonzero(use)
    raw_u = ms.raw[idx_use]
    ang_u = ang[idx_use]
    sw = np.ones(idx_use.size)

    def resid(theta: np.ndarray, idx: np.ndarray) -> np.ndarray:
        v = dict(dec_vals)
        for n, x in zip(names, theta):
            _set(v, n, x)
        try:
            cfg = QuadrantConfig.from_params(_clip_to_spec(v))
        except ParameterError:
            return np.full((idx.size, 2), 1e3)
        r = decode_quadrant(raw_u[idx], cfg)
        # NaN where invalid; sw: the errors-in-variables weights (ones for truth)
        return (np.degrees(vector_to_angles(r.vector)) - ang_u[idx]) * sw[idx, None]

    theta0 = np.array([_get(values, n) for n in names])
    sig_ref = reference_sigma_rad(ms)
    if sig_ref is not None:  # errors in variables: weigh each sample by its reference error
        r0 = resid(theta0, np.arange(idx_use.size))
        sw = np.sqrt(reference_weights(np.degrees(sig_ref[idx_use]),
                                       float(np.sqrt(np.nanmean(r0 ** 2)))))
        notes.append(f'polynomial stage: samples weighed by their reference error '
                     f'({SIGMA_COLUMN})')
    scale = np.array([max(abs(t), 0.01) * 0.01 + 1e-3 for t in theta0])
    lsq = robust_least_squares(resid, theta0, idx_use.size, x_scale=scale,
                               clip_sigma=clip_sigma, progress=progress)
    weak = find_unconstrained(lsq.extra['jacobian'], names, scale)
    params = []
    for i, n in enumerate(names):
        fitted = n not in weak
        if fitted:
            _set(values, n, lsq.theta[i])
        else:
            notes.append(f"'{n}' is not constrained by the data: kept at its base value")
        params.append(FitParam(n, _get(values, n), float(lsq.sigma[i]) if fitted else math.nan,
                               _get(base, n), fitted, '' if fitted else 'not constrained',
                               'polynomial'))
    params += kept_params
    res_rms = float(np.sqrt(np.mean(lsq.residuals[lsq.kept] ** 2)))
    stage = {'name': f'polynomial (decoded angles, {method})', 'n_used': int(lsq.kept.sum()),
             'n_rejected': lsq.n_rejected, 'rms': res_rms, 'unit': 'deg per axis'}
    return CalibrationFit(values, params, notes, [stage], lsq.n_rejected, lsq.rejected_reason)


def fit_quadrant(ms: MeasurementSet, base: Mapping[str, Any],
                 fit: Optional[Sequence[str]] = None, clip_sigma: float = 4.0,
                 progress: Progress = None) -> CalibrationFit:
    """Fit the quadrant sensor (both stages) to ``ms``; ``base`` are resolved parameters.

    ``fit`` lists parameter names to fit (default all constrained ones); a listed parameter
    the data cannot constrain raises :class:`CalibrationError` naming it.
    """
    if ms.sensor != 'quadrant':
        raise CalibrationError(f"measurement set is for the '{ms.sensor}' sensor, not quadrant")
    if len(ms) < min_samples_quadrant():
        raise CalibrationError(f'too few samples: {len(ms)}, a quadrant calibration needs at '
                               f'least {min_samples_quadrant()}')
    require_angle_span(ms, MIN_AXIS_SPAN_DEG,
                       'calibration.poly_x, calibration.poly_y or the geometry')
    sig_names = None
    explicit = fit is not None
    if fit is not None:
        sig_names = ['intensity_v'] + [n for n in _SIGNAL_NAMES
                                       if any(n == f or n.startswith(f + '[') for f in fit)]
    s1 = fit_signal_stage(ms, base, sig_names, clip_sigma, progress, explicit)
    fit_poly = fit is None or any(f.startswith('calibration.') for f in fit)
    params, notes, stages = list(s1.params), list(s1.notes), list(s1.stages)
    values = s1.values
    rejected, reason = s1.rejected, s1.reject_reason
    if fit_poly:
        unsat = ~_saturated_mask(ms, values, max(values['signal.noise_sigma_v'], 1e-4)).any(1)
        s2 = fit_polynomial_stage(ms.subset(unsat), values, base, clip_sigma, progress,
                                  tuple(fit or ()))
        values = s2.values
        params += s2.params
        notes += s2.notes
        stages += s2.stages
        rejected = max(rejected, s2.rejected)
        reason = '; '.join(r for r in (reason, s2.reject_reason) if r)
    values['calibration.status'] = 'fitted'
    return CalibrationFit(values, params, notes, stages, rejected, reason, s1.raw_gof)
