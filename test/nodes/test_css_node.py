# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The CSS node as a process: every input answered, the body-frame earth_vector input."""

from pathlib import Path
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3Stamped
from node_harness import angle_error_deg, make_image
import numpy as np
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Image

from sun_sensor_ros.core.css.sim import CssSimParams, simulate_css
from sun_sensor_ros.core.frames import angular_error_deg
from sun_sensor_ros.core.rates import mounting_matrix
from sun_sensor_ros.core.registry import get_kind
from sun_sensor_ros.launching import Launcher
from sun_sensor_ros.nodes.sensor_node import kind_of_executable

ROOT = Path(__file__).resolve().parents[2]
KIND = get_kind('css')
RPY_DEG = [10.0, -20.0, 90.0]       # the assembly turned in the body: body != sensor frame


def _mounting_yaml(tmp_path: Path) -> Path:
    path = tmp_path / 'mounting.yaml'
    path.write_text(f'/**/{KIND.node_name}:\n  ros__parameters:\n    mounting:\n'
                    f'      rpy_deg: {RPY_DEG}\n', encoding='utf-8')
    return path


def _telemetry(n: int, earth_sensor: np.ndarray):
    """Return images of n suns with 30 % albedo from one Earth direction (sensor frame)."""
    rng = np.random.default_rng(7)
    sun = rng.normal(size=(n * 4, 3))
    sun /= np.linalg.norm(sun, axis=1, keepdims=True)
    sun = sun[angular_error_deg(sun, np.repeat(earth_sensor[None], len(sun), 0)) > 100.0][:n]
    cfg = KIND.config({})
    raw = simulate_css(sun, CssSimParams.from_config(cfg, earth_albedo=0.3, noise_sigma_v=0.0,
                                                     adc_bits=0),
                       earth=np.repeat(earth_sensor[None], n, 0))
    values, encoding = KIND.to_images(raw, cfg)
    return values, encoding, sun


class _Client:
    def __init__(self, launcher: Launcher, ns: str) -> None:
        ctx = launcher.context()
        self.node = rclpy.create_node('css_test_client', context=ctx,
                                      start_parameter_services=False)
        qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
        self.vectors, self.statuses = [], []
        self.node.create_subscription(Vector3Stamped, f'{ns}/sun_vector', self.vectors.append,
                                      qos)
        self.node.create_subscription(DiagnosticArray, f'{ns}/status', self.statuses.append,
                                      qos)
        self.raw = self.node.create_publisher(Image, f'{ns}/raw', qos)
        self.earth = self.node.create_publisher(Vector3Stamped, f'{ns}/earth_vector', 10)
        self.executor = SingleThreadedExecutor(context=ctx)
        self.executor.add_node(self.node)
        self.launcher = launcher
        launcher.wait_for_topics(publishers=[f'{ns}/sun_vector', f'{ns}/status'],
                                 subscribers=[f'{ns}/raw', f'{ns}/earth_vector'])
        self.spin_until(lambda: self.raw.get_subscription_count() >= 1
                        and self.earth.get_subscription_count() >= 1)

    def spin_until(self, cond, timeout_s: float = 20.0) -> None:
        deadline = time.monotonic() + timeout_s
        while not cond():
            self.launcher.check_alive()
            if time.monotonic() > deadline:
                raise TimeoutError('no answer from the css node')
            self.executor.spin_once(timeout_sec=0.01)

    def send(self, msg: Image, resend_s: float = 0.0) -> DiagnosticArray:
        """Send ``msg`` and return its status (resent every ``resend_s`` until answered)."""
        stamp = (msg.header.stamp.sec, msg.header.stamp.nanosec)

        def answered():
            return any((s.header.stamp.sec, s.header.stamp.nanosec) == stamp
                       for s in self.statuses)
        self.raw.publish(msg)
        deadline = time.monotonic() + 20.0
        while not answered():
            end = time.monotonic() + (resend_s or 20.0)
            self.spin_until(lambda: answered() or time.monotonic() > end)
            if not answered():
                assert time.monotonic() < deadline, 'the css node never answered'
                self.raw.publish(msg)
        self.spin_until(lambda: len(self.vectors) >= len(self.statuses))
        return next(s for s in self.statuses
                    if (s.header.stamp.sec, s.header.stamp.nanosec) == stamp)

    def vector(self, stamp) -> Vector3Stamped:
        return next(v for v in self.vectors if (v.header.stamp.sec, v.header.stamp.nanosec)
                    == stamp)

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()


def _value(status: DiagnosticArray, key: str) -> str:
    return next(kv.value for kv in status.status[0].values if kv.key == key)


def _earth_msg(vec: np.ndarray, sec: int) -> Vector3Stamped:
    msg = Vector3Stamped()
    msg.header.stamp.sec = sec
    msg.header.frame_id = 'base_link'
    msg.vector.x, msg.vector.y, msg.vector.z = (float(c) for c in vec)
    return msg


def test_the_node_name_runs_the_css_kind():
    kind, rest = kind_of_executable(['/install/lib/sun_sensor_ros/css_sun_sensor', '--ros-args'])
    assert kind.name == 'css' and rest[1:] == ['--ros-args']


def test_css_node_corrects_albedo_with_a_body_frame_earth_vector(tmp_path):
    earth_sensor = np.array([0.3, -0.8, 0.5])
    earth_sensor /= np.linalg.norm(earth_sensor)
    earth_body = mounting_matrix(RPY_DEG) @ earth_sensor
    values, encoding, sun = _telemetry(8, earth_sensor)
    yaml_path = ROOT / 'config' / KIND.params_file
    with Launcher() as launcher:
        proc = launcher.start('sun_sensor_node', name=KIND.node_name, namespace='sat',
                              args=['css'], params_files=[yaml_path, _mounting_yaml(tmp_path)])
        client = _Client(launcher, '/sat')
        try:
            bad = client.send(make_image(np.zeros((2, 2)), '32FC1', sec=1), resend_s=0.5)
            assert _value(bad, 'flag_names') == 'BAD_INPUT'    # a 2 x 2 image: answered
            # no Earth direction yet: decoded, the albedo inside the sigma, not removed
            plain = []
            for i in range(4):
                st = client.send(make_image(values[i], encoding, sec=100, nanosec=i))
                assert _value(st, 'earth_corrected') == '0'
                plain.append(angle_error_deg(client.vector((100, i)), sun[i]))
            # a NaN vector is ignored (warned about); the good one after it is used
            client.earth.publish(_earth_msg(np.array([np.nan, 0.0, 1.0]), 100))
            client.earth.publish(_earth_msg(2.0 * earth_body, 100))
            k = 0
            while True:   # the Earth topic and the raw topic are not ordered: resend
                st = client.send(make_image(values[0], encoding, sec=100, nanosec=100 + k))
                k += 1
                if _value(st, 'earth_corrected') == '1':
                    break
                assert k < 2000, 'earth_vector never used'
            corrected = []
            for i in range(4):
                st = client.send(make_image(values[i], encoding, sec=100, nanosec=10_000 + i))
                assert _value(st, 'earth_corrected') == '1'
                corrected.append(angle_error_deg(client.vector((100, 10_000 + i)), sun[i]))
            # a reading stamped 10 s after the Earth direction: too old to correct with
            st = client.send(make_image(values[1], encoding, sec=110))
            assert _value(st, 'earth_corrected') == '0'
        finally:
            client.close()
        codes = launcher.stop()
        output = proc.output()
    assert codes[KIND.node_name] == 0, output
    # noise-free readings: the correction leaves only the disc model's error; the Earth
    # turned by the mounting's transpose is what makes it right
    assert np.max(corrected) < 0.1 < np.min(plain), (corrected, plain)
    assert 'earth_vector ignored' in output, output
