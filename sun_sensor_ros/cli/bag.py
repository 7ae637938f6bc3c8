# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""``sun_sensor_bag``: process, play, record and inspect rosbag2 files without rosbag2.

Sub-commands::

    sun_sensor_bag info IN
    sun_sensor_bag process IN OUT --params YAML [--sensor quadrant|array] [--raw-topic T]
                           [--copy-inputs] [--storage sqlite3|mcap]
    sun_sensor_bag process FOLDER|'GLOB' ... OUT --params YAML [--workers N]
                           [--scheduler tcp://host:8786] [--name-pattern REGEX]
    sun_sensor_bag process IN OUT --fusion FUSION_YAML [--sensor-params NAME=YAML ...]
    sun_sensor_bag play IN [--rate R] [--loop] [--clock] [--topics T ...]
    sun_sensor_bag record OUT --topics T ... [--duration S] [--count N]

``process`` decodes every raw message offline exactly as the node does
(:mod:`sun_sensor_ros.pipeline.bags`) and writes ``sun_vector`` and ``status`` beside the raw
topic (``/quadrant/raw`` -> ``/quadrant/sun_vector``, ``/quadrant/status``) with the input's
log time and header stamp; with ``--fusion`` every raw topic of the fusion YAML's
sensors is decoded and fused into ``/body/sun_vector`` and ``/body/status``
(:mod:`sun_sensor_ros.pipeline.fusion`, the fusion node's own path). Given a folder or a
glob of bags (a fleet, docs/fleet.md) it processes each on dask into ``OUT/<path below
the folder>`` and writes the fleet report ``OUT/fleet.json``, ``fleet.csv`` and
``fleet_trend.png``. ``play`` publishes the recorded serialized bytes as they are, at the
recorded timing, with ``/clock`` for nodes run with ``use_sim_time``. ``record`` subscribes
with ``raw=True`` and writes the serialized bytes.
``play`` and ``record`` accept ``--ros-args ...`` (for example ``-p use_sim_time:=true``).

Exit codes: 0 success (also after Ctrl-C in play/record); 1 bad arguments or parameters;
2 the bag cannot be read or written (missing, wrong-typed or unknown topic); 3 the input bag
is damaged: what could be read was processed and written, the rest is reported; 130
interrupted ``process`` (what was written is kept in ``OUT.partial``). A fleet: 3 when
some bags failed or were damaged (each a row of the report with its error), 130 when
interrupted (the report lists what ran).
"""

import argparse
import os
import signal
import sys
from typing import Any, List, Optional

from sun_sensor_ros.cli.fleet_args import add_fleet_options
from sun_sensor_ros.core.errors import BagError, FleetError, ParameterError
from sun_sensor_ros.core.registry import kind_names
from sun_sensor_ros.nodes.signals import StopSignals
from sun_sensor_ros.pipeline.bags import (EXIT_BAG, EXIT_DAMAGED, EXIT_INTERRUPTED, EXIT_OK,
                                          EXIT_USAGE)

__all__ = ['main']

PROG = 'sun_sensor_bag'


# -- command line ---------------------------------------------------------------------------

def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog=PROG, description=__doc__.split('\n\n')[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest='command', required=True)
    info = sub.add_parser('info', help='list the topics of a bag')
    info.add_argument('bag')
    pr = sub.add_parser('process', help='decode raw telemetry offline, as the node does')
    pr.add_argument('bag', nargs='+', help='input rosbag2 (folder, .db3 or .mcap); or '
                    'folders or quoted globs of bags (a fleet, run on dask)')
    pr.add_argument('out', help='output rosbag2 folder, or the fleet output folder (must '
                    'not exist, see --overwrite)')
    pr.add_argument('--params', help="the sensor node's parameter YAML")
    pr.add_argument('--sensor', choices=kind_names(),
                    help='sensor kind (default: from the topic name or the YAML)')
    pr.add_argument('--raw-topic', help="raw topic (default: the one Image topic '.../raw')")
    pr.add_argument('--namespace', help="the node's namespace for the YAML and status name "
                    '(default: the raw topic namespace)')
    pr.add_argument('--node-name', help="node name (default: the kind's node name)")
    pr.add_argument('--copy-inputs', action='store_true', help='copy all input topics too')
    pr.add_argument('--storage', choices=('sqlite3', 'mcap'), default='sqlite3')
    pr.add_argument('--overwrite', action='store_true', help='replace an existing OUT')
    pr.add_argument('--no-progress', action='store_true', help='never show a progress bar')
    pr.add_argument('--quiet', action='store_true', help='no progress bar, no summary')
    pr.add_argument('--jobs', type=int, default=0, help='worker processes for stateless '
                    'decoders; 0 = automatic (default), 1 = none (one bag)')
    pr.add_argument('--truth-topic', default=None,
                    help="fleet: the reference Vector3Stamped topic for the report's error "
                         '(default: <namespace>/truth where the bag has it)')
    pr.add_argument('--fusion', metavar='YAML', help="the fusion node's YAML: decode every "
                    'raw topic of its sensors (<namespace>/raw) and fuse them into '
                    '/body/sun_vector and /body/status, as the live graph does')
    pr.add_argument('--sensor-params', nargs='*', default=[], metavar='NAME=YAML',
                    help="with --fusion: a sensor's node YAML (default: its kind's shipped "
                         'file)')
    pr.add_argument('--imu-topic', default='/imu',
                    help='with --fusion: the body rates (sensor_msgs/Imu; default /imu)')
    add_fleet_options(pr)
    pl = sub.add_parser('play', help='replay a bag onto the ROS graph')
    pl.add_argument('bag')
    pl.add_argument('--rate', type=float, default=1.0, help='speed factor (default 1)')
    pl.add_argument('--loop', action='store_true', help='play again and again')
    pl.add_argument('--clock', action='store_true', help='publish /clock (bag log time)')
    pl.add_argument('--clock-period', type=float, default=0.01, dest='clock_period',
                    help='max /clock period between messages (s, default 0.01)')
    pl.add_argument('--topics', nargs='+', help='only these topics (default all)')
    pl.add_argument('--queue', type=int, default=1000, help='publisher queue depth')
    pl.add_argument('--delay', type=float, default=0.0, help='wait before playing (s)')
    pl.add_argument('--wait-for-subscribers', action='store_true',
                    help='start only when every topic has a subscriber')
    pl.add_argument('--wait-timeout', type=float, default=10.0)
    rc = sub.add_parser('record', help='record topics from the ROS graph')
    rc.add_argument('bag', help='output rosbag2 folder (must not exist)')
    rc.add_argument('--topics', nargs='+', required=True)
    rc.add_argument('--type', nargs='*', help='TOPIC=pkg/msg/Type for topics not yet '
                    'published')
    rc.add_argument('--duration', type=float, default=0.0, help='stop after S seconds')
    rc.add_argument('--count', type=int, default=0, help='stop after N messages in total')
    rc.add_argument('--storage', choices=('sqlite3', 'mcap'), default='sqlite3')
    rc.add_argument('--queue', type=int, default=1000, help='subscription queue depth')
    rc.add_argument('--wait-timeout', type=float, default=10.0,
                    help='how long to wait for the topics to appear (s)')
    return p


def cmd_info(args: argparse.Namespace) -> int:
    """Print the topics, types and counts of a bag."""
    from sun_sensor_ros.io.bags import BagReader, known_type
    with BagReader(args.bag) as bag:
        print(f'{args.bag}: {bag.storage}, {bag.message_count} messages')
        for name, meta in sorted(bag.topics.items()):
            note = '' if known_type(meta.msgtype) else '  (unknown type)'
            print(f'  {name}  {meta.msgtype}  {meta.count}{note}')
        for e in bag.errors:
            print(f'  problem: {e}')
    return EXIT_OK


def cmd_process(args: argparse.Namespace) -> int:
    """Process one bag, or every bag of the folders / globs given (a fleet, on dask)."""
    from sun_sensor_ros.fleet.discovery import is_fleet_input
    from sun_sensor_ros.pipeline.bags import process_bag
    options = {'params': args.params, 'sensor': args.sensor, 'raw_topic': args.raw_topic,
               'copy_inputs': args.copy_inputs, 'storage': args.storage,
               'namespace': args.namespace, 'node_name': args.node_name}
    quiet = args.quiet or args.no_progress
    if args.fusion:
        return _fuse(args)
    if is_fleet_input(args.bag):
        from sun_sensor_ros.fleet import process_fleet
        fleet = process_fleet(args.bag, args.out, options, args.truth_topic,
                              args.name_pattern, args.scheduler, args.workers,
                              progress=False if quiet else None, overwrite=args.overwrite)
        if not args.quiet:
            print(fleet.text())
        if fleet.interrupted:
            return EXIT_INTERRUPTED
        return EXIT_OK if fleet.ok else EXIT_DAMAGED
    summary = process_bag(args.bag[0], args.out, overwrite=args.overwrite,
                          progress=False if quiet else None, jobs=args.jobs, **options)
    if not args.quiet:
        print(summary.text())
    return EXIT_DAMAGED if summary.damaged else EXIT_OK


def _fuse(args: argparse.Namespace) -> int:
    """Run ``process --fusion``: every fused sensor's raw topic of one bag, then the fusion."""
    from sun_sensor_ros.pipeline.fusion import fuse_bag
    params = {}
    for item in args.sensor_params:
        name, sep, path = item.partition('=')
        if not sep or not name or not path:
            raise ParameterError('--sensor-params', f"'{item}' is not NAME=YAML")
        params[name] = path
    if len(args.bag) != 1:
        raise ParameterError('bag', '--fusion takes one bag')
    summary = fuse_bag(args.bag[0], args.out, args.fusion, params, args.imu_topic,
                       args.storage, args.overwrite)
    if not args.quiet:
        counts = ', '.join(f'{n} {c}' for n, c in summary.raw.items())
        print(f'{PROG} process --fusion: raw messages {counts}; {summary.rates} rates; '
              f'{summary.fused} fused -> /body/sun_vector, /body/status')
        for p in summary.problems:
            print(f'  problem: {p}')
    return EXIT_OK


def _raise_interrupt(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt


def main(argv: Optional[List[str]] = None) -> int:
    """Entry point of ``sun_sensor_bag``; returns the exit code.

    ``play`` and ``record`` record SIGINT / SIGTERM instead of raising and end cleanly (exit
    0) in any phase. Run as the process (``argv`` None) the signals stay ignored after the
    shutdown until the process exits; called with an ``argv`` (in process) the previous
    handlers are put back.
    """
    own_process = argv is None
    argv = list(sys.argv[1:] if argv is None else argv)
    live = bool(argv) and argv[0] in ('play', 'record')
    stop = StopSignals()
    if live:
        stop.install()
    try:
        return _main(argv, live, stop)
    finally:
        if live and not own_process:
            stop.restore()


def _main(argv: List[str], live: bool, stop: StopSignals) -> int:
    try:
        if live:
            from sun_sensor_ros.nodes.bag_live import init_ros
            argv = init_ros(argv, stop)
        args = _parser().parse_args(argv)
    except SystemExit as exc:
        if live:
            from sun_sensor_ros.nodes.bag_live import shutdown_ros
            shutdown_ros()
        return EXIT_USAGE if exc.code else EXIT_OK
    previous = None
    if not live:
        # SIGTERM ends a long process like Ctrl-C: the output is finished as OUT.partial.
        try:
            previous = signal.signal(signal.SIGTERM, _raise_interrupt)
        except ValueError:  # not the main thread: leave signals alone
            previous = None
    try:
        return _run(args, stop)
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _run(args: argparse.Namespace, stop: StopSignals) -> int:
    try:
        if args.command == 'info':
            return cmd_info(args)
        if args.command in ('play', 'record'):
            from sun_sensor_ros.nodes import bag_live
            return (bag_live.cmd_play if args.command == 'play' else bag_live.cmd_record)(
                args, stop)
        return cmd_process(args)
    except ParameterError as exc:
        print(f'{PROG} {args.command}: error: {exc}', file=sys.stderr)
        return EXIT_USAGE
    except (BagError, FleetError) as exc:
        print(f'{PROG} {args.command}: error: {exc}', file=sys.stderr)
        return EXIT_BAG
    except KeyboardInterrupt:
        kept = f"; what was written is in '{args.out}.partial'" if args.command == 'process' \
            else ''
        print(f'{PROG} {args.command}: interrupted{kept}', file=sys.stderr)
        return EXIT_INTERRUPTED


if __name__ == '__main__':
    os.environ.setdefault('PYTHONUNBUFFERED', '1')
    raise SystemExit(main())
