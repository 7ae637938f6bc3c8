# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The unmodelled effects every pinhole over a four-channel detector shares (gap diagnosis).

A pinhole displaced or at another height, channel gains and dark offsets other than
modelled, diffuse stray light on every channel, the detector rotated about the boresight:
each acts on simulator parameters with the same field names in every four-channel kind
(``channel_gain``, ``dark_offset_v``, ``pinhole_offset_mm``, ``pinhole_height_mm`` /
``height_error_mm``, ``albedo_v``, ``rotation_about_boresight_deg``), so the kinds' catalogues
take them from :func:`four_channel_effects` (see :mod:`sun_sensor_ros.core.effects` for the
conventions).
"""

from dataclasses import replace
import math
from typing import Any, Dict

import numpy as np

from sun_sensor_ros.core.effects import add2, Effect, EffectParam, random_offset_mm, Theta

__all__ = ['four_channel_effects']

#: The names of the shared effects, in the order the catalogues list them.
SHARED_EFFECTS = ('channel_gain_mismatch', 'dark_offset', 'pinhole_offset',
                  'pinhole_height_error', 'albedo', 'rotation_about_boresight')


def _gain_vector(th: np.ndarray) -> np.ndarray:
    # Three log-gains of B, C, D against the mean; A closes the sum to zero so that the
    # overall scale stays with the intensity nuisance.
    e = np.array([-(th[0] + th[1] + th[2]), th[0], th[1], th[2]], dtype=np.float64)
    return np.exp(e)


def _gain(base: Any, th: np.ndarray) -> Any:
    g = np.asarray(base.channel_gain, dtype=np.float64) * _gain_vector(th)
    return replace(base, channel_gain=tuple(float(v) for v in g))


def _gain_sample(rng: np.random.Generator, base: Any, ctx: Dict[str, float]) -> Theta:
    while True:
        th = rng.uniform(-0.08, 0.08, size=3)
        g = np.log(_gain_vector(th))
        if np.max(np.abs(g)) >= 0.04:
            return th


def _dark(base: Any, th: np.ndarray) -> Any:
    d = np.asarray(base.dark_offset_v, dtype=np.float64) + th
    return replace(base, dark_offset_v=tuple(float(v) for v in d))


def _dark_sample(rng: np.random.Generator, base: Any, ctx: Dict[str, float]) -> Theta:
    # Unequal offsets (an equal offset on all four channels is the albedo effect).
    while True:
        th = rng.uniform(-0.05, 0.05, size=4)
        if np.ptp(th) >= 0.03:
            return th


def _pinhole(base: Any, th: np.ndarray) -> Any:
    return replace(base, pinhole_offset_mm=add2(base.pinhole_offset_mm, th))


def _pinhole_sample(rng: np.random.Generator, base: Any, ctx: Dict[str, float]) -> Theta:
    return random_offset_mm(rng, 0.04, 0.15)


def _height(base: Any, th: np.ndarray) -> Any:
    # A log scale of the built height: any value is a positive height (a negative one would
    # be a mirror image, which is the mirrored_mounting effect, not a height).
    h = (float(base.pinhole_height_mm) + float(base.height_error_mm)) * math.exp(float(th[0]))
    return replace(base, height_error_mm=h - float(base.pinhole_height_mm))


def _albedo(base: Any, th: np.ndarray) -> Any:
    return replace(base, albedo_v=float(base.albedo_v) + float(th[0]))


def _rotation(base: Any, th: np.ndarray) -> Any:
    return replace(base, rotation_about_boresight_deg=float(base.rotation_about_boresight_deg)
                   + float(th[0]))


# The shared effects with no kind named (four_channel_effects names it).
_TEMPLATES: Dict[str, Effect] = {e.name: e for e in (
    Effect('channel_gain_mismatch', '',
           'per-channel responsivity differs (log-gains of B, C, D; A closes the sum to 0)',
           (EffectParam('log_gain_b', '', 0.0, -0.5, 0.5, 0.02, 0.08, True, 0.02),
            EffectParam('log_gain_c', '', 0.0, -0.5, 0.5, 0.02, 0.08, True, 0.02),
            EffectParam('log_gain_d', '', 0.0, -0.5, 0.5, 0.02, 0.08, True, 0.02)),
           _gain, _gain_sample),
    Effect('dark_offset', '',
           'per-channel dark offsets (dark current, amplifier offset)',
           tuple(EffectParam(f'dark_offset_{c}_v', 'V', 0.0, -0.5, 0.5, 0.01, 0.05, True,
                             0.01) for c in 'abcd'),
           _dark, _dark_sample),
    Effect('pinhole_offset', '',
           'the pinhole is displaced in the detector plane',
           (EffectParam('dx_mm', 'mm', 0.0, -0.6, 0.6, 0.04, 0.15, True, 0.05),
            EffectParam('dy_mm', 'mm', 0.0, -0.6, 0.6, 0.04, 0.15, True, 0.05)),
           _pinhole, _pinhole_sample),
    Effect('pinhole_height_error', '',
           'the pinhole height differs from its design value (log of the ratio built / '
           'design: always a positive height)',
           (EffectParam('log_height_ratio', '', 0.0, -1.4, 1.4, 0.04, 0.1, True, 0.02),),
           _height),
    Effect('albedo', '',
           'diffuse stray light (Earth albedo, lab reflections): the same extra signal on '
           'all four channels',
           (EffectParam('albedo_v', 'V', 0.0, -0.5, 1.0, 0.03, 0.1, False, 0.02),),
           _albedo),
    Effect('rotation_about_boresight', '',
           'the detector is rotated about the boresight against the mounting frame',
           (EffectParam('rotation_deg', 'deg', 0.0, -360.0, 360.0, 2.0, 6.0, True, 1.0,
                        (90.0, 180.0, -90.0), period=360.0),),
           _rotation),
)}


def four_channel_effects(sensor: str) -> Dict[str, Effect]:
    """Return the shared effects of kind ``sensor``, by name (order of :data:`SHARED_EFFECTS`)."""
    return {n: replace(_TEMPLATES[n], sensor=sensor) for n in SHARED_EFFECTS}
