# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Model-class benchmark: the default fit beside the true model and the best regression.

Run alone with ``.venv/bin/python bench/bench_models.py`` or through ``bench/run.py
--only models``. For each simulated sensor class (issue #13), on a random 25 % held out:
the held-out RMS of the default ``fit`` (every candidate class, the lowest held-out error
wins), of the true model (the simulator's own inverse: the HORYU-IV decoder given the true
parameters; for the cosine-diode sensor the exact least-squares inverse of its four
normals), and of the regression candidate fitted to the same training samples; the class
chosen; the fit time. Then the time of a default fit on 10,000 samples (bar: 60 s).
"""

import math
import time
from typing import Any, Callable, Dict, Optional, Sequence, Tuple

import numpy as np

from sun_sensor_ros.calibration.common import decode_set, error_stats, load_sensor_params
from sun_sensor_ros.calibration.lab_sensors import (cosine_diodes_light, grid_deg, lab_set,
                                                    psd_light, sweep_deg)
from sun_sensor_ros.calibration.run import calibrate
from sun_sensor_ros.calibration.simdata import make_directions, simulate_set
from sun_sensor_ros.core.frames import angular_error_deg, normalize
from sun_sensor_ros.core.measurements import MeasurementSet

TILT_DEG = 35.0
GAINS = (1.0, 1.05, 0.97, 1.02)
DARK = (900.0, 905.0, 898.0, 902.0)
COUNTS_BASE = {'signal.unit': 'counts', 'signal.full_scale_v': 1023.0, 'signal.adc_bits': 10,
               'signal.polarity': [-1, -1, -1, -1], 'signal.dark_offset_v': list(DARK),
               'signal.noise_sigma_v': 1.0, 'saturation.u_sat_v': 1023.0,
               'saturation.u_max_v': 800.0, 'thresholds.sun_presence_v': 50.0}
PSD_BASE = {'signal.polarity': [-1] * 4, 'signal.dark_offset_v': [3.0] * 4,
            'signal.adc_bits': 0, 'signal.noise_sigma_v': 0.0027,
            'thresholds.sun_presence_v': 0.2}
PSD_H_MM, PSD_HALF_MM, PINCUSHION = 5.0, 2.5, 0.3
Q_EFFECTS = {'noise_sigma_v': 0.0066, 'adc_bits': 12, 'channel_gain': (1.0, 1.02, 0.98, 1.01),
             'dark_offset_v': (0.01, 0.0, 0.02, 0.005), 'pinhole_offset_mm': (0.02, -0.03)}


def _cosine_inverse_rms(ms: MeasurementSet, mask: np.ndarray) -> float:
    """Held-out RMS (deg) of the exact inverse of the cosine-diode model (its true model)."""
    t = math.radians(TILT_DEG)
    az = np.radians([135.0, 45.0, -45.0, -135.0])
    normals = np.stack([np.sin(t) * np.cos(az), np.sin(t) * np.sin(az),
                        np.full(4, np.cos(t))], axis=1) * np.asarray(GAINS)[:, None]
    light = -(ms.raw - np.asarray(DARK)[None, :])
    v = normalize(light @ np.linalg.pinv(normals).T)
    return float(np.sqrt(np.mean(angular_error_deg(v[mask], ms.sun[mask]) ** 2)))


def _psd_inverse_rms(lateral: str) -> Callable[[MeasurementSet, np.ndarray], float]:
    """Return the held-out RMS (deg) of the exact PSD inverse (its true model)."""
    def rms(ms: MeasurementSet, mask: np.ndarray) -> float:
        cur = -(ms.raw[mask] - 3.0)
        xm = (cur[:, 1] - cur[:, 0]) / (cur[:, 1] + cur[:, 0])
        ym = (cur[:, 3] - cur[:, 2]) / (cur[:, 3] + cur[:, 2])
        xi, eta = xm.copy(), ym.copy()
        if lateral == 'tetra':       # undo the pincushion by fixed-point iteration
            for _ in range(50):
                xi = xm / (1.0 - PINCUSHION * eta ** 2)
                eta = ym / (1.0 - PINCUSHION * xi ** 2)
        v = normalize(np.stack([-xi * PSD_HALF_MM, -eta * PSD_HALF_MM,
                                np.full(xi.shape, PSD_H_MM)], axis=1))
        return float(np.sqrt(np.mean(angular_error_deg(v, ms.sun[mask]) ** 2)))
    return rms


def _horyu_cases() -> Tuple[Dict[str, Any], Callable[[MeasurementSet, np.ndarray], float]]:
    base, _ = load_sensor_params(None, 'quadrant')
    truth = dict(base, **{'geometry.pinhole_offset_x_mm': 0.02,
                          'geometry.pinhole_offset_y_mm': -0.03,
                          'signal.channel_gain': list(Q_EFFECTS['channel_gain']),
                          'signal.dark_offset_v': list(Q_EFFECTS['dark_offset_v'])})

    def true_rms(ms: MeasurementSet, mask: np.ndarray) -> float:
        return error_stats(ms, decode_set(ms, truth), mask).rms
    return base, true_rms


def _row(name: str, ms: MeasurementSet, base: Dict[str, Any],
         true_rms: Callable[[MeasurementSet, np.ndarray], float]) -> None:
    t0 = time.perf_counter()
    res = calibrate(ms, base, holdout_fraction=0.25, seed=1)
    dt = time.perf_counter() - t0
    rows = {r['model']: r for r in res.candidates}
    chosen = next((m for m, r in rows.items() if r['chosen']), '?')
    reg = rows.get(f'{ms.sensor}/regression', {}).get('holdout') or {}
    print(f'{name:44s} {res.holdout.rms:8.4f} {true_rms(ms, res.holdout_mask):8.4f} '
          f'{reg.get("rms") or math.nan:8.4f} {chosen:>19s} '
          f'{100 * res.holdout.valid_fraction:6.1f}% {dt:6.1f}')


def model_classes() -> None:
    """Print the per-class table."""
    print('held-out RMS (deg): default fit, true model, best regression (same training '
          'samples); class chosen; valid; fit s')
    print(f'{"class":44s} {"default":>8s} {"true":>8s} {"regr.":>8s} {"chosen":>19s} '
          f'{"valid":>7s} {"fit s":>6s}')
    base, true_rms = _horyu_cases()
    ms = simulate_set('quadrant', make_directions('grid', 4.5, 0.25, seed=3, jitter=True),
                      base, Q_EFFECTS, seed=3)
    _row('HORYU-IV pinhole quadrant, grid +-4.5 deg', ms, base, true_rms)
    counts, _ = load_sensor_params(None, 'quadrant', COUNTS_BASE)

    def light(s: np.ndarray) -> np.ndarray:
        return cosine_diodes_light(s, TILT_DEG, GAINS)
    for label, ang, lamps in (
            ('cosine diodes, inverting, counts, sweep +-35', sweep_deg(35.0, 0.1), (1.0,)),
            ('  same, 3 sweeps at 1x, 2x, 3x lamp', sweep_deg(35.0, 0.1), (1.0, 2.0, 3.0)),
            ('cosine diodes, inverting, counts, grid +-20', grid_deg(20.0, 0.5), (1.0,))):
        ms = lab_set(ang, light, 250.0 / max(lamps), DARK, (-1,) * 4, 1.0, 10, 1023.0, 7,
                     lamps)
        _row(label, ms, counts, _cosine_inverse_rms)
    psd, _ = load_sensor_params(None, 'quadrant', PSD_BASE)
    for lateral in ('duo', 'tetra'):
        ms = lab_set(grid_deg(20.0, 0.5), lambda s: psd_light(
            s, lateral, PSD_H_MM, PSD_HALF_MM, PINCUSHION), 2.0, (3.0,) * 4, (-1,) * 4,
            0.0027, 0, 3.3, 9)
        _row(f'PSD {lateral}-lateral, inverting, V, grid +-20', ms, psd,
             _psd_inverse_rms(lateral))
    print('(true model: the simulator inverted exactly; a single-axis sweep spreads its noise '
          'into the unswept axis, which the regression knows is constant)')


def fit_time_10k() -> None:
    """Print the time of a default fit on 10,000 samples of each class."""
    base, _ = _horyu_cases()
    counts, _ = load_sensor_params(None, 'quadrant', COUNTS_BASE)
    cases = (
        ('HORYU-IV quadrant, random +-4.5 deg', simulate_set(
            'quadrant', make_directions('random', 4.5, samples=10000, seed=4), base,
            Q_EFFECTS, seed=4), base),
        ('cosine diodes, grid +-20 deg', lab_set(
            grid_deg(20.0, 0.4)[:10000], lambda s: cosine_diodes_light(s, TILT_DEG, GAINS),
            250.0, DARK, (-1,) * 4, 1.0, 10, 1023.0, 8), counts))
    print('\ndefault fit on 10,000 samples (bar 60 s)')
    for name, ms, b in cases:
        t0 = time.perf_counter()
        res = calibrate(ms, b, holdout_fraction=0.25, seed=1)
        dt = time.perf_counter() - t0
        chosen = next((r['model'] for r in res.candidates if r['chosen']), '?')
        print(f'{name:44s} {len(ms):6d} samples {dt:6.1f} s (chose {chosen}, held-out RMS '
              f'{res.holdout.rms:.4f} deg)')


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Print the model-class tables."""
    model_classes()
    fit_time_10k()
    return 0


if __name__ == '__main__':
    main()
