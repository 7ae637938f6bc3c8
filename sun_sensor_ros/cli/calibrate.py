# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
r"""``sun_sensor_calibrate``: fit a sensor from a measurement set, or evaluate a calibration.

::

    sun_sensor_calibrate fit --sensor quadrant --data sweep.csv --out my_quadrant.yaml \\
        [--base-params config/horyu4_quadrant.yaml] [--holdout 0.25] [--report DIR] \\
        [--model NAME] [--truth-sigma-deg S]
    sun_sensor_calibrate evaluate --params my_quadrant.yaml --data other_sweep.csv \\
        [--out-csv per_sample.csv] [--out-json summary.json]
    sun_sensor_calibrate nominal --sensor quadrant --out config/horyu4_quadrant.yaml

Without ``--model`` and ``--fit``, ``fit`` fits every model class of the kind and of the
kinds of the same raw layout (``--sensor quadrant`` also fits ``psd/physical``) and keeps
the one of the lowest held-out error (the report's candidate table says which and why);
the YAML is the winning kind's parameter file and the report names the node that loads it.

Exit status 0 on success, 2 for bad input (the message names the file, row, column or
parameter), 3 when the chosen calibration is absurd (its held-out error is not far below
the spread of the truth angles, or too few samples decode: no YAML is written, the report
is), 1 for an unexpected failure. The YAML is written last and atomically, so an
error or an interrupt never leaves a half-written file.
"""

import argparse
import csv
import io
import json
import sys
import time
from typing import Any, Dict, Optional, Sequence

import numpy as np

from sun_sensor_ros.cli.reference_args import add_truth_sigma_argument, apply_truth_sigma
from sun_sensor_ros.core.errors import SunSensorError
from sun_sensor_ros.core.registry import get_kind, kind_names

__all__ = ['main']

PROG = 'sun_sensor_calibrate'


def _parser() -> argparse.ArgumentParser:
    from sun_sensor_ros.calibration.run import HOLDOUT_MODES
    p = argparse.ArgumentParser(prog=PROG, description=__doc__.split('\n\n')[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest='command', required=True)
    f = sub.add_parser('fit', help='fit parameters and write the sensor YAML')
    f.add_argument('--sensor', required=True, choices=kind_names())
    f.add_argument('--data', required=True, help='measurement set: CSV or rosbag2')
    f.add_argument('--out', required=True, help='calibrated parameter YAML to write')
    f.add_argument('--base-params', help='YAML with the geometry, decoder choice and start '
                   'values (default: the parameter defaults)')
    f.add_argument('--holdout', type=float, default=0.25,
                   help='fraction of samples held out for scoring (default 0.25; 0 = none)')
    f.add_argument('--holdout-mode', choices=HOLDOUT_MODES, default='random',
                   help='how held-out samples are chosen (default random)')
    f.add_argument('--holdout-data', help='separate measurement set used only for scoring')
    f.add_argument('--seed', type=int, default=0, help='seed of the random split')
    f.add_argument('--fit', help='comma-separated parameter names to fit (default: all the '
                   'data constrains); a listed one the data cannot constrain is an error')
    f.add_argument('--clip-sigma', type=float, default=4.0,
                   help='outlier rejection threshold in robust sigmas (0 = off)')
    f.add_argument('--report', help='folder for report.json, report.md and PNG plots')
    f.add_argument('--model', help="fit only this model class: one of the kind's (quadrant: "
                   'physical, regression) or KIND/MODEL of a kind of the same raw layout '
                   '(psd/physical); default: all of them, the lowest held-out error wins')
    f.add_argument('--uncertainty', choices=('sandwich', 'jackknife'),
                   help='array: linearised sandwich (default) or delete-a-group jackknife '
                   '(about 10x slower, less optimistic for 1-bit readout)')
    f.add_argument('--raw-topic', help='bag input: raw telemetry topic')
    f.add_argument('--truth-topic', help='bag input: truth Vector3Stamped topic')
    add_truth_sigma_argument(f)
    f.add_argument('--no-progress', action='store_true', help='no progress bar')
    e = sub.add_parser('evaluate', help='decode a set with given parameters and score it')
    e.add_argument('--params', required=True, help='parameter YAML (as the node loads it)')
    e.add_argument('--data', required=True, help='measurement set: CSV or rosbag2')
    e.add_argument('--sensor', choices=kind_names(),
                   help='sensor kind (default: from the data columns)')
    e.add_argument('--out-csv', help='per-sample results CSV')
    e.add_argument('--out-json', help='JSON summary')
    e.add_argument('--raw-topic', help='bag input: raw telemetry topic')
    e.add_argument('--truth-topic', help='bag input: truth Vector3Stamped topic')
    n = sub.add_parser('nominal', help="write a kind's shipped parameter file (its "
                       'calibration recomputed on the nominal simulator)')
    n.add_argument('--sensor', required=True, choices=kind_names())
    n.add_argument('--out', required=True, help='parameter YAML to write')
    m = sub.add_parser('mounting', help="fit a sensor's mounting relative to another from "
                       'samples where both see the sun; write it into the fusion YAML')
    m.add_argument('--fusion', required=True, help='the fusion YAML (sensors, namespaces, '
                   'mountings)')
    m.add_argument('--data', required=True, help="bag of both sensors' outputs (sun_sensor_bag "
                   'process --fusion writes them)')
    m.add_argument('--reference', required=True, help='the sensor whose mounting is kept')
    m.add_argument('--sensor', required=True, help='the sensor whose mounting is fitted')
    m.add_argument('--out', required=True, help='fusion YAML to write')
    return p


def _check_yaml_has_node(path: str, sensor: str) -> None:
    """Refuse a YAML with no entry for the sensor's node (it would silently load defaults)."""
    import yaml

    from sun_sensor_ros.core.errors import ParameterError
    try:
        doc = yaml.safe_load(open(path, encoding='utf-8'))
    except (OSError, yaml.YAMLError) as exc:
        raise ParameterError('params_file', f"cannot read '{path}': {exc}") from None
    node = get_kind(sensor).node_name
    keys = [str(k) for k in doc] if isinstance(doc, dict) else []
    if not any(k.rstrip('/').split('/')[-1] in (node, '**') for k in keys):
        raise ParameterError('params_file', f"'{path}' has no entry for node '{node}' (keys: "
                             f"{', '.join(keys) or 'none'}); expected '/**/{node}:'")


def _fit(args: argparse.Namespace) -> int:
    from sun_sensor_ros.calibration.common import load_sensor_params, stated_params
    from sun_sensor_ros.calibration.report import format_report, write_fit_report, write_params
    from sun_sensor_ros.calibration.run import calibrate
    from sun_sensor_ros.io.measurements import read_measurements
    if args.base_params:
        _check_yaml_has_node(args.base_params, args.sensor)
    base, unknown = load_sensor_params(args.base_params, args.sensor)
    for u in unknown:
        print(f'{PROG}: warning: unknown parameter {u!r} in {args.base_params} ignored',
              file=sys.stderr)
    ms = apply_truth_sigma(read_measurements(args.data, sensor=args.sensor,
                                             raw_topic=args.raw_topic,
                                             truth_topic=args.truth_topic), args)
    hold = None
    if args.holdout_data:
        hold = read_measurements(args.holdout_data, sensor=args.sensor,
                                 raw_topic=args.raw_topic, truth_topic=args.truth_topic)
    fit = [s.strip() for s in args.fit.split(',') if s.strip()] if args.fit else None
    options = {k: v for k, v in (('uncertainty', args.uncertainty), ('model', args.model))
               if v is not None}
    res = calibrate(ms, base, args.holdout, args.holdout_mode, args.seed, hold, fit,
                    args.clip_sigma, progress=not args.no_progress, options=options,
                    stated=stated_params(args.base_params, args.sensor))
    res.params_path = str(args.out)
    text = format_report(res)
    print(text, end='')
    if args.report:
        for p in write_fit_report(args.report, res, ms):
            print(f'wrote {p}')
    if res.absurd:
        print(f'{PROG}: error: calibration rejected: {res.absurd}; {args.out} not written',
              file=sys.stderr)
        return 3
    header = (f'Calibrated by {PROG} on {time.strftime("%Y-%m-%d %H:%M:%S")} from '
              f'{args.data} ({len(ms)} samples)\n{res.split}\n'
              + (f'{res.choice}\n' if res.choice else '')
              + f'decode with: {res.node_command()}\n'
              + ''.join(f'front end: {t}\n' for t in (res.front_end or {}).get('findings', []))
              + f"{res.outside.get('verdict', '')}\n"
              f'training: {res.train.line()}; {res.decoding}\n'
              + (f'held out: {res.holdout.line()}; {res.holdout_decoding or res.decoding}\n'
                 if res.holdout is not None else ''))
    write_params(args.out, res, header=header)
    print(f"wrote {args.out} (the {res.sensor} kind's parameter file; decode with: "
          f'{res.node_command()})')
    return 0


def evaluate(params_path: str, data: Any, sensor: Optional[str] = None) -> Dict[str, Any]:
    """Decode a measurement set with a params file as the node would; return a summary.

    ``data`` is a path or a MeasurementSet. The summary holds ``stats`` (ErrorStats as a
    dict), ``flag_counts``, ``decoding`` (time series or sample by sample, and why) and
    the per-sample arrays under ``samples``. With ``tracking.enabled`` in the YAML the
    tracker runs over the set in time order (its gyro the set's ``w_x, w_y, w_z``): the
    per-sample rows then carry the samples it resolved (TRACKED), ``samples['filtered']``
    its rows and ``filtered`` their scores (valid fraction, RMS and max error in deg).
    """
    from sun_sensor_ros.calibration.common import (decode_set, error_stats, load_sensor_params,
                                                   make_config, sample_errors)
    from sun_sensor_ros.core.flags import Flag
    from sun_sensor_ros.core.measurements import MeasurementSet, set_decoding
    from sun_sensor_ros.io.measurements import read_measurements
    ms = data if isinstance(data, MeasurementSet) else read_measurements(data, sensor=sensor)
    ms.require_truth('evaluating a calibration')
    _check_yaml_has_node(params_path, ms.sensor)
    values, unknown = load_sensor_params(params_path, ms.sensor)
    cfg = make_config(ms.sensor, values)
    decoding = set_decoding(ms, cfg)
    res = decode_set(ms, values, cfg, decoding)
    filtered, filtered_stats = None, None
    tracking = _tracking_config(params_path, ms.sensor, values)
    if tracking.enabled:
        from sun_sensor_ros.core.tracking.offline import track_set
        tracked = track_set(ms, cfg, tracking, res)
        res, filtered = tracked.measurement, tracked.filtered
        filtered_stats = _filtered_stats(ms, filtered)
    stats = error_stats(ms, res)
    flags = np.asarray(res.flags, dtype=np.int64)
    counts = {f.name: int(np.count_nonzero(flags & f.value)) for f in Flag
              if f.value and np.count_nonzero(flags & f.value)}
    return {'sensor': ms.sensor, 'params': str(params_path), 'n': len(ms),
            'stats': stats.as_dict(), 'flag_counts': counts, 'unknown_params': unknown,
            'decoding': decoding.text, 'filtered': filtered_stats,
            'samples': {'ms': ms, 'result': res, 'errors': sample_errors(ms, res),
                        'filtered': filtered}}


def _tracking_config(params_path: str, sensor: str, values: Dict[str, Any]) -> Any:
    """Return the YAML's ``tracking.*`` configuration (with the sensor's mounting)."""
    from sun_sensor_ros.core.params import MOUNTING_RPY_DEG
    from sun_sensor_ros.core.tracking.config import TrackingConfig
    from sun_sensor_ros.io.params import load_params_file
    given = load_params_file(params_path, get_kind(sensor).node_name)
    own = {k: v for k, v in given.items() if k.startswith('tracking.')}
    return TrackingConfig.from_params({**own, MOUNTING_RPY_DEG: values[MOUNTING_RPY_DEG]})


def _filtered_stats(ms: Any, filtered: Any) -> Dict[str, Any]:
    """Return the filtered rows' valid fraction and RMS / max error (deg) against truth."""
    from sun_sensor_ros.core.frames import angular_error_deg
    v = filtered.valid
    err = angular_error_deg(filtered.vector[v], ms.sun[v])
    return {'n': len(ms), 'n_valid': int(v.sum()), 'valid_fraction': float(v.mean()),
            'rms': float(np.sqrt(np.mean(err ** 2))) if err.size else None,
            'max': float(err.max()) if err.size else None}


def _per_sample_csv(summary: Dict[str, Any]) -> str:
    from sun_sensor_ros.core.flags import flag_names
    ms = summary['samples']['ms']
    res = summary['samples']['result']
    err = summary['samples']['errors']
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator='\n')
    extras = sorted(res.extras)
    filt = summary['samples'].get('filtered')
    w.writerow(['t', 'sun_x', 'sun_y', 'sun_z', 'vec_x', 'vec_y', 'vec_z', 'valid', 'flags',
                'flag_names', 'sigma_deg', 'err_x_deg', 'err_y_deg', 'err_deg'] + extras
               + (['filt_x', 'filt_y', 'filt_z', 'filt_sigma_deg'] if filt is not None
                  else []))

    def f(v: float) -> str:
        return '' if not np.isfinite(v) else format(float(v), '.9g')
    for i in range(len(ms)):
        tail = ([f(x) for x in filt.vector[i]] + [f(filt.sigma_deg[i])] if filt is not None
                else [])
        w.writerow([f(ms.t[i])] + [f(x) for x in ms.sun[i]] + [f(x) for x in res.vector[i]]
                   + [int(res.valid[i]), int(res.flags[i]), '|'.join(flag_names(res.flags[i])),
                      f(res.sigma_deg[i]), f(err['err_x_deg'][i]), f(err['err_y_deg'][i]),
                      f(err['err_deg'][i])] + [str(res.extras[k][i]) for k in extras] + tail)
    return buf.getvalue()


def _evaluate(args: argparse.Namespace) -> int:
    from sun_sensor_ros.io.atomic import atomic_write_text
    from sun_sensor_ros.io.measurements import read_measurements
    ms = read_measurements(args.data, sensor=args.sensor, raw_topic=args.raw_topic,
                           truth_topic=args.truth_topic)
    summary = evaluate(args.params, ms)
    s = summary['stats']
    print(f"{ms.sensor}: {summary['n']} samples from {args.data}, params {args.params}, "
          f"{summary['decoding']}")
    print(f"valid fraction: {s['valid_fraction']:.4f} ({s['n_valid']}/{s['n']})")
    print(f"{'':8s} {'RMS':>9s} {'mean':>9s} {'max':>9s}   (deg; per-axis mean is signed)")
    for lab, k in (('x', '_x'), ('y', '_y'), ('total', '')):
        vals = [s[f'{m}{k}'] for m in ('rms', 'mean', 'max')]
        print(f'{lab:8s} ' + ' '.join(f'{v:9.4f}' if v is not None else f'{"n/a":>9s}'
                                      for v in vals))
    if summary['flag_counts']:
        print('flags: ' + ', '.join(f'{k} {v}' for k, v in summary['flag_counts'].items()))
    fs = summary['filtered']
    if fs is not None:
        rms = 'n/a' if fs['rms'] is None else f"{fs['rms']:.4f}"
        mx = 'n/a' if fs['max'] is None else f"{fs['max']:.4f}"
        print(f"filtered (tracking): valid {fs['valid_fraction']:.4f} ({fs['n_valid']}/"
              f"{fs['n']}), RMS {rms} deg, max {mx} deg")
    if args.out_csv:
        atomic_write_text(args.out_csv, _per_sample_csv(summary))
        print(f'wrote {args.out_csv}')
    if args.out_json:
        out = {k: v for k, v in summary.items() if k != 'samples'}
        out['data'] = str(args.data)
        atomic_write_text(args.out_json, json.dumps(out, indent=2) + '\n')
        print(f'wrote {args.out_json}')
    return 0


def _nominal(args: argparse.Namespace) -> int:
    from sun_sensor_ros.core.parts import CALIBRATION, part
    from sun_sensor_ros.io.params import write_params_file
    kind = get_kind(args.sensor)
    values, header = part(kind, CALIBRATION).nominal_params()
    write_params_file(args.out, kind.node_name, values, header=header, specs=kind.specs)
    print(f'wrote {args.out}')
    return 0


def _mounting(args: argparse.Namespace) -> int:
    from sun_sensor_ros.calibration.relative_mounting import (pairs_from_bag,
                                                              write_relative_mounting)
    from sun_sensor_ros.core.fusion.mounting import relative_mounting
    fit = relative_mounting(*pairs_from_bag(args.data, args.fusion, args.reference,
                                            args.sensor))
    values = write_relative_mounting(args.fusion, args.out, args.reference, args.sensor, fit)
    print(f'{args.sensor} against {args.reference}: {fit.pairs} samples, residual RMS '
          f'{fit.rms_deg:.4f} deg, chi2/dof {fit.chi2_per_dof:.2f}; mounting.rpy_deg '
          f"{values[f'{args.sensor}.mounting.rpy_deg']}, 1-sigma "
          f"{values[f'{args.sensor}.mounting.sigma_deg']} deg")
    print(f'wrote {args.out}')
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the tool; return the exit status."""
    args = _parser().parse_args(argv)
    commands = {'fit': _fit, 'evaluate': _evaluate, 'nominal': _nominal,
                'mounting': _mounting}
    try:
        return commands[args.command](args)
    except SunSensorError as exc:
        print(f'{PROG}: error: {exc}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f'{PROG}: interrupted; the parameter YAML was not written', file=sys.stderr)
        return 130


if __name__ == '__main__':
    sys.exit(main())
