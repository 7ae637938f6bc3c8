# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The catalogue of candidate unmodelled effects for the sim-to-real gap diagnosis.

Each :class:`Effect` is a parametrised modification of the simulator parameters
(:class:`sun_sensor_ros.sim.quadrant.QuadrantSimParams` or
:class:`sun_sensor_ros.sim.array.ArraySimParams`) made with ``dataclasses.replace``: the
simulators themselves are never reimplemented here. An effect knows

* its parameters (:class:`EffectParam`: name, unit, bounds, the null value that means
  "effect absent" and start values for the fit),
* how a parameter vector ``theta`` modifies a base parameter set (:meth:`Effect.apply`),
* how to draw random, clearly visible parameters for the validation
  (:meth:`Effect.sample`).

Parameters are offsets from the base (nominal) model wherever that is physical, so the
null vector is zero and ``apply(base, null)`` returns the base unchanged. The overall
source intensity and the noise level are *not* effects: the diagnosis fits them as
nuisance parameters in every fit.

The ``dead_pixels`` effect is discrete (``discrete=True``): its ``theta`` is a pair of
pixel-index tuples ``(x, y)`` found from the data by the diagnosis, not by least squares.
"""

from dataclasses import dataclass, replace
import math
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

import numpy as np

__all__ = [
    'ARRAY_EFFECTS',
    'Effect',
    'EffectParam',
    'QUADRANT_EFFECTS',
    'apply_effects',
    'effects_for',
    'get_effect',
]

Theta = Any  # np.ndarray for continuous effects, (x_idx, y_idx) for dead_pixels
SampleFn = Callable[[np.random.Generator, Any, Mapping[str, float]], Theta]


@dataclass(frozen=True)
class EffectParam:
    """One continuous effect parameter.

    ``null`` is the value for "effect absent"; ``lower``/``upper`` bound the fit;
    ``sample_low``/``sample_high`` bound the magnitude drawn by the validation sampler (a
    random sign is applied when ``signed``); ``scale`` is a typical magnitude (least-squares
    ``x_scale``); ``starts`` are extra start values for the fit (besides ``null``).
    """

    name: str
    unit: str
    null: float
    lower: float
    upper: float
    sample_low: float
    sample_high: float
    signed: bool = True
    scale: float = 1.0
    starts: Tuple[float, ...] = ()

    def draw(self, rng: np.random.Generator) -> float:
        """Draw one visible value: magnitude in [sample_low, sample_high], random sign."""
        v = float(rng.uniform(self.sample_low, self.sample_high))
        if self.signed and rng.random() < 0.5:
            v = -v
        return self.null + v if self.signed else v


@dataclass(frozen=True)
class Effect:
    """A candidate unmodelled effect: a parametrised modification of the sim params."""

    name: str
    sensor: str
    description: str
    params: Tuple[EffectParam, ...]
    apply_fn: Callable[[Any, Theta], Any]
    sample_fn: Optional[SampleFn] = None
    discrete: bool = False

    @property
    def n_params(self) -> int:
        """Return the number of continuous parameters (0 for a discrete effect)."""
        return len(self.params)

    @property
    def param_names(self) -> List[str]:
        """Parameter names with units, for reports (``'dx_mm'``...)."""
        return [p.name for p in self.params]

    def null(self) -> Theta:
        """Parameter vector meaning "effect absent"."""
        if self.discrete:
            return ((), ())
        return np.array([p.null for p in self.params], dtype=np.float64)

    def lower(self) -> np.ndarray:
        """Lower bounds (continuous effects)."""
        return np.array([p.lower for p in self.params], dtype=np.float64)

    def upper(self) -> np.ndarray:
        """Upper bounds (continuous effects)."""
        return np.array([p.upper for p in self.params], dtype=np.float64)

    def scale(self) -> np.ndarray:
        """Typical magnitudes (continuous effects)."""
        return np.array([p.scale for p in self.params], dtype=np.float64)

    def apply(self, base: Any, theta: Theta) -> Any:
        """Return ``base`` (a frozen sim-params dataclass) modified by this effect."""
        if not self.discrete:
            theta = np.asarray(theta, dtype=np.float64)
            if theta.shape != (self.n_params,):
                raise ValueError(f"effect '{self.name}': expected {self.n_params} "
                                 f'parameters, got shape {theta.shape}')
        return self.apply_fn(base, theta)

    def sample(self, rng: np.random.Generator, base: Any,
               context: Optional[Mapping[str, float]] = None) -> Theta:
        """Draw random parameters that make the effect clearly visible (validation).

        ``context`` carries data-dependent scales, e.g. ``peak_channel_v`` (the largest
        nominal channel signal of the truth set) or ``lit_pixels_x``/``lit_pixels_y``
        (indices of pixels lit somewhere in the set).
        """
        ctx = dict(context or {})
        if self.sample_fn is not None:
            return self.sample_fn(rng, base, ctx)
        return np.array([p.draw(rng) for p in self.params], dtype=np.float64)

    def describe(self, theta: Theta) -> Dict[str, Any]:
        """Parameter values as a JSON-friendly dict keyed by parameter name."""
        if self.discrete:
            x, y = theta
            return {'dead_pixels_x': [int(i) for i in x], 'dead_pixels_y': [int(i) for i in y]}
        theta = np.asarray(theta, dtype=np.float64)
        return {p.name: float(v) for p, v in zip(self.params, theta)}

    def is_null(self, theta: Theta) -> bool:
        """Return True when ``theta`` means "effect absent"."""
        if self.discrete:
            return not (len(theta[0]) or len(theta[1]))
        return bool(np.allclose(np.asarray(theta, dtype=np.float64), self.null()))


def apply_effects(base: Any, effects: Iterable[Tuple[Effect, Theta]]) -> Any:
    """Apply several ``(effect, theta)`` pairs in order to ``base``."""
    p = base
    for eff, theta in effects:
        p = eff.apply(p, theta)
    return p


def _add2(t: Sequence[float], d: Sequence[float]) -> Tuple[float, float]:
    return (float(t[0]) + float(d[0]), float(t[1]) + float(d[1]))


# ---------------------------------------------------------------- quadrant effects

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


def _gain_vector(th: np.ndarray) -> np.ndarray:
    # Three log-gains of B, C, D against the mean; A closes the sum to zero so that the
    # overall scale stays with the intensity nuisance.
    e = np.array([-(th[0] + th[1] + th[2]), th[0], th[1], th[2]], dtype=np.float64)
    return np.exp(e)


def _q_gain(base: Any, th: np.ndarray) -> Any:
    g = np.asarray(base.channel_gain, dtype=np.float64) * _gain_vector(th)
    return replace(base, channel_gain=tuple(float(v) for v in g))


def _q_gain_sample(rng: np.random.Generator, base: Any, ctx: Dict[str, float]) -> Theta:
    while True:
        th = rng.uniform(-0.08, 0.08, size=3)
        g = np.log(_gain_vector(th))
        if np.max(np.abs(g)) >= 0.04:
            return th


def _q_dark(base: Any, th: np.ndarray) -> Any:
    d = np.asarray(base.dark_offset_v, dtype=np.float64) + th
    return replace(base, dark_offset_v=tuple(float(v) for v in d))


def _q_dark_sample(rng: np.random.Generator, base: Any, ctx: Dict[str, float]) -> Theta:
    # Unequal offsets (an equal offset on all four channels is the albedo effect).
    while True:
        th = rng.uniform(-0.05, 0.05, size=4)
        if np.ptp(th) >= 0.03:
            return th


def _q_pinhole(base: Any, th: np.ndarray) -> Any:
    return replace(base, pinhole_offset_mm=_add2(base.pinhole_offset_mm, th))


def _random_offset_mm(rng: np.random.Generator, r_min_mm: float, r_max_mm: float) -> Theta:
    """Draw an (x, y) offset in mm: length uniform in [r_min, r_max], direction uniform."""
    r = rng.uniform(r_min_mm, r_max_mm)
    phi = rng.uniform(0.0, 2.0 * math.pi)
    return np.array([r * math.cos(phi), r * math.sin(phi)])


def _q_pinhole_sample(rng: np.random.Generator, base: Any, ctx: Dict[str, float]) -> Theta:
    return _random_offset_mm(rng, 0.04, 0.15)


def _q_height(base: Any, th: np.ndarray) -> Any:
    return replace(base, height_error_mm=float(base.height_error_mm) + float(th[0]))


def _q_source(base: Any, th: np.ndarray) -> Any:
    return replace(base, source_diameter_deg=float(base.source_diameter_deg) + float(th[0]))


def _q_albedo(base: Any, th: np.ndarray) -> Any:
    return replace(base, albedo_v=float(base.albedo_v) + float(th[0]))


def _q_rotation(base: Any, th: np.ndarray) -> Any:
    return replace(base, rotation_about_boresight_deg=float(base.rotation_about_boresight_deg)
                   + float(th[0]))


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
    Effect('channel_gain_mismatch', 'quadrant',
           'per-channel responsivity differs (log-gains of B, C, D; A closes the sum to 0)',
           (EffectParam('log_gain_b', '', 0.0, -0.5, 0.5, 0.02, 0.08, True, 0.02),
            EffectParam('log_gain_c', '', 0.0, -0.5, 0.5, 0.02, 0.08, True, 0.02),
            EffectParam('log_gain_d', '', 0.0, -0.5, 0.5, 0.02, 0.08, True, 0.02)),
           _q_gain, _q_gain_sample),
    Effect('dark_offset', 'quadrant',
           'per-channel dark offsets (dark current, amplifier offset)',
           tuple(EffectParam(f'dark_offset_{c}_v', 'V', 0.0, -0.5, 0.5, 0.01, 0.05, True,
                             0.01) for c in 'abcd'),
           _q_dark, _q_dark_sample),
    Effect('pinhole_offset', 'quadrant',
           'the pinhole is displaced in the detector plane',
           (EffectParam('dx_mm', 'mm', 0.0, -0.6, 0.6, 0.04, 0.15, True, 0.05),
            EffectParam('dy_mm', 'mm', 0.0, -0.6, 0.6, 0.04, 0.15, True, 0.05)),
           _q_pinhole, _q_pinhole_sample),
    Effect('pinhole_height_error', 'quadrant',
           'the pinhole height differs from its design value',
           (EffectParam('dh_mm', 'mm', 0.0, -2.0, 2.0, 0.2, 0.5, True, 0.1),),
           _q_height),
    Effect('source_angular_size', 'quadrant',
           'the source disc is larger than modelled (lab lamp instead of the sun)',
           (EffectParam('d_diameter_deg', 'deg', 0.0, 0.0, 8.0, 2.0, 4.0, False, 1.0,
                        (2.0, 4.0)),),
           _q_source),
    Effect('albedo', 'quadrant',
           'diffuse stray light (Earth albedo, lab reflections): the same extra signal on '
           'all four channels',
           (EffectParam('albedo_v', 'V', 0.0, -0.5, 1.0, 0.03, 0.1, False, 0.02),),
           _q_albedo),
    Effect('rotation_about_boresight', 'quadrant',
           'the detector is rotated about the boresight against the mounting frame',
           (EffectParam('rotation_deg', 'deg', 0.0, -20.0, 20.0, 2.0, 6.0, True, 1.0),),
           _q_rotation),
)}


# ---------------------------------------------------------------- array effects

def _a_source(base: Any, th: np.ndarray) -> Any:
    return replace(base, source_diameter_deg=float(base.source_diameter_deg) + float(th[0]))


def _a_stray(base: Any, th: np.ndarray) -> Any:
    return replace(base, stray_light=float(base.stray_light) + float(th[0]))


def _a_dead(base: Any, th: Theta) -> Any:
    x, y = th
    dx = tuple(sorted({int(i) for i in base.dead_pixels_x} | {int(i) for i in x}))
    dy = tuple(sorted({int(i) for i in base.dead_pixels_y} | {int(i) for i in y}))
    return replace(base, dead_pixels_x=dx, dead_pixels_y=dy)


def _a_dead_sample(rng: np.random.Generator, base: Any, ctx: Dict[str, Any]) -> Theta:
    out = []
    for axis in ('x', 'y'):
        lit = np.asarray(ctx.get(f'lit_pixels_{axis}', np.arange(int(base.pixel_count))))
        k = int(rng.integers(1, 4))
        out.append(tuple(sorted(int(i) for i in rng.choice(lit, size=k, replace=False))))
    return (out[0], out[1])


def _a_readout(base: Any, th: np.ndarray) -> Any:
    return replace(base, readout_error_rate=float(base.readout_error_rate) + float(th[0]))


def _a_threshold(base: Any, th: np.ndarray) -> Any:
    return replace(base, threshold_offset=float(base.threshold_offset) + float(th[0]))


def _a_offset(base: Any, th: np.ndarray) -> Any:
    return replace(base, mask_offset_mm=_add2(base.mask_offset_mm, th))


def _a_offset_sample(rng: np.random.Generator, base: Any, ctx: Dict[str, float]) -> Theta:
    return _random_offset_mm(rng, 0.03, 0.1)


def _a_height(base: Any, th: np.ndarray) -> Any:
    return replace(base, mask_height_error_mm=float(base.mask_height_error_mm) + float(th[0]))


def _a_rotation(base: Any, th: np.ndarray) -> Any:
    return replace(base, mask_rotation_deg=float(base.mask_rotation_deg) + float(th[0]))


ARRAY_EFFECTS: Dict[str, Effect] = {e.name: e for e in (
    Effect('source_angular_size', 'array',
           'the source disc is larger than modelled (lab lamp instead of the sun)',
           (EffectParam('d_diameter_deg', 'deg', 0.0, -0.5, 6.0, 1.5, 3.0, False, 0.5,
                        (1.5, 3.0)),),
           _a_source),
    Effect('stray_light', 'array',
           'a diffuse background (albedo, lab reflections) seen through the slits lifts the '
           'dark pixels, more towards the edge of the FOV',
           (EffectParam('stray_light', 'fraction of full scale with the mask removed', 0.0,
                        0.0, 3.0, 0.3, 0.6, False, 0.15, (0.5,)),),
           _a_stray),
    Effect('dead_pixels', 'array', 'pixels that never read lit',
           (), _a_dead, _a_dead_sample, discrete=True),
    Effect('readout_errors', 'array',
           'random readout errors: a read holds, with this probability, a burst of flipped '
           'neighbouring pixels',
           (EffectParam('readout_error_rate', 'per read', 0.0, 0.0, 0.5, 0.03, 0.08, False,
                        0.01, (0.01, 0.05)),),
           _a_readout),
    Effect('threshold_offset', 'array',
           'the comparator threshold differs from its nominal value',
           (EffectParam('threshold_offset', 'fraction of full scale', 0.0, -0.45, 0.45, 0.24,
                        0.3, True, 0.05),),
           _a_threshold),
    Effect('mask_offset', 'array', 'the mask is displaced over the arrays',
           (EffectParam('dx_mm', 'mm', 0.0, -0.3, 0.3, 0.03, 0.1, True, 0.02),
            EffectParam('dy_mm', 'mm', 0.0, -0.3, 0.3, 0.03, 0.1, True, 0.02)),
           _a_offset, _a_offset_sample),
    Effect('mask_height_error', 'array', 'the mask height differs from its design value',
           (EffectParam('dh_mm', 'mm', 0.0, -0.5, 0.5, 0.05, 0.15, True, 0.03),),
           _a_height),
    Effect('mask_rotation', 'array', 'the mask is rotated about the boresight',
           (EffectParam('rotation_deg', 'deg', 0.0, -10.0, 10.0, 1.0, 3.0, True, 0.5),),
           _a_rotation),
)}


def effects_for(sensor: str) -> Dict[str, Effect]:
    """Return the catalogue of one sensor family ('quadrant' or 'array')."""
    if sensor == 'quadrant':
        return QUADRANT_EFFECTS
    if sensor == 'array':
        return ARRAY_EFFECTS
    raise ValueError(f"sensor: expected 'quadrant' or 'array', got {sensor!r}")


def get_effect(sensor: str, name: str) -> Effect:
    """Return one catalogue effect; raises ValueError naming the unknown effect."""
    cat = effects_for(sensor)
    if name not in cat:
        raise ValueError(f"effect '{name}' is not in the {sensor} catalogue "
                         f"({', '.join(cat)})")
    return cat[name]
