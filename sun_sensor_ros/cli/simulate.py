# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
r"""``sun_sensor_simulate``: write a simulated measurement set of either sensor.

::

    sun_sensor_simulate --sensor quadrant --out grid.csv --mode grid --range-deg 5 \\
        --step-deg 0.25 --effect noise_sigma_v=0.0066 --effect channel_gain=1,1.02,0.98,1
    sun_sensor_simulate --sensor array --out sweep.csv --mode sweep_x --range-deg 50 \\
        --step-deg 0.1 --effect mask_offset_mm=0.01,0 --seed 3
    sun_sensor_simulate --sensor quadrant --out sweep_bag --format bag --mode sweep_y

The nominal model comes from ``--params`` (a sensor YAML; default the parameter
defaults) through ``SimParams.from_config``; each ``--effect name=value`` replaces one
simulator field (QuadrantSimParams / ArraySimParams names; comma-separated for tuples).
The output is a measurement-set CSV (or a rosbag2 with ``/raw`` and ``/truth``), written
atomically. Exit status 2 on bad input.
"""

import argparse
import sys
from typing import Optional, Sequence

from sun_sensor_ros.core.errors import SunSensorError

__all__ = ['main']

PROG = 'sun_sensor_simulate'


def _parser() -> argparse.ArgumentParser:
    from sun_sensor_ros.calibration.simdata import DIRECTION_MODES
    p = argparse.ArgumentParser(prog=PROG, description=__doc__.split('\n\n')[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter,
                                epilog='Quadrant effects: pinhole_offset_mm, height_error_mm, '
                                'rotation_about_boresight_deg, source_diameter_deg, '
                                'intensity_v, channel_gain, dark_offset_v, albedo_v, '
                                'saturation_v, crosstalk_k, noise_sigma_v, adc_bits. Array '
                                'effects: mask_offset_mm, mask_height_error_mm, '
                                'mask_rotation_deg, source_diameter_deg, readout_bits, '
                                'threshold_offset, stray_light, reflection, dead_pixels_x, '
                                'hot_pixels_x, readout_error_rate, noise_sigma, n_reads.')
    from sun_sensor_ros.core.registry import kind_names
    p.add_argument('--sensor', required=True, choices=kind_names())
    p.add_argument('--out', required=True, help='output CSV (or bag folder with --format bag)')
    p.add_argument('--format', choices=('csv', 'bag'), default='csv')
    p.add_argument('--storage', choices=('sqlite3', 'mcap'), default='sqlite3',
                   help='bag storage (with --format bag)')
    p.add_argument('--params', help='sensor parameter YAML for the nominal model')
    p.add_argument('--mode', choices=DIRECTION_MODES, default='grid',
                   help='grid over both angles, single-axis sweep, or random angles')
    p.add_argument('--range-deg', type=float, default=None,
                   help="half-range per axis (default: the kind's sweep_range_deg)")
    p.add_argument('--step-deg', type=float, default=None,
                   help="grid/sweep step (default: the kind's sweep_step_deg)")
    p.add_argument('--samples', type=int, default=1000, help='samples for --mode random')
    p.add_argument('--jitter', action='store_true', help='jitter grid points within a step')
    p.add_argument('--effect', action='append', default=[], metavar='NAME=VALUE',
                   help='simulator field to set (repeatable)')
    p.add_argument('--outliers', type=float, default=0.0,
                   help='fraction of samples to corrupt grossly (tests outlier rejection)')
    p.add_argument('--rate-hz', type=float, default=100.0, help='sample rate for t')
    p.add_argument('--seed', type=int, default=0, help='random seed (noise, angles, jitter)')
    return p


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the tool; return the exit status."""
    args = _parser().parse_args(argv)
    try:
        from sun_sensor_ros.calibration.common import load_sensor_params
        from sun_sensor_ros.calibration.simdata import make_directions, parse_effect, simulate_set
        from sun_sensor_ros.core.parts import part, SIMULATION
        from sun_sensor_ros.core.registry import get_kind
        from sun_sensor_ros.io.measurements import write_measurements_bag, write_measurements_csv
        sim = part(get_kind(args.sensor), SIMULATION)
        rng_deg = args.range_deg if args.range_deg is not None else sim.sweep_range_deg
        step = args.step_deg if args.step_deg is not None else sim.sweep_step_deg
        values, unknown = load_sensor_params(args.params, args.sensor)
        for u in unknown:
            print(f'{PROG}: warning: unknown parameter {u!r} ignored', file=sys.stderr)
        effects = dict(parse_effect(e) for e in args.effect)
        ang = make_directions(args.mode, rng_deg, step, args.samples, args.seed, args.jitter)
        ms = simulate_set(args.sensor, ang, values, effects, args.seed, args.rate_hz,
                          args.outliers)
        if args.format == 'bag':
            write_measurements_bag(args.out, ms, storage=args.storage)
        else:
            write_measurements_csv(args.out, ms)
    except (SunSensorError, ValueError, TypeError) as exc:
        print(f'{PROG}: error: {exc}', file=sys.stderr)
        return 2
    print(f'wrote {args.out}: {len(ms)} {args.sensor} samples ({args.mode}, +-{rng_deg:g} deg, '
          f'seed {args.seed}' + (f", effects {', '.join(args.effect)}" if args.effect else '')
          + ')')
    return 0


if __name__ == '__main__':
    sys.exit(main())
