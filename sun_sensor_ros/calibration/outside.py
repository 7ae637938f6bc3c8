# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""What a calibration does with suns outside its field, and which models can tell.

A calibration is fitted and scored on the directions of its set; a flight sensor also sees
the sun outside them, where a decoder that cannot tell such a sun from one inside outputs
a confident wrong vector. Only a model that describes the raw signals everywhere can say
what the sensor reads out there. So:

* a **describing class** is a model whose fit leaves a raw-signal residual within
  :data:`DESCRIBES_GOF` of the noise estimated from the data (a mismatch below
  ``sqrt(1.3^2 - 1) = 0.83`` noise sigma, invisible per sample): a kind's physical
  calibration that fits raw signals (its ``raw_gof``), or a registered
  :class:`~sun_sensor_ros.core.model_class.ModelClass` of the raw layout fitted here;
* :func:`outside_check` simulates, with the best describing class and the estimated
  noise, suns at :data:`N_OUTSIDE` directions outside the set's field (beyond its largest
  truth angle per axis plus :data:`MARGIN_DEG`, up to :data:`MAX_OFF_AXIS_DEG` off axis),
  decodes them with a candidate's values exactly as its node would, and counts the valid
  outputs wrong by more than ``max(0.5 deg, 5 sigma)``; a candidate with any is not
  vouched for there.
"""

from dataclasses import dataclass
import math
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence

import numpy as np

from sun_sensor_ros.calibration.common import decode_set, make_config
from sun_sensor_ros.core.frames import angular_error_deg
from sun_sensor_ros.core.measurements import MeasurementSet
from sun_sensor_ros.core.parts import part, SIMULATION
from sun_sensor_ros.core.registry import get_kind, model_classes

__all__ = ['DESCRIBES_GOF', 'Describer', 'MAX_OFF_AXIS_DEG', 'N_OUTSIDE', 'class_describer',
           'kind_describer', 'outside_check', 'outside_directions', 'wrong_mask']

#: A model describes the raw signals when its residual RMS is within this factor of the
#: noise (see the module docstring).
DESCRIBES_GOF = 1.3
#: Out-of-field directions start this far (deg) beyond the set's largest truth angle ...
MARGIN_DEG = 0.5
#: ... and end this far off axis (deg).
MAX_OFF_AXIS_DEG = 60.0
#: Number of simulated out-of-field suns.
N_OUTSIDE = 3000
#: A valid output is wrong when its error exceeds max(WRONG_DEG, WRONG_SIGMA x sigma).
WRONG_DEG = 0.5
WRONG_SIGMA = 5.0


@dataclass
class Describer:
    """A model that describes a set's raw signals: its name, fit quality and simulator."""

    name: str
    gof: float
    simulate: Callable[[np.ndarray, np.random.Generator], np.ndarray]

    @property
    def describes(self) -> bool:
        """Return True when the fit is at the noise level (:data:`DESCRIBES_GOF`)."""
        return math.isfinite(self.gof) and self.gof <= DESCRIBES_GOF


def wrong_mask(vector: np.ndarray, sigma_deg: np.ndarray, valid: np.ndarray,
               sun: np.ndarray) -> np.ndarray:
    """Return (N,) bool: valid outputs wrong by more than max(0.5 deg, 5 sigma)."""
    err = angular_error_deg(vector, sun)
    limit = np.maximum(WRONG_DEG, WRONG_SIGMA * np.asarray(sigma_deg, dtype=np.float64))
    with np.errstate(invalid='ignore'):
        return np.asarray(valid, dtype=bool) & ~(err <= limit)


def outside_directions(ms: MeasurementSet, n: int = N_OUTSIDE, seed: int = 0) -> np.ndarray:
    """Return ``n`` unit sun vectors (n, 3) outside the truth angles of ``ms`` (docstring)."""
    rng = np.random.default_rng(seed)
    box = np.abs(ms.angles_deg()).max(axis=0) + MARGIN_DEG
    out: List[np.ndarray] = []
    cos_max = math.cos(math.radians(MAX_OFF_AXIS_DEG))
    while sum(len(o) for o in out) < n:
        z = rng.uniform(cos_max, 1.0, 4 * n)      # uniform over the spherical cap
        phi = rng.uniform(0.0, 2.0 * math.pi, 4 * n)
        r = np.sqrt(1.0 - z * z)
        s = np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)
        ang = np.degrees(np.arctan2(s[:, :2], s[:, 2:3]))
        out.append(s[(np.abs(ang) > box[None, :]).any(axis=1)])
    return np.concatenate(out)[:n]


def outside_check(sensor: str, values: Mapping[str, Any], describer: Describer,
                  sun: np.ndarray, seed: int = 0) -> Dict[str, Any]:
    """Decode ``describer``'s raw samples of out-of-field suns with ``values`` of ``sensor``.

    Returns the counts (``n``, ``n_valid``, ``n_wrong``), the largest error of a valid
    output, ``ok`` (no wrong output) and a sentence for the report.
    """
    rng = np.random.default_rng(seed)
    raw = describer.simulate(sun, rng)
    ms = MeasurementSet(sensor, 0.1 * np.arange(len(sun)), sun, raw)
    res = decode_set(ms, values, make_config(sensor, values))
    wrong = wrong_mask(res.vector, res.sigma_deg, res.valid, sun)
    err = angular_error_deg(res.vector, sun)
    n_valid = int(np.count_nonzero(res.valid))
    worst = float(np.nanmax(err[res.valid])) if n_valid else 0.0
    off = np.degrees(np.arccos(np.clip(sun[:, 2], -1.0, 1.0)))
    text = (f'{len(sun)} suns outside the field ({off.min():.1f}-{off.max():.0f} deg off axis, '
            f'simulated by {describer.name}): {n_valid} decoded as valid, '
            f'{int(wrong.sum())} of them wrong by more than max({WRONG_DEG:g} deg, '
            f'{WRONG_SIGMA:g} sigma)' + (f' (up to {worst:.2f} deg)' if wrong.any() else ''))
    return {'n': len(sun), 'n_valid': n_valid, 'n_wrong': int(wrong.sum()),
            'max_error_deg': worst, 'ok': not wrong.any(), 'by': describer.name,
            'text': text}


def kind_describer(label: str, sensor: str, values: Mapping[str, Any], gof: float
                   ) -> Describer:
    """Return a describer simulating with ``sensor``'s own simulator at ``values``."""
    sim = part(get_kind(sensor), SIMULATION)
    params = sim.sim_params(make_config(sensor, values))

    def simulate(sun: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        return sim.simulate(sun, params, rng)
    return Describer(label, gof, simulate)


def class_describer(cls: Any, raw: np.ndarray, sun: np.ndarray, noise: float,
                    lsb: float, max_nfev: int = 300) -> Describer:
    """Fit model class ``cls`` to raw samples (N, C) of ``sun`` (N, 3); return its describer.

    Least squares in units of ``noise`` from the class's own starts; the simulator adds
    Gaussian noise and rounds to ``lsb`` (0: analog).
    """
    sigma = max(float(noise), 1e-12)
    x = np.asarray(raw, dtype=np.float64)
    theta = cls.fit(sun, x, lambda pred: (pred - x) / sigma, max_nfev)
    if theta is None:
        return Describer(f'class {cls.name}', math.inf, lambda s, r: np.zeros((len(s), 0)))
    resid = cls.predict(theta, sun) - x
    gof = float(np.sqrt(np.mean(resid * resid))) / sigma

    def simulate(s: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        v = cls.predict(theta, s) + rng.normal(0.0, sigma, (len(s),) + x.shape[1:])
        return np.round(v / lsb) * lsb if lsb > 0.0 else v
    return Describer(f'class {cls.name}', gof, simulate)


def class_describers(ms: MeasurementSet, noise: Optional[float], lsb: float,
                     exclude: Sequence[str] = ()) -> List[Describer]:
    """Return a describer per registered model class of the set's raw layout."""
    if noise is None or not noise > 0.0:
        return []
    return [class_describer(c, ms.raw, ms.sun, noise, lsb)
            for c in model_classes(tuple(ms.sample_shape)) if c.name not in exclude]
