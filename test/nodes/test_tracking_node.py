# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The quadrant node with tracking on, as a process: Imu in, both output pairs out.

The node's four outputs per raw message are compared byte for byte with the same message
path run offline (:class:`~sun_sensor_ros.pipeline.serialized.SensorPipeline`, what
``sun_sensor_bag process`` runs), with the gyro samples given ahead of the raw messages
as the client publishes them.
"""

from pathlib import Path
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3, Vector3Stamped
import numpy as np
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from sensor_msgs.msg import Image, Imu

from sun_sensor_ros.core.flags import Flag
from sun_sensor_ros.core.tracking import scenarios as sc
from sun_sensor_ros.core.tracking.paths import gyro_samples, make_path, sensor_samples
from sun_sensor_ros.launching import Launcher
from sun_sensor_ros.pipeline.serialized import build_pipeline

ROOT = Path(__file__).resolve().parents[2]
EXE = 'quadrant_sun_sensor'
YAML = ROOT / 'config' / 'horyu4_quadrant.yaml'
TOPICS = ('sun_vector', 'status', 'filtered/sun_vector', 'filtered/status')
AHEAD = 5          # gyro samples sent this many sensor samples ahead of the raw ones


def _messages():
    """Return (raw Images, Imu messages per sample index, sun) along a path to the edge."""
    pipe = build_pipeline('quadrant', str(YAML))
    kind, cfg = pipe.kind, pipe.cfg
    path = make_path((0.0, 0.0), [((4.95, 0.6), 2.0), ((3.0, 0.0), 2.0)], hold_s=0.2)
    rng = np.random.default_rng(24)
    raw, _ = sensor_samples(kind, cfg, path, rng)
    g_t, g_w = gyro_samples(path, sc.GYRO_NOISE_DEG_S_RT_HZ, sc.GYRO_BIAS_DEG_S, rng)
    values, encoding = kind.to_images(raw, cfg)
    images, imus = [], []
    for i, t in enumerate(path.stamps_ns.tolist()):
        img = Image()
        arr = values[i].astype('<f4' if encoding == '32FC1' else '<f8')
        img.header.stamp.sec, img.header.stamp.nanosec = 100 + t // 10**9, t % 10**9
        img.height, img.width = arr.shape
        img.encoding = '32FC1' if arr.dtype.itemsize == 4 else '64FC1'
        img.step = arr.shape[1] * arr.itemsize
        img.data = arr.tobytes()
        images.append(img)
        imu = Imu()
        tg = int(g_t[i])
        imu.header.stamp.sec, imu.header.stamp.nanosec = 100 + tg // 10**9, tg % 10**9
        imu.angular_velocity = Vector3(x=float(g_w[i, 0]), y=float(g_w[i, 1]),
                                       z=float(g_w[i, 2]))
        imus.append(imu)
    return images, imus


def _warm_up_image() -> Image:
    """Return a message the node rejects (BAD_INPUT) stamped before the path: no estimate."""
    img = Image()
    img.header.stamp.sec = 1
    img.height, img.width, img.encoding, img.step, img.data = 1, 1, 'mono8', 1, b'\x00'
    return img


def _offline(images, imus):
    """Return the four CDR outputs per message of the offline message path."""
    pipe = build_pipeline('quadrant', str(YAML), namespace='/sat',
                          overrides={'tracking.enabled': True})
    pipe.run([serialize_message(_warm_up_image())])
    out = []
    fed = 0
    for i, img in enumerate(images):
        for imu in imus[fed:i + AHEAD]:   # what the client has published before raw i
            st = imu.header.stamp
            w = imu.angular_velocity
            pipe.add_gyro(np.array([st.sec * 10**9 + st.nanosec]), np.array([[w.x, w.y, w.z]]))
        fed = max(fed, min(i + AHEAD, len(imus)))
        chunk = pipe.run([serialize_message(img)])
        out.append(chunk.encoded[0] + chunk.filtered[0])
    return out


def _same(received: bytes, sent: bytes) -> bool:
    """Return True for the same CDR message (the transport pads to 4 bytes at the end)."""
    received = bytes(received)
    pad = received[len(sent):]
    return received[:len(sent)] == sent and len(pad) < 4 and not pad.strip(b'\x00')


def test_tracking_node_outputs_equal_the_offline_path(tmp_path):
    images, imus = _messages()
    expected = _offline(images, imus)
    yaml = tmp_path / 'tracking.yaml'
    yaml.write_text(f'/**/{EXE}:\n  ros__parameters:\n    tracking:\n      enabled: true\n',
                    encoding='utf-8')
    got = {t: [] for t in TOPICS}
    with Launcher() as launcher:
        proc = launcher.start(EXE, name=EXE, namespace='sat', params_files=[YAML, yaml])
        ctx = launcher.context()
        node = rclpy.create_node('tracking_test_client', context=ctx,
                                 start_parameter_services=False)
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        for t in TOPICS:
            node.create_subscription(Vector3Stamped if t.endswith('sun_vector')
                                     else DiagnosticArray, f'/sat/{t}', got[t].append, qos,
                                     raw=True)
        raw_pub = node.create_publisher(Image, '/sat/raw', qos)
        imu_pub = node.create_publisher(Imu, '/sat/imu', qos)
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(node)
        try:
            launcher.wait_for_topics(publishers=[f'/sat/{t}' for t in TOPICS],
                                     subscribers=['/sat/raw', '/sat/imu'])
            deadline = time.monotonic() + 20.0
            while (raw_pub.get_subscription_count() < 1
                   or imu_pub.get_subscription_count() < 1):
                assert time.monotonic() < deadline
                ex.spin_once(timeout_sec=0.01)
            # the node's reader can lag the graph: resend a rejected message until answered
            # (the repeats have the same stamp: they change no state), then forget it
            warm = _warm_up_image()
            end = time.monotonic() + 20.0
            while not got['filtered/status']:
                assert time.monotonic() < end, 'the node never answered'
                raw_pub.publish(warm)
                stop = time.monotonic() + 0.3
                while not got['filtered/status'] and time.monotonic() < stop:
                    ex.spin_once(timeout_sec=0.01)
            stop = time.monotonic() + 0.5
            while time.monotonic() < stop:
                ex.spin_once(timeout_sec=0.01)
            for t in TOPICS:
                got[t].clear()
            fed = 0
            for i, img in enumerate(images):
                for imu in imus[fed:i + AHEAD]:
                    imu_pub.publish(imu)
                fed = max(fed, min(i + AHEAD, len(imus)))
                raw_pub.publish(img)
                end = time.monotonic() + 10.0
                while len(got['filtered/status']) < i + 1 or len(got['status']) < i + 1:
                    launcher.check_alive()
                    assert time.monotonic() < end, f'no answer to message {i}'
                    ex.spin_once(timeout_sec=0.01)
            end = time.monotonic() + 2.0
            while any(len(got[t]) < len(images) for t in TOPICS) and time.monotonic() < end:
                ex.spin_once(timeout_sec=0.01)
        finally:
            ex.shutdown()
            node.destroy_node()
        codes = launcher.stop()
        output = proc.output()
    assert codes[EXE] == 0, output
    assert all(len(got[t]) == len(images) for t in TOPICS), {t: len(v) for t, v in got.items()}
    for k, t in enumerate(TOPICS):
        mismatched = [i for i in range(len(images)) if not _same(got[t][i], expected[i][k])]
        assert not mismatched, (f'{t}: {len(mismatched)} messages differ, first '
                                f'{mismatched[:3]}: {bytes(got[t][mismatched[0]])!r} != '
                                f'{expected[mismatched[0]][k]!r}' if mismatched else '')
    # the path reaches the edge: some samples were resolved (TRACKED) and the filter tracks
    tracked = [e for e in expected if Flag.TRACKED.name.encode() in e[1]]
    assert len(tracked) > 5
    assert b'tracking' in expected[-1][3]
