# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Unmodelled effects for the sim-to-real gap diagnosis: the types every catalogue uses.

Each :class:`Effect` is a parametrised modification of the simulator parameters
(:class:`sun_sensor_ros.core.quadrant.sim.QuadrantSimParams` or
:class:`sun_sensor_ros.core.array.sim.ArraySimParams`) made with ``dataclasses.replace``: the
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
Other discrete effects (a mirrored mounting: a tuple holding the mirror axis, or empty)
give their own null value, description and free-parameter count (:class:`Discrete`).

A periodic parameter (``period > 0``: a rotation about the boresight covers the whole
circle) has no bound a fit can end at; its fitted value is wrapped into
``(-period / 2, period / 2]`` around its null. :meth:`Effect.at_bound` names the other
parameters that ended at a bound, which says the effect needed more than its range.
"""

from dataclasses import dataclass
import math
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from sun_sensor_ros.core.errors import CalibrationError

__all__ = ['AT_BOUND_TOLERANCE', 'Discrete', 'EARTH_ALBEDO_PARAMS', 'EARTH_SAMPLE_DIAMETER_DEG',
           'EARTH_SAMPLE_LIMB_DEG', 'Effect', 'EffectParam', 'add2', 'apply_earth_albedo',
           'apply_effects', 'earth_albedo_grid', 'earth_albedo_starts', 'pick_effects',
           'random_offset_mm', 'sample_earth_albedo', 'scale_earth_brightness']

#: A fitted parameter within this fraction of its range from a bound is "at the bound".
AT_BOUND_TOLERANCE = 1e-3

Theta = Any  # np.ndarray for continuous effects, (x_idx, y_idx) for dead_pixels
SampleFn = Callable[[np.random.Generator, Any, Mapping[str, float]], Theta]


@dataclass(frozen=True)
class EffectParam:
    """One continuous effect parameter.

    ``null`` is the value for "effect absent"; ``lower``/``upper`` bound the fit;
    ``sample_low``/``sample_high`` bound the magnitude drawn by the validation sampler (a
    random sign is applied when ``signed``); ``scale`` is a typical magnitude (least-squares
    ``x_scale``); ``starts`` are extra start values for the fit (besides ``null``);
    ``period`` > 0 makes the parameter an angle on a circle of that period (no bound).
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
    period: float = 0.0

    def wrap(self, value: float) -> float:
        """Return ``value`` wrapped into ``(null - period / 2, null + period / 2]`` if periodic."""
        if self.period <= 0:
            return float(value)
        half = 0.5 * self.period
        d = math.fmod(float(value) - self.null + half, self.period)
        d = d + self.period if d <= 0 else d
        return self.null + d - half

    def at_bound(self, value: float) -> bool:
        """Return True when ``value`` ended at a bound that is not the null (not periodic)."""
        if self.period > 0:
            return False
        tol = AT_BOUND_TOLERANCE * (self.upper - self.lower)
        return any(abs(value - b) <= tol and abs(b - self.null) > tol
                   for b in (self.lower, self.upper))

    def draw(self, rng: np.random.Generator) -> float:
        """Draw one visible value: magnitude in [sample_low, sample_high], random sign."""
        v = float(rng.uniform(self.sample_low, self.sample_high))
        if self.signed and rng.random() < 0.5:
            v = -v
        return self.null + v if self.signed else v


@dataclass(frozen=True)
class Discrete:
    """How a discrete effect other than the dead pixels says what its ``theta`` is.

    ``null`` means "effect absent"; ``describe`` gives the JSON-friendly values;
    ``n_free`` counts the values the data chose (for the score's parameter penalty).
    """

    null: Theta
    describe: Callable[[Theta], Dict[str, Any]]
    n_free: Callable[[Theta], int]


def _dead_pixels_describe(theta: Theta) -> Dict[str, Any]:
    x, y = theta
    return {'dead_pixels_x': [int(i) for i in x], 'dead_pixels_y': [int(i) for i in y]}


#: The default discrete theta: a pair of pixel-index tuples (dead pixels).
PIXEL_PAIRS = Discrete(((), ()), _dead_pixels_describe, lambda th: len(th[0]) + len(th[1]))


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
    discrete_kind: Discrete = PIXEL_PAIRS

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
            return self.discrete_kind.null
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
            return self.discrete_kind.describe(theta)
        theta = np.asarray(theta, dtype=np.float64)
        return {p.name: float(v) for p, v in zip(self.params, theta)}

    def is_null(self, theta: Theta) -> bool:
        """Return True when ``theta`` means "effect absent"."""
        if self.discrete:
            return self.discrete_kind.n_free(theta) == 0
        return bool(np.allclose(np.asarray(theta, dtype=np.float64), self.null()))

    def n_free(self, theta: Theta) -> int:
        """Return the free values of a fitted ``theta`` (parameters, or the discrete count)."""
        return self.discrete_kind.n_free(theta) if self.discrete else self.n_params

    def wrap(self, theta: np.ndarray) -> np.ndarray:
        """Return a continuous ``theta`` (P,) with its periodic parameters wrapped."""
        return np.array([p.wrap(v) for p, v in zip(self.params, theta)], dtype=np.float64)

    def at_bound(self, theta: Theta) -> List[str]:
        """Return the names of the parameters of ``theta`` that ended at a bound."""
        if self.discrete:
            return []
        return [p.name for p, v in zip(self.params, np.asarray(theta, dtype=np.float64))
                if p.at_bound(float(v))]


#: Parameters of the extended Earth albedo (:mod:`sun_sensor_ros.core.albedo`), shared by
#: both catalogues: the disc's flux as a fraction of the sun's, its centre relative to the
#: sun and its size. The null is no albedo at the simulators' default disc.
EARTH_ALBEDO_PARAMS = (
    EffectParam('earth_albedo', 'fraction of the sun', 0.0, 0.0, 50.0, 0.0, 0.0, False, 0.05),
    EffectParam('earth_azimuth_deg', 'deg', 0.0, -360.0, 360.0, 0.0, 0.0, False, 10.0,
                period=360.0),
    EffectParam('earth_offset_deg', 'deg', 40.0, 0.0, 120.0, 0.0, 0.0, False, 3.0),
    EffectParam('earth_diameter_deg', 'deg', 60.0, 5.0, 140.0, 0.0, 0.0, False, 5.0),
)


def apply_earth_albedo(base: Any, th: np.ndarray) -> Any:
    """Set the extended albedo of sim params ``base`` (any kind with the three fields)."""
    from dataclasses import replace
    return replace(base, earth_albedo=float(base.earth_albedo) + float(th[0]),
                   earth_direction_deg=(float(th[1]), float(th[2])),
                   earth_diameter_deg=float(th[3]))


def earth_albedo_grid(offset_deg: Sequence[float]) -> List[np.ndarray]:
    """Start vectors (4,) of 60 deg discs in four azimuths (brightness 1: scale it)."""
    return [np.array([1.0, az, off, 60.0]) for off in offset_deg
            for az in (0.0, 90.0, 180.0, 270.0)]


#: The validation's extended albedo: a disc 40-80 deg wide whose limb is 6-12 deg from the
#: sun (the part of the Earth a sensor near the limb sees).
EARTH_SAMPLE_DIAMETER_DEG = (40.0, 80.0)
EARTH_SAMPLE_LIMB_DEG = (6.0, 12.0)


def scale_earth_brightness(base: Any, th: np.ndarray, peak_fn: Callable[[Any], float],
                           level: float) -> np.ndarray:
    """Return ``th`` (4,) with the brightness that makes ``peak_fn`` of the disc ``level``.

    ``peak_fn`` maps sim params to the largest signal of the kind at the boresight sun;
    the signal is linear in the brightness, so one evaluation at ``th[0]`` scales it.
    """
    out = np.array(th, dtype=np.float64)
    unit = float(peak_fn(apply_earth_albedo(base, out))) / max(float(out[0]), 1e-12)
    out[0] = float(level) / max(unit, 1e-9)
    return out


def sample_earth_albedo(rng: np.random.Generator, base: Any,
                        peak_fn: Callable[[Any], float], level_range: Tuple[float, float],
                        scale: float = 1.0) -> np.ndarray:
    """Draw a visible extended albedo (4,) (:data:`EARTH_ALBEDO_PARAMS` order).

    The disc's size and limb distance are drawn in :data:`EARTH_SAMPLE_DIAMETER_DEG` and
    :data:`EARTH_SAMPLE_LIMB_DEG`, its azimuth uniformly; its brightness makes the kind's
    largest boresight signal (``peak_fn`` of sim params) a fraction drawn in
    ``level_range`` of ``scale`` (the kind's peak signal).
    """
    dia = float(rng.uniform(*EARTH_SAMPLE_DIAMETER_DEG))
    th = np.array([1.0, float(rng.uniform(-180.0, 180.0)),
                   0.5 * dia + float(rng.uniform(*EARTH_SAMPLE_LIMB_DEG)), dia])
    return scale_earth_brightness(base, th, peak_fn, float(rng.uniform(*level_range)) * scale)


def earth_albedo_starts(effect: 'Effect', base: Any, peak_fn: Callable[[Any], float],
                        level: float) -> List[np.ndarray]:
    """Fit starts (4,) of the extended albedo: discs whose limb is 8 or 14 deg from the sun.

    Each in four azimuths, as bright as makes ``peak_fn`` (the kind's largest boresight
    signal) ``level``; clipped to the effect's bounds.
    """
    return [np.clip(scale_earth_brightness(base, th, peak_fn, level), effect.lower(),
                    effect.upper()) for th in earth_albedo_grid((38.0, 44.0))]


def pick_effects(catalogue: Mapping[str, Effect], names: Iterable[str], sensor: str
                 ) -> List[Effect]:
    """Return the effects ``names`` of ``catalogue``; CalibrationError naming an unknown one."""
    out = []
    for n in names:
        if n not in catalogue:
            raise CalibrationError(f"effect '{n}' is not in the {sensor} catalogue "
                                   f"({', '.join(catalogue)})")
        out.append(catalogue[n])
    return out


def apply_effects(base: Any, effects: Iterable[Tuple[Effect, Theta]]) -> Any:
    """Apply several ``(effect, theta)`` pairs in order to ``base``."""
    p = base
    for eff, theta in effects:
        p = eff.apply(p, theta)
    return p


def add2(t: Sequence[float], d: Sequence[float]) -> Tuple[float, float]:
    """Return the pair ``t + d`` as floats (an offset effect on a 2-vector parameter)."""
    return (float(t[0]) + float(d[0]), float(t[1]) + float(d[1]))


def random_offset_mm(rng: np.random.Generator, r_min_mm: float, r_max_mm: float) -> Theta:
    """Draw an (x, y) offset in mm: length uniform in [r_min, r_max], direction uniform."""
    r = rng.uniform(r_min_mm, r_max_mm)
    phi = rng.uniform(0.0, 2.0 * math.pi)
    return np.array([r * math.cos(phi), r * math.sin(phi)])
