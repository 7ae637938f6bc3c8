# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Split a measurement set, fit a sensor on the training part, score both parts.

The held-out samples never enter the fit; both parts are decoded afterwards with the
fitted values exactly as the node would (:func:`decode_set`), in file order: as a time
series when the set is one, else sample by sample (:func:`set_decoding`; the report says
which).
"""

import math
from typing import Any, Collection, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from sun_sensor_ros.calibration.candidates import (as_kind, kind_base, model_choices,
                                                   ModelChoice)
from sun_sensor_ros.calibration.choose import (absurd_reason, at_bound, Candidate,
                                               choice_reason, choose, describe_failure,
                                               rejection_reason)
from sun_sensor_ros.calibration.common import (check_values, decode_set, error_stats,
                                               make_config, sample_errors)
from sun_sensor_ros.calibration.frontend import (front_end_of, front_end_values, FrontEnd,
                                                 with_channel_order)
from sun_sensor_ros.calibration.outside import (class_describers, Describer, DESCRIBES_GOF,
                                                kind_describer, outside_check,
                                                outside_directions)
from sun_sensor_ros.calibration.report import CalibrationResult
from sun_sensor_ros.core import frontend as fe
from sun_sensor_ros.core.errors import CalibrationError, ParameterError
from sun_sensor_ros.core.measurements import MeasurementSet, set_decoding
from sun_sensor_ros.core.params import CALIBRATION_STATUS
from sun_sensor_ros.core.parts import CALIBRATION, find_part, MEASUREMENTS, part, SIMULATION
from sun_sensor_ros.core.registry import get_kind

__all__ = ['HOLDOUT_MODES', 'UNCHECKED_STATUS', 'calibrate', 'split_holdout']

HOLDOUT_MODES = ('random', 'time', 'checker')
#: calibration.status of values that no model could check outside their field.
UNCHECKED_STATUS = 'fitted-in-field'


def split_holdout(ms: MeasurementSet, fraction: float, mode: str = 'random', seed: int = 0,
                  cell_deg: float = 1.0) -> Tuple[np.ndarray, str]:
    """Return ``(holdout_mask (N,) bool, description)``.

    Modes: 'random' (a seeded random ``fraction``), 'time' (the last ``fraction`` of the
    samples in time), 'checker' (alternate ``cell_deg`` cells of the two angles: tests
    interpolation between calibrated regions; ``fraction`` is then about 0.5).
    """
    n = len(ms)
    if not 0.0 <= fraction < 1.0:
        raise CalibrationError(f'holdout fraction {fraction} is not in [0, 1)')
    if fraction == 0.0:
        return np.zeros(n, dtype=bool), 'no held-out samples (all used for the fit)'
    if mode == 'random':
        rng = np.random.default_rng(seed)
        k = int(round(fraction * n))
        mask = np.zeros(n, dtype=bool)
        mask[rng.choice(n, size=k, replace=False)] = True
        desc = f'random {100 * fraction:.0f}% held out (seed {seed})'
    elif mode == 'time':
        order = np.argsort(ms.t, kind='stable')
        k = int(round(fraction * n))
        mask = np.zeros(n, dtype=bool)
        mask[order[n - k:]] = True
        desc = f'last {100 * fraction:.0f}% in time held out'
    elif mode == 'checker':
        ang = ms.angles_deg()
        cells = np.floor(ang / cell_deg).astype(np.int64)
        mask = (cells.sum(axis=1) % 2) == 1
        desc = f'checkerboard of {cell_deg:g} deg angle cells held out'
    else:
        raise CalibrationError(f"holdout mode '{mode}' is not one of {', '.join(HOLDOUT_MODES)}")
    return mask, f'{desc}: {int((~mask).sum())} training, {int(mask.sum())} held-out samples'


def calibrate(ms: MeasurementSet, base: Mapping[str, Any], holdout_fraction: float = 0.25,
              holdout_mode: str = 'random', seed: int = 0,
              holdout_set: Optional[MeasurementSet] = None,
              fit: Optional[Sequence[str]] = None, clip_sigma: float = 4.0,
              progress: bool = False, options: Optional[Mapping[str, Any]] = None,
              stated: Optional[Collection[str]] = None) -> CalibrationResult:
    """Fit ``ms.sensor``'s data on the training part of ``ms`` and score it.

    Args:
        ms: the measurement set.
        base: resolved base parameters (geometry, decoder choice, start values).
        holdout_fraction, holdout_mode, seed: the split (see :func:`split_holdout`);
            ignored when ``holdout_set`` is given (then all of ``ms`` trains).
        holdout_set: a separate set used only for scoring.
        fit: parameter names to fit (default: everything the data constrains).
        clip_sigma: outlier threshold of the sigma clipping (0 disables it).
        progress: show a tqdm progress bar (stderr).
        options: the kind's own fitting options (its ``calibration_options``, for example
            the array's ``uncertainty``: 'sandwich' or 'jackknife'); ``model`` forces one of
            the kind's ``calibration_models`` or ``KIND/MODEL`` of a kind of the same raw
            layout. Without it (and without ``fit``) every model class of the kind and of
            those kinds is fitted (:mod:`sun_sensor_ros.calibration.candidates`) and the
            one of the lowest held-out error is chosen
            (:mod:`sun_sensor_ros.calibration.choose`).
        stated: the parameter names the base YAML states. The front end it does not
            state is read from the training samples
            (:mod:`sun_sensor_ros.calibration.frontend`); None: ``base`` is the front end.

    Returns:
        :class:`CalibrationResult` with validated values ready to write (of the chosen
        candidate's kind, ``sensor``; ``data_sensor`` is ``ms.sensor``), the candidate
        table, the reason of the choice, the front end read from the data, what the
        values decode outside the field and, when the chosen calibration is absurd, why
        (``absurd``: the caller must not write it as a usable calibration).

    """
    from tqdm import tqdm
    ms.require_truth('calibration')
    if holdout_set is not None:
        holdout_set.require_truth('the held-out set')
    kind = get_kind(ms.sensor)
    cal = part(kind, CALIBRATION)
    options = dict(options or {})
    unknown = [k for k in options if k not in cal.calibration_options]
    if unknown:
        raise CalibrationError(f"option(s) {', '.join(unknown)} not used by the {kind.name} "
                               'calibration (it takes: '
                               f"{', '.join(cal.calibration_options) or 'none'})")
    need = 30
    if len(ms) < need:
        raise CalibrationError(f'too few samples: {len(ms)} in the set, a {ms.sensor} '
                               f'calibration needs at least {need}')
    if holdout_set is not None:
        if holdout_set.sensor != ms.sensor:
            raise CalibrationError(f"held-out set is for '{holdout_set.sensor}', the fit set "
                                   f"for '{ms.sensor}'")
        hold = np.zeros(len(ms), dtype=bool)
        split = f'all {len(ms)} samples train; separate held-out set of {len(holdout_set)}'
    else:
        hold, split = split_holdout(ms, holdout_fraction, holdout_mode, seed)
    train = ms.subset(~hold)
    fmt = find_part(kind, MEASUREMENTS)
    front = front_end_of(train, stated) if fmt is not None \
        and fmt.fixed_sample_shape is not None else None
    choices = model_choices(kind, ms.sample_shape, options.get('model'), fit is not None)
    # Models of their own kind's physics first: one that describes the raw signals settles
    # the front end the shared (geometry-free) models then start from.
    choices.sort(key=lambda c: c.model in part(c.kind, CALIBRATION).shared_models)
    bar = tqdm(desc=f'fitting {ms.sensor}', unit='round', disable=not progress, leave=False)
    run = _Run(kind, ms, train, hold, holdout_set, base, fit, clip_sigma, bar.update, options,
               len(choices) > 1, front, stated)
    cands = []
    try:
        for choice in choices:
            cands.append(run.candidate(choice))
    finally:
        bar.close()
    describer = run.describer(cands)
    if describer is not None:
        directions = outside_directions(train, seed=seed)
        for c in cands:
            if c.score is not None and math.isfinite(c.score.rms):
                c.outside = outside_check(c.sensor, c.values, describer, directions, seed)
    best = choose(cands)
    if best is None:
        raise CalibrationError('no candidate model could be fitted: ' + '; '.join(
            f'{c.model}: {c.finding}' for c in cands))
    # Everything below is the winning kind's: its decoder, its parameter file.
    win = get_kind(best.sensor)
    ms_w, hold_w = as_kind(ms, win), as_kind(holdout_set, win)
    out, values, cfg = best.fit, best.values, make_config(win.name, best.values)
    decoding = set_decoding(ms_w, cfg)
    dec = decode_set(ms_w, values, cfg, decoding)
    hold_decoding = set_decoding(hold_w, cfg).text if hold_w is not None else ''
    notes = list(out.notes)
    reason = ''
    if len(cands) > 1:
        on = 'held-out' if best.holdout is not None else 'training (no held-out samples)'
        reason = choice_reason(best, cands, on)
        notes.insert(0, reason)
    notes += [f"candidate '{c.model}': {c.finding}" for c in cands if c.finding]
    notes += [f"candidate '{c.model}': {', '.join(c.at_bound)} fitted at a bound of the "
              'parameter range' for c in cands if c.at_bound]
    outside = _outside_verdict(best, describer, run.describers)
    notes.append(outside)
    absurd = absurd_reason(best.score, (holdout_set if holdout_set is not None
                                        else ms.subset(hold) if hold.any()
                                        else ms).angles_deg())
    if best.outside is None and front is not None:
        # (nothing vouches for it beyond its calibrated field: the node's diagnostics say so)
        values = dict(values, **{CALIBRATION_STATUS: UNCHECKED_STATUS})
    if not absurd and best.outside is not None and not best.outside['ok']:
        absurd = ('every candidate decodes suns outside the field wrongly: '
                  f"{best.model}: {best.outside['text']}")
    res = CalibrationResult(win.name, values, out.params, best.train, best.holdout, split,
                            notes, out.rejected, out.reject_reason, out.stages, dec,
                            hold if hold.any() else None, decoding.text, hold_decoding,
                            [c.row() for c in cands] if len(cands) > 1 else [],
                            reason, absurd,
                            [c.line() for c in cands] if len(cands) > 1 else [],
                            data_sensor=ms.sensor)
    if front is not None:
        # (each candidate read the front end anew: the report shows the chosen one's)
        front.values = {k: values[k] for k in front.inferred if k in values}
    res.front_end = None if front is None else front.as_dict()
    res.outside = dict(best.outside or {}, verdict=outside)
    return res


def _outside_verdict(best: Candidate, describer: Optional[Describer],
                     tried: Sequence[Describer]) -> str:
    """Return the report's sentence on what the chosen values do outside the field."""
    if best.outside is not None:
        return f"outside the field: {best.outside['text']}"
    fits = ', '.join(f'{d.name} {d.gof:.2f}x noise' for d in tried if math.isfinite(d.gof))
    return ('outside the field: NOT CHECKED - no model class describes the raw signals at '
            f'the noise level (raw residual within {DESCRIBES_GOF:g}x the noise'
            + (f'; {fits}' if fits else '') + '), so nothing says what this calibration '
            'decodes of a sun outside the directions it was fitted on; it is valid only '
            'where its ratios were calibrated')


class _Run:
    """One calibration's candidates: their common inputs and the front end they share."""

    def __init__(self, kind: Any, ms: MeasurementSet, train: MeasurementSet, hold: np.ndarray,
                 holdout_set: Optional[MeasurementSet], base: Mapping[str, Any],
                 fit: Optional[Sequence[str]], clip_sigma: float, progress: Any,
                 options: Mapping[str, Any], several: bool, front: Optional[FrontEnd],
                 stated: Optional[Collection[str]]) -> None:
        self.kind, self.ms, self.train, self.hold = kind, ms, train, hold
        self.holdout_set, self.base, self.fit = holdout_set, base, fit
        self.clip_sigma, self.progress, self.options = clip_sigma, progress, options
        self.several, self.front, self.stated = several, front, stated
        #: the front end of a candidate that describes the raw signals (set by the first)
        self.settled: Optional[Dict[str, Any]] = None
        self.describers: List[Describer] = []

    def candidate(self, choice: ModelChoice) -> Candidate:
        """Fit and score one candidate with the front end it is due (module docstring)."""
        own = choice.kind
        start = front_end_values(self.front, kind_base(own, self.kind, self.base),
                                 self.train.raw, self.stated)
        shared = choice.model in part(own, CALIBRATION).shared_models
        if shared and self.settled is not None:
            start.update({k: v for k, v in self.settled.items() if k in start})
        if not shared:
            start = self._ordered(own, start)
        cand = self._fit(choice, start)
        if not shared and self.front is not None and self.front.sign_open \
                and math.isfinite(cand.gof):
            # (only a fit of the raw signals can tell the two signs apart; a failed trial
            # of the other sign is a finding, never the candidate's failure)
            flipped = front_end_values(self.front, kind_base(own, self.kind, self.base),
                                       self.train.raw, self.stated,
                                       self.front.estimate.flipped(self.train.raw))
            flipped = self._ordered(own, flipped)
            # (a trial on a subsample tells a wrong sign, many times the noise, from the
            # right one; only a better trial is fitted on every sample)
            step = max(1, -(-len(self.train) // SIGN_TRIAL_SAMPLES))
            other = self._fit(choice, flipped, several=True,
                              train=self.train.subset(slice(None, None, step)))
            if step > 1 and _gof(other) < _gof(cand):
                other = self._fit(choice, flipped, several=True)
            better = other if _gof(other) < _gof(cand) else cand
            if math.isfinite(_gof(better)):
                worse = other if better is cand else cand
                better.finding = '; '.join(t for t in (better.finding, (
                    f'global polarity {list(better.values[fe.POLARITY])} settled by this '
                    f'model: raw signals {_gof(better):.2f}x noise against '
                    f'{_gof(worse):.2f}x with every channel the other way round')) if t)
            cand = better
        if cand.describes and self.settled is None and cand.values is not None:
            self.settled = {k: cand.values[k] for k in _FRONT_END if k in cand.values}
            if self.front is not None:
                self.front.findings.append(
                    f'front end of {cand.model} (its raw-signal fit {cand.gof:.2f}x the noise) '
                    'used by the geometry-free models: ' + ', '.join(
                        f'{k} {_short(self.settled[k])}' for k in self.settled))
        return cand

    def _ordered(self, own: Any, start: Mapping[str, Any]) -> Dict[str, Any]:
        """Return ``start`` with the channel order of the data against ``own``'s model."""
        sun, ident = self.train.sun, list(range(self.train.raw.shape[1]))

        def nominal(values: Mapping[str, Any]) -> np.ndarray:
            sim = part(own, SIMULATION)
            raw = sim.simulate(sun, sim.sim_params(make_config(own.name, values)),
                               np.random.default_rng(0))
            return fe.light_signals(raw, values[fe.DARK_OFFSET], values[fe.POLARITY], None,
                                    ident)
        try:
            return with_channel_order(self.front, start, self.train.raw, sun, nominal,
                                      self.stated)
        except (ValueError, ParameterError) as exc:
            # (a model that cannot simulate these values cannot read the order either)
            if self.front is not None:
                self.front.findings.append(f'channel order not read with {own.name}: {exc}')
            return dict(start)

    def _fit(self, choice: ModelChoice, start: Mapping[str, Any],
             several: Optional[bool] = None, train: Optional[MeasurementSet] = None
             ) -> Candidate:
        return _candidate(choice, self.kind, self.ms, train or self.train, self.hold,
                          self.holdout_set, start, self.fit, self.clip_sigma, self.progress,
                          self.options, self.several if several is None else several)

    def describer(self, cands: Sequence[Candidate]) -> Optional[Describer]:
        """Return the model that best describes the raw signals at the noise level, if any.

        The candidates whose fits were of raw signals, then the registered model classes
        of the raw layout; their fit qualities are kept for the report.
        """
        out = [kind_describer(c.model, c.sensor, c.values, c.gof) for c in cands
               if math.isfinite(c.gof) and c.values is not None]
        fmt = find_part(self.kind, MEASUREMENTS)
        if fmt is not None and fmt.fixed_sample_shape is not None \
                and not any(d.describes for d in out):
            start = front_end_values(self.front, self.base, self.train.raw, self.stated)
            noise = float(start.get(fe.NOISE, 0.0))
            lsb = fe.lsb(float(start.get(fe.FULL_SCALE, 0.0)), int(start.get(fe.ADC_BITS, 0)))
            out += class_describers(self.train, noise, lsb)
        self.describers = out
        good = [d for d in out if d.describes]
        return min(good, key=lambda d: d.gof) if good else None


#: The other global sign is tried on at most this many training samples first.
SIGN_TRIAL_SAMPLES = 2000
#: The front-end parameters a describing physical fit hands to the geometry-free models.
_FRONT_END = (fe.CHANNEL_MAP, fe.POLARITY, fe.DARK_OFFSET, fe.GAIN, fe.NOISE)


def _gof(c: Candidate) -> float:
    return c.gof if math.isfinite(c.gof) else math.inf


def _short(v: Any) -> str:
    if isinstance(v, (list, tuple)):
        return '[' + ', '.join(f'{float(x):.5g}' for x in v) + ']'
    return f'{float(v):.5g}'


def _candidate(choice: ModelChoice, kind: Any, ms: MeasurementSet, train: MeasurementSet,
               hold: np.ndarray, holdout_set: Optional[MeasurementSet],
               base: Mapping[str, Any], fit: Optional[Sequence[str]], clip_sigma: float,
               progress: Any, options: Mapping[str, Any], several: bool) -> Candidate:
    """Fit one model class of ``choice.kind`` on ``train`` and score it as its node decodes.

    ``kind`` is the requested kind (of ``options``); ``base`` is already the candidate
    kind's (its front end applied); the sets are read as ``choice.kind``'s data. With
    ``several`` candidates a failed fit is a finding of the candidate; alone it raises.
    A candidate that decodes nothing says which check rejected the samples.
    """
    own, own_cal = choice.kind, part(choice.kind, CALIBRATION)
    opts = {k: v for k, v in options.items() if k in own_cal.calibration_options}
    opts.pop('model', None)
    if choice.model is not None:
        opts['model'] = choice.model
    label = choice.label
    ms, train, holdout_set = as_kind(ms, own), as_kind(train, own), as_kind(holdout_set, own)
    try:
        out = own_cal.calibrate(train, base, fit, clip_sigma, progress, **opts)
        values = check_values(own.name, out.values)
        cfg = make_config(own.name, values)
    except (CalibrationError, ParameterError) as exc:
        if not several:
            raise
        return Candidate(label, finding=describe_failure(label, exc, train.raw, base),
                         sensor=own.name)
    dec = decode_set(ms, values, cfg, set_decoding(ms, cfg))
    train_stats = error_stats(ms, dec, ~hold)
    score_ms, score_dec, rows = ms, dec, ~hold
    if holdout_set is not None:
        hd = set_decoding(holdout_set, cfg)
        score_ms, rows = holdout_set, np.ones(len(holdout_set), dtype=bool)
        score_dec = decode_set(holdout_set, values, cfg, hd)
        hold_stats = error_stats(holdout_set, score_dec)
    elif hold.any():
        hold_stats = error_stats(ms, dec, hold)
        rows = hold
    else:
        hold_stats = None
    err = sample_errors(score_ms, score_dec)['err_deg'][rows]
    finding = ''
    if not np.any(score_dec.valid[rows]):
        finding = rejection_reason(score_dec.flags[rows], score_ms.raw[rows], values)
    return Candidate(label, out, values, train_stats, hold_stats, finding=finding,
                     at_bound=at_bound(out.params, own.specs), errors_deg=err,
                     valid=score_dec.valid[rows] & np.isfinite(err), sensor=own.name,
                     gof=out.raw_gof)
