# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""``sun_sensor_demo`` (``make demo``): simulator + the sensor nodes, live table, summary.

See :mod:`sun_sensor_ros.nodes.demo` for what it starts and prints, and its exit code.
"""

import argparse
from typing import List, Optional

from sun_sensor_ros.core.registry import kind_names

__all__ = ['main']


def main(argv: Optional[List[str]] = None) -> int:
    """Entry point of ``sun_sensor_demo``."""
    parser = argparse.ArgumentParser(prog='sun_sensor_demo', description=__doc__.split(
        '\n\n')[0])
    parser.add_argument('--duration', type=float, default=20.0,
                        help='seconds to run (default 20: one pass of the motion script)')
    parser.add_argument('--rate', type=float, default=50.0, help='telemetry rate (Hz)')
    parser.add_argument('--seed', type=int, default=0, help='simulator noise seed')
    parser.add_argument('--sensors', nargs='+', choices=kind_names(),
                        help='sensor kinds to run (default: all)')
    parser.add_argument('--spacecraft', action='store_true',
                        help='the simulated tumbling spacecraft and its body-frame fusion '
                             '(spacecraft.launch.py sim:=true) instead')
    args = parser.parse_args(argv)
    if args.duration <= 0 or args.rate <= 0:
        parser.error('--duration and --rate must be positive')
    if args.spacecraft:
        from sun_sensor_ros.nodes.spacecraft_demo import run_spacecraft_demo
        return run_spacecraft_demo(args.duration)
    from sun_sensor_ros.nodes.demo import run_demo
    return run_demo(args.duration, args.rate, args.seed, sensors=args.sensors)


if __name__ == '__main__':
    raise SystemExit(main())
