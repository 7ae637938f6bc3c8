# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Calibration of the DESCENT array sensor from a measurement set.

Stages:

0. ``readout``: when the codes exceed the base ``readout.bits``, the smallest supported
   width that holds the largest code is used for the fit and written (the report says so);
   a code no supported width holds is an error naming its row and column.
1. ``pixels``: dead and stuck pixels are found from the data. Among the samples in which
   both neighbours of a pixel are lit (codes at or above half the largest code), a pixel
   that is dark in more than 90 % of them is dead; among those in which both neighbours are
   dark, one lit in more than 90 % is stuck. A pixel needs at least 10 such samples to be
   judged; both lists are merged with the base ``dead_pixels``.
2. ``levels``: the readout threshold, midway between the dark and the lit code levels
   (multi-bit readout only: with 1-bit codes every threshold in (0, 1) decodes alike, so
   it is reported as not constrained).
3. ``decode`` (angle space): the mask offset per axis, the mask height and the per-side
   linear calibration alpha, beta of each axis (eq. 3-4) are fitted jointly by decoding
   the samples with
   :class:`ArrayDecoder` (residuals: decoded minus truth angles, deg), each sample on its
   own (no stamps: no jump rejection, whatever the set's order); the written YAML keeps
   the base jump parameters. Joint fitting keeps the strong correlation between offset and
   beta (and height and alpha) inside the reported uncertainties.

An axis the data does not sweep keeps its base alpha / beta and mask offset. A side (the
negative or positive angles of an axis) with fewer than 10 samples keeps its base values.
"""

import math
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from sun_sensor_ros.core.array.config import ArrayConfig
from sun_sensor_ros.core.errors import CalibrationError, ParameterError
from sun_sensor_ros.core.fitting import (CalibrationFit, find_unconstrained, FitParam,
                                         jackknife_sigma, robust_least_squares)
from sun_sensor_ros.core.frames import vector_to_angles
from sun_sensor_ros.core.measurements import MeasurementSet, require_angle_span

__all__ = ['Calibration', 'MIN_AXIS_SPAN_DEG', 'estimate_threshold', 'find_bad_pixels',
           'fit_array', 'min_samples_array', 'readout_bits_for']

MIN_AXIS_SPAN_DEG = 2.0
_MIN_SIDE_SAMPLES = 10
Progress = Optional[Callable[[int], None]]


def min_samples_array() -> int:
    """Fewest samples an array fit accepts."""
    return 30


def find_bad_pixels(codes: np.ndarray, max_code: int, min_cases: int = 10,
                    fraction: float = 0.9) -> Tuple[List[int], List[int], List[int]]:
    """Find dead and stuck pixels of one array from its codes (N, P).

    Returns ``(dead, stuck, unjudged)`` pixel index lists (see the module docstring). A
    second pass judges the pixels left over (for example two adjacent dead pixels) against
    their nearest judged good neighbours up to 4 pixels away, round after round.
    """
    lit = np.asarray(codes, dtype=np.float64) >= 0.5 * max_code
    n, p = lit.shape
    dead: List[int] = []
    stuck: List[int] = []

    def judge(i: int, nb: List[int]) -> Optional[str]:
        both_lit = lit[:, nb[0]] & lit[:, nb[1]]
        both_dark = ~lit[:, nb[0]] & ~lit[:, nb[1]]
        if both_lit.sum() >= min_cases and np.mean(~lit[both_lit, i]) > fraction:
            return 'dead'
        if both_dark.sum() >= min_cases and np.mean(lit[both_dark, i]) > fraction:
            return 'stuck'
        # Cleared only when both tests could run (a dead neighbour hides a dead pixel).
        if both_lit.sum() >= min_cases and both_dark.sum() >= min_cases:
            return 'ok'
        return None

    unjudged = []
    for i in range(p):
        nb = [j for j in (i - 1, i + 1) if 0 <= j < p]
        if len(nb) == 1:  # an end pixel: use the two pixels on its inner side
            nb = [nb[0], nb[0] + (1 if i == 0 else -1)]
        v = judge(i, nb)
        if v == 'dead':
            dead.append(i)
        elif v == 'stuck':
            stuck.append(i)
        elif v is None:
            unjudged.append(i)
    pending = list(unjudged)
    changed = True
    while pending and changed:  # judged pixels become references for the next round
        changed = False
        for i in list(pending):
            bad = set(dead) | set(stuck) | set(pending)
            left = [j for j in range(i - 1, max(i - 5, -1), -1) if j not in bad]
            right = [j for j in range(i + 1, min(i + 5, p)) if j not in bad]
            nb = left[:1] + right[:1] if left and right else (left or right)[:2]
            v = judge(i, nb) if len(nb) == 2 else None
            if v is None:
                continue
            pending.remove(i)
            changed = True
            if v == 'dead':
                dead.append(i)
            elif v == 'stuck':
                stuck.append(i)
    still = pending
    return sorted(dead), sorted(stuck), still


def estimate_threshold(codes: np.ndarray, max_code: int) -> Tuple[float, float]:
    """Readout threshold (fraction of full scale) midway between dark and lit levels.

    Returns ``(threshold, sigma)``: the midpoint of the median dark code (below half scale)
    and the median lit code, and its 1-sigma from the spreads of the two populations.
    Multi-bit readout only (1-bit codes carry no level information).
    """
    c = np.asarray(codes, dtype=np.float64).ravel() / float(max_code)
    dark, lit = c[c < 0.5], c[c >= 0.5]
    if dark.size < 10 or lit.size < 10:
        raise CalibrationError('readout.threshold: too few dark or lit pixel codes to find '
                               'the levels')

    def med_sigma(a: np.ndarray) -> float:
        return 1.2533 * float(np.std(a)) / math.sqrt(a.size)
    thr = 0.5 * (float(np.median(dark)) + float(np.median(lit)))
    return thr, 0.5 * math.hypot(med_sigma(dark), med_sigma(lit))


def readout_bits_for(ms: MeasurementSet) -> int:
    """Smallest supported ``readout.bits`` (``READOUT_BITS``) that holds every code of ``ms``.

    Raises :class:`CalibrationError` naming the row and column of a code no supported width
    holds (negative, not an integer, or above the widest).
    """
    from sun_sensor_ros.core.array import READOUT_BITS
    widest = (1 << max(READOUT_BITS)) - 1
    for axis, codes in (('x', ms.raw[:, 0]), ('y', ms.raw[:, 1])):
        c = np.asarray(codes, dtype=np.float64)
        bad = ~((c >= 0) & (c <= widest) & (c == np.round(c)))
        if bad.any():
            r, col = np.argwhere(bad)[0]
            raise CalibrationError(f"row {r}, column '{axis}{col}': code {c[r, col]:g} fits no "
                                   f'readout.bits of {", ".join(map(str, READOUT_BITS))} '
                                   f'(codes 0..{widest})')
    top = int(max(np.max(ms.raw[:, 0], initial=0), np.max(ms.raw[:, 1], initial=0)))
    return min(b for b in READOUT_BITS if (1 << b) - 1 >= top)


def _readout_width(ms: MeasurementSet, values: Dict[str, Any], notes: List[str]) -> None:
    """Widen ``readout.bits`` in ``values`` to what the codes need (stage 0), with a note."""
    bits = readout_bits_for(ms)
    base = int(values['readout.bits'])
    if bits > base:
        top = int(max(ms.raw[:, 0].max(), ms.raw[:, 1].max()))
        values['readout.bits'] = bits
        notes.append(f'readout.bits: the codes reach {top}, more than {(1 << base) - 1} of '
                     f'the base readout.bits {base}; fitted and written with readout.bits '
                     f'{bits}, the smallest supported width that holds them')


def _get(values: Mapping[str, Any], name: str) -> float:
    return float(values[name])


def fit_array(ms: MeasurementSet, base: Mapping[str, Any],
              fit: Optional[Sequence[str]] = None, clip_sigma: float = 4.0,
              progress: Progress = None, uncertainty: str = 'sandwich') -> CalibrationFit:
    """Fit the array sensor to ``ms`` (stages in the module docstring).

    ``fit`` lists parameter names to fit (default: all the data constrains); a listed
    parameter the data cannot constrain raises :class:`CalibrationError` naming it.
    ``uncertainty`` is 'sandwich' (linearised) or 'jackknife' (delete-a-group, about 10x
    slower; the larger of the two is reported).
    """
    from sun_sensor_ros.core.array import ArrayDecoder, decode_array
    if ms.sensor != 'array':
        raise CalibrationError(f"measurement set is for the '{ms.sensor}' sensor, not array")
    if len(ms) < min_samples_array():
        raise CalibrationError(f'too few samples: {len(ms)}, an array calibration needs at '
                               f'least {min_samples_array()}')
    values = dict(base)
    notes: List[str] = []
    _readout_width(ms, values, notes)
    cfg0 = ArrayConfig.from_params(values)
    if ms.sample_shape[-1] != cfg0.x.pixel_count:
        raise CalibrationError(f'the set has {ms.sample_shape[-1]} pixels per array, '
                               f'geometry.pixel_count is {cfg0.x.pixel_count}')
    params: List[FitParam] = []
    explicit = set(fit or ())

    def wanted(name: str) -> bool:
        return fit is None or name in explicit or any(name.startswith(f + '.') for f in
                                                      explicit)

    # Stage 1: pixels.
    for axis, codes in (('x', ms.raw[:, 0]), ('y', ms.raw[:, 1])):
        name = f'dead_pixels.{axis}'
        if not wanted(name):
            continue
        dead, stuck, unjudged = find_bad_pixels(codes, cfg0.max_code)
        merged = sorted({int(i) for i in values[name]} | set(dead) | set(stuck))
        values[name] = merged
        found = ', '.join([f'{i} dead' for i in dead] + [f'{i} stuck' for i in stuck])
        notes.append(f'{name}: {found or "no dead or stuck pixel found"}'
                     + (f'; {len(unjudged)} pixel(s) never seen with both neighbours lit '
                        'or dark could not be judged' if unjudged else '')
                     + f'; written: {merged}')
    # Stage 2: readout threshold from the code levels, then the decode-space fit.
    ang = ms.angles_deg()
    span = require_angle_span(ms, MIN_AXIS_SPAN_DEG,
                              'calibration.x.*, calibration.y.* or the mask geometry')
    fit_vals = dict(values)
    first = ArrayDecoder(ArrayConfig.from_params(fit_vals)).decode(ms.raw)
    use = first.valid
    if use.sum() < min_samples_array():
        raise CalibrationError(f'too few samples decoded as valid: {int(use.sum())}, at least '
                               f'{min_samples_array()} needed (check coverage and geometry)')
    names: List[str] = []
    kept: List[Tuple[str, str]] = []
    per_axis_h = [a for a in ('x', 'y') if values[f'geometry.{a}.mask_height_mm'] > 0]
    h_names = [f'geometry.{a}.mask_height_mm' for a in per_axis_h] or \
        ['geometry.mask_height_mm']
    for n in h_names:
        names.append(n)
    if cfg0.readout_bits > 1:
        if wanted('readout.threshold'):
            thr, thr_sigma = estimate_threshold(np.concatenate([ms.raw[:, 0], ms.raw[:, 1]]),
                                                cfg0.max_code)
            values['readout.threshold'] = thr
            fit_vals['readout.threshold'] = thr
            params.append(FitParam('readout.threshold', thr, thr_sigma,
                                   _get(base, 'readout.threshold'), True,
                                   'midway between the dark and lit code levels', 'levels'))
    else:
        kept.append(('readout.threshold', '1-bit codes decode alike for every threshold'))
    for k, axis in enumerate(('x', 'y')):
        axis_names = [f'geometry.mask_offset_{axis}_mm']
        for side, sel in (('neg', ang[use, k] < 0), ('pos', ang[use, k] >= 0)):
            side_names = [f'calibration.{axis}.alpha_{side}',
                          f'calibration.{axis}.beta_{side}_deg']
            if span[k] < MIN_AXIS_SPAN_DEG:
                kept += [(n, f'axis {axis} spans {span[k]:.3g} deg only') for n in side_names]
            elif sel.sum() < _MIN_SIDE_SAMPLES:
                kept += [(n, f'{int(sel.sum())} valid samples on that side') for n in side_names]
            else:
                axis_names += side_names
        if span[k] < MIN_AXIS_SPAN_DEG:
            kept.append((axis_names[0], f'axis {axis} spans {span[k]:.3g} deg only'))
            axis_names = axis_names[1:]
        names += axis_names
    names = [n for n in names if wanted(n)]
    for n, why in kept:
        if n in explicit:
            raise CalibrationError(f"parameter '{n}' cannot be fitted from this set: {why}")
        params.append(FitParam(n, _get(values, n), math.nan, _get(base, n), False, why,
                               'decode'))
        notes.append(f"'{n}' is not constrained by the data ({why}): kept at its base value")
    idx_use = np.flatnonzero(use)
    cx, cy, ang_u = ms.raw[:, 0][idx_use], ms.raw[:, 1][idx_use], ang[idx_use]

    def resid(theta: np.ndarray, idx: np.ndarray) -> np.ndarray:
        v = dict(fit_vals)
        for n, x in zip(names, theta):
            v[n] = float(x)
        try:
            cfg = ArrayConfig.from_params(v)
        except ParameterError:
            return np.full((idx.size, 2), 1e3)
        r = decode_array(cx[idx], cy[idx], cfg)[0]
        out = np.degrees(vector_to_angles(r.vector)) - ang_u[idx]  # NaN where invalid
        if span[0] < MIN_AXIS_SPAN_DEG:
            out[:, 0] = 0.0
        if span[1] < MIN_AXIS_SPAN_DEG:
            out[:, 1] = 0.0
        return out

    stages = []
    rejected, reason = 0, ''
    if names:
        theta0 = np.array([_get(values, n) for n in names])
        scale = np.array([_scale(n) for n in names])
        lsq = robust_least_squares(resid, theta0, idx_use.size, x_scale=scale,
                                   clip_sigma=clip_sigma, progress=progress,
                                   diff_step=scale * 1e-2)
        weak = find_unconstrained(lsq.extra['jacobian'], names, scale)
        for n in weak:
            if n in explicit:
                raise CalibrationError(f"parameter '{n}' is not constrained by the data")
        if weak:
            notes += [f"'{n}' is not constrained by the data: kept at its base value"
                      for n in weak]
            names = [n for n in names if n not in weak]
            lsq = robust_least_squares(resid, np.array([_get(values, n) for n in names]),
                                       idx_use.size, x_scale=np.array([_scale(n) for n in names]),
                                       clip_sigma=clip_sigma, progress=progress,
                                       diff_step=np.array([_scale(n) for n in names]) * 1e-2)
            params += [FitParam(n, _get(values, n), math.nan, _get(base, n), False,
                                'not constrained', 'decode') for n in weak]
        sigma = lsq.sigma
        if uncertainty == 'jackknife':
            sc = np.array([_scale(n) for n in names])
            jk = jackknife_sigma(resid, lsq, sc, diff_step=sc * 1e-2, progress=progress)
            sigma = np.maximum(jk, lsq.sigma)
        for i, n in enumerate(names):
            values[n] = float(lsq.theta[i])
            params.append(FitParam(n, float(lsq.theta[i]), float(sigma[i]), _get(base, n),
                                   True, '', 'decode'))
        rms = float(np.sqrt(np.mean(lsq.residuals[lsq.kept] ** 2)))
        stages.append({'name': 'decode (decoded angles, sample by sample)',
                       'n_used': int(lsq.kept.sum()), 'n_rejected': lsq.n_rejected,
                       'rms': rms, 'unit': 'deg per axis'})
        rejected, reason = lsq.n_rejected, lsq.rejected_reason
    n_invalid = int((~use).sum())
    if n_invalid:
        notes.append(f'{n_invalid} sample(s) decoded invalid with the base values were not '
                     'used in the fit')
    values['calibration.status'] = 'fitted'
    params.sort(key=lambda p: p.name)
    return CalibrationFit(values, params, notes, stages, rejected, reason)


def _scale(name: str) -> float:
    if 'alpha' in name:
        return 0.01
    if 'beta' in name:
        return 0.05
    if 'threshold' in name:
        return 0.02
    return 0.005  # mm


class Calibration:
    """The array's calibration part (:mod:`sun_sensor_ros.core.parts`): :func:`fit_array`."""

    calibration_options = ('uncertainty',)
    calibration_models: Tuple[str, ...] = ()
    shared_models: Tuple[str, ...] = ()

    def __init__(self, kind: Any) -> None:
        """Calibrate the array kind."""
        self.kind = kind

    def calibrate(self, ms: MeasurementSet, base: Mapping[str, Any],
                  fit: Optional[Sequence[str]] = None, clip_sigma: float = 4.0,
                  progress: Optional[Callable[[int], Any]] = None,
                  **options: Any) -> CalibrationFit:
        """Fit the per-side linear calibration and the mask (:func:`fit_array`)."""
        return fit_array(ms, base, fit, clip_sigma, progress, **options)

    def nominal_params(self, **options: Any) -> Tuple[Dict[str, Any], str]:
        """Return the defaults: the identity calibration of the nominal geometry."""
        from sun_sensor_ros.core.array.config import ARRAY_PARAMS
        cfg = ArrayConfig(frame_id='sun_sensor_array')
        header = ('DESCENT array sun sensor: parameters of the array_sun_sensor node, keyed\n'
                  '/**/ so it loads in any namespace. The identity calibration of the nominal\n'
                  'geometry; fit a real sensor with sun_sensor_calibrate.\n')
        values = cfg.to_params()
        return {s.name: values[s.name] for s in ARRAY_PARAMS}, header
