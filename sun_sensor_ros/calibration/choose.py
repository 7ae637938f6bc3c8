# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Candidate model classes of a calibration, the choice by held-out error, the sanity bound.

A kind lists the model classes its calibration fits (the calibration part's ``calibration_models``,
the option ``model``); kinds of the same raw layout add theirs
(:mod:`sun_sensor_ros.calibration.candidates`, labels ``KIND/MODEL``). With no ``--model``
and no ``--fit``, every class is fitted to the same training samples and decoded exactly
as its kind's node decodes. Among the classes that keep
at least :data:`VALID_SHARE` of the best valid fraction (a class must not win by declaring
the hard samples invalid), the one of the lowest held-out RMS over the samples valid for
all of them wins (the same samples for every class: a class that also decodes the
difficult edge samples is not penalised for them). A class whose
fit fails or ends with a value outside its parameter range is a finding ("this model does
not describe the data"), and the others go on. The chosen calibration is rejected as
absurd (:func:`absurd_reason`) when its held-out error is not far below the spread of the
truth angles or it decodes too few samples.
"""

from dataclasses import dataclass, field
import math
from typing import Any, Dict, List, Mapping, Optional, Sequence

from sun_sensor_ros.calibration.common import ErrorStats
from sun_sensor_ros.core.fitting import FitParam

__all__ = ['ABSURD_FRACTION', 'ABSURD_MAX_DEG', 'Candidate', 'MIN_VALID_FRACTION',
           'VALID_SHARE', 'absurd_reason', 'at_bound', 'choice_reason', 'choose',
           'describe_failure', 'rejection_reason', 'scale_hint']

#: A candidate must keep this share of the best candidate's valid fraction to compete.
VALID_SHARE = 0.9
#: The chosen calibration is absurd when its RMS exceeds this fraction of the truth
#: angles' RMS spread about their mean (it explains little of the motion) ...
ABSURD_FRACTION = 0.25
#: ... or this many degrees, ...
ABSURD_MAX_DEG = 10.0
#: ... or it decodes fewer than this fraction of the samples.
MIN_VALID_FRACTION = 0.5
#: Width of the model column of the text table ('quadrant/regression').
MODEL_WIDTH = 20


@dataclass
class Candidate:
    """One model class tried: its fit (None when it failed) and its scores."""

    model: str
    fit: Any = None
    values: Optional[Dict[str, Any]] = None
    train: Optional[ErrorStats] = None
    holdout: Optional[ErrorStats] = None
    finding: str = ''
    at_bound: List[str] = field(default_factory=list)
    chosen: bool = False
    #: per scored sample (held-out, else training): angle error (deg) and validity
    errors_deg: Any = None
    valid: Any = None
    #: RMS (deg) over the samples valid for every competing class (set by :func:`choose`)
    common_rms: float = math.nan
    #: the kind whose decoder scored it and whose node loads its parameter file
    sensor: str = ''
    #: raw-signal residual RMS over the noise of a fit of raw signals (nan: not such a fit)
    gof: float = math.nan
    #: what its values decode of suns outside the set's field
    #: (:func:`~sun_sensor_ros.calibration.outside.outside_check`; None: not checked)
    outside: Optional[Dict[str, Any]] = None

    @property
    def describes(self) -> bool:
        """Return True when its fit describes the raw signals at the noise level."""
        from sun_sensor_ros.calibration.outside import DESCRIBES_GOF
        return math.isfinite(self.gof) and self.gof <= DESCRIBES_GOF

    @property
    def score(self) -> Optional[ErrorStats]:
        """Return the statistics the choice uses: held-out, else training."""
        return self.holdout if self.holdout is not None else self.train

    def row(self) -> Dict[str, Any]:
        """JSON-friendly row of the candidate table."""
        return {'model': self.model, 'kind': self.sensor, 'chosen': self.chosen,
                'train': None if self.train is None else self.train.as_dict(),
                'holdout': None if self.holdout is None else self.holdout.as_dict(),
                'common_rms': None if not math.isfinite(self.common_rms) else self.common_rms,
                'finding': self.finding, 'at_bound': list(self.at_bound),
                'raw_gof': None if not math.isfinite(self.gof) else self.gof,
                'outside': self.outside}

    @staticmethod
    def header() -> str:
        """Return the heading of the text table of :meth:`line`."""
        return (f'{"model":{MODEL_WIDTH}s} {"training":>10s} {"held-out":>10s} {"valid":>8s} '
                f'{"common":>10s}')

    def line(self) -> str:
        """One line of the text table."""
        s = self.score
        if s is None:
            return f'{self.model:{MODEL_WIDTH}s} {"-":>10s} {"-":>10s} {"-":>8s} {"-":>10s}  ' \
                f'{self.finding}'
        tr = self.train.rms if self.train is not None else math.nan
        mark = '  <- chosen' if self.chosen else ''
        bound = f" (at bound: {', '.join(self.at_bound)})" if self.at_bound else ''
        raw = f' (raw signals {self.gof:.2f}x noise)' if math.isfinite(self.gof) else ''
        out = '' if self.outside is None else (
            f" (outside the field: {self.outside['n_wrong']} of {self.outside['n']} wrong)")
        return (f'{self.model:{MODEL_WIDTH}s} {tr:10.4f} {s.rms:10.4f} '
                f'{100 * s.valid_fraction:7.1f}% {self.common_rms:10.4f}{mark}{bound}{raw}'
                f'{out}')


def at_bound(params: Sequence[FitParam], specs: Sequence[Any]) -> List[str]:
    """Return the names of fitted parameters that ended at a bound of their spec."""
    by_name = {s.name: s for s in specs}
    out = []
    for p in params:
        spec = by_name.get(p.name.split('[')[0])
        if spec is None or not p.fitted:
            continue
        for b in (spec.min, spec.max):
            if b is not None and abs(p.value - b) <= 1e-6 * max(1.0, abs(b)):
                out.append(p.name)
                break
    return out


def choose(cands: Sequence[Candidate]) -> Optional[Candidate]:
    """Mark and return the competitive candidate of the lowest RMS on the common samples.

    Scored candidates with a finite RMS compete, less those whose values decode a sun
    outside the field wrongly (:attr:`Candidate.outside`, when any was checked: a class
    that cannot tell such a sun from one inside does not win, whatever its error inside).
    A competitor keeps at least VALID_SHARE of the best valid fraction, where the best is
    that of a class that describes the raw signals at the noise level if there is one
    (:attr:`Candidate.describes`: the samples it declares ambiguous are ambiguous, and no
    class wins by decoding them). The RMS is over the samples valid for every competitor
    (its own RMS when they share none). None when no candidate was scored.
    """
    import numpy as np
    scored = [c for c in cands if c.score is not None and math.isfinite(c.score.rms)]
    if not scored:
        return None
    safe = [c for c in scored if c.outside is None or c.outside['ok']]
    if any(c.outside is not None for c in scored) and safe:
        scored = safe
    trusted = [c for c in scored if c.describes]
    best_valid = max(c.score.valid_fraction for c in (trusted or scored))
    pool = [c for c in scored
            if c in trusted or c.score.valid_fraction >= VALID_SHARE * best_valid]
    common = np.logical_and.reduce([np.asarray(c.valid, dtype=bool) for c in pool])
    for c in pool:
        e = np.asarray(c.errors_deg, dtype=np.float64)
        c.common_rms = float(np.sqrt(np.mean(e[common] ** 2))) if common.any() \
            else c.score.rms
    best = min(pool, key=lambda c: c.common_rms)
    best.chosen = True
    return best


def choice_reason(best: Candidate, cands: Sequence[Candidate], on: str) -> str:
    """Return why ``best`` was chosen, in words (``on``: 'held-out' or 'training')."""
    others = [c for c in cands if c is not best and c.score is not None
              and math.isfinite(c.score.rms)]
    text = (f"model '{best.model}' chosen: lowest {on} RMS on the samples every competing "
            f'class decodes, {best.common_rms:.4g} deg ({best.score.rms:.4g} deg over its '
            f'{100 * best.score.valid_fraction:.1f}% valid)')
    if others:
        text += '; ' + ', '.join(
            f"'{c.model}' {c.common_rms:.4g} deg" if math.isfinite(c.common_rms)
            else f"'{c.model}' out ({100 * c.score.valid_fraction:.1f}% valid)"
            for c in others)
    unsafe = [c.model for c in others if c.outside is not None and not c.outside['ok']]
    if unsafe:
        text += (f"; out: {', '.join(unsafe)} (decodes suns outside the field wrongly, "
                 f"{best.outside['by'] if best.outside else 'see the candidate table'})")
    failed = [c.model for c in cands if c.score is None]
    if failed:
        text += f"; not usable: {', '.join(failed)}"
    return text


def absurd_reason(stats: ErrorStats, angles_deg: Any) -> str:
    """Return why a calibration's ``stats`` are absurd for truth angles (N, 2) deg, or ''."""
    import numpy as np
    ang = np.asarray(angles_deg, dtype=np.float64)
    spread = float(np.sqrt(np.mean(np.sum((ang - ang.mean(axis=0)) ** 2, axis=1))))
    if not math.isfinite(stats.rms) or stats.valid_fraction < MIN_VALID_FRACTION:
        return (f'only {100 * stats.valid_fraction:.1f}% of the samples decode as valid '
                f'(at least {100 * MIN_VALID_FRACTION:.0f}% expected)')
    if stats.rms > ABSURD_MAX_DEG or stats.rms > ABSURD_FRACTION * spread:
        return (f'RMS error {stats.rms:.4g} deg against a truth-angle spread of '
                f'{spread:.4g} deg RMS (limit {ABSURD_FRACTION:g} x spread and '
                f'{ABSURD_MAX_DEG:g} deg): no candidate model describes this sensor')
    return ''


def describe_failure(model: str, exc: Exception, raw: Any = None,
                     values: Optional[Mapping[str, Any]] = None) -> str:
    """Return the finding of a candidate whose fit failed with ``exc``.

    With the raw samples and the values the fit started from, a front end that cannot be
    the data's is named (:func:`scale_hint`).
    """
    text = str(exc) or type(exc).__name__
    hint = scale_hint(raw, values) if raw is not None and values is not None else ''
    if any(k in text for k in ('rejected by the parameter spec', 'is below the minimum',
                               'is above the maximum', ' is outside ')):
        text = f'{text}: a fitted value outside its range, this model does not describe ' \
               'the data'
    else:
        text = f'fit failed: {text}'
    return f'{text}; {hint}' if hint else text


def scale_hint(raw: Any, values: Mapping[str, Any]) -> str:
    """Return why raw samples (N, C) cannot be read with the front end of ``values`` ('')."""
    import numpy as np
    from sun_sensor_ros.core import frontend as fe
    if fe.FULL_SCALE not in values:
        return ''
    x = np.asarray(raw, dtype=np.float64)
    fs = float(values[fe.FULL_SCALE])
    unit = values.get(fe.UNIT, '')
    if x.size and np.all(x > fs):
        return (f'every value is above the full scale {fs:g} {unit}: the data are not in '
                f'{unit or "this unit"} (state signal.unit and signal.full_scale_v, or let '
                'the fit read them: no signal.* in the base YAML)')
    if fe.DARK_OFFSET in values and fe.POLARITY in values:
        light = fe.light_signals(x, values[fe.DARK_OFFSET], values[fe.POLARITY], None,
                                 values.get(fe.CHANNEL_MAP, tuple(range(x.shape[1]))))
        neg = [k for k in range(light.shape[1]) if np.mean(light[:, k] < 0.0) >= 0.9]
        if neg:
            return (f"channel(s) {', '.join(str(k) for k in neg)} read negative light in 90 % "
                    f'of the samples with {fe.POLARITY} {list(values[fe.POLARITY])} and '
                    f'{fe.DARK_OFFSET} {list(values[fe.DARK_OFFSET])}: the polarity or the '
                    "reference level is not the data's")
    return ''


def rejection_reason(flags: Any, raw: Any, values: Mapping[str, Any]) -> str:
    """Return which checks rejected every sample (the flags' counts) and a front-end hint."""
    import numpy as np
    from sun_sensor_ros.core.flags import Flag, INVALID
    f = np.asarray(flags, dtype=np.int64)
    counts = [(int(np.count_nonzero(f & int(b))), b.name) for b in Flag
              if int(b) & int(INVALID) and np.count_nonzero(f & int(b))]
    counts.sort(reverse=True)
    text = (f'none of the {f.size} scored samples decodes as valid: '
            + ', '.join(f'{name} on {n}' for n, name in counts)) if counts else \
        f'none of the {f.size} scored samples decodes as valid'
    hint = scale_hint(raw, values)
    return f'{text}; {hint}' if hint else text
