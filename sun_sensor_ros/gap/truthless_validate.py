# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Validation of the truthless diagnosis: simulated spins with withheld effects.

Each run simulates a spinning spacecraft (:func:`simulate_spin`): segments of a spin about
an axis near the boresight, at constant rates or with a nutation and a varying spin rate,
the sun (and an Earth albedo's disc) fixed in inertial space, a gyro with white noise and
a constant bias. The set keeps only the raw samples and the measured rates (no sun vectors)
and is diagnosed with the nominal parameters (:func:`sun_sensor_ros.gap.diagnose.diagnose`);
the confusion matrix and rates are those of :func:`sun_sensor_ros.gap.validate.summarise`
against :data:`TRUTHLESS_BARS`. Effects the diagnosis finds unobservable without truth are
listed; the strict top-1 rate counts their runs, a second rate leaves them out.
"""

import math
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from sun_sensor_ros.core.albedo import carried_y_axis
from sun_sensor_ros.core.effects import apply_effects, Effect
from sun_sensor_ros.core.errors import SunSensorError
from sun_sensor_ros.core.frames import angles_to_vector
from sun_sensor_ros.core.measurements import MeasurementSet
from sun_sensor_ros.core.parts import GAP, MEASUREMENTS, part, SIMULATION
from sun_sensor_ros.core.rates import propagate, rate_attitudes, RATE_COLUMNS
from sun_sensor_ros.core.registry import get_kind
from sun_sensor_ros.gap.diagnose import diagnose
from sun_sensor_ros.gap.validate import default_values, NONE, summarise

__all__ = ['GYRO_BIAS_RAD_S', 'GYRO_NOISE_RAD_S', 'GYRO_NOISE_RANGE', 'TRUTHLESS_BARS',
           'run_truthless_case', 'run_truthless_validation', 'simulate_spin', 'truthless_cases']

#: Per-sample white noise of the simulated gyro (rad/s, 1 sigma per axis).
GYRO_NOISE_RAD_S = 2e-4
#: Range of the factor on GYRO_NOISE_RAD_S drawn per validation run.
GYRO_NOISE_RANGE = (0.5, 2.0)
#: Largest bias component of the simulated gyro (rad/s, drawn uniformly in +-this).
GYRO_BIAS_RAD_S = 2e-3
#: Bars of a truthless validation (issue 14): top-1 over the catalogue, "no significant
#: gap" on effect-free spins. The held-out shrink beside an oracle's is not measured
#: without truth (the oracle would need the true sun vectors of every nuisance).
TRUTHLESS_BARS = {'top1': 0.8, 'no_gap_on_clean': 0.9}
#: The prediction of a run whose set the diagnosis refused (counted as a miss).
FAILED = 'failed'
#: Sample step (s) and segments of a simulated spin; a pause between segments.
STEP_S = 0.02
N_SEGMENTS = 3
PAUSE_S = 5.0
#: Range of the sun's angle off the spin axis, as fractions of the kind's
#: ``validation_fov_deg`` (the quadrant's +-5 deg: 1-3.5 deg; the array's +-45 deg: 9-31.5
#: deg): a wide field is used wide, where a scale or distortion error shows.
SUN_CONE_FRACTION = (0.2, 0.7)
#: Largest tangent of the spin axis's tilt off the boresight per axis, per degree of the
#: kind's ``validation_fov_deg`` (the quadrant: 0.03, 1.7 deg; the PSD: 0.12, 6.8 deg; the
#: array: 0.27, 15 deg). About the boresight itself a scale or radial-distortion error
#: only changes the radius of the sun's circle, which is a different sun direction; off it
#: the gyro pins the circle's centre, which such an error moves.
SPIN_TILT_PER_FOV_DEG = 0.006


def _spin_rates(t: np.ndarray, varying: bool, rng: np.random.Generator, tilt_max: float
                ) -> np.ndarray:
    """Return true body rates (n, 3) rad/s of one segment: a spin about an axis near +Z.

    ``tilt_max``: the largest tangent of the axis's tilt per axis.
    """
    spin = rng.uniform(0.3, 0.8) * rng.choice([-1.0, 1.0])
    tilt = rng.uniform(-tilt_max, tilt_max, 2) * abs(spin)
    w = np.tile([tilt[0], tilt[1], spin], (len(t), 1))
    if varying:
        f = rng.uniform(0.05, 0.2, 3)
        ph = rng.uniform(0.0, 2.0 * np.pi, 3)
        amp = 0.02 * abs(spin)
        w[:, 0] += amp * np.sin(2 * np.pi * f[0] * t + ph[0])
        w[:, 1] += amp * np.cos(2 * np.pi * f[1] * t + ph[1])
        w[:, 2] *= 1.0 + 0.3 * np.sin(2 * np.pi * f[2] * t + ph[2])
    return w


def simulate_spin(sensor: str, values: Mapping[str, Any], true_effects: Sequence[str],
                  n: int, rng: np.random.Generator, varying: bool = False,
                  gyro_noise_rad_s: float = GYRO_NOISE_RAD_S,
                  gyro_bias_rad_s: float = GYRO_BIAS_RAD_S
                  ) -> Tuple[MeasurementSet, Any, List[Tuple[Effect, Any]], Dict[str, Any]]:
    """Simulate a truthless spin set; returns (set, true params, effects, motion truth).

    ``n`` samples in :data:`N_SEGMENTS` segments separated by a pause; each segment's sun
    starts :data:`SUN_CONE_FRACTION` of the kind's field off the boresight, the spin axis is
    tilted off it by up to :data:`SPIN_TILT_PER_FOV_DEG`. The motion truth holds ``sun``
    (n, 3), the segment start directions ``sun_start`` (S, 3), ``bias_rad_s`` (3,) and
    ``seg`` (n,).
    """
    kind = get_kind(sensor)
    sim, gap = part(kind, SIMULATION), part(kind, GAP)
    cat = gap.effects()
    per = int(math.ceil(n / N_SEGMENTS))
    t_parts, w_parts, seg_parts, starts = [], [], [], []
    t0 = 0.0
    for s in range(N_SEGMENTS):
        m = min(per, n - s * per)
        tt = t0 + np.arange(m) * STEP_S
        t_parts.append(tt)
        w_parts.append(_spin_rates(tt - t0, varying, rng,
                                   SPIN_TILT_PER_FOV_DEG * gap.validation_fov_deg))
        seg_parts.append(np.full(m, s))
        cone = np.radians(rng.uniform(*SUN_CONE_FRACTION) * gap.validation_fov_deg)
        az = rng.uniform(0.0, 2.0 * np.pi)
        starts.append(angles_to_vector(np.array([cone * np.cos(az)]),
                                       np.array([cone * np.sin(az)]))[0])
        t0 = float(tt[-1]) + PAUSE_S
    t, w, seg = np.concatenate(t_parts), np.concatenate(w_parts), np.concatenate(seg_parts)
    sun_start = np.array(starts)
    att = rate_attitudes(t, w, seg)
    sun = propagate(att, seg, sun_start)
    base = sim.sim_params(kind.config(values))
    base = sim.sim_scaled(base, float(rng.uniform(0.85, 1.15)))
    ctx = gap.effect_context(sun, base)
    pairs = [(cat[name], cat[name].sample(rng, base, ctx)) for name in true_effects]
    truth = apply_effects(base, pairs)
    # An Earth albedo turns with the spin as the sun does (core/albedo.py).
    raw = part(kind, MEASUREMENTS).measurement_raw(
        sim.simulate(sun, truth, rng, earth_ref=carried_y_axis(att)))
    bias = rng.uniform(-gyro_bias_rad_s, gyro_bias_rad_s, 3)
    meas = w + bias + rng.normal(0.0, gyro_noise_rad_s, w.shape)
    extra = {c: meas[:, j].copy() for j, c in enumerate(RATE_COLUMNS)}
    ms = MeasurementSet(sensor, t, None, raw, extra=extra,
                        meta={'motion': 'varying spin' if varying else 'constant spin'})
    return ms, truth, pairs, {'sun': sun, 'sun_start': sun_start, 'bias_rad_s': bias,
                              'seg': seg}


def run_truthless_case(sensor: str, values: Mapping[str, Any], true_effects: Sequence[str],
                       n: int, seed: int, varying: bool = False,
                       effect_names: Optional[Sequence[str]] = None) -> Dict[str, Any]:
    """Simulate and diagnose one truthless spin; returns truth, prediction and verdict.

    A set the diagnosis refuses (SunSensorError) is predicted :data:`FAILED`, its verdict
    the error.

    The gyro noise of the run is drawn within :data:`GYRO_NOISE_RANGE` times
    :data:`GYRO_NOISE_RAD_S` (its bias within +-:data:`GYRO_BIAS_RAD_S`).
    """
    rng = np.random.default_rng(seed)
    noise = GYRO_NOISE_RAD_S * float(rng.uniform(*GYRO_NOISE_RANGE))
    ms, _, pairs, motion = simulate_spin(sensor, values, true_effects, n, rng, varying,
                                         gyro_noise_rad_s=noise)
    try:
        rep = diagnose(ms, values, seed=seed, localise_gap=False, effect_names=effect_names)
    except SunSensorError as exc:
        # A set the diagnosis refuses is a miss of the validation, not its end.
        return {'sensor': sensor, 'true': list(true_effects), 'predicted': FAILED,
                'equivalent': [], 'selected': [], 'verdict': f'failed: {exc}', 'shrink_pct': 0.0,
                'oracle_shrink_pct': 0.0, 'unobservable': [], 'varying': bool(varying),
                'seed': int(seed), 'gyro_noise_rad_s': noise,
                'gyro_bias_rad_s': [float(b) for b in motion['bias_rad_s']],
                'true_params': {e.name: e.describe(th) for e, th in pairs},
                'fitted_params': {}, 'oracle_observable': True}
    top = rep['effects'][0]['name'] if rep['significant_gap'] and rep['effects'] else NONE
    if rep['significant_gap'] and not rep['selected']['effects']:
        top = 'unexplained'
    hidden = sorted(rep['truthless']['unobservable'])
    return {'sensor': sensor, 'true': list(true_effects), 'predicted': top,
            'equivalent': list(rep['effects'][0].get('equivalent_to', []))
            if top not in (NONE, 'unexplained') else [],
            'selected': rep['selected']['effects'], 'verdict': rep['verdict'],
            'shrink_pct': 0.0, 'oracle_shrink_pct': 0.0, 'unobservable': hidden,
            'varying': bool(varying), 'seed': int(seed),
            'gyro_noise_rad_s': noise,
            'gyro_bias_rad_s': [float(b) for b in motion['bias_rad_s']],
            'true_params': {e.name: e.describe(th) for e, th in pairs},
            'fitted_params': rep['selected']['params'],
            'oracle_observable': not any(e in hidden for e in true_effects)}


def truthless_cases(names: Sequence[str], runs: int, clean_runs: int, seed: int = 0
                    ) -> List[Tuple[List[str], int, bool]]:
    """Return the runs ``(withheld effects, seed, varying)`` of a truthless validation.

    ``clean_runs`` effect-free runs (seeds ``seed + 1000 r``), then ``runs`` rounds of the
    effects ``names`` (seeds ``seed + 1000 k + 1``, distinct from the effect-free ones, so
    a validation split over processes by ``runs`` / ``clean_runs`` draws the same sets).
    Constant and varying rates alternate along each round and between rounds, so every
    effect gets both kinds of motion from two rounds on.
    """
    cases = [([], seed + 1000 * r, bool(r % 2)) for r in range(clean_runs)]
    for r in range(runs):
        for i, name in enumerate(names):
            cases.append(([name], seed + 1000 * (r * len(names) + i) + 1, bool((r + i) % 2)))
    return cases


def run_truthless_validation(sensor: str, runs: int, seed: int = 0, n_samples: int = 900,
                             values: Optional[Mapping[str, Any]] = None,
                             effect_names: Optional[Sequence[str]] = None,
                             progress: bool = True, clean_runs: Optional[int] = None,
                             on_record: Optional[Callable[[Dict[str, Any]], None]] = None
                             ) -> Dict[str, Any]:
    """Run ``runs`` truthless spins per catalogue effect and ``clean_runs`` effect-free ones.

    ``clean_runs`` defaults to ``runs``; the runs are :func:`truthless_cases`. Returns the
    summary of :func:`sun_sensor_ros.gap.validate.summarise` plus ``unobservable`` (effect
    -> runs in which the diagnosis found it unobservable), ``records`` (every run) and
    ``top1_rate_observable`` over the runs whose withheld effect was observable.
    ``on_record`` gets each run's record as soon as it is done (a long validation keeps
    what it ran when it is stopped).
    """
    from tqdm import tqdm
    if values is None:
        values = default_values(sensor)
    catalogue = part(get_kind(sensor), GAP).effects()
    names = list(catalogue) if effect_names is None else list(effect_names)
    cases = truthless_cases(names, runs, runs if clean_runs is None else clean_runs, seed)
    records = []
    for true, s, varying in tqdm(cases, desc=f'validate {sensor} truthless',
                                 disable=not progress, leave=False):
        records.append(run_truthless_case(sensor, values, true, n_samples, s, varying,
                                          effect_names))
        if on_record is not None:
            on_record(records[-1])
    out = summarise(sensor, names, records, bars=TRUTHLESS_BARS)
    hidden: Dict[str, int] = {}
    for r in records:
        for e in r['unobservable']:
            hidden[e] = hidden.get(e, 0) + 1
    out['unobservable'] = hidden
    out['records'] = records
    out['truthless'] = True
    return out
