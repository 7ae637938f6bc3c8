# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The shared ROS-free message path: no rclpy, and batched == one message at a time."""

import subprocess
import sys
import textwrap

from cdr_reference import encode_status
import numpy as np
from pipeline_rows import output_row
import pytest

from sun_sensor_ros.core.flags import Flag
from sun_sensor_ros.core.registry import get_kind
from sun_sensor_ros.io.cdr import decode_image, encode_image
from sun_sensor_ros.launching import config_file
from sun_sensor_ros.pipeline.path import (build_state, convert, decode, NODE_PARAMS, outputs,
                                          resolve_node_params, StampChecker, stamps_ns)

_BLOCKER = textwrap.dedent("""
    import sys
    BLOCKED = ('rclpy', 'rcl_interfaces', 'sensor_msgs', 'geometry_msgs', 'diagnostic_msgs',
               'builtin_interfaces', 'rosgraph_msgs', 'std_msgs')

    class Blocker:
        def find_spec(self, name, path=None, target=None):
            if name.split('.')[0] in BLOCKED:
                raise ImportError(f'{name} is blocked: the offline path must be ROS-free')
            return None

    sys.meta_path.insert(0, Blocker())
""")


def test_offline_path_imports_and_runs_without_rclpy(tmp_path):
    """Import the pipeline, bag processing and ``sun_sensor_bag process`` with rclpy blocked."""
    script = _BLOCKER + textwrap.dedent(f"""
        import sun_sensor_ros.pipeline
        import sun_sensor_ros.cli.bag
        from sun_sensor_ros.io.telemetry_bag import write_telemetry_bag
        from sun_sensor_ros.launching import config_file
        from sun_sensor_ros.pipeline.bags import process_bag
        for sensor, cfg in (('quadrant', 'horyu4_quadrant.yaml'),
                            ('array', 'descent_array.yaml')):
            src = {str(tmp_path)!r} + '/in_' + sensor
            write_telemetry_bag(src, sensor, 50, rate_hz=100.0)
            s = process_bag(src, src + '_out', str(config_file(cfg)), progress=False, jobs=1)
            assert s.counts['inputs'] == 50, s.counts
        assert not any(m.split('.')[0] == 'rclpy' for m in sys.modules)
        print('ok')
    """)
    res = subprocess.run([sys.executable, '-c', script], capture_output=True, text=True,
                         timeout=300)
    assert res.returncode == 0, res.stderr[-3000:]
    assert res.stdout.strip().endswith('ok')


def _state(sensor):
    from sun_sensor_ros.io.params import load_params_file
    kind = get_kind(sensor)
    given = load_params_file(str(config_file(kind.params_file)), kind.node_name, '/')
    values, _ = resolve_node_params(kind.specs + NODE_PARAMS, given)
    return kind, values


def _outputs(msgs, state, checker):
    """Run the message path over ``msgs`` (CDR image views) with their stamps."""
    stamps = [(m.sec, m.nanosec) for m in msgs]
    conv = convert(msgs, state)
    res = decode(conv, stamps_ns(stamps), state)
    return outputs(res, conv, stamps, checker), res


def _images(sensor, n, rng):
    """CDR-decoded raw images of one layout, some of them malformed."""
    out = []
    for i in range(n):
        if sensor == 'quadrant':
            arr = rng.uniform(0.2, 0.8, size=(2, 2)).astype('<f4')
            enc = '32FC1'
            if i % 7 == 3:
                arr[0, 1] = np.nan          # rejected by the conversion
            if i % 11 == 5:
                arr[1, 0] = -5.0            # rejected by the decoder (BAD_INPUT)
        else:
            arr = np.zeros((2, 144), np.uint8)
            lo = int(rng.integers(10, 60))
            arr[:, lo:lo + 25] = 1
            arr[:, lo + 45:lo + 70] = 1
            enc = 'mono8'
            if i % 9 == 4:
                arr[0, 3] = 7                # a code above the 1-bit range
        data = arr.tobytes()
        out.append(decode_image(encode_image(i // 3, i, 'raw', 2, arr.shape[1], enc,
                                             arr.shape[1] * arr.itemsize, data)))
    return out


@pytest.mark.parametrize('sensor', ['quadrant', 'array'])
def test_batch_equals_one_at_a_time(sensor):
    """The path over a chunk == the same path per message, bit for bit."""
    rng = np.random.default_rng(7)
    msgs = _images(sensor, 40, rng)
    kind, values = _state(sensor)
    batch_state = build_state(kind, values)
    single_state = build_state(kind, values)  # its own decoder history
    out, _ = _outputs(msgs, batch_state, StampChecker())
    rows = [output_row(out, i) for i in range(len(out))]
    checker = StampChecker()
    assert any(out.problems) and not all(out.problems)
    for i, msg in enumerate(msgs):
        one, _ = _outputs([msg], single_state, checker)
        row = output_row(one, 0)
        assert (row.problem, row.error) == (rows[i].problem, rows[i].error)
        assert row.flags == rows[i].flags and row.anomaly == rows[i].anomaly
        assert row.values == rows[i].values and row.message == rows[i].message
        # The decoders are bitwise batch-invariant (one compiled code path per sample).
        assert np.array_equal([row.x, row.y, row.z], [rows[i].x, rows[i].y, rows[i].z],
                              equal_nan=True)
    # repeated stamps (i // 3) are anomalies; NaN vector exactly where invalid
    assert sum(bool(r.anomaly) for r in rows) > 0
    for r in rows:
        assert np.isnan(r.x) == (r.level == 2)
    assert any(r.flags & int(Flag.BAD_INPUT) for r in rows)


@pytest.mark.parametrize('sensor', ['quadrant', 'array'])
def test_status_columns_encode_as_single_statuses(sensor):
    """OutputEncoder.encode_statuses over a batch == each row alone, byte for byte."""
    from sun_sensor_ros.io.cdr import OutputEncoder
    rng = np.random.default_rng(3)
    msgs = _images(sensor, 30, rng)
    kind, values = _state(sensor)
    out, _ = _outputs(msgs, build_state(kind, values), StampChecker())
    enc = OutputEncoder('frame_x', '/ns/node', 'hw')
    many = enc.encode_statuses([m.sec for m in msgs], [m.nanosec for m in msgs], out.status)
    for i, m in enumerate(msgs):
        r = output_row(out, i)
        assert many[i] == encode_status(enc, m.sec, m.nanosec, r.level, r.message, r.values)
    assert any(out.status.errors)
