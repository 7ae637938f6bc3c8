# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""``sun_sensor_gap``: diagnose the sim-to-real gap of a measurement set, or validate it.

Diagnose::

    sun_sensor_gap --params config/horyu4_quadrant.yaml --data measured.csv --report out/
        [--split random|fov|time] [--seed 0] [--test-fraction 0.3] [--effects a,b]
        [--truth-sigma-deg S] [--rates-frame sensor|body]

A truthless set (body rates ``w_x, w_y, w_z`` instead of ``sun_x, sun_y, sun_z``) is
diagnosed with the sun direction and the gyro bias as nuisances (the report says so). It
writes ``out/report.json``, ``out/report.md`` and PNG plots (atomically: all or nothing).
With a folder or a quoted glob of sets as ``--data`` (a fleet, docs/fleet.md) every set is
diagnosed on dask (``--workers N``, ``--scheduler tcp://...``, ``--name-pattern REGEX``)
into ``out/<satellite>/<day...>/`` and ``out/fleet.json``, ``fleet.csv``,
``fleet_trend.png`` are written.

Validate on simulated data whose effect is withheld from the model::

    sun_sensor_gap validate [--sensor KIND [KIND ...] | all] [--runs 3] [--seed 0]
        [--samples 1500] [--pairs 0] [--classes 0] [--truth-sigma-deg 0] [--json F]
        [--truthless [--clean-runs N] [--records F.jsonl]] [--check]

``--truthless`` simulates spins without truth for each kind and checks the issue's bars
(top-1 80 %, no gap 90 %).

Exit status: 0 on success, 2 on bad input (the message names the problem), 1 when
``validate --check`` finds a bar not met; a fleet: 3 when some sets failed (each is a row
of the fleet report, with its error), 130 when interrupted (the report lists what ran).
"""

import argparse
from functools import partial
import json
from pathlib import Path
import sys
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

from sun_sensor_ros.cli.fleet_args import add_fleet_options
from sun_sensor_ros.cli.reference_args import add_truth_sigma_argument, apply_truth_sigma
from sun_sensor_ros.core.errors import SunSensorError
from sun_sensor_ros.core.params import MOUNTING_RPY_DEG
from sun_sensor_ros.core.registry import kind_names

__all__ = ['diagnose_file', 'load_values_for', 'main']


def load_values_for(params_path: str, sensor: str) -> Dict[str, Any]:
    """Resolve the parameters of ``sensor`` from a YAML file as the node would.

    Raises ParameterError when the file has no entry for the sensor's node (for example an
    array YAML given with quadrant data), naming the node and the keys found.
    """
    import yaml
    from sun_sensor_ros.calibration.common import load_sensor_params
    from sun_sensor_ros.core.errors import ParameterError
    from sun_sensor_ros.core.registry import get_kind
    from sun_sensor_ros.io.params import load_params_file
    node = get_kind(sensor).node_name
    flat = load_params_file(params_path, node)
    if not flat:
        try:
            keys = list(yaml.safe_load(Path(params_path).read_text(encoding='utf-8')) or {})
        except Exception:  # noqa: BLE001 - load_params_file already validated the file
            keys = []
        raise ParameterError('params_file', f"'{params_path}' has no parameters for node "
                             f"'{node}' (the data is {sensor} data; top-level keys: "
                             f"{', '.join(map(str, keys)) or 'none'})")
    values, unknown = load_sensor_params(params_path, sensor)
    for name in unknown:
        print(f"warning: '{params_path}': unknown parameter '{name}' ignored", file=sys.stderr)
    return values


def _diagnose_parser() -> argparse.ArgumentParser:
    from sun_sensor_ros.core.rates import RATES_FRAMES
    p = argparse.ArgumentParser(
        prog='sun_sensor_gap',
        description='Diagnose the sim-to-real gap of a measurement set against the nominal '
                    "model of a sensor's parameter YAML (see also: sun_sensor_gap validate).")
    p.add_argument('--params', required=True, help='sensor parameter YAML (as the node loads)')
    p.add_argument('--data', required=True,
                   help='measurement set: CSV or rosbag2; or a folder or quoted glob of them '
                        '(a fleet: each diagnosed on dask, docs/fleet.md)')
    p.add_argument('--report', required=True, help='output folder (replaced atomically)')
    p.add_argument('--split', choices=('random', 'fov', 'time'), default='random',
                   help='how the held-out samples are chosen (default random)')
    p.add_argument('--seed', type=int, default=0, help='seed of the split and subsampling')
    p.add_argument('--test-fraction', type=float, default=0.3,
                   help='held-out fraction, in (0.05, 0.8) (default 0.3)')
    p.add_argument('--effects', default='',
                   help='comma-separated subset of the catalogue (default: all)')
    add_truth_sigma_argument(p)
    p.add_argument('--rates-frame', choices=RATES_FRAMES, default='sensor',
                   help='frame of the body rates of a truthless set (default sensor; body '
                        f'needs the mounting rotation {MOUNTING_RPY_DEG} in --params)')
    p.add_argument('--raw-topic', default=None, help='bag: raw telemetry topic')
    p.add_argument('--truth-topic', default=None, help='bag: truth Vector3Stamped topic')
    p.add_argument('--no-plots', action='store_true', help='skip the PNG plots')
    p.add_argument('--quiet', action='store_true', help='no progress bar, no summary')
    add_fleet_options(p)
    return p


def _validate_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog='sun_sensor_gap validate',
        description='Validate the diagnosis on simulated sets with withheld effects: prints '
                    'the confusion matrix, the top-1 identification rate and the held-out '
                    "shrink beside the oracle's.")
    p.add_argument('--sensor', nargs='+', choices=kind_names() + ('all',), default=['all'],
                   help='sensor kinds to validate (default all)')
    p.add_argument('--runs', type=int, default=3, help='runs per effect and effect-free')
    p.add_argument('--seed', type=int, default=0)
    p.add_argument('--samples', type=int, default=1500, help='samples per simulated set')
    p.add_argument('--pairs', type=int, default=0, help='extra two-effect runs')
    p.add_argument('--classes', type=int, default=0,
                   help='runs per alternative model class of the same sample shape (data '
                        'the nominal class cannot describe; default 0)')
    p.add_argument('--params', action='append', default=[], metavar='KIND=YAML',
                   help="a kind's parameter YAML (default: the shipped one); repeatable")
    p.add_argument('--truth-sigma-deg', type=float, default=0.0,
                   help='simulated reference error (deg per axis; default 0: truth)')
    p.add_argument('--truthless', action='store_true',
                   help='simulate spins without truth (gyro rates with noise and bias) and '
                        'diagnose with the sun as a nuisance (default samples: 900)')
    p.add_argument('--clean-runs', type=int, default=None,
                   help='--truthless: effect-free runs (default: --runs)')
    p.add_argument('--records', default=None,
                   help='--truthless: append each run as a JSON line to this file as it ends')
    p.add_argument('--json', default=None, help='also write the summary as JSON')
    p.add_argument('--check', action='store_true', help='exit 1 if a bar is not met')
    p.add_argument('--quiet', action='store_true', help='no progress bar')
    return p


def diagnose_file(args: argparse.Namespace, data: str, report: str, progress: bool = False
                  ) -> Tuple[Dict[str, Any], Any, Dict[str, Any]]:
    """Diagnose the set ``data`` with the options ``args``, writing the report to ``report``.

    What ``sun_sensor_gap --data DATA --report REPORT`` runs, for one set or for each set
    of a fleet (on a dask worker). Returns ``(report document, measurement set, resolved
    parameter values)``. Raises SunSensorError for bad input (nothing written).
    """
    from sun_sensor_ros.core.errors import CalibrationError
    from sun_sensor_ros.gap.diagnose import diagnose, MIN_SAMPLES
    from sun_sensor_ros.gap.report import write_report
    from sun_sensor_ros.io.measurements import read_measurements
    if not 0.05 < args.test_fraction < 0.8:
        raise CalibrationError(f'--test-fraction: {args.test_fraction} is not in (0.05, 0.8)')
    folder = Path(report)
    if folder.exists() and not folder.is_dir():
        raise CalibrationError(f"--report: '{folder}' exists and is not a folder")
    ms = read_measurements(data, min_samples=MIN_SAMPLES, raw_topic=args.raw_topic,
                           truth_topic=args.truth_topic)
    apply_truth_sigma(ms, args)
    values = load_values_for(args.params, ms.sensor)
    names: Optional[List[str]] = [s.strip() for s in args.effects.split(',') if s.strip()] \
        or None
    rep = diagnose(ms, values, split=args.split, seed=args.seed,
                   test_fraction=args.test_fraction, effect_names=names,
                   progress=progress, rates_frame=getattr(args, 'rates_frame', 'sensor'))
    doc = write_report(rep, folder, plots=not args.no_plots)
    return doc, ms, values


def _run_fleet(args: argparse.Namespace) -> int:
    """Diagnose every set of the folder or glob ``--data`` on dask; write the fleet report."""
    from sun_sensor_ros.fleet import gap_fleet
    summary = gap_fleet(args.data, args.report, partial(diagnose_file, args),
                        name_pattern=args.name_pattern, scheduler=args.scheduler,
                        workers=args.workers, progress=False if args.quiet else None,
                        plot=not args.no_plots)
    if not args.quiet:
        print(summary.text())
    if summary.interrupted:
        return 130
    return 0 if summary.ok else 3


def _run_diagnose(argv: Sequence[str]) -> int:
    args = _diagnose_parser().parse_args(argv)
    from sun_sensor_ros.fleet.discovery import is_fleet_input, MEASUREMENT_SUFFIXES
    if is_fleet_input([args.data], MEASUREMENT_SUFFIXES):
        return _run_fleet(args)
    doc, _, _ = diagnose_file(args, args.data, args.report, progress=not args.quiet)
    report = Path(args.report)
    if not args.quiet:
        b = doc['baseline']
        if 'truthless' in doc:
            tl = doc['truthless']
            print(f"mode: {tl['mode']} ({tl['n_segments']} segment(s)); not observable "
                  'without truth: ' + (', '.join(tl['unobservable']) or 'none'))
        print(f"verdict: {doc['verdict']}")
        print(f"baseline held-out raw RMS {b['raw_rms']:.4g} {doc['raw_unit']}, angle RMS "
              f"{b['angle_rms_deg']:.4g} deg" if b['angle_rms_deg'] is not None else
              f"baseline held-out raw RMS {b['raw_rms']:.4g} {doc['raw_unit']}")
        for e in doc['effects'][:5]:
            h = e['heldout']
            red = h['raw_reduction_pct']
            print(f"  {e['rank']}. {e['name']}: raw RMS -> {h['raw_rms_after']:.4g} "
                  f"({red:.1f}% less), t = {h['loss_t']:.1f}"
                  + (' (significant)' if e['significant'] else '') if red is not None
                  else f"  {e['rank']}. {e['name']}")
        print(f"unexplained fraction: {doc['unexplained_fraction']:.3f}")
        print(f'report: {report}/report.json, report.md')
    return 0


def _validation_sensors(args: argparse.Namespace) -> List[str]:
    """Return the kinds ``--sensor`` names (every kind for 'all'), each once, in order."""
    return list(kind_names()) if 'all' in args.sensor else list(dict.fromkeys(args.sensor))


def _end_validation(args: argparse.Namespace, out: Mapping[str, Any]) -> int:
    """Write ``--json`` (the summary per kind); return 1 if ``--check`` finds a bar unmet."""
    from sun_sensor_ros.gap.report import to_jsonable
    from sun_sensor_ros.io.atomic import atomic_write_text
    if args.json:
        atomic_write_text(args.json, json.dumps(to_jsonable(out), indent=2) + '\n')
    ok = all(all(s['bars_met'].values()) for s in out.values())
    return 1 if (args.check and not ok) else 0


def _run_validate(argv: Sequence[str]) -> int:
    args = _validate_parser().parse_args(argv)
    from sun_sensor_ros.core.errors import CalibrationError
    from sun_sensor_ros.gap.validate import default_values, format_summary, run_validation
    # A truthless validation may be split into effect-free and effect runs (--runs 0).
    if args.runs < (0 if args.truthless and args.clean_runs else 1):
        raise CalibrationError(f'--runs: {args.runs} must be at least 1')
    if not 0.0 <= args.truth_sigma_deg <= 5.0:
        raise CalibrationError(f'--truth-sigma-deg: {args.truth_sigma_deg} is not in [0, 5]')
    if args.classes < 0:
        raise CalibrationError(f'--classes: {args.classes} must not be negative')
    if args.samples < 200:
        raise CalibrationError(f'--samples: {args.samples} must be at least 200')
    if args.truthless:
        return _run_validate_truthless(args)
    sensors = _validation_sensors(args)
    paths: Dict[str, str] = {}
    for item in args.params:
        name, sep, path = item.partition('=')
        if not sep or name not in kind_names() or not path:
            raise CalibrationError(f"--params '{item}': expected KIND=YAML with KIND one of "
                                   f"{', '.join(kind_names())}")
        paths[name] = path
    out: Dict[str, Any] = {}
    for sensor in sensors:
        path = paths.get(sensor)
        values = load_values_for(path, sensor) if path else default_values(sensor)
        s = run_validation(sensor, args.runs, args.seed, args.samples, args.pairs, values,
                           progress=not args.quiet, classes=args.classes,
                           ref_sigma_deg=args.truth_sigma_deg)
        print(format_summary(s))
        print()
        out[sensor] = s
    return _end_validation(args, out)


def _run_validate_truthless(args: argparse.Namespace) -> int:
    """Run ``validate --truthless``: spins without truth, per sensor kind."""
    import time
    from sun_sensor_ros.core.errors import CalibrationError
    from sun_sensor_ros.gap.report import to_jsonable
    from sun_sensor_ros.gap.truthless_validate import run_truthless_validation
    from sun_sensor_ros.gap.validate import default_values, format_summary
    sensors = _validation_sensors(args)
    samples = 900 if args.samples == 1500 else args.samples
    if args.clean_runs is not None and args.clean_runs < 0:
        raise CalibrationError(f'--clean-runs: {args.clean_runs} must not be negative')

    def keep(record: Dict[str, Any]) -> None:
        with open(args.records, 'a', encoding='utf-8') as f:
            f.write(json.dumps(to_jsonable(record)) + '\n')
    out: Dict[str, Any] = {}
    for sensor in sensors:
        t0 = time.perf_counter()
        s = run_truthless_validation(sensor, args.runs, args.seed, samples,
                                     default_values(sensor), progress=not args.quiet,
                                     clean_runs=args.clean_runs,
                                     on_record=keep if args.records else None)
        per_run = (time.perf_counter() - t0) / max(s['n_single'] + s['n_clean'], 1)
        print(format_summary(s))
        print('not observable without truth (runs): '
              + (', '.join(f'{k} ({v})' for k, v in s['unobservable'].items()) or 'none'))
        print(f'time per run: {per_run:.1f} s ({samples} samples)')
        print()
        s['time_per_run_s'] = per_run
        out[sensor] = s
    return _end_validation(args, out)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Entry point of ``sun_sensor_gap`` (returns the exit status)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        if argv and argv[0] == 'validate':
            return _run_validate(argv[1:])
        return _run_diagnose(argv)
    except SunSensorError as exc:
        print(f'sun_sensor_gap: error: {exc}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print('sun_sensor_gap: interrupted; no report written', file=sys.stderr)
        return 130


if __name__ == '__main__':
    sys.exit(main())
