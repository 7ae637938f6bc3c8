# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Simulated measurement sets for trying, testing and benchmarking the calibration tools.

Sun directions come from a grid over both angles, a single-axis sweep (a turntable about
one axis) or uniform random angles; grids are traversed in serpentine order so that
consecutive samples stay close: at the default 100 Hz such a set is a time series, decoded
with the array decoder's jump rejection on (core.measurements.set_decoding), a random
set is decoded sample by sample. Raw data come from the package simulators with any of
their effects switched on.
"""

from dataclasses import fields
from typing import Any, Dict, Mapping, Optional

import numpy as np

from sun_sensor_ros.core.errors import CalibrationError
from sun_sensor_ros.core.frames import angles_to_vector
from sun_sensor_ros.core.measurements import MeasurementSet
from sun_sensor_ros.core.parts import MEASUREMENTS, part, SIMULATION
from sun_sensor_ros.core.registry import get_kind

__all__ = ['DIRECTION_MODES', 'make_directions', 'parse_effect', 'simulate_set']

DIRECTION_MODES = ('grid', 'sweep_x', 'sweep_y', 'random')


def make_directions(mode: str, range_deg: float, step_deg: float = 0.5, samples: int = 0,
                    seed: int = 0, jitter: bool = False) -> np.ndarray:
    """Return (N, 2) truth angles (alpha_x, alpha_y) in deg.

    Args:
        mode: 'grid' (both axes every ``step_deg`` over +-``range_deg``, serpentine),
            'sweep_x' (alpha_x swept, alpha_y 0: a turntable about the sensor Y axis),
            'sweep_y' (alpha_y swept), or 'random' (``samples`` uniform angles).
        range_deg: half-width of the covered range per axis (deg).
        step_deg: grid / sweep step (deg).
        samples: number of random samples (mode 'random').
        seed: seed of the random angles and of the jitter.
        jitter: add a uniform offset within +-step/2 to every grid / sweep point (so that
            repeated runs sample different sub-step phases).

    """
    rng = np.random.default_rng(seed)
    if range_deg <= 0 or step_deg <= 0:
        raise CalibrationError(f'range_deg ({range_deg}) and step_deg ({step_deg}) must be '
                               'positive')
    axis = np.arange(-range_deg, range_deg + 0.5 * step_deg, step_deg)
    if mode == 'grid':
        rows = [axis if i % 2 == 0 else axis[::-1] for i in range(axis.size)]
        ax = np.concatenate(rows)
        ay = np.repeat(axis, axis.size)
        ang = np.stack([ax, ay], axis=1)
    elif mode in ('sweep_x', 'sweep_y'):
        ang = np.zeros((axis.size, 2))
        ang[:, 0 if mode == 'sweep_x' else 1] = axis
    elif mode == 'random':
        if samples <= 0:
            raise CalibrationError('mode random needs samples > 0')
        ang = rng.uniform(-range_deg, range_deg, size=(samples, 2))
        return ang
    else:
        raise CalibrationError(f"direction mode '{mode}' is not one of "
                               f"{', '.join(DIRECTION_MODES)}")
    if jitter:
        j = rng.uniform(-0.5 * step_deg, 0.5 * step_deg, size=ang.shape)
        if mode == 'sweep_x':
            j[:, 1] = 0.0
        elif mode == 'sweep_y':
            j[:, 0] = 0.0
        ang = np.clip(ang + j, -range_deg, range_deg)
    return ang


def parse_effect(text: str) -> tuple:
    """Parse ``name=value`` (value a number, a bool, or comma-separated numbers)."""
    if '=' not in text:
        raise CalibrationError(f"effect '{text}' is not of the form name=value")
    name, value = text.split('=', 1)
    name = name.strip()
    parts = [v.strip() for v in value.split(',') if v.strip()]
    conv = []
    for v in parts:
        if v.lower() in ('true', 'false'):
            conv.append(v.lower() == 'true')
            continue
        try:
            conv.append(int(v) if v.lstrip('-').isdigit() else float(v))
        except ValueError:
            raise CalibrationError(f"effect '{name}': {v!r} is not a number") from None
    if not conv:
        raise CalibrationError(f"effect '{name}': no value")
    return name, (conv[0] if len(conv) == 1 and ',' not in value else tuple(conv))


def simulate_set(sensor: str, angles_deg: np.ndarray, values: Mapping[str, Any],
                 effects: Optional[Mapping[str, Any]] = None, seed: int = 0,
                 rate_hz: float = 100.0, outlier_fraction: float = 0.0) -> MeasurementSet:
    """Simulate a measurement set of ``sensor`` for truth angles (N, 2) in deg.

    The simulator starts from ``SimParams.from_config(Config.from_params(values))`` (so the
    nominal model matches the parameter file) and ``effects`` replace simulator fields
    (names as in the kind's simulator parameters). ``outlier_fraction`` of the samples get
    a gross corruption (the simulation part's ``corrupt``), to exercise outlier rejection; their
    indices go into ``meta['outliers']``.
    """
    rng = np.random.default_rng(seed)
    ang = np.asarray(angles_deg, dtype=np.float64)
    sun = angles_to_vector(np.radians(ang[:, 0]), np.radians(ang[:, 1]))
    kind = get_kind(sensor)
    sim = part(kind, SIMULATION)
    cfg = kind.config(values)
    effects = dict(effects or {})
    nominal = sim.sim_params(cfg)
    known = {f.name: f for f in fields(nominal)}
    for k in effects:
        if k not in known:
            raise CalibrationError(f"effect '{k}' is not a {type(nominal).__name__} field; "
                                   f"known: {', '.join(sorted(known))}")
    p = sim.sim_params(cfg, **_coerce(effects, known))
    raw = part(kind, MEASUREMENTS).measurement_raw(sim.simulate(sun, p, rng))
    t = np.arange(len(sun)) / float(rate_hz)
    meta: Dict[str, str] = {'simulated': sensor, 'seed': str(seed)}
    meta.update({f'effect.{k}': str(v) for k, v in effects.items()})
    n_out = int(round(outlier_fraction * len(sun)))
    bad = np.sort(rng.choice(len(sun), size=n_out, replace=False)) if n_out else np.array([], int)
    if n_out:
        raw = np.array(raw)
        raw[bad] = sim.corrupt(raw[bad], rng)
        meta['outliers'] = ' '.join(str(int(i)) for i in bad)
    return MeasurementSet(sensor, t, sun, raw, meta=meta)


def _coerce(effects: Mapping[str, Any], known: Mapping[str, Any]) -> Dict[str, Any]:
    out = {}
    for k, v in effects.items():
        default = known[k].default
        if isinstance(default, tuple) and not isinstance(v, tuple):
            v = (v,)
        if isinstance(default, float) and isinstance(v, int) and not isinstance(v, bool):
            v = float(v)
        out[k] = v
    return out
