# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The HORYU-IV quadrant sensor's catalogue of candidate unmodelled effects, its gap part.

Each effect modifies :class:`~sun_sensor_ros.core.quadrant.sim.QuadrantSimParams` with
``dataclasses.replace`` (see :mod:`sun_sensor_ros.core.effects` for the conventions); the
ones every four-channel kind has come from :mod:`sun_sensor_ros.core.four_channel.effects`.
:class:`Gap` is the kind's gap part (:mod:`sun_sensor_ros.core.parts`).
"""

from dataclasses import replace
from typing import Any, Dict

import numpy as np

from sun_sensor_ros.core.effects import (apply_earth_albedo, Discrete, EARTH_ALBEDO_PARAMS,
                                         Effect, EffectParam, sample_earth_albedo, Theta)
from sun_sensor_ros.core.four_channel.effects import four_channel_effects
from sun_sensor_ros.core.four_channel.parts import FourChannelGap
from sun_sensor_ros.core.frontend import invert_channels

__all__ = ['FRONT_END', 'Gap', 'MIRROR', 'QUADRANT_EFFECTS', 'earth_peak_v']

_SHARED = four_channel_effects('quadrant')


def _q_saturation(base: Any, th: np.ndarray) -> Any:
    # theta[0] is the saturation level in V; the null (10 V) keeps the base level, any
    # other value can only lower it (the base model may already clip at full scale).
    u = float(th[0])
    sat = float(base.saturation_v) if u >= 9.99 else min(u, float(base.saturation_v))
    return replace(base, saturation_v=sat,
                   crosstalk_k=float(base.crosstalk_k) + float(th[1]))


def _q_saturation_sample(rng: np.random.Generator, base: Any, ctx: Dict[str, float]) -> Theta:
    peak = float(ctx.get('peak_channel_v', 1.0))
    return np.array([rng.uniform(0.55, 0.8) * peak, rng.uniform(0.1, 0.3)])


def _q_gaps(base: Any, th: np.ndarray) -> Any:
    return replace(base, gap_mm=max(0.0, float(base.gap_mm) + float(th[0])))


def _q_gaps_sample(rng: np.random.Generator, base: Any, ctx: Dict[str, float]) -> Theta:
    g0 = float(base.gap_mm)
    d = rng.uniform(0.06, 0.15)
    if rng.random() < 0.5 and g0 - d >= 0.0:
        d = -d
    return np.array([d])


def _q_source(base: Any, th: np.ndarray) -> Any:
    return replace(base, source_diameter_deg=float(base.source_diameter_deg) + float(th[0]))


def earth_peak_v(params: Any) -> float:
    """Return the largest extended-albedo channel (V) at the boresight sun."""
    from sun_sensor_ros.core.quadrant.sim import earth_albedo_signals
    return float(np.max(earth_albedo_signals(np.array([[0.0, 0.0, 1.0]]), params)))


def _q_earth_sample(rng: np.random.Generator, base: Any, ctx: Dict[str, float]) -> Theta:
    """Draw an Earth disc whose signal is 4-10 % of the peak channel at the boresight sun."""
    return sample_earth_albedo(rng, base, earth_peak_v, (0.04, 0.10),
                               float(ctx.get('peak_channel_v', 1.0)))


def _q_mirror(base: Any, th: Theta) -> Any:
    return replace(base, mirror_axis_deg=float(th[0])) if len(th) else base


def _q_mirror_sample(rng: np.random.Generator, base: Any, ctx: Dict[str, float]) -> Theta:
    return (float(rng.uniform(0.0, 180.0)),)


#: A mirrored mounting: theta is () (not mirrored) or (mirror axis in deg,).
MIRROR = Discrete((), lambda th: {'mirror_axis_deg': float(th[0]) if len(th) else None}, len)


def _q_front_end(base: Any, th: Theta) -> Any:
    channels, reference_fs = th
    if not len(channels):
        return base
    pol, dark = invert_channels(base.polarity, base.dark_offset_v, channels, reference_fs,
                                base.full_scale_v)
    return replace(base, polarity=pol, dark_offset_v=dark)


def _q_front_end_sample(rng: np.random.Generator, base: Any, ctx: Dict[str, float]) -> Theta:
    # One or two inverted channels; their reference level high enough that the falling
    # output stays within the range (above the peak signal), as a real inverting stage's.
    fs = float(base.full_scale_v)
    low = min(0.9, max(0.5, float(ctx.get('peak_channel_v', 0.0)) / fs + 0.1))
    channels = tuple(sorted(int(k) for k in rng.choice(4, size=int(rng.integers(1, 3)),
                                                       replace=False)))
    return channels, tuple(float(rng.uniform(low, 0.95)) for _ in channels)


#: A front end other than modelled: theta is (inverted channels in model order, their
#: reference levels as fractions of the full scale); ((), ()) is the modelled front end.
#: Each inverted channel's sign and level are two values the data chose.
FRONT_END = Discrete(((), ()), lambda th: {
    'inverted_channels': ['ABCD'[int(k)] for k in th[0]],
    'reference_level_fs': [float(v) for v in th[1]]}, lambda th: 2 * len(th[0]))


QUADRANT_EFFECTS: Dict[str, Effect] = {e.name: e for e in (
    Effect('saturation_crosstalk', 'quadrant',
           'channels clip at U_sat and a fraction k of the excess leaks into the two '
           'neighbouring photodiodes (HORYU-IV in-orbit anomaly)',
           (EffectParam('saturation_v', 'V', 10.0, 0.05, 10.0, 0.0, 0.0, False, 0.3),
            EffectParam('crosstalk_k', '', 0.0, -0.2, 0.6, 0.0, 0.0, False, 0.1,
                        (0.15,))),
           _q_saturation, _q_saturation_sample),
    Effect('photodiode_gaps', 'quadrant',
           'the insensitive gaps between the photodiodes are wider or narrower than modelled',
           (EffectParam('gap_error_mm', 'mm', 0.0, -0.1, 0.5, 0.06, 0.15, True, 0.05),),
           _q_gaps, _q_gaps_sample),
    _SHARED['channel_gain_mismatch'],
    _SHARED['dark_offset'],
    _SHARED['pinhole_offset'],
    _SHARED['pinhole_height_error'],
    Effect('source_angular_size', 'quadrant',
           'the source disc is larger than modelled (lab lamp instead of the sun)',
           (EffectParam('d_diameter_deg', 'deg', 0.0, 0.0, 8.0, 2.0, 4.0, False, 1.0,
                        (2.0, 4.0)),),
           _q_source),
    _SHARED['albedo'],
    Effect('extended_albedo', 'quadrant',
           'Earth albedo from a disc tens of degrees wide beside the sun: through the '
           'pinhole it lights the quadrants unevenly and moves with the sun',
           EARTH_ALBEDO_PARAMS, apply_earth_albedo, _q_earth_sample),
    _SHARED['rotation_about_boresight'],
    Effect('mirrored_mounting', 'quadrant',
           'the detector is mounted mirrored (upside down): a reflection about the detector-'
           'plane axis at mirror_axis_deg, which with a rotation covers every mounting',
           (), _q_mirror, _q_mirror_sample, discrete=True, discrete_kind=MIRROR),
    Effect('front_end', 'quadrant',
           'the front end differs per channel: a channel reads the other way round (an '
           'inverting stage the model does not know of) about its own reference level, '
           'given as a fraction of signal.full_scale_v',
           (), _q_front_end, _q_front_end_sample, discrete=True, discrete_kind=FRONT_END),
)}


class Gap(FourChannelGap):
    """The quadrant's gap part: :data:`QUADRANT_EFFECTS`, the Gaussian channel likelihood."""

    catalogue = QUADRANT_EFFECTS
    validation_fov_deg = 5.0

    def gap_model(self, ms: Any, values: Any) -> Any:
        """Return a :class:`~sun_sensor_ros.core.quadrant.gap_model.QuadrantGapModel`."""
        from sun_sensor_ros.core.quadrant.gap_model import QuadrantGapModel
        return QuadrantGapModel(ms, values)
