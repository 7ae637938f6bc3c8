# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Split a measurement set, fit a sensor on the training part, score both parts.

The held-out samples never enter the fit; both parts are decoded afterwards with the
fitted values exactly as the node would (:func:`decode_set`), in file order: as a time
series when the set is one, else sample by sample (:func:`set_decoding`; the report says
which).
"""

from typing import Any, Mapping, Optional, Sequence, Tuple

import numpy as np

from sun_sensor_ros.calibration.candidates import (as_kind, kind_base, model_choices,
                                                   ModelChoice)
from sun_sensor_ros.calibration.choose import (absurd_reason, at_bound, Candidate,
                                               choice_reason, choose, describe_failure)
from sun_sensor_ros.calibration.common import (check_values, decode_set, error_stats,
                                               make_config, sample_errors)
from sun_sensor_ros.calibration.report import CalibrationResult
from sun_sensor_ros.core.errors import CalibrationError, ParameterError
from sun_sensor_ros.core.measurements import MeasurementSet, set_decoding
from sun_sensor_ros.core.parts import CALIBRATION, part
from sun_sensor_ros.core.registry import get_kind

__all__ = ['HOLDOUT_MODES', 'calibrate', 'split_holdout']

HOLDOUT_MODES = ('random', 'time', 'checker')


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
              progress: bool = False, options: Optional[Mapping[str, Any]] = None
              ) -> CalibrationResult:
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

    Returns:
        :class:`CalibrationResult` with validated values ready to write (of the chosen
        candidate's kind, ``sensor``; ``data_sensor`` is ``ms.sensor``), the candidate
        table, the reason of the choice and, when the chosen calibration is absurd, why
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
    choices = model_choices(kind, ms.sample_shape, options.get('model'), fit is not None)
    bar = tqdm(desc=f'fitting {ms.sensor}', unit='round', disable=not progress, leave=False)
    cands = []
    try:
        for choice in choices:
            cands.append(_candidate(choice, kind, ms, train, hold, holdout_set, base, fit,
                                    clip_sigma, bar.update, options, len(choices) > 1))
    finally:
        bar.close()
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
    truth = (holdout_set if holdout_set is not None else ms.subset(hold) if hold.any()
             else ms).angles_deg()
    return CalibrationResult(win.name, values, out.params, best.train, best.holdout, split,
                             notes, out.rejected, out.reject_reason, out.stages, dec,
                             hold if hold.any() else None, decoding.text, hold_decoding,
                             [c.row() for c in cands] if len(cands) > 1 else [],
                             reason, absurd_reason(best.score, truth),
                             [c.line() for c in cands] if len(cands) > 1 else [],
                             data_sensor=ms.sensor)


def _candidate(choice: ModelChoice, kind: Any, ms: MeasurementSet, train: MeasurementSet,
               hold: np.ndarray, holdout_set: Optional[MeasurementSet],
               base: Mapping[str, Any], fit: Optional[Sequence[str]], clip_sigma: float,
               progress: Any, options: Mapping[str, Any], several: bool) -> Candidate:
    """Fit one model class of ``choice.kind`` on ``train`` and score it as its node decodes.

    ``kind`` is the requested kind (of ``base`` and ``options``); the sets are read as
    ``choice.kind``'s data. With ``several`` candidates a failed fit is a finding of the
    candidate; alone it raises.
    """
    own, own_cal = choice.kind, part(choice.kind, CALIBRATION)
    opts = {k: v for k, v in options.items() if k in own_cal.calibration_options}
    opts.pop('model', None)
    if choice.model is not None:
        opts['model'] = choice.model
    label = choice.label
    ms, train, holdout_set = as_kind(ms, own), as_kind(train, own), as_kind(holdout_set, own)
    try:
        out = own_cal.calibrate(train, kind_base(own, kind, base), fit, clip_sigma, progress,
                                **opts)
        values = check_values(own.name, out.values)
        cfg = make_config(own.name, values)
    except (CalibrationError, ParameterError) as exc:
        if not several:
            raise
        return Candidate(label, finding=describe_failure(label, exc), sensor=own.name)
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
    return Candidate(label, out, values, train_stats, hold_stats,
                     at_bound=at_bound(out.params, own.specs), errors_deg=err,
                     valid=score_dec.valid[rows] & np.isfinite(err), sensor=own.name)
