# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Node latency and drops at 1 kHz, for both sensor nodes (``make bench``).

Three processes per run, all in a private ROS domain (LOCALHOST discovery):

* the node under test, started from its console script with its params file (or, with
  ``--rev REV``, the node of another git revision, for before/after comparisons);
* a publisher process (this file with ``--publisher``) sending raw telemetry on ``raw`` at
  the given rate, paced with sleeps, best effort (the sensor-data QoS) or reliable with a
  5,000-deep queue (``--qos``); each message's ``header.stamp`` is the wall-clock time just
  before ``publish``, and the stamps sent are written to a file at the end;
* the receiver (this process) subscribed to ``sun_vector`` and ``status``, noting the
  wall-clock time each output arrives.

Both clients are light and well behaved, so that on a 2-core machine they measure the node
and not themselves: the messages are serialized (CDR) in and out, and each client freezes
its start-up objects out of the garbage collector, as the node does. Latency of one input =
arrival of the later of its two outputs minus its input stamp. A drop is an input without
both outputs. Bars (issue 15): 0 drops, p99 <= 2 ms, max <= 10 ms, p50 within 1.5 x the
passthrough node's (the same node with a decoder that costs nothing).

The steady-state rows start sending once discovery has settled; the discovery-transient
rows let another participant join the domain while the telemetry flows, which stalls every
process's data flow for about 0.3 s in the middleware (see ``DISCOVERY_SETTLE_S``): their bar
is that nothing is lost. The client's own longest ``publish()`` call is in the table, as a
stall of the publisher is no fault of the node.

Run alone: ``.venv/bin/python bench/bench_node_latency.py [--duration 10] [--rate 1000]
[--qos best_effort reliable] [--transient quadrant passthrough] [--rev REV]``.
"""

import argparse
import contextlib
import os
from pathlib import Path
import struct
import subprocess
import sys
import tempfile
import time
from typing import Dict, Iterator, List, Optional, Sequence, Tuple

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
NODES = {
    'quadrant': ('quadrant_sun_sensor', 'config/horyu4_quadrant.yaml'),
    'array': ('array_sun_sensor', 'config/descent_array.yaml'),
    # The quadrant node with a decoder that costs nothing: the node layer's own share.
    'passthrough': ('passthrough_sun_sensor', 'config/horyu4_quadrant.yaml'),
    # The quadrant node with tracking.enabled and an Imu topic at the telemetry rate.
    'quadrant_tracking': ('quadrant_sun_sensor', 'config/horyu4_quadrant.yaml'),
}
#: Rows whose node tracks (tracking.enabled, issue 24): the publisher also sends an Imu
#: message before each raw one; the value is the kind whose telemetry is sent.
TRACKING = {'quadrant_tracking': 'quadrant'}
TARGET_P99_MS = 2.0
TARGET_MAX_MS = 10.0
TARGET_P50_VS_PASSTHROUGH = 1.5
# A participant that joins the domain stalls the data flow of the others for 0.26-0.34 s
# (Fast DDS 2.14 from the PyPI wheels, SHM or UDP, sync or async publishing) 1-3 s later;
# the passthrough node and the clients' own publish() calls stall alike. The steady-state
# rows therefore start sending once discovery of the publisher has settled, and the
# discovery-transient rows (a participant joining JOIN_AT_S into the run) show the stall.
DISCOVERY_SETTLE_S = 3.0
JOIN_AT_S = 2.0
QOS_MODES = ('best_effort', 'reliable')


# -- telemetry ---------------------------------------------------------------------------

def _telemetry(sensor: str, n: int, seed: int = 1) -> List[np.ndarray]:
    """Return ``n`` raw images (2-D arrays, image layout) over the kind's sweep range."""
    from sun_sensor_ros.core.frames import angles_to_vector
    from sun_sensor_ros.core.parts import part, SIMULATION
    from sun_sensor_ros.core.registry import get_kind
    rng = np.random.default_rng(seed)
    kind = get_kind('quadrant' if sensor == 'passthrough' else sensor)
    sim = part(kind, SIMULATION)
    cfg = kind.config({})
    half = 0.8 * sim.sweep_range_deg  # well inside the field of view
    a = np.radians(rng.uniform(-half, half, size=(n, 2)))
    sun = angles_to_vector(a[:, 0], a[:, 1])
    params = sim.sim_params(cfg, noise_sigma_v=0.0066) if kind.name == 'quadrant' else \
        sim.sim_params(cfg)
    values, encoding = kind.to_images(sim.simulate(sun, params, rng), cfg)
    dtype = np.float32 if encoding == '32FC1' else np.uint8
    return [v.astype(dtype) for v in values]


def _image(arr: np.ndarray) -> object:
    from sensor_msgs.msg import Image
    msg = Image()
    msg.height, msg.width = arr.shape
    msg.encoding = '32FC1' if arr.dtype == np.float32 else 'mono8'
    msg.is_bigendian = 0
    msg.step = arr.shape[1] * arr.itemsize
    msg.data = arr.tobytes()
    return msg


# -- publisher process -------------------------------------------------------------------

def wait_for_reader(pub: object, timeout_s: float = 20.0) -> None:
    """Wait until ``pub`` has a matched subscription, then let discovery settle."""
    deadline = time.monotonic() + timeout_s
    while pub.get_subscription_count() < 1 and time.monotonic() < deadline:
        time.sleep(0.01)
    time.sleep(DISCOVERY_SETTLE_S)


def _joiner(linger_s: float) -> int:
    """Join the domain as an idle node for ``linger_s`` (the discovery-transient rows)."""
    import rclpy
    rclpy.init()
    node = rclpy.create_node('latency_joiner')
    time.sleep(linger_s)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


def paced(n: int, rate_hz: float) -> Iterator[int]:
    """Yield 0..n-1, each at its slot of a fixed-rate schedule (no drift, no catch-up sleep)."""
    period_ns = int(round(1e9 / rate_hz))
    start = time.monotonic_ns() + 10_000_000
    for i in range(n):
        wait_ns = start + i * period_ns - time.monotonic_ns()
        if wait_ns > 0:
            time.sleep(wait_ns * 1e-9)
        yield i


def _publisher(sensor: str, topic: str, rate_hz: float, duration_s: float, out: str,
               qos_mode: str = 'best_effort', join_at_s: float = -1.0) -> int:
    import gc

    import rclpy
    from rclpy.qos import qos_profile_sensor_data, QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import Image

    from sun_sensor_ros.io.cdr import encode_image
    images = _telemetry(TRACKING.get(sensor, sensor), 500)
    rclpy.init()
    node = rclpy.create_node('latency_publisher')
    qos = (qos_profile_sensor_data if qos_mode == 'best_effort' else
           QoSProfile(depth=5000, reliability=ReliabilityPolicy.RELIABLE))
    pub = node.create_publisher(Image, topic, qos)
    imu_pub, imu = None, None
    if sensor in TRACKING:
        from sensor_msgs.msg import Imu
        imu_pub = node.create_publisher(Imu, topic.rsplit('/', 1)[0] + '/imu', qos)
        imu = Imu()
        imu.angular_velocity.x = 1e-4   # a slow, constant rate (rad/s)
        wait_for_reader(imu_pub)
    wait_for_reader(pub)
    n = int(round(rate_hz * duration_s))
    stamps = np.zeros(n, dtype=np.int64)
    returned = np.zeros(n, dtype=np.int64)  # when publish() returned: the client's own stalls
    layouts = [(a.shape[0], a.shape[1], '32FC1' if a.dtype == np.float32 else 'mono8',
                a.shape[1] * a.itemsize, a.tobytes()) for a in images]
    gc.collect()
    gc.freeze()   # a light client: no collection of its start-up objects while it paces
    join_at = int(round(join_at_s * rate_hz)) if join_at_s >= 0 else -1
    joiner = None
    for i in paced(n, rate_hz):
        if i == join_at:  # a participant joins the domain while the telemetry flows
            joiner = subprocess.Popen([sys.executable, '-P', str(Path(__file__).resolve()),
                                       '--joiner', str(max(duration_s - join_at_s, 1.0))])
        h, w, enc, step, data = layouts[i % len(layouts)]
        now = time.time_ns()
        sec, nanosec = divmod(now, 1_000_000_000)
        if imu_pub is not None:  # the rate of the step first, as a gyro on the bus would
            imu.header.stamp.sec, imu.header.stamp.nanosec = sec, nanosec
            imu_pub.publish(imu)
        pub.publish(encode_image(sec, nanosec, 'raw', h, w, enc, step, data))
        returned[i] = time.time_ns()
        stamps[i] = now
    np.save(out, np.stack([stamps, returned]))
    time.sleep(0.5)  # let the last samples leave before the writer is destroyed
    if joiner is not None and joiner.wait(timeout=60) != 0:
        return 1
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


def _passthrough_node() -> int:
    """Run the quadrant node with a decoder that costs nothing (conversion and publishing)."""
    from sun_sensor_ros.core.quadrant.kind import QuadrantKind
    from sun_sensor_ros.core.result import DecodeResult
    from sun_sensor_ros.nodes.process import run_node
    from sun_sensor_ros.nodes.sensor_node import SensorNode

    class _Constant:
        def decode(self, raw: np.ndarray, stamps_ns: object = None) -> DecodeResult:
            n = raw.shape[0]
            return DecodeResult(np.tile([0.0, 0.0, 1.0], (n, 1)), np.zeros(n, np.uint32),
                                np.full(n, 0.01), {e.name: e.column(n) for e in kind.extras})

        def reset(self) -> None:
            pass

    class _Passthrough(QuadrantKind):
        def decoder(self, cfg: object) -> _Constant:
            return _Constant()

        def warm_up(self, cfg: object) -> None:
            pass

    kind = _Passthrough()
    return run_node(lambda: SensorNode(kind, 'quadrant_sun_sensor'), None,
                    prog='passthrough_sun_sensor')


# -- one node run ------------------------------------------------------------------------

@contextlib.contextmanager
def _revision(rev: Optional[str]) -> Iterator[Optional[Path]]:
    """Yield a temporary git worktree of ``rev`` (None: no revision, this checkout)."""
    if not rev:
        yield None
        return
    with tempfile.TemporaryDirectory(prefix='bench_rev_') as tmp:
        path = Path(tmp) / 'tree'
        subprocess.run(['git', 'worktree', 'add', '--detach', str(path), rev], cwd=ROOT,
                       check=True, capture_output=True)
        try:
            yield path
        finally:
            subprocess.run(['git', 'worktree', 'remove', '--force', str(path)], cwd=ROOT,
                           capture_output=True)


def _node_command(sensor: str, rev_dir: Optional[Path]
                  ) -> Tuple[str, List[str], bool, Dict[str, str]]:
    """Return ``(executable or module, args, is_module, extra env)`` that start the node.

    With ``rev_dir`` (a checkout of another revision) the node's package comes from there
    (PYTHONPATH): ``sun_sensor_ros.nodes.sensor_node.main`` with the kind where that module
    exists, else the older per-sensor module ``python -m sun_sensor_ros.nodes.<kind>_node``.
    """
    exe, _ = NODES[sensor]
    if sensor == 'passthrough':
        if rev_dir is not None:
            raise ValueError("--rev: the passthrough node is this revision's own")
        return sys.executable, ['-P', str(Path(__file__).resolve()), '--passthrough-node'], \
            False, {}
    if rev_dir is None:
        return exe, [], False, {}
    # -P: the working folder (this checkout) must not come before PYTHONPATH (the revision)
    env = {'PYTHONPATH': str(rev_dir)}
    if (rev_dir / 'sun_sensor_ros' / 'nodes' / 'sensor_node.py').is_file():
        run = 'import sys; from sun_sensor_ros.nodes.sensor_node import main; sys.exit(main())'
        return sys.executable, ['-P', '-c', run, sensor], False, env
    return sys.executable, ['-P', '-m', f'sun_sensor_ros.nodes.{sensor}_node'], False, env


def measure(sensor: str, rate_hz: float = 1000.0, duration_s: float = 10.0,
            env: Optional[Dict[str, str]] = None,
            params: Optional[Dict[str, str]] = None, qos_mode: str = 'best_effort',
            rev_dir: Optional[Path] = None, join_at_s: float = -1.0) -> Dict[str, float]:
    """Run one node at ``rate_hz`` for ``duration_s``; return counts and latencies (ms).

    With ``join_at_s`` >= 0 another participant joins the domain that long after the first
    input (the discovery transient).
    """
    import gc

    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import Vector3Stamped
    import rclpy
    from rclpy.experimental import EventsExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    from sun_sensor_ros.launching import Launcher
    from sun_sensor_ros.nodes.latency_trace import ENV as TRACE_ENV

    exe, yaml_file = NODES[sensor]
    ns = f'bench_{sensor}'
    command, args, module, node_env = _node_command(sensor, rev_dir)
    if sensor in TRACKING:
        params = dict(params or {}, **{'tracking.enabled': 'true'})
    with tempfile.TemporaryDirectory() as tmp, Launcher(env=env) as launcher:
        trace_file = os.path.join(tmp, 'trace.npz')
        node_env = dict(node_env, **{TRACE_ENV: trace_file})
        pfiles = [ROOT / yaml_file] if (ROOT / yaml_file).is_file() else []
        extra = [a for k, v in (params or {}).items() for a in ('-p', f'{k}:={v}')]
        proc = launcher.start(command, name=exe, namespace=ns, node_name=exe,
                              params_files=pfiles, ros_args=extra, args=args,
                              python_module=module, env=node_env)
        ctx = launcher.context()
        node = rclpy.create_node('latency_receiver', context=ctx)
        arrivals: Dict[str, Dict[int, int]] = {'v': {}, 's': {}}
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        stamp_of = struct.Struct('<Ii').unpack_from

        def recorder(key: str):
            table = arrivals[key]

            def cb(data: bytes) -> None:  # serialized: the stamp is bytes 4..12 of the CDR
                t = time.time_ns()
                sec, nanosec = stamp_of(data, 4)
                table[sec * 1_000_000_000 + nanosec] = t
            return cb

        node.create_subscription(Vector3Stamped, f'/{ns}/sun_vector', recorder('v'), qos,
                                 raw=True)
        node.create_subscription(DiagnosticArray, f'/{ns}/status', recorder('s'), qos,
                                 raw=True)
        seen = {'inputs_total': 0}

        def on_diagnostics(msg) -> None:
            for st in msg.status:
                if st.name.startswith(f'/{ns}/'):
                    for kv in st.values:
                        if kv.key == 'inputs_total':
                            seen['inputs_total'] = int(kv.value)

        node.create_subscription(DiagnosticArray, '/diagnostics', on_diagnostics, 10)
        executor = EventsExecutor(context=ctx)  # the receiver must outpace the node
        executor.add_node(node)
        launcher.wait_for_topics(publishers=[f'/{ns}/sun_vector', f'/{ns}/status'],
                                 subscribers=[f'/{ns}/raw'], timeout_s=120.0)
        deadline = time.monotonic() + 10.0
        while (node.count_publishers(f'/{ns}/status') < 1 and time.monotonic() < deadline):
            executor.spin_once(timeout_sec=0.01)
        stamps_file = os.path.join(tmp, 'stamps.npy')
        gc.collect()
        gc.freeze()   # the receiver must not stall on its own start-up objects either
        cpu0_s = _cpu_time_s(proc.pid)
        pub = launcher.start(sys.executable, name='publisher',
                             args=['-P', str(Path(__file__).resolve()), '--publisher', sensor,
                                   '--topic', f'/{ns}/raw', '--rate', str(rate_hz),
                                   '--duration', str(duration_s), '--stamps', stamps_file,
                                   '--qos', qos_mode, '--join-at', str(join_at_s)])
        end = time.monotonic() + duration_s + 40.0
        while pub.poll() is None and time.monotonic() < end:
            executor.spin_once(timeout_sec=0.01)
        grace = time.monotonic() + 2.5  # > one /diagnostics period
        while time.monotonic() < grace:
            executor.spin_once(timeout_sec=0.01)
        cpu1_s = _cpu_time_s(proc.pid)
        if pub.poll() != 0 or not os.path.exists(stamps_file):
            raise RuntimeError(f'publisher failed:\n{pub.output()[-2000:]}')
        stamps, returned = np.load(stamps_file)
        node.destroy_node()
        codes = launcher.stop()
        node_rc = codes.get(exe)
        trace = dict(np.load(trace_file)) if os.path.exists(trace_file) else None
    out = _summarise(stamps, arrivals, node_rc)
    out.update(_attribute(stamps, arrivals, trace))
    out['node_inputs'] = float(seen['inputs_total'])
    out.update(_client_stalls(stamps, returned, rate_hz))
    # CPU time is far less sensitive to other load on the machine than latency is.
    out['cpu_us'] = (cpu1_s - cpu0_s) / max(seen['inputs_total'], 1) * 1e6
    return out


def _client_stalls(stamps: np.ndarray, returned: np.ndarray, rate_hz: float
                   ) -> Dict[str, float]:
    """Return the publisher's longest ``publish()`` call and pacing slip (ms).

    Both are the client's own: an input published late or a burst after a slip is no fault
    of the node, but it shows in the node's latency and drops.
    """
    if stamps.size < 2:
        return {'pub_call_max_ms': float('nan'), 'pub_slip_max_ms': float('nan')}
    return {'pub_call_max_ms': float((returned - stamps).max() * 1e-6),
            'pub_slip_max_ms': float((np.diff(stamps).max() - 1e9 / rate_hz) * 1e-6)}


def _cpu_time_s(pid: int) -> float:
    """Return the user + system CPU time (s) of process ``pid`` (Linux /proc)."""
    try:
        with open(f'/proc/{pid}/stat', encoding='ascii') as fh:
            fields = fh.read().rsplit(')', 1)[1].split()
    except OSError:
        return float('nan')
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def _summarise(stamps: np.ndarray, arrivals: Dict[str, Dict[int, int]],
               node_rc: Optional[int]) -> Dict[str, float]:
    lat = []
    drops = 0
    for s in stamps.tolist():
        tv = arrivals['v'].get(s)
        ts = arrivals['s'].get(s)
        if tv is None or ts is None:
            drops += 1
            continue
        lat.append((max(tv, ts) - s) * 1e-6)
    lat_ms = np.asarray(lat) if lat else np.full(1, np.nan)
    return {'inputs': float(stamps.size), 'pairs': float(len(lat)), 'drops': float(drops),
            'p50_ms': float(np.percentile(lat_ms, 50)), 'p99_ms': float(np.percentile(lat_ms, 99)),
            'max_ms': float(np.max(lat_ms)), 'over_2ms': float(np.sum(lat_ms > 2.0)),
            'over_10ms': float(np.sum(lat_ms > 10.0)),
            'node_rc': float(-1 if node_rc is None else node_rc)}


def _attribute(stamps: np.ndarray, arrivals: Dict[str, Dict[int, int]],
               trace: Optional[Dict[str, np.ndarray]]) -> Dict[str, float]:
    """Blame each late input (> 2 ms or dropped) on what the node's trace shows.

    A late input whose interval [stamp, arrival] overlaps a callback of the node longer
    than 1 ms is 'slow callback'; one overlapping a garbage collection longer than 1 ms is
    'gc'; otherwise the node was not the one busy ('waiting': scheduling, the clients, the
    middleware). Without a trace (an older revision) the counts are NaN.
    """
    nan = float('nan')
    if trace is None:
        return {'cb_max_ms': nan, 'gc_max_ms': nan, 'late_slow_cb': nan, 'late_gc': nan,
                'late_waiting': nan}
    cb_s, cb_d = trace['start_ns'], trace['duration_ns']
    # collections while messages flow (the node's own one before it spins is harmless)
    during = trace['gc_start_ns'] >= (cb_s.min() if cb_s.size else 0)
    gc_s, gc_d = trace['gc_start_ns'][during], trace['gc_duration_ns'][during]
    slow = cb_d > 1_000_000
    long_gc = gc_d > 1_000_000
    counts = {'late_slow_cb': 0, 'late_gc': 0, 'late_waiting': 0}
    end_default = stamps.max() + 50_000_000 if stamps.size else 0
    for s in stamps.tolist():
        tv, ts = arrivals['v'].get(s), arrivals['s'].get(s)
        end = max(tv, ts) if tv is not None and ts is not None else end_default
        if end - s <= 2_000_000:
            continue
        if (long_gc & (gc_s < end) & (gc_s + gc_d > s)).any():
            counts['late_gc'] += 1
        elif (slow & (cb_s < end) & (cb_s + cb_d > s)).any():
            counts['late_slow_cb'] += 1
        else:
            counts['late_waiting'] += 1
    return {'cb_max_ms': float(cb_d.max() * 1e-6) if cb_d.size else nan,
            'gc_max_ms': float(gc_d.max() * 1e-6) if gc_d.size else 0.0,
            **{k: float(v) for k, v in counts.items()}}


def _met(r: Dict[str, float], ref: Optional[Dict[str, float]], transient: bool) -> bool:
    """Return whether row ``r`` meets its bars (``ref``: the passthrough's row, same QoS).

    A steady-state row meets all of issue 15's bars; a discovery-transient row only the
    one a node can keep through a stall of the middleware: nothing lost.
    """
    if transient:
        return r['drops'] == 0
    p50_ok = ref is None or r['p50_ms'] <= TARGET_P50_VS_PASSTHROUGH * ref['p50_ms']
    return (r['drops'] == 0 and r['p99_ms'] <= TARGET_P99_MS and r['max_ms'] <= TARGET_MAX_MS
            and p50_ok)


def _table(rows: Dict[Tuple[str, str, bool], Dict[str, float]], rate_hz: float,
           duration_s: float) -> str:
    """Return the markdown tables of ``rows`` keyed by (node, publisher QoS, transient)."""
    head = (f'Node latency, input stamp -> both outputs received, {rate_hz:.0f} Hz for '
            f'{duration_s:.0f} s from another process. Steady state (sending starts '
            f'{DISCOVERY_SETTLE_S:g} s after the match) bars: 0 drops, p99 <= '
            f'{TARGET_P99_MS:.1f} ms, max <= {TARGET_MAX_MS:.0f} ms, p50 <= '
            f"{TARGET_P50_VS_PASSTHROUGH:g} x the passthrough's with the same publisher. "
            f'Discovery transient (another participant joins {JOIN_AT_S:g} s in): 0 drops; '
            "the stall is the middleware's (see the passthrough row and the client's own "
            'publish() calls)')
    lines = [head, '',
             '| node | publisher | joins | inputs | node received | output pairs | drops | '
             'p50 ms | p99 ms | max ms | > 2 ms | > 10 ms | client publish() max ms | '
             'node CPU us/msg | exit | met |',
             '|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|']
    blame = ['', 'Late inputs (> 2 ms or dropped) by what the node was doing (node trace):', '',
             '| node | publisher | joins | slowest callback ms | longest GC ms | during a slow '
             'callback | during a GC | node not busy |',
             '|---|---|---|---:|---:|---:|---:|---:|']
    for (name, qos, transient), r in rows.items():
        met = _met(r, rows.get(('passthrough_sun_sensor', qos, transient)), transient)
        joins = f'at {JOIN_AT_S:g} s' if transient else '-'
        lines.append(f"| {name} | {qos} | {joins} | {r['inputs']:.0f} | {r['node_inputs']:.0f} "
                     f"| {r['pairs']:.0f} | {r['drops']:.0f} | "
                     f"{r['p50_ms']:.3f} | {r['p99_ms']:.3f} | {r['max_ms']:.3f} | "
                     f"{r['over_2ms']:.0f} | {r['over_10ms']:.0f} | {r['pub_call_max_ms']:.1f} | "
                     f"{r['cpu_us']:.0f} | {r['node_rc']:.0f} | {'yes' if met else 'NO'} |")
        blame.append(f"| {name} | {qos} | {joins} | {r['cb_max_ms']:.2f} | "
                     f"{r['gc_max_ms']:.2f} | {r['late_slow_cb']:.0f} | {r['late_gc']:.0f} | "
                     f"{r['late_waiting']:.0f} |")
    return '\n'.join(lines + blame)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Measure both nodes and print the table; ``argv`` defaults to no options."""
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--duration', type=float, default=10.0, help='seconds per node')
    parser.add_argument('--rate', type=float, default=1000.0, help='input rate (Hz)')
    parser.add_argument('--sensors', nargs='+', choices=sorted(NODES),
                        default=['quadrant', 'array', 'passthrough', 'quadrant_tracking'],
                        help='passthrough: the quadrant node with a no-cost decoder; '
                        'quadrant_tracking: with tracking.enabled and an Imu topic')
    parser.add_argument('--executor', choices=('events', 'single_threaded'), default=None,
                        help='executor of the node (default: its parameter, events)')
    parser.add_argument('--param', action='append', default=[], metavar='NAME:=VALUE',
                        help='extra node parameter (repeatable), e.g. decoder.method:=polynomial')
    parser.add_argument('--qos', nargs='+', choices=QOS_MODES, default=list(QOS_MODES),
                        help='publisher QoS: best_effort (sensor data) and/or reliable '
                        '(depth 5000); default both')
    parser.add_argument('--rev', default=None,
                        help='run the sensor nodes of this git revision (a temporary '
                        'worktree), for before/after tables; the clients stay this '
                        "revision's")
    parser.add_argument('--nice', type=int, default=0,
                        help='niceness increment of all three processes (negative, as root: '
                        'priority over other load on a shared machine)')
    parser.add_argument('--transient', nargs='*', choices=sorted(NODES),
                        default=['quadrant', 'passthrough'],
                        help='nodes also measured with a participant joining the domain '
                        f'{JOIN_AT_S:g} s in (default: quadrant passthrough; none: no option '
                        'values)')
    parser.add_argument('--inner', action='store_true', help=argparse.SUPPRESS)
    parser.add_argument('--joiner', type=float, help=argparse.SUPPRESS)
    parser.add_argument('--join-at', type=float, default=-1.0, help=argparse.SUPPRESS)
    parser.add_argument('--publisher', choices=sorted(NODES), help=argparse.SUPPRESS)
    parser.add_argument('--passthrough-node', action='store_true', help=argparse.SUPPRESS)
    parser.add_argument('--topic', help=argparse.SUPPRESS)
    parser.add_argument('--stamps', help=argparse.SUPPRESS)
    argv = list(argv) if argv is not None else []
    if '--passthrough-node' in argv:
        return _passthrough_node()  # its other arguments are --ros-args for rclpy
    args = parser.parse_args(argv)
    if args.joiner is not None:
        return _joiner(args.joiner)
    if args.publisher:
        return _publisher(args.publisher, args.topic, args.rate, args.duration, args.stamps,
                          args.qos[0], args.join_at)
    if not args.inner:
        if args.nice:
            os.nice(args.nice)  # inherited by the node and publisher processes
        # Measure in a clean interpreter: ``-P`` keeps this folder off sys.path (the bench
        # modules are named bench_*.py so that none shadows a stdlib module anyway).
        # Its output is printed from here, so bench/run.py's tee to the results file sees it.
        res = subprocess.run([sys.executable, '-P', str(Path(__file__).resolve()), '--inner']
                             + argv, stdout=subprocess.PIPE, text=True)
        print(res.stdout, end='')
        if res.returncode:
            raise RuntimeError(f'node latency measurement failed (exit code {res.returncode})')
        return 0
    env = {'SUN_SENSOR_EXECUTOR': args.executor} if args.executor else None
    params = dict(p.split(':=', 1) for p in args.param)
    rows = {}
    load_before = os.getloadavg()[0]
    with _revision(args.rev) as rev_dir:
        runs = [(s, False) for s in args.sensors] + [(s, True) for s in args.transient]
        runs = [(s, t) for s, t in runs if not (rev_dir and s == 'passthrough')]
        for transient in (False, True):
            for qos in args.qos:
                for sensor in [s for s, t in runs if t == transient]:
                    name = NODES[sensor][0] + (' + tracking' if sensor in TRACKING else '')
                    rows[(name, qos, transient)] = measure(
                        sensor, args.rate, args.duration, env, params, qos, rev_dir,
                        JOIN_AT_S if transient else -1.0)
    if args.rev:
        print(f'sensor nodes of revision {args.rev}')
    print(_table(rows, args.rate, args.duration))
    # Three Python processes per run share the machine: other load distorts the numbers.
    print(f'\n{os.cpu_count()} CPUs; 1-min load average {load_before:.2f} before, '
          f'{os.getloadavg()[0]:.2f} after; node parameters: {params or "as in the YAML"}; '
          f'executor: {args.executor or "events"}; niceness {os.nice(0)}')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
