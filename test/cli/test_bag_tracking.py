# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""``sun_sensor_bag process`` with tracking: both output pairs, as the node's message path.

The node's path (:class:`~sun_sensor_ros.pipeline.serialized.SensorPipeline`) is compared
with the node process itself in test/nodes/test_tracking_node.py; here the bag tool must
write what that path makes of the bag's raw and Imu messages in bag order.
"""

from pathlib import Path

import numpy as np
from rclpy.serialization import serialize_message
from sensor_msgs.msg import Imu

from sun_sensor_ros.core.flags import Flag
from sun_sensor_ros.core.tracking import scenarios as sc
from sun_sensor_ros.core.tracking.paths import gyro_samples, make_path, sensor_samples
from sun_sensor_ros.io.bags import BagReader, BagWriter, IMAGE
from sun_sensor_ros.io.cdr import encode_image
from sun_sensor_ros.pipeline.bags import process_bag
from sun_sensor_ros.pipeline.serialized import build_pipeline

ROOT = Path(__file__).resolve().parents[2]
YAML = ROOT / 'config' / 'horyu4_quadrant.yaml'
T0_NS = 50 * 10**9


def _imu(t_ns: int, w: np.ndarray) -> bytes:
    msg = Imu()
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(t_ns, 10**9)
    av = msg.angular_velocity
    av.x, av.y, av.z = (float(c) for c in w)
    return bytes(serialize_message(msg))


def _bag(tmp_path: Path) -> Path:
    """Raw and Imu of a path to the fine-field edge; every 7th rate logged after its raw."""
    pipe = build_pipeline('quadrant', str(YAML))
    kind, cfg = pipe.kind, pipe.cfg
    path = make_path((0.0, 0.0), [((4.95, 0.5), 2.0), ((2.0, 0.0), 2.0)], hold_s=0.2)
    rng = np.random.default_rng(7)
    raw, _ = sensor_samples(kind, cfg, path, rng)
    g_t, g_w = gyro_samples(path, sc.GYRO_NOISE_DEG_S_RT_HZ, sc.GYRO_BIAS_DEG_S, rng)
    values, encoding = kind.to_images(raw, cfg)
    out = tmp_path / 'in'
    with BagWriter(out) as w:
        w.add_topic('/quadrant/raw', IMAGE)
        w.add_topic('/quadrant/imu', 'sensor_msgs/msg/Imu')
        for i, t in enumerate((path.stamps_ns + T0_NS).tolist()):
            img = values[i].astype('<f4')
            sec, ns = divmod(t, 10**9)
            data = encode_image(sec, ns, 'sun_sensor_quadrant', img.shape[0], img.shape[1],
                                encoding, img.shape[1] * 4, img.tobytes())
            late = i % 7 == 3
            w.write('/quadrant/imu', t + (2 if late else -1), _imu(int(g_t[i]) + T0_NS,
                                                                   g_w[i]))
            w.write('/quadrant/raw', t, data)
    return out


def test_bag_process_writes_the_node_outputs_with_tracking(tmp_path):
    src = _bag(tmp_path)
    yaml = tmp_path / 'tracking.yaml'
    yaml.write_text(YAML.read_text(encoding='utf-8')
                    + '    tracking:\n      enabled: true\n', encoding='utf-8')
    summary = process_bag(str(src), str(tmp_path / 'out'), str(yaml), jobs=4)
    assert summary.jobs == 1            # the tracker needs every message in order
    # what the node's message path makes of the bag's messages in bag order
    pipe = build_pipeline('quadrant', str(yaml), '/quadrant')
    want = {t: [] for t in ('/quadrant/sun_vector', '/quadrant/status',
                            '/quadrant/filtered/sun_vector', '/quadrant/filtered/status')}
    from sun_sensor_ros.io.bags import deserialize, stamp_ns
    with BagReader(src) as bag:
        for m in bag.messages():
            if m.topic == '/quadrant/imu':
                msg = deserialize(m.data, 'sensor_msgs/msg/Imu')
                w = msg.angular_velocity
                pipe.add_gyro(np.array([stamp_ns(msg.header.stamp)]),
                              np.array([[w.x, w.y, w.z]]))
                continue
            chunk = pipe.run([bytes(m.data)])
            for topic, data in zip(want, chunk.encoded[0] + chunk.filtered[0]):
                want[topic].append(data)
    with BagReader(tmp_path / 'out') as bag:
        got = {t: [] for t in want}
        for m in bag.messages():
            got[m.topic].append(bytes(m.data))
    n = len(want['/quadrant/sun_vector'])
    assert n > 300
    for topic in want:
        assert got[topic] == want[topic], topic
    tracked = [s for s in want['/quadrant/status'] if Flag.TRACKED.name.encode() in s]
    assert len(tracked) > 5
    assert sum(b'tracking' in s for s in want['/quadrant/filtered/status']) > 0.8 * n
