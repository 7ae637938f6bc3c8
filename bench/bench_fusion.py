# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Body-frame fusion benchmark (issue #25): the simulated tumbling spacecraft's bars.

Run alone with ``.venv/bin/python bench/bench_fusion.py`` or through ``bench/run.py --only
fusion``. Six CSS faces at 1 % noise with 30 % Earth albedo, the quadrant on +X, the array
on +Y, a gyro, eclipses (:mod:`sun_sensor_ros.core.fusion.spacecraft`): validity over the
sphere outside eclipse, the CSS alone with and without the Earth direction, the fused
error where the quadrant sees the sun against the quadrant's alone, the handover jumps, a
5 deg bias and a stuck reading on each sensor, the relative mounting from 1,000
overlapping samples, and the fusion core's time per fused sample.
"""

import math
import time
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from sun_sensor_ros.core.frames import angular_error_deg
from sun_sensor_ros.core.fusion import FusionConfig, FusionCore
from sun_sensor_ros.core.fusion.mounting import relative_mounting
from sun_sensor_ros.core.fusion.spacecraft import (default_sensors, fuse_run, MountedSensor,
                                                   simulate_sensors, Trajectory, tumble,
                                                   with_fault)

SENSORS = default_sensors(albedo=0.3)


def _core(names: Sequence[str]) -> FusionCore:
    values = {'sensors': list(names)}
    values.update({f'{s.name}.mounting.rpy_deg': list(s.rpy_deg) for s in SENSORS
                   if s.name in names})
    return FusionCore(FusionConfig.from_params(values))


def _errors(out: list, sun: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    valid = np.array([o.valid for o in out])
    vec = np.array([o.vector for o in out])
    sig = np.array([o.sigma_deg for o in out])
    err = np.full(len(out), np.nan)
    err[valid] = angular_error_deg(vec[valid], sun[valid])
    return valid, err, sig


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(x ** 2))) if len(x) else math.nan


def _sphere_validity() -> None:
    rng = np.random.default_rng(5)
    sun, earth = rng.normal(size=(20000, 3)), rng.normal(size=(20000, 3))
    sun /= np.linalg.norm(sun, axis=1, keepdims=True)
    earth /= np.linalg.norm(earth, axis=1, keepdims=True)
    keep = angular_error_deg(sun, earth) > 72.0
    n = int(keep.sum())
    traj = Trajectory(np.arange(n) * 10.0, sun[keep], earth[keep], np.ones(n, bool),
                      np.zeros((n, 3)), np.zeros((n, 3)))
    valid, err, sig = _errors(fuse_run(_core([s.name for s in SENSORS]), traj,
                                       simulate_sensors(traj, SENSORS, rng), gyro=False),
                              traj.sun)
    print(f'Sphere, {n} directions outside eclipse (Earth known): valid '
          f'{100 * valid.mean():.2f} % (bar 100 %), RMS {_rms(err[valid]):.3f} deg, max '
          f'error / sigma {np.nanmax(err / sig):.2f}')


def _css_alone(traj: Trajectory, res: Dict) -> None:
    print('\nCSS alone along the tumble (outside eclipse):')
    print(f'  {"Earth direction":<16s} {"valid":>7s} {"RMS deg":>8s} {"sigma RMS":>10s} '
          f'{"max err/sig":>11s}')
    for known in (True, False):
        dec = res if known else simulate_sensors(traj, SENSORS[:1], np.random.default_rng(2),
                                                 earth_known=False)
        valid, err, sig = _errors(fuse_run(_core(['css']), traj, {'css': dec['css']}),
                                  traj.sun)
        ok = valid & traj.lit
        print(f'  {"given" if known else "not given":<16s} '
              f'{100 * ok.sum() / traj.lit.sum():6.1f}% {_rms(err[ok]):8.3f} '
              f'{_rms(sig[ok]):10.3f} {np.max(err[ok] / sig[ok]):11.2f}')
    print('  bar: <= 1.0 deg RMS with the Earth direction given')


def _passes() -> Tuple[Trajectory, Dict]:
    traj = tumble(9000, rate_deg_s=2.0, mean_tilt_deg=0.0, nod_deg=7.0, sun_start=[1, 0, 0],
                  precession_deg_s=2.0, seed=3)
    return traj, simulate_sensors(traj, SENSORS, np.random.default_rng(4))


def _fine(traj: Trajectory, res: Dict) -> None:
    names = [s.name for s in SENSORS]
    out = fuse_run(_core(names), traj, res)
    fused = _errors(out, traj.sun)[1]
    alone = _errors(fuse_run(_core(['quadrant']), traj, {'quadrant': res['quadrant']}),
                    traj.sun)[1]
    q = res['quadrant'].valid
    print(f'\nWhere the quadrant sees the sun ({int(q.sum())} samples): fused RMS '
          f'{_rms(fused[q]):.4f} deg, quadrant alone {_rms(alone[q]):.4f} deg, ratio '
          f'{_rms(fused[q]) / _rms(alone[q]):.4f} (bar <= 1.05)')
    jumps = [angular_error_deg(out[k - 1].vector[None], out[k].vector[None])[0]
             / max(out[k - 1].sigma_deg, out[k].sigma_deg)
             for k in range(1, len(q)) if q[k] != q[k - 1]]
    print(f'Handover fine <-> coarse: {len(jumps)} handovers, largest jump '
          f'{max(jumps):.2f} fused sigma (the larger of the two sides; bar 3)')


def _onset(valid: np.ndarray, margin: int = 5) -> int:
    return next(k for k in range(20 + margin, len(valid) - 3 * margin)
                if valid[k - margin:k + 3 * margin].all())


def _faults(traj: Trajectory, res: Dict) -> None:
    names = [s.name for s in SENSORS]
    print('\nFaults (from a sample where the sensor and the CSS see the sun; with the gyro):')
    print(f'  {"sensor":<9s} {"fault":<6s} {"out after":>10s} {"worst err/bar":>14s} '
          f'{"outputs over bar":>17s}')
    for name in names:
        for fault in ('bias', 'stuck'):
            start = _onset(res[name].valid & res['css'].valid)
            faulty = dict(res)
            faulty[name] = with_fault(res[name], fault, start, bias_deg=5.0)
            out = fuse_run(_core(names), traj, faulty)
            valid, err, sig = _errors(out, traj.sun)
            bar = np.maximum(0.5, 5.0 * sig)
            mount = next(s for s in SENSORS if s.name == name).matrix
            own = angular_error_deg(faulty[name].vector, traj.sun @ mount)
            beyond = start + int(np.argmax(own[start:] > 3.0 * faulty[name].sigma_deg[start:]))
            first = next((k for k in range(start, len(out)) if name in out[k].excluded), None)
            delay = f'{first - beyond:+d} smp' if first is not None else 'never'
            print(f'  {name:<9s} {fault:<6s} {delay:>10s} {np.nanmax(err / bar):14.2f} '
                  f'{int(np.sum(err[valid] > bar[valid])):>10d} / {int(valid.sum())}')
    print('  out after: samples from the first with the sensor beyond 3 of its sigma '
          '(bar <= +1); bar: max(0.5 deg, 5 sigma)')


def _mounting() -> None:
    quad = MountedSensor('quadrant', 'quadrant', (0.0, 90.0, 0.0))
    arr = MountedSensor('array', 'array', (0.3, 90.2, -0.4))
    rng = np.random.default_rng(1)
    off = np.radians(rng.uniform(-4.0, 4.0, (1000, 2)))
    sun = np.column_stack([np.ones(1000), np.tan(off[:, 0]), np.tan(off[:, 1])])
    sun /= np.linalg.norm(sun, axis=1, keepdims=True)
    traj = Trajectory(np.arange(1000) * 0.1, sun, -sun, np.ones(1000, bool),
                      np.zeros((1000, 3)), np.zeros((1000, 3)))
    res = simulate_sensors(traj, (quad, arr), rng)
    fit = relative_mounting(res['quadrant'].vector, res['quadrant'].sigma_deg,
                            res['array'].vector, res['array'].sigma_deg)
    err = fit.rotation @ (quad.matrix.T @ arr.matrix).T
    err_deg = math.degrees(math.acos(min(1.0, (np.trace(err) - 1.0) / 2.0)))
    print(f'\nRelative mounting, quadrant and array on +X, {fit.pairs} overlapping samples: '
          f'error {err_deg:.4f} deg (bar 0.05), stated 1-sigma '
          f"{', '.join(f'{s:.4f}' for s in fit.sigma_deg)} deg, chi2/dof "
          f'{fit.chi2_per_dof:.2f}')


def _speed(traj: Trajectory, res: Dict) -> None:
    names = [s.name for s in SENSORS]
    core = _core(names)
    t0 = time.perf_counter()
    fuse_run(core, Trajectory(traj.t_s[:2000], traj.sun[:2000], traj.earth[:2000],
                              traj.lit[:2000], traj.w_true[:2000], traj.w_gyro[:2000]),
             {n: type(r)(r.vector[:2000], r.flags[:2000], r.sigma_deg[:2000], {})
              for n, r in res.items()})
    per = (time.perf_counter() - t0) / 2000
    print(f'\nFusion core: {1e3 * per:.3f} ms per fused sample of 3 sensors with the gyro '
          f'(3 sample inputs and 1 rate: {4 / per:.0f} inputs/s on one core)')


def main(argv: Optional[List[str]] = None) -> int:
    """Print the fusion tables; returns 0."""
    _sphere_validity()
    traj = tumble(6000, orbit_period_s=1500.0, seed=1)
    res = simulate_sensors(traj, SENSORS, np.random.default_rng(2))
    valid, err, sig = _errors(fuse_run(_core([s.name for s in SENSORS]), traj, res), traj.sun)
    print(f'Tumble ({len(traj.t_s)} samples, {100 * (~traj.lit).mean():.0f} % in eclipse): '
          f'valid outside eclipse {100 * valid[traj.lit].mean():.2f} %, RMS '
          f'{_rms(err[valid & traj.lit]):.3f} deg, max error / sigma {np.nanmax(err / sig):.2f}')
    _css_alone(traj, res)
    ptraj, pres = _passes()
    _fine(ptraj, pres)
    _faults(ptraj, pres)
    _mounting()
    _speed(ptraj, pres)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
