# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The demo's processes and live view (``sun_sensor_demo``, ``make demo``).

Starts, as separate processes in a private ROS domain (:mod:`sun_sensor_ros.launching`):
``sun_sensor_sim`` (simulated telemetry of every kind along the scripted demo motion: slow
spin near the boresight, a widening cone out of the fields of view, an eclipse, a tumble
behind the sensor) and one ``sun_sensor_node <kind>`` per kind (``--sensors``, default
every kind of :mod:`sun_sensor_ros.core.registry`) in the namespace of
its name, with its shipped YAML. It subscribes to the truth and the outputs, prints a table
a few times per second (time, sun vector, flags and error against truth for the sensors
side by side), stops everything with SIGINT after ``--duration`` seconds (default 20, one
pass of the motion script) and prints a summary: messages in and out, valid fraction, RMS
and maximum error, exit codes.

On a terminal the table scrolls (one row per refresh, header repeated every 20 rows); in a
non-tty (CI log) it prints one row per second. Exit code 0 when every process exited 0
and every sensor produced outputs, 1 otherwise.
"""

import math
import sys
import time
from typing import Any, Dict, List, Optional, TextIO

import numpy as np

from sun_sensor_ros.core.registry import get_kind, kind_names
from sun_sensor_ros.launching import config_file, Launcher

__all__ = ['SensorStats', 'run_demo']

_NS = 1_000_000_000
_CELL = 45


class SensorStats:
    """What the demo saw of one sensor: truth by stamp, outputs, errors."""

    def __init__(self, name: str) -> None:
        self.name = name
        self.truth: Dict[int, np.ndarray] = {}
        self.outputs = 0
        self.valid = 0
        self.errors_deg: List[float] = []
        self.last: Optional[Dict[str, Any]] = None
        self.flag_counts: Dict[str, int] = {}
        self._pending: Dict[int, Dict[str, Any]] = {}
        # valid outputs whose truth had not arrived yet (the executor may take the node's
        # output before the simulator's truth of the same stamp)
        self._awaiting_truth: Dict[int, np.ndarray] = {}

    def on_truth(self, msg: Any) -> None:
        """Store a truth vector by its stamp; score an output that came before it."""
        v = msg.vector
        stamp = msg.header.stamp.sec * _NS + msg.header.stamp.nanosec
        self.truth[stamp] = np.array([v.x, v.y, v.z])
        out = self._awaiting_truth.pop(stamp, None)
        if out is not None:
            err = self._score(out, self.truth[stamp])
            for row in (self._pending.get(stamp), self.last):
                if row is not None and row.get('stamp') == stamp:
                    row['error_deg'] = err

    def _score(self, v: np.ndarray, truth: np.ndarray) -> float:
        from sun_sensor_ros.core.frames import angular_error_deg
        err = float(angular_error_deg(v, truth))
        self.errors_deg.append(err)
        return err

    def on_vector(self, msg: Any) -> None:
        """Record a decoded sun vector and its error against the truth of the same stamp."""
        stamp = msg.header.stamp.sec * _NS + msg.header.stamp.nanosec
        v = np.array([msg.vector.x, msg.vector.y, msg.vector.z])
        self.outputs += 1
        err = math.nan
        truth = self.truth.get(stamp)
        if np.isfinite(v).all():
            self.valid += 1
            if truth is not None:
                err = self._score(v, truth)
            else:
                self._awaiting_truth[stamp] = v
                if len(self._awaiting_truth) > 1000:    # truth that never came
                    for old in sorted(self._awaiting_truth)[:500]:
                        del self._awaiting_truth[old]
        self._merge(stamp, vector=v, error_deg=err)

    def _merge(self, stamp: int, **fields: Any) -> None:
        """Merge a vector or status into the row of its stamp; show complete rows only."""
        row = self._pending.get(stamp)
        if row is None:
            row = self._pending[stamp] = {'stamp': stamp}
            if len(self._pending) > 200:  # outputs whose partner never came
                for old in sorted(self._pending)[:100]:
                    del self._pending[old]
        row.update(fields)
        if 'vector' in row and 'flags' in row:
            self.last = row
            del self._pending[stamp]

    def on_status(self, msg: Any) -> None:
        """Record the flag names of the latest status."""
        if not msg.status:
            return
        names = next((kv.value for kv in msg.status[0].values if kv.key == 'flag_names'), '')
        stamp = msg.header.stamp.sec * _NS + msg.header.stamp.nanosec
        for n in names.split(',') if names else ['OK']:
            self.flag_counts[n] = self.flag_counts.get(n, 0) + 1
        self._merge(stamp, flags=names or 'OK')

    def rms_max(self) -> tuple:
        """Return (RMS, max) error in deg over valid outputs with truth (NaN if none)."""
        if not self.errors_deg:
            return math.nan, math.nan
        e = np.asarray(self.errors_deg)
        return float(np.sqrt(np.mean(e * e))), float(e.max())


def _cell(stats: SensorStats) -> str:
    row = stats.last
    if not row or 'vector' not in row:
        return f"{'(waiting)':<{_CELL}}"
    v = row['vector']
    vec = ('     ---      ---      --- ' if not np.isfinite(v).all()
           else f'{v[0]:+8.4f} {v[1]:+8.4f} {v[2]:+8.4f} ')
    err = row.get('error_deg', math.nan)
    err_text = '   ---' if math.isnan(err) else f'{err:6.3f}'
    flags = row.get('flags', '')
    short = flags.split(',')[0] if flags else ''
    if flags.count(',') and short:
        short += '+'
    return f'{vec}{short[:12]:<12} {err_text}'


def _header(sensors: List[str]) -> str:
    sub = f"{'sx':>8} {'sy':>8} {'sz':>8} {'flags':<12} {'err':>6}"
    titles = ' | '.join(f'{s:^{_CELL}}' for s in sensors)
    rule = '-' * 6 + ''.join('-+-' + '-' * _CELL for _ in sensors)
    return (f"{'t [s]':>6} | {titles}\n{'':>6} | " + ' | '.join(sub for _ in sensors)
            + f'\n{rule}')


def run_demo(duration_s: float = 20.0, rate_hz: float = 50.0, seed: int = 0,
             out: TextIO = sys.stdout, refresh_s: Optional[float] = None,
             sensors: Optional[List[str]] = None) -> int:
    """Run the demo with ``sensors`` (kind names, default all); return its exit code."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import Vector3Stamped
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    tty = out.isatty()
    refresh_s = refresh_s or (0.25 if tty else 1.0)
    sensors = list(sensors or kind_names())
    yaml = {s: config_file(get_kind(s).params_file) for s in sensors}
    stats = {s: SensorStats(s) for s in sensors}
    # the nodes track with the simulator's gyro (tracking.enabled): filtered/sun_vector
    filtered = {s: SensorStats(f'{s} filt') for s in sensors}
    print(f"sun_sensor_demo: simulator + {', '.join(sensors)} sun-sensor nodes for "
          f'{duration_s:g} s', file=out)
    with Launcher(stop_timeout_s=5.0) as launcher:
        print(f'  ROS_DOMAIN_ID={launcher.domain_id}, discovery LOCALHOST; logs in '
              f'{launcher.log_dir}', file=out, flush=True)
        ctx = launcher.context()
        node = rclpy.create_node('sun_sensor_demo', context=ctx,
                                 start_parameter_services=False)
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        for s in sensors:
            st = stats[s]
            ft = filtered[s]
            node.create_subscription(Vector3Stamped, f'/{s}/truth',
                                     lambda m, a=st, b=ft: (a.on_truth(m), b.on_truth(m)), qos)
            node.create_subscription(Vector3Stamped, f'/{s}/filtered/sun_vector', ft.on_vector,
                                     qos)
            node.create_subscription(Vector3Stamped, f'/{s}/sun_vector', st.on_vector, qos)
            node.create_subscription(DiagnosticArray, f'/{s}/status', st.on_status, qos)
        subs = node.subscriptions
        executor = SingleThreadedExecutor(context=ctx)
        executor.add_node(node)
        procs = [launcher.start('sun_sensor_node', name=s, args=[s], namespace=s,
                                params_files=[yaml[s]], params={'tracking.enabled': True})
                 for s in sensors]
        code = 0
        try:
            launcher.wait_for_topics(publishers=[f'/{s}/sun_vector' for s in sensors],
                                     subscribers=[f'/{s}/raw' for s in sensors],
                                     timeout_s=60.0)
            procs.append(launcher.start('sun_sensor_sim', name='sim', params={
                'rate_hz': float(rate_hz), 'seed': int(seed), 'wait_for_subscribers': True,
                'duration_s': float(duration_s),
                # Stamps from the simulation clock: the table's time is the motion's time,
                # however busy the machine (the nodes copy stamps, they need no sim time).
                'publish_clock': True, 'sensors': sensors,
                **{f'{s}.params_file': str(path) for s, path in yaml.items()}}))
            _wait_matched(executor, list(subs), launcher, 60.0)
            _table(executor, stats, duration_s, refresh_s, out, tty, launcher)
        except KeyboardInterrupt:
            print('\ninterrupted: stopping', file=out)
        except (RuntimeError, TimeoutError) as exc:
            print(f'sun_sensor_demo: error: {exc}', file=out)
            code = 1
        finally:
            codes = launcher.stop()
            t_end = time.monotonic() + 0.5
            while time.monotonic() < t_end:  # the last outputs in flight
                executor.spin_once(timeout_sec=0.05)
            executor.shutdown()
            node.destroy_node()
        _summary({**stats, **{f'{s} filt': f for s, f in filtered.items()}}, codes, procs,
                 out)
    if any(c != 0 for c in codes.values()) or not all(st.outputs for st in stats.values()):
        code = 1
    return code


def _wait_matched(executor: Any, subs: List[Any], launcher: Launcher, timeout_s: float
                  ) -> None:
    """Wait until every subscription of the demo is matched with a publisher."""
    deadline = time.monotonic() + timeout_s
    while not all(sub.get_publisher_count() > 0 for sub in subs):
        launcher.check_alive()
        if time.monotonic() > deadline:
            missing = [sub.topic_name for sub in subs if sub.get_publisher_count() == 0]
            raise TimeoutError(f'no publisher matched on {", ".join(missing)}')
        executor.spin_once(timeout_sec=0.02)


def _table(executor: Any, stats: Dict[str, SensorStats], duration_s: float,
           refresh_s: float, out: TextIO, tty: bool, launcher: Launcher) -> None:
    """Print rows until the simulator has run ``duration_s`` of simulated time and ended."""
    t0: Optional[int] = None
    start = time.monotonic()
    next_print = start
    rows = 0
    sim = next(p for p in launcher.processes if p.name == 'sim')
    ended: Optional[float] = None
    last_shown = -1
    while time.monotonic() - start < duration_s + 60.0:
        executor.spin_once(timeout_sec=0.02)
        now = time.monotonic()
        if ended is None and sim.poll() is not None:
            ended = now
        if ended is not None and now - ended > 0.5:  # the last outputs arrived
            break
        if now < next_print:
            continue
        next_print = now + refresh_s
        for p in launcher.processes:
            if p is not sim and p.poll() is not None:
                launcher.check_alive()
        if sim.poll() not in (None, 0):
            raise RuntimeError(f'the simulator exited with code {sim.returncode}')
        stamps = [st.last['stamp'] for st in stats.values() if st.last]
        if not stamps or max(stamps) == last_shown:
            continue  # nothing new since the previous row
        last_shown = max(stamps)
        if t0 is None:
            t0 = min(stamps)
        if rows % 20 == 0:
            print(_header(list(stats)), file=out)
        t = (max(stamps) - t0) / _NS
        print(f'{t:6.2f} | ' + ' | '.join(_cell(st) for st in stats.values()), file=out,
              flush=True)
        rows += 1


def _summary(stats: Dict[str, SensorStats], codes: Dict[str, int], procs: List[Any],
             out: TextIO) -> None:
    print('\nsummary', file=out)
    print(f"  {'sensor':<13} {'truth in':>8} {'outputs':>8} {'valid':>7} {'RMS err':>9} "
          f"{'max err':>9}  most frequent flags", file=out)
    for s, st in stats.items():
        rms, mx = st.rms_max()
        frac = f'{100.0 * st.valid / st.outputs:6.1f}%' if st.outputs else '    n/a'
        flags = sorted(st.flag_counts.items(), key=lambda kv: -kv[1])[:3]
        flag_text = ', '.join(f'{k} {v}' for k, v in flags)
        print(f'  {s:<13} {len(st.truth):>8} {st.outputs:>8} {frac:>7} '
              f"{'n/a' if math.isnan(rms) else f'{rms:.3f} deg':>9} "
              f"{'n/a' if math.isnan(mx) else f'{mx:.3f} deg':>9}  {flag_text}", file=out)
    text = ', '.join(f'{name} {code}' for name, code in codes.items())
    print(f'  exit codes: {text}', file=out)
    for p in procs:
        for note in p.notes:
            print(f'  note: {note}', file=out)
        if p.returncode not in (0, None):
            tail = '\n    '.join(p.output().splitlines()[-10:])
            print(f'  {p.name} output:\n    {tail}', file=out)
    out.flush()
