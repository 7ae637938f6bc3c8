# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Sensors that are not ours: the no-flag fit beside the anchor and the true class.

Run alone with ``.venv/bin/python bench/bench_foreign.py`` or through ``bench/run.py``.
Prints, for every practice set in ``../shared/foreign`` (``$FOREIGN_SETS``): the held-out
RMS and valid share of ``fit --sensor quadrant --data TRAIN`` with no other flag, the
anchor (an engineer's 2-D polynomial with the front end known), the fit forced to the
set's true class where the package has it, and the fit's wall time; then the wall time of
a default fit on 10,000 samples of the HORYU-IV simulator (bar: 60 s).
"""

import argparse
import json
import os
from pathlib import Path
import sys
import tempfile
import time
from typing import Optional, Sequence

import numpy as np

from sun_sensor_ros.cli import calibrate as cli
from sun_sensor_ros.core.frames import angles_to_vector
from sun_sensor_ros.core.measurements import MeasurementSet
from sun_sensor_ros.core.params import resolve_params
from sun_sensor_ros.core.parts import part, SIMULATION
from sun_sensor_ros.core.registry import get_kind
from sun_sensor_ros.io.measurements import write_measurements_csv

SETS = Path(os.environ.get('FOREIGN_SETS', Path(__file__).resolve().parents[2] / 'shared'
                           / 'foreign'))
#: The model each practice set's part is, where the package has its class.
TRUE_MODEL = {'quadrant_inverted_counts': 'quadrant/physical',
              'psd_inverting_volts': 'psd/physical', 'wide_fov_counts': None}
N_TIMED = 10000


def _fit(train: Path, out: Path, *extra: str) -> float:
    t0 = time.perf_counter()
    rc = cli.main(['fit', '--sensor', 'quadrant', '--data', str(train), '--out', str(out),
                   '--no-progress', *extra])
    dt = time.perf_counter() - t0
    return dt if rc == 0 else float('nan')


def _held_out(yaml: Path, test: Path) -> str:
    if not yaml.exists():
        return f"{'-':>9s} {'-':>6s}"
    s = cli.evaluate(str(yaml), str(test))['stats']
    return f"{s['rms']:9.4f} {s['valid_fraction']:6.3f}"


def practice_sets(work: Path) -> None:
    """Print the practice-set table (module docstring)."""
    anchors = SETS / 'anchors.json'
    if not anchors.is_file():
        print(f'\nforeign practice sets: none in {SETS} (skipped)')
        return
    table = json.loads(anchors.read_text())
    print('\nforeign practice sets: no-flag fit (held-out at another lamp intensity) beside '
          'the anchor and the true class')
    print(f"{'set':26s} {'anchor':>8s} {'no-flag':>9s} {'valid':>6s} {'ratio':>6s} "
          f"{'fit s':>6s} | {'true class':18s} {'held-out':>9s} {'valid':>6s}")
    for name, row in table.items():
        train, test = SETS / f'{name}_train.csv', SETS / f'{name}_test.csv'
        y = work / f'{name}.yaml'
        dt = _fit(train, y)
        s = cli.evaluate(str(y), str(test))['stats'] if y.exists() else None
        ratio = s['rms'] / row['anchor_rms_deg'] if s else float('nan')
        line = (f"{name:26s} {row['anchor_rms_deg']:8.4f} "
                + (f"{s['rms']:9.4f} {s['valid_fraction']:6.3f}" if s else f"{'-':>9s} "
                   f"{'-':>6s}") + f' {ratio:6.2f} {dt:6.1f}')
        model = TRUE_MODEL.get(name)
        if model is None:
            line += f" | {'(no kind)':18s} {'-':>9s} {'-':>6s}"
        else:
            yt = work / f'{name}_true.yaml'
            _fit(train, yt, '--model', model)
            line += f' | {model:18s} ' + _held_out(yt, test)
        print(line)


def timed_default_fit(work: Path) -> None:
    """Print the wall time of a default fit on :data:`N_TIMED` simulated samples."""
    kind = get_kind('quadrant')
    values, _ = resolve_params(kind.specs, {})
    rng = np.random.default_rng(7)
    a = np.radians(rng.uniform(-5.0, 5.0, (N_TIMED, 2)))
    sun = angles_to_vector(a[:, 0], a[:, 1])
    sim = part(kind, SIMULATION)
    raw = sim.simulate(sun, sim.sim_params(kind.config(values)), rng)
    data = work / 'horyu_10k.csv'
    write_measurements_csv(data, MeasurementSet('quadrant', 0.01 * np.arange(N_TIMED), sun,
                                                raw))
    _fit(data, work / 'warm.yaml', '--model', 'regression')      # kernels compiled
    dt = _fit(data, work / 'horyu_10k.yaml')
    print(f'\ndefault fit (no flag) of {N_TIMED} HORYU-IV samples: {dt:.1f} s '
          f'(bar: 60 s) {"ok" if dt <= 60.0 else "OVER"}')


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the foreign-sensor benchmark."""
    argparse.ArgumentParser(description=__doc__.splitlines()[0]).parse_args(
        [] if argv is None and __name__ != '__main__' else argv)
    with tempfile.TemporaryDirectory(prefix='bench_foreign_') as d:
        practice_sets(Path(d))
        timed_default_fit(Path(d))
    return 0


if __name__ == '__main__':
    sys.exit(main())
