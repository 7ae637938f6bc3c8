# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Tracking benchmark (issue 24): the filter beside the memoryless decoder and the bound.

Simulated slow paths (0.5 deg/s sweeps at 100 Hz, quadrant noise 0.2 % FS, gyro noise
0.005 deg/s/sqrt(Hz), bias (0.05, -0.03, 0.04) deg/s) through the shipped YAMLs, each run
as the node runs it (:func:`sun_sensor_ros.core.tracking.scenarios.run_case`): the
memoryless decoder's rows, ``sun_vector`` (the same rows plus the TRACKED samples) and
``filtered/sun_vector``. Tables:

* quadrant sweeps over the +-5 deg square (lines 0.5 deg apart): valid fraction over the
  square, RMS inside +-4.5 deg beside the single-sample Cramer-Rao bound, NEES;
* array (1 bit) sweeps along the diagonals over +-14 deg: RMS per axis, NEES;
* re-acquisition after a 60 s eclipse; paths that leave the field and come back, and
  10 deg/s slews (a gyro that sees them, one that misses them, none): outputs wrong by
  more than max(0.5 deg, 5 sigma), resets;
* the per-message cost of the node's message path with tracking off and on.

Run standalone (``python bench/bench_tracking.py``, ``--quick`` for shorter paths) or
from bench/run.py (``--only tracking``).
"""

import argparse
import os
import sys
import time
from typing import List, Optional, Sequence, Tuple

import numpy as np

if __package__ in (None, ''):
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from sun_sensor_ros.calibration.common import load_sensor_params  # noqa: E402
from sun_sensor_ros.core.flags import Flag  # noqa: E402
from sun_sensor_ros.core.parts import part, SIMULATION  # noqa: E402
from sun_sensor_ros.core.quadrant.sim import quadrant_crb_deg  # noqa: E402
from sun_sensor_ros.core.registry import get_kind  # noqa: E402
from sun_sensor_ros.core.tracking import scenarios as sc  # noqa: E402
from sun_sensor_ros.core.tracking.paths import raster  # noqa: E402
from sun_sensor_ros.core.tracking.scoring import axis_errors_deg  # noqa: E402

__all__ = ['main']

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SEED = 20260424
Check = Tuple[str, bool, str]


def _shipped(name: str, yaml: str):
    kind = get_kind(name)
    values, _ = load_sensor_params(os.path.join(ROOT, 'config', yaml), name)
    return kind, kind.config(values)


def _quadrant_table(checks: List[Check], spacing_deg: float) -> None:
    kind, cfg = _shipped('quadrant', 'horyu4_quadrant.yaml')
    print('Quadrant (HORYU-IV), sweeps along X over +-5 deg, lines '
          f'{spacing_deg} deg apart, 0.5 deg/s, 100 Hz, 0.2 % FS:')
    print(f'  {"gyro":<8s} {"rows":>16s} {"valid +-5":>10s} {"RMS +-4.5":>10s} '
          f'{"/ bound":>8s} {"NEES/2":>7s} {"wrong":>6s}')
    for gyro in (True, False):
        t0 = time.perf_counter()
        r = sc.run_case(kind, cfg, raster(5.0, spacing_deg), SEED, gyro=gyro)
        dt = time.perf_counter() - t0
        ang = r.path.angles_deg
        square = (np.abs(ang) <= 5.0).all(axis=1)
        inner = (np.abs(ang) <= 4.5).all(axis=1)
        rows = np.flatnonzero(inner)[::50]
        sim = part(kind, SIMULATION).sim_params(cfg)
        bound = float(np.sqrt(np.mean(quadrant_crb_deg(r.path.sun[rows], sim) ** 2)))
        wm, wf = r.wrong_counts()
        tracked = (r.measurement.flags & int(Flag.TRACKED)) != 0
        nees = r.nees_ratio()
        g = 'yes' if gyro else 'no'
        for name, rows_, wrong in (('memoryless', r.memoryless, ''),
                                   ('sun_vector', r.measurement, wm),
                                   ('filtered', r.filtered, wf)):
            v = rows_.valid[square].mean()
            rms = r.rms_deg(name if name != 'sun_vector' else 'measurement', inner)
            ne = f'{nees:7.3f}' if name == 'filtered' else ' ' * 7
            print(f'  {g:<8s} {name:>16s} {100 * v:9.2f}% {rms:10.4f} {rms / bound:8.2f} '
                  f'{ne} {wrong!s:>6s}')
        print(f'  {"":<8s} {"bound (CRB)":>16s} {"":>10s} {bound:10.4f}   '
              f'({tracked.sum()} TRACKED of {square.sum()} samples in the square, '
              f'{len(r.path)} samples tracked in {dt:.1f} s with the simulation)')
        filt_v = r.measurement.valid[square].mean()
        filt_rms = r.rms_deg('filtered', inner)
        if gyro:
            checks.append(('quadrant sun_vector valid over +-5 deg >= 99 % (gyro)',
                           filt_v >= 0.99, f'{100 * filt_v:.2f} %'))
            checks.append(('quadrant filtered RMS +-4.5 deg <= 0.5x bound (gyro)',
                           filt_rms <= 0.5 * bound, f'{filt_rms / bound:.2f}x'))
        else:
            print(f'  (without a gyro: sun_vector valid {100 * filt_v:.2f} % over the '
                  'square; the constant-rate prediction is wider, so fewer edge samples '
                  'pass the margin the prediction must keep from the edge)')
            checks.append(('quadrant filtered RMS +-4.5 deg <= 0.5x bound (no gyro)',
                           filt_rms <= 0.5 * bound, f'{filt_rms / bound:.2f}x'))
        checks.append((f'quadrant NEES/2 in 0.7-1.4 ({"gyro" if gyro else "no gyro"})',
                       0.7 <= nees <= 1.4, f'{nees:.3f}'))
        checks.append((f'quadrant sweeps: no wrong output ({"gyro" if gyro else "no gyro"})',
                       wm == 0 and wf == 0, f'{wm} sun_vector, {wf} filtered'))


def _array_table(checks: List[Check], half_deg: float) -> None:
    kind, cfg = _shipped('array', 'descent_array.yaml')
    print(f'\nArray (DESCENT, 1 bit), sweeps along the diagonals over +-{half_deg:g} deg, '
          '0.5 deg/s, 100 Hz:')
    print(f'  {"gyro":<8s} {"rows":>12s} {"RMS x":>8s} {"RMS y":>8s} {"valid":>8s} '
          f'{"NEES/2":>7s} {"wrong":>6s}')
    for gyro in (True, False):
        r = sc.run_case(kind, cfg, sc.diagonal_sweeps(half_deg, 4.0), SEED + 1, gyro=gyro)
        wm, wf = r.wrong_counts()
        nees = r.nees_ratio()
        g = 'yes' if gyro else 'no'
        for name, rows in (('memoryless', r.memoryless), ('filtered', r.filtered)):
            v = rows.valid
            rms = np.sqrt(np.mean(axis_errors_deg(rows.vector[v], r.path.sun[v]) ** 2,
                                  axis=0))
            ne = f'{nees:7.3f}' if name == 'filtered' else ' ' * 7
            print(f'  {g:<8s} {name:>12s} {rms[0]:8.4f} {rms[1]:8.4f} {100 * v.mean():7.2f}% '
                  f'{ne} {wf if name == "filtered" else wm:>6d}')
            if name == 'filtered':
                worst = float(rms.max())
                label = 'gyro' if gyro else 'no gyro'
                checks.append((f'array 1-bit filtered <= 0.02 deg per axis ({label})',
                               worst <= 0.02, f'{worst:.4f} deg'))
                checks.append((f'array NEES/2 in 0.7-1.4 ({label})', 0.7 <= nees <= 1.4,
                               f'{nees:.3f}'))


def _robustness_table(checks: List[Check]) -> None:
    kind, cfg = _shipped('quadrant', 'horyu4_quadrant.yaml')
    print('\nQuadrant, honest in every phase: "wrong" = valid outputs with error > '
          'max(0.5 deg, 5 sigma):')
    print(f'  {"case":<40s} {"samples":>8s} {"wrong sv":>9s} {"wrong filt":>10s} '
          f'{"resets":>7s} {"re-acq":>7s}')
    eclipse, back = sc.eclipse_path(60.0)
    slew, window = sc.slew_path()
    cases = (('60 s eclipse, gyro', eclipse, True, None),
             ('60 s eclipse, no gyro', eclipse, False, None),
             ('leave and re-enter the field, gyro', sc.excursion_path(), True, None),
             ('leave and re-enter the field, no gyro', sc.excursion_path(), False, None),
             ('10 deg/s slews, gyro sees them', slew, True, None),
             ('10 deg/s slews, gyro misses them', slew, True, window),
             ('10 deg/s slews, no gyro', slew, False, None))
    for k, (name, path, gyro, blind) in enumerate(cases):
        r = sc.run_case(kind, cfg, path, SEED + 10 + k, gyro=gyro, blind_s=blind)
        wm, wf = r.wrong_counts()
        reacq = str(r.reacquired_after(back)) if path is eclipse else ''
        print(f'  {name:<40s} {len(path):8d} {wm:9d} {wf:10d} {r.tracker.resets:7d} '
              f'{reacq:>7s}')
        checks.append((f'no wrong output: {name}', wm == 0 and wf == 0,
                       f'{wm} sun_vector, {wf} filtered'))
        if path is eclipse:
            n = r.reacquired_after(back)
            checks.append((f're-acquisition <= 10 samples after a 60 s eclipse '
                           f'({"gyro" if gyro else "no gyro"})', n <= 10, f'{n} samples'))


def _cost_table(checks: List[Check], n: int) -> None:
    """Per-message cost of the node's message path (one raw CDR message), tracking off / on.

    The in-process part of the node's latency at 1 kHz (the node_latency section measures
    the whole node; it was not rerun with tracking here).
    """
    from sun_sensor_ros.core.tracking.paths import gyro_samples, make_path, sensor_samples
    from sun_sensor_ros.io.cdr import encode_image
    from sun_sensor_ros.pipeline.serialized import build_pipeline
    yaml = os.path.join(ROOT, 'config', 'horyu4_quadrant.yaml')
    base = build_pipeline('quadrant', yaml)
    # 2 deg/s from 3.5 deg: the sun reaches the fine-field edge, where samples are resolved
    path = make_path((3.5, 0.0), [((5.0, 0.3), 2.0)], rate_hz=1000.0, oversample=2)
    rng = np.random.default_rng(SEED)
    raw, _ = sensor_samples(base.kind, base.cfg, path, rng)
    g_t, g_w = gyro_samples(path, sc.GYRO_NOISE_DEG_S_RT_HZ, sc.GYRO_BIAS_DEG_S, rng)
    values, encoding = base.kind.to_images(raw, base.cfg)
    msgs = []
    for i, t in enumerate(path.stamps_ns[:n].tolist()):
        img = values[i].astype('<f4')
        msgs.append(encode_image(t // 10**9, t % 10**9, 'q', 2, 2, encoding, 8, img.tobytes()))
    print(f'\nPer-message cost of the message path (quadrant, one raw message per call, 1 kHz '
          f'path to the fine-field edge, {len(msgs)} messages; ms):')
    print(f'  {"tracking":<26s} {"p50":>8s} {"p99":>8s} {"max":>8s} {"CPU p50":>8s} '
          f'{"CPU p99":>8s}   (wall time includes the other jobs of a shared machine)')
    for label, over in (('off', {}), ('on, gyro at 1 kHz', {'tracking.enabled': True})):
        pipe = build_pipeline('quadrant', yaml, overrides=over)
        times, cpu = [], []
        for i, m in enumerate(msgs):
            t0, c0 = time.perf_counter(), time.thread_time()
            if over:
                pipe.add_gyro(g_t[i:i + 1], g_w[i:i + 1])
            pipe.run([m])
            times.append(1e3 * (time.perf_counter() - t0))
            cpu.append(1e3 * (time.thread_time() - c0))
        tt = np.array(times[50:])              # after the first calls (caches, compile)
        cc = np.array(cpu[50:])
        p50, p99 = np.percentile(tt, [50, 99])
        c50, c99 = np.percentile(cc, [50, 99])
        print(f'  {label:<26s} {p50:8.3f} {p99:8.3f} {tt.max():8.3f} {c50:8.3f} {c99:8.3f}')
        if over:
            resolved = pipe.tracking.tracker.counters.resolved
            print(f'  ({resolved} samples resolved against the prediction)')
            checks.append(('message path with tracking, CPU p99 per message < 1 ms (of the '
                           "node's 2 ms)", c99 < 1.0, f'{c99:.3f} ms'))


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Print the tables and the checks; return 0."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--quick', action='store_true', help='shorter paths')
    args = parser.parse_args(argv if argv is not None else [])
    checks: List[Check] = []
    _quadrant_table(checks, 1.0 if args.quick else 0.5)
    _array_table(checks, 10.0 if args.quick else 14.0)
    _robustness_table(checks)
    _cost_table(checks, 2000 if args.quick else 5000)
    print('\nChecks (issue 24):')
    for name, ok, value in checks:
        print(f'  [{"PASS" if ok else "FAIL"}] {name}: {value}')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
