# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The front end a calibration starts from: the YAML's where it says, the data's elsewhere.

A base YAML may state the front end (``signal.*``) or not (no ``--base-params``, or one
without it). What it does not state is read from the training samples
(:func:`~sun_sensor_ros.core.frontend_infer.estimate_front_end`): unit and full scale,
each channel's polarity, its reference level and the noise; the level parameters in the
raw unit (sun presence, saturation, the normal-incidence sum) follow from them. What was
read, and what the data could not settle, goes into the report (:class:`FrontEnd`) and,
being part of the values, into the YAML, so the node decodes as the evaluation did.

Where the data leave the global sign open (one lamp intensity, a field too narrow for the
cosine law), a physical model class settles it: the calibration fits it under both
signs and keeps the one whose raw signals it describes better
(:mod:`sun_sensor_ros.calibration.run`).
"""

from dataclasses import dataclass, field
import math
from typing import Any, Callable, Collection, Dict, List, Mapping, Optional

import numpy as np

from sun_sensor_ros.core import frontend as fe
from sun_sensor_ros.core.channel_order import channel_order, in_model_order
from sun_sensor_ros.core.frontend_infer import (ADC_WIDTHS, ANALOG_LEVELS_V, estimate_front_end,
                                                FrontEndEstimate, Scale)
from sun_sensor_ros.core.measurements import MeasurementSet
from sun_sensor_ros.core.series_noise import channel_noise

__all__ = ['FrontEnd', 'LEVELS', 'front_end_of', 'front_end_values', 'with_channel_order']

#: The front-end quantities and the parameters each one sets.
QUANTITIES: Dict[str, tuple] = {
    'scale': (fe.UNIT, fe.FULL_SCALE, fe.ADC_BITS, fe.COUNTS_TO_UNIT),
    'polarity': (fe.POLARITY,),
    'reference': (fe.DARK_OFFSET,),
    'noise': (fe.NOISE,),
}
#: Level parameters in the raw unit that follow from the front end (where a kind has them).
LEVELS = (fe.SUN_PRESENCE, fe.SATURATION_LEVEL, fe.U_MAX)
#: The sun counts as present above this fraction of the dimmest usual light sum (5 %).
PRESENCE_FRACTION = 0.1
#: A channel that rises with light keeps room for this many times its brightest light.
HEADROOM = 2.0


@dataclass
class FrontEnd:
    """The front end of a calibration: values, what was inferred, what was not."""

    values: Dict[str, Any]
    inferred: List[str] = field(default_factory=list)
    findings: List[str] = field(default_factory=list)
    estimate: Optional[FrontEndEstimate] = None

    @property
    def sign_open(self) -> bool:
        """Return True when the polarity was inferred but its global sign not settled."""
        return self.estimate is not None and fe.POLARITY in self.inferred \
            and not self.estimate.sign_settled

    def as_dict(self) -> Dict[str, Any]:
        """JSON-friendly summary for the report."""
        return {'inferred': list(self.inferred), 'findings': list(self.findings),
                'values': {k: self.values[k] for k in self.inferred if k in self.values},
                'settled': {} if self.estimate is None else dict(self.estimate.settled)}


def _stated(stated: Optional[Collection[str]], names: tuple) -> bool:
    return stated is None or any(n in stated for n in names)


def _settle_scale(scale: Scale, raw: np.ndarray, est: FrontEndEstimate) -> Scale:
    """Return ``scale`` with room for brighter light on the channels that rise with it.

    A reading only bounds the full scale from below; a lab set recorded at one lamp may be
    decoded at a brighter one, and too small a full scale calls that light impossible.
    A ceiling the readings pile up at (``2^b - 1`` codes) is the converter's, kept as is.
    """
    x = np.asarray(raw, dtype=np.float64)
    need = float(np.max(x))
    for k, p in enumerate(est.polarity):
        if p > 0:
            need = max(need, est.reference[k] + HEADROOM * (float(x[:, k].max())
                                                            - est.reference[k]))
    if scale.unit == 'counts':
        if int(np.sum(x == scale.full_scale)) >= 3:
            return scale
        bits = next((b for b in ADC_WIDTHS if 2 ** b - 1 >= need), ADC_WIDTHS[-1])
        fs = float(2 ** bits - 1)
        if fs == scale.full_scale:
            return scale
        return Scale('counts', fs, bits, 1.0, f'{scale.text}; {bits} bits for room above the '
                     f'brightest light ({HEADROOM:g}x)')
    level = next((v for v in ANALOG_LEVELS_V if v >= need), None)
    if level is None or scale.unit != 'V' or scale.adc_bits > 0:
        return scale          # (a converter's steps fix its full scale)
    if level == scale.full_scale:
        return scale
    return Scale('V', float(level), 0, float(level) / 4095.0,
                 f'{scale.text}; {level:g} V for room above the brightest light '
                 f'({HEADROOM:g}x)')


def front_end_of(ms: MeasurementSet, stated: Optional[Collection[str]]) -> Optional[FrontEnd]:
    """Return the front end read from ``ms`` for what ``stated`` does not name; None if all.

    ``stated`` are the parameter names the base YAML gives (None: the caller's base
    values are the front end, nothing is read).
    """
    if stated is None or all(_stated(stated, names) for names in QUANTITIES.values()):
        return None
    t = np.asarray(ms.t, dtype=np.float64)

    def noise_of(raw: np.ndarray, pred: np.ndarray, lsb: float):
        sigma, _, how = channel_noise(raw, ms.sun, t, lsb, pred)
        return sigma, how
    est = estimate_front_end(ms.raw, None if ms.truthless else ms.sun, t, noise_of)
    est.scale = _settle_scale(est.scale, ms.raw, est)
    return FrontEnd({}, [], list(est.findings), est)


def front_end_values(front: Optional[FrontEnd], base: Mapping[str, Any], raw: np.ndarray,
                     stated: Optional[Collection[str]], est: Optional[FrontEndEstimate] = None
                     ) -> Dict[str, Any]:
    """Return ``base`` with the front end of ``est`` (default ``front.estimate``) applied.

    Only the quantities ``stated`` does not name change, and the level parameters of
    :data:`LEVELS` the base has and ``stated`` does not; ``front.inferred`` records
    them (the report's values are the chosen candidate's). ``raw`` (N, C) are the training samples.
    """
    out = dict(base)
    if front is None:
        return out
    est = est or front.estimate
    s = est.scale
    inferred: List[str] = []

    def put(name: str, value: Any) -> None:
        if name in out:
            out[name] = value
            inferred.append(name)
    if not _stated(stated, QUANTITIES['scale']):
        put(fe.UNIT, s.unit)
        put(fe.FULL_SCALE, s.full_scale)
        put(fe.ADC_BITS, s.adc_bits)
        put(fe.COUNTS_TO_UNIT, s.counts_to_unit)
    if not _stated(stated, QUANTITIES['polarity']):
        put(fe.POLARITY, [int(p) for p in est.polarity])
    if not _stated(stated, QUANTITIES['reference']):
        put(fe.DARK_OFFSET, [float(r) for r in est.reference])
    if not _stated(stated, QUANTITIES['noise']) and est.noise is not None and est.noise > 0:
        put(fe.NOISE, float(est.noise))
    if inferred:
        light = fe.light_signals(raw, out[fe.DARK_OFFSET], out[fe.POLARITY], None,
                                 out.get(fe.CHANNEL_MAP, tuple(range(raw.shape[1]))))
        total = light.sum(axis=1)
        sigma = float(out.get(fe.NOISE, 0.0))
        fs = float(out[fe.FULL_SCALE])
        room = [fs - r if p > 0 else r
                for p, r in zip(out[fe.POLARITY], out[fe.DARK_OFFSET])]
        levels = {
            fe.SUN_PRESENCE: max(PRESENCE_FRACTION * float(np.percentile(total, 5)),
                                 10.0 * sigma * math.sqrt(raw.shape[1])),
            fe.SATURATION_LEVEL: max(min(room), 0.0),
            fe.U_MAX: float(np.median(total)),
        }
        for name, value in levels.items():
            if stated is not None and name in stated:
                continue
            put(name, float(value))
    # (every candidate's front end adds to one record: the channel order read for one
    # kind must not be dropped by the next call; the values come from the chosen one)
    front.inferred += [k for k in inferred if k not in front.inferred]
    return out


def with_channel_order(front: Optional[FrontEnd], values: Mapping[str, Any], raw: np.ndarray,
                       sun: np.ndarray, nominal: Callable[[Mapping[str, Any]], np.ndarray],
                       stated: Optional[Collection[str]]) -> Dict[str, Any]:
    """Return ``values`` with the channel order read from the data, where it is not stated.

    ``values`` carry the front end in raw-column order (identity ``signal.channel_map``);
    ``nominal(values)`` returns the model's light (N, C) in model order for ``sun`` (N, 3)
    (the kind's simulator). A permutation the data settle
    (:func:`~sun_sensor_ros.core.channel_order.channel_order`) becomes the channel map, and
    the per-channel reference, polarity and gain are rearranged into model order with it.
    """
    out = dict(values)
    ident = list(range(raw.shape[1]))
    if front is None or _stated(stated, (fe.CHANNEL_MAP,)) or fe.CHANNEL_MAP not in out \
            or list(out[fe.CHANNEL_MAP]) != ident:
        return out
    light = fe.light_signals(raw, out[fe.DARK_OFFSET], out[fe.POLARITY], None, ident)
    order, how = channel_order(light, nominal(out))
    if how not in front.findings:
        front.findings.append(how)
    if order is None or list(order) == ident:
        return out
    out[fe.CHANNEL_MAP] = list(order)
    for name in (fe.DARK_OFFSET, fe.POLARITY, fe.GAIN):
        if name in out:
            out[name] = in_model_order(list(out[name]), order)
    if fe.CHANNEL_MAP not in front.inferred:
        front.inferred.append(fe.CHANNEL_MAP)
    return out
