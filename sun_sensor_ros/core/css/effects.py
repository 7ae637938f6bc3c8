# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The coarse sun sensor's catalogue of candidate unmodelled effects, its gap part.

Each effect modifies :class:`~sun_sensor_ros.core.css.sim.CssSimParams` with
``dataclasses.replace`` (conventions: :mod:`sun_sensor_ros.core.effects`). The catalogue
does not depend on the diode count: its parameters act on every diode through its normal
(an assembly rotation, a gain that varies with the facing direction, a response other
than the cosine law, a field stop) or on all alike (diffuse light, the Earth disc).
:class:`Gap` is the kind's gap part (:mod:`sun_sensor_ros.core.parts`).
"""

from dataclasses import replace
from typing import Any, Dict, Mapping, Tuple

import numpy as np

from sun_sensor_ros.core.effects import (apply_earth_albedo, EARTH_ALBEDO_PARAMS, Effect,
                                         EffectParam, sample_earth_albedo, Theta)
from sun_sensor_ros.core.frontend import light_signals

__all__ = ['CSS_EFFECTS', 'Gap', 'earth_peak']


def _rotation(base: Any, th: np.ndarray) -> Any:
    rpy = np.asarray(base.rotation_rpy_deg, dtype=np.float64) + th
    return replace(base, rotation_rpy_deg=tuple(float(v) for v in rpy))


def _gain_gradient(base: Any, th: np.ndarray) -> Any:
    g = np.asarray(base.gain_gradient, dtype=np.float64) + th
    return replace(base, gain_gradient=tuple(float(v) for v in g))


def _gain_gradient_sample(rng: np.random.Generator, base: Any, ctx: Dict[str, float]
                          ) -> Theta:
    # 3-8 % more responsive toward a random direction than away from it
    d = rng.normal(size=3)
    return d / np.linalg.norm(d) * rng.uniform(0.03, 0.08)


def _cosine(base: Any, th: np.ndarray) -> Any:
    return replace(base, cosine_exponent=float(base.cosine_exponent) + float(th[0]))


def _field_stop(base: Any, th: np.ndarray) -> Any:
    return replace(base, field_stop_deg=min(float(base.field_stop_deg), float(th[0])))


def _field_stop_sample(rng: np.random.Generator, base: Any, ctx: Dict[str, float]) -> Theta:
    return np.array([rng.uniform(60.0, 80.0)])


def _albedo(base: Any, th: np.ndarray) -> Any:
    return replace(base, albedo_v=float(base.albedo_v) + float(th[0]))


def _albedo_sample(rng: np.random.Generator, base: Any, ctx: Dict[str, float]) -> Theta:
    return np.array([rng.uniform(0.03, 0.1) * float(ctx.get('peak_channel_v', 1.0))])


def earth_peak(params: Any) -> float:
    """Return the largest Earth-albedo diode signal (raw unit) at the boresight sun."""
    from sun_sensor_ros.core.css.sim import diode_light
    light = diode_light(np.array([[0.0, 0.0, 1.0]]), replace(params, intensity=0.0))
    return float(np.max(light * params.full_sun_v * np.asarray(params.channel_gain)))


def _earth_sample(rng: np.random.Generator, base: Any, ctx: Dict[str, float]) -> Theta:
    """Draw an Earth disc whose signal is 5-15 % of the peak diode at the boresight sun."""
    return sample_earth_albedo(rng, base, earth_peak, (0.05, 0.15),
                               float(ctx.get('peak_channel_v', 1.0)))


CSS_EFFECTS: Dict[str, Effect] = {e.name: e for e in (
    Effect('assembly_rotation', 'css',
           'the diode assembly is turned against its frame (every normal by the same small '
           'rotation: URDF roll, pitch, yaw)',
           tuple(EffectParam(f'rotation_{a}_deg', 'deg', 0.0, -20.0, 20.0, 1.0, 4.0, True, 0.5)
                 for a in ('roll', 'pitch', 'yaw')),
           _rotation),
    Effect('gain_gradient', 'css',
           'the responsivity changes across the assembly (a temperature gradient, ageing on '
           'the sunlit side): gain exp(g . n_k) of the diode of normal n_k',
           tuple(EffectParam(f'gain_gradient_{a}', '', 0.0, -0.5, 0.5, 0.0, 0.0, True, 0.02)
                 for a in 'xyz'),
           _gain_gradient, _gain_gradient_sample),
    Effect('non_cosine_response', 'css',
           'the response falls faster than the cosine law at grazing incidence (Fresnel '
           'reflection, the package window): max(cos, 0)^(1 + k)',
           (EffectParam('cosine_exponent', '', 0.0, -0.5, 2.0, 0.1, 0.4, False, 0.05),),
           _cosine),
    Effect('field_stop', 'css',
           'a housing limits each diode to a cone about its normal (no light beyond '
           'field_stop_deg)',
           (EffectParam('field_stop_deg', 'deg', 90.0, 30.0, 90.0, 0.0, 0.0, False, 2.0,
                        (80.0, 70.0)),),
           _field_stop, _field_stop_sample),
    Effect('albedo', 'css',
           'diffuse stray light (reflections off the structure, the Earth very wide and even): '
           'the same extra signal on every diode',
           (EffectParam('albedo_v', 'V', 0.0, -0.5, 1.0, 0.0, 0.0, False, 0.02),),
           _albedo, _albedo_sample),
    Effect('extended_albedo', 'css',
           'Earth albedo from a disc tens of degrees wide beside the sun: each diode sees the '
           'part of it in front of its face',
           EARTH_ALBEDO_PARAMS, apply_earth_albedo, _earth_sample),
)}


class Gap:
    """The CSS's gap part: :data:`CSS_EFFECTS`, Gaussian diode residuals."""

    validation_fov_deg = 60.0

    def __init__(self, kind: Any) -> None:
        """Diagnose the css kind."""
        self.kind = kind

    def gap_model(self, ms: Any, values: Mapping[str, Any]) -> Any:
        """Return a :class:`~sun_sensor_ros.core.css.gap_model.CssGapModel`."""
        from sun_sensor_ros.core.css.gap_model import CssGapModel
        return CssGapModel(ms, values)

    def effects(self) -> Mapping[str, Effect]:
        """Return :data:`CSS_EFFECTS`."""
        return CSS_EFFECTS

    def effect_context(self, sun: np.ndarray, params: Any) -> Dict[str, Any]:
        """Return ``peak_channel_v``: the noise-free largest diode signal over sun vectors."""
        from sun_sensor_ros.core.css.sim import simulate_css
        v = simulate_css(sun, replace(params, noise_sigma_v=0.0, adc_bits=0), None)
        light = light_signals(v, params.dark_offset_v, params.polarity, None,
                              params.channel_map)
        return {'peak_channel_v': float(np.max(light))}

    def model_classes(self) -> Tuple[Any, ...]:
        """Return no model classes of the kind's own."""
        return ()
