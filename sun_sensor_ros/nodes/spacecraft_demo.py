# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The spacecraft demo (``sun_sensor_demo --spacecraft``): the body-frame vector live.

Starts the plan of ``spacecraft.launch.py sim:=true``
(:func:`sun_sensor_ros.spacecraft_plan.plan_spacecraft`: six CSS faces, the quadrant on
+X, the array on +Y, the simulated tumbling spacecraft, ``sun_sensor_fusion``) in a
private ROS domain, prints once a second the body-frame sun vector, its sigma, its state,
the sensors that carry it and those excluded, and its error against the simulator's
``body/truth``; then a summary (valid fraction, RMS error, largest error over sigma, the
time each sensor carried the vector) and the exit codes. Exit 0 when every process
exited 0 and fused outputs arrived.
"""

import math
import sys
import time
from typing import Any, Dict, Optional, TextIO

import numpy as np

from sun_sensor_ros.launching import config_file, find_executable, Launcher
from sun_sensor_ros.spacecraft_plan import FUSION_FILE, plan_spacecraft

__all__ = ['run_spacecraft_demo']

_NS = 1_000_000_000


def _stamp(msg: Any) -> int:
    return msg.header.stamp.sec * _NS + msg.header.stamp.nanosec


def run_spacecraft_demo(duration_s: float = 20.0, out: Optional[TextIO] = None) -> int:
    """Run the demo for ``duration_s`` seconds; return the exit code."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import Vector3Stamped
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    out = out or sys.stdout
    config = str(config_file(FUSION_FILE).parent)
    plan = plan_spacecraft({'sim': 'true'}, config)
    truth: Dict[int, np.ndarray] = {}
    fused: Dict[int, Dict[str, Any]] = {}
    with Launcher(stop_timeout_s=5.0) as launcher:
        for n in plan:
            exe, module = n.executable, False
            if exe == 'sun_sensor_fusion':
                try:
                    find_executable(exe)
                except FileNotFoundError:   # an install older than the fusion: its module
                    exe, module = 'sun_sensor_ros.nodes.fusion_node', True
            launcher.start(exe, name=n.name, namespace=n.namespace or None, node_name=n.name,
                           params_files=n.params_files, params=n.params, args=n.arguments,
                           python_module=module)
        ctx = launcher.context()
        node = rclpy.create_node('spacecraft_demo', context=ctx, start_parameter_services=False)
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)

        def on_truth(m: Any) -> None:
            truth[_stamp(m)] = np.array([m.vector.x, m.vector.y, m.vector.z])

        def on_vec(m: Any) -> None:
            fused.setdefault(_stamp(m), {})['v'] = np.array([m.vector.x, m.vector.y,
                                                             m.vector.z])

        def on_status(m: Any) -> None:
            fused.setdefault(_stamp(m), {}).update(
                {kv.key: kv.value for kv in m.status[0].values})
        node.create_subscription(Vector3Stamped, '/body/truth', on_truth, qos)
        node.create_subscription(Vector3Stamped, '/body/sun_vector', on_vec, qos)
        node.create_subscription(DiagnosticArray, '/body/status', on_status, qos)
        executor = SingleThreadedExecutor(context=ctx)
        executor.add_node(node)
        print(f'{"t s":>6s}  {"body sun vector":^26s} {"sigma":>7s} {"err deg":>8s} '
              f'{"state":<12s} contributors / excluded', file=out)
        try:
            launcher.wait_for_topics(publishers=['/body/sun_vector', '/body/truth'],
                                     timeout_s=60.0)
            start = time.monotonic()
            next_print = start + 1.0
            while time.monotonic() - start < duration_s:
                launcher.check_alive()
                executor.spin_once(timeout_sec=0.02)
                if time.monotonic() >= next_print and fused:
                    next_print += 1.0
                    _row(fused, truth, time.monotonic() - start, out)
        finally:
            executor.shutdown()
            node.destroy_node()
        codes = launcher.stop()
    return _summary(fused, truth, codes, out)


def _error(f: Dict[str, Any], t: Optional[np.ndarray]) -> float:
    v = f.get('v')
    if t is None or v is None or not np.isfinite(v).all():
        return math.nan
    return math.degrees(math.acos(max(-1.0, min(1.0, float(v @ t)))))


def _row(fused: Dict[int, Dict[str, Any]], truth: Dict[int, np.ndarray], t_s: float,
         out: TextIO) -> None:
    whole = [k for k, f in fused.items() if 'v' in f and 'state' in f]
    if not whole:           # a vector whose status is still on its way
        return
    stamp = max(whole)
    f = fused[stamp]
    v = f['v']
    vec = ' '.join(f'{c:+.4f}' for c in v) if np.isfinite(v).all() else '(none)'
    excl = f" / {f['excluded']}" if f.get('excluded') else ''
    print(f'{t_s:6.1f}  {vec:^26s} {float(f["sigma_deg"]):7.3f} '
          f'{_error(f, truth.get(stamp)):8.3f} {f["state"]:<12s} '
          f"{f.get('contributors') or '-'}{excl}", file=out)


def _summary(fused: Dict[int, Dict[str, Any]], truth: Dict[int, np.ndarray],
             codes: Dict[str, int], out: TextIO) -> int:
    rows = [f for k, f in fused.items() if 'v' in f and 'state' in f and k in truth]
    errs = [(_error(f, truth[k]), float(f['sigma_deg'])) for k, f in fused.items()
            if 'v' in f and 'state' in f and k in truth]
    ok = [(e, s) for e, s in errs if math.isfinite(e)]
    carried: Dict[str, int] = {}
    for f in rows:
        for name in filter(None, f.get('contributors', '').split(',')):
            carried[name] = carried.get(name, 0) + 1
    print(f'\nfused outputs {len(rows)}, valid {len(ok)} '
          f'({100 * len(ok) / max(len(rows), 1):.1f} %, eclipses aside)', file=out)
    if ok:
        rms = math.sqrt(sum(e * e for e, _ in ok) / len(ok))
        print(f'RMS error {rms:.3f} deg, largest error / sigma '
              f'{max(e / s for e, s in ok):.2f}', file=out)
    print('carried by: ' + ', '.join(f'{n} {100 * c / max(len(rows), 1):.0f} %'
                                     for n, c in sorted(carried.items())), file=out)
    print('exit codes: ' + ', '.join(f'{n} {c}' for n, c in codes.items()), file=out)
    return 0 if rows and all(c == 0 for c in codes.values()) else 1
