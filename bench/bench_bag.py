# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""``sun_sensor_bag process`` throughput (target: at least 20,000 raw messages/s).

Writes simulated telemetry bags (quadrant and array) with rosbags, runs
:func:`sun_sensor_ros.pipeline.bags.process_bag` on them and prints raw messages decoded per
second of wall time and of CPU time (the machine may be shared), the total messages
handled (read + written) per second, and where the time goes per message: bag read, CDR
split of the raw Images (``decode_images_uniform``), the shared message path
(``pipeline.path``: ``convert_values`` + ``decode``, one conversion and one decoder call
per chunk; ``outputs``: stamp check and status strings, column by column) and CDR encode of both
outputs.

Run alone: ``.venv/bin/python bench/bench_bag.py [--n N]``.
"""

import argparse
from pathlib import Path
import shutil
import sys
import tempfile
import time
from typing import Dict, List, Optional

TARGET_MSGS_S = 20000.0


def _cpu() -> float:
    """CPU time of this process and its finished children (s)."""
    import os
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def _stages(bag: Path, sensor: str, params: Optional[str], n_max: int = 20000
            ) -> Dict[str, float]:
    """CPU microseconds per raw message of each stage of the offline path (chunks of 4096)."""
    from sun_sensor_ros.io.bags import BagReader
    from sun_sensor_ros.io.cdr import decode_images_uniform, OutputEncoder
    from sun_sensor_ros.io.image import payload_to_array
    from sun_sensor_ros.pipeline.path import (convert_values, decode, outputs, StampChecker,
                                              stamps_ns)
    from sun_sensor_ros.pipeline.serialized import build_pipeline
    pipe = build_pipeline(sensor, params, f'/{sensor}')
    clock = time.process_time
    t0 = clock()
    with BagReader(bag) as b:
        everything = [m.data for m in b.messages([f'/{sensor}/raw'])]
    t1 = clock()
    read_us = (t1 - t0) * 1e6 / max(len(everything), 1)
    datas = everything[:n_max]
    n = len(datas)
    enc = OutputEncoder(pipe.frame_id, pipe.status_name, 'hw')
    checker = StampChecker()
    spent = [0.0] * 4
    for k in range(0, n, 4096):
        chunk = datas[k:k + 4096]
        a = clock()
        first, secs, nanosecs, payload = decode_images_uniform(chunk)
        b_ = clock()
        stamps = list(zip(secs, nanosecs))
        conv = convert_values(payload_to_array(first, payload), first.encoding, pipe.state)
        res = decode(conv, stamps_ns(stamps), pipe.state)
        c = clock()
        out = outputs(res, conv, stamps, checker)
        d = clock()
        enc.encode_statuses(secs, nanosecs, out.status)
        for sec, nanosec, (x, y, z) in zip(secs, nanosecs, out.vectors):
            enc.encode_vector(sec, nanosec, x, y, z)
        e = clock()
        for i, dt in enumerate((b_ - a, c - b_, d - c, e - d)):
            spent[i] += dt
    us = 1e6 / max(n, 1)
    return {'bag read': read_us, 'CDR split Images': spent[0] * us,
            'convert + decode (batched)': spent[1] * us,
            'stamps + status strings': spent[2] * us, 'CDR encode outputs': spent[3] * us}


def run(n_quadrant: int = 100000, n_array: int = 20000, keep: bool = False) -> List[Dict]:
    """Write the bags, process them, print the tables; return the measured rows."""
    from sun_sensor_ros.core.quadrant.sim import QuadrantSimParams
    from sun_sensor_ros.io.telemetry_bag import write_telemetry_bag
    from sun_sensor_ros.launching import config_file
    from sun_sensor_ros.pipeline.bags import process_bag
    tmp = Path(tempfile.mkdtemp(prefix='bench_bag_'))
    rows = []
    try:
        cases = [('quadrant', n_quadrant, str(config_file('horyu4_quadrant.yaml'))),
                 ('array', n_array, str(config_file('descent_array.yaml')))]
        for sensor, n, params in cases:
            src = tmp / f'{sensor}_in'
            sim = QuadrantSimParams(noise_sigma_v=0.0066, adc_bits=12,
                                    source_diameter_deg=0.53) if sensor == 'quadrant' else None
            t = time.perf_counter()
            write_telemetry_bag(str(src), sensor, n, rate_hz=1000.0, sim_params=sim)
            t_write = time.perf_counter() - t
            stages = _stages(src, sensor, params)
            for jobs in ((1, 0) if sensor == 'quadrant' else (1,)):
                dst = tmp / f'{sensor}_out_{jobs}'
                wall0, cpu0 = time.perf_counter(), _cpu()
                summary = process_bag(str(src), str(dst), params, progress=False, jobs=jobs)
                wall, cpu = time.perf_counter() - wall0, _cpu() - cpu0
                n_in = summary.counts['inputs']
                rows.append({'sensor': sensor, 'n': n_in, 'jobs': summary.jobs, 'wall_s': wall,
                             'cpu_s': cpu, 'raw_per_s_wall': n_in / wall,
                             'raw_per_s_cpu': n_in / cpu,
                             'total_per_s_wall': (n_in + summary.written) / wall,
                             'valid': summary.counts['valid'], 'write_s': t_write,
                             'stages': stages})
    finally:
        if not keep:
            shutil.rmtree(tmp, ignore_errors=True)
    print(f'sun_sensor_bag process throughput (target >= {TARGET_MSGS_S:,.0f} raw msgs/s; '
          'decoders as configured in the shipped YAML)\n')
    print(f"{'sensor':<9} {'raw msgs':>9} {'jobs':>4} {'wall s':>7} {'cpu s':>7} "
          f"{'raw/s wall':>11} {'raw/s cpu':>10} {'all msgs/s':>11} {'target':>7}")
    for r in rows:
        ok = 'met' if r['raw_per_s_wall'] >= TARGET_MSGS_S else 'MISSED'
        print(f"{r['sensor']:<9} {r['n']:>9} {r['jobs']:>4} {r['wall_s']:>7.2f} "
              f"{r['cpu_s']:>7.2f} "
              f"{r['raw_per_s_wall']:>11,.0f} {r['raw_per_s_cpu']:>10,.0f} "
              f"{r['total_per_s_wall']:>11,.0f} {ok:>7}")
    print('\n"all msgs/s" counts every message read or written (1 raw in, 2 outputs out);')
    print('"cpu s" includes the worker processes; jobs > 1: quadrant chunks decoded in')
    print('parallel (same bytes out). Wall rates depend on how busy the machine is.')
    print('\nCPU time per raw message by stage (us):')
    names = list(rows[0]['stages']) if rows else []
    per_sensor = {r['sensor']: r['stages'] for r in rows}
    print(f"{'stage':<30}" + ''.join(f'{s:>10}' for s in per_sensor))
    for name in names:
        print(f'{name:<30}' + ''.join(f'{st[name]:>10.1f}' for st in per_sensor.values()))
    totals = ''.join(f'{sum(st.values()):>10.1f}' for st in per_sensor.values())
    print(f"{'total of these stages':<30}" + totals)
    return rows


def main(argv: Optional[List[str]] = None) -> None:
    """Entry point for bench/run.py (section ``bag``) and for running this file alone."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--n', type=int, default=100000, help='quadrant messages')
    parser.add_argument('--n-array', type=int, default=20000, help='array messages')
    args = parser.parse_args(argv if argv is not None else
                             (sys.argv[1:] if __name__ == '__main__' else []))
    run(args.n, args.n_array)


if __name__ == '__main__':
    main()
