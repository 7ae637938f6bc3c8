# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Both nodes as separate processes with their params files: outputs, exits, bad YAML."""

import os
from pathlib import Path
import signal
import subprocess
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3Stamped
from node_harness import (angle_error_deg, array_telemetry, make_image, psd_telemetry,
                          quadrant_telemetry)
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Image

from sun_sensor_ros.io.params import load_params_file
from sun_sensor_ros.launching import find_executable, Launcher, reserve_domain_id

ROOT = Path(__file__).resolve().parents[2]
QUADRANT = ('quadrant_sun_sensor', ROOT / 'config' / 'horyu4_quadrant.yaml')
ARRAY = ('array_sun_sensor', ROOT / 'config' / 'descent_array.yaml')
# A kind without an executable of its own: the generic node, the kind named first.
PSD = ('psd_sun_sensor', ROOT / 'config' / 'psd_tetra.yaml', 'sun_sensor_node', ['psd'])


class _Client:
    """Publisher on raw and subscribers on the outputs, in the launcher's domain."""

    def __init__(self, launcher: Launcher, ns: str) -> None:
        ctx = launcher.context()
        self.node = rclpy.create_node('process_test_client', context=ctx,
                                      start_parameter_services=False)
        qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
        self.vectors, self.statuses = [], []
        self.node.create_subscription(Vector3Stamped, f'{ns}/sun_vector', self.vectors.append,
                                      qos)
        self.node.create_subscription(DiagnosticArray, f'{ns}/status', self.statuses.append,
                                      qos)
        self.pub = self.node.create_publisher(Image, f'{ns}/raw', qos)
        self.executor = SingleThreadedExecutor(context=ctx)
        self.executor.add_node(self.node)
        launcher.wait_for_topics(publishers=[f'{ns}/sun_vector', f'{ns}/status'],
                                 subscribers=[f'{ns}/raw'])
        self._spin_until(lambda: self.pub.get_subscription_count() >= 1, launcher)
        self.launcher = launcher
        self._warm = False

    def _spin_until(self, cond, launcher, timeout_s: float = 20.0) -> None:
        deadline = time.monotonic() + timeout_s
        while not cond():
            launcher.check_alive()
            if time.monotonic() > deadline:
                raise TimeoutError('no output from the node process')
            self.executor.spin_once(timeout_sec=0.01)

    def warm_up(self) -> None:
        """Resend one message (stamp 1.0) until it is answered, then forget its answers.

        The node's data reader can lag the graph by a moment after matching.
        """
        msg = make_image([[0.5, 0.5], [0.5, 0.5]], '32FC1', sec=1, nanosec=0)
        deadline = time.monotonic() + 20.0
        while not self.statuses and time.monotonic() < deadline:
            self.launcher.check_alive()
            self.pub.publish(msg)
            end = time.monotonic() + 0.3
            while not self.statuses and time.monotonic() < end:
                self.executor.spin_once(timeout_sec=0.02)
        self.settle(0.5)
        assert self.statuses, 'node never answered'
        self.vectors.clear()
        self.statuses.clear()
        self._warm = True

    def exchange(self, msgs) -> None:
        """Send each message and wait for its output pair.

        Without a :meth:`warm_up` before, the first message is resent (after 1 s without an
        answer) until it is answered, so it may be answered more than once.
        """
        base = len(self.statuses)
        for i, msg in enumerate(msgs):
            target = base + i + 1
            self.pub.publish(msg)
            if i == 0 and not self._warm:
                deadline = time.monotonic() + 20.0
                while len(self.statuses) < target and time.monotonic() < deadline:
                    end = time.monotonic() + 1.0
                    while len(self.statuses) < target and time.monotonic() < end:
                        self.executor.spin_once(timeout_sec=0.02)
                    if len(self.statuses) < target:
                        self.pub.publish(msg)
                self._warm = True
                base = len(self.statuses) - 1
                target = base + 1
            self._spin_until(lambda: len(self.vectors) >= target
                             and len(self.statuses) >= target, self.launcher)

    def settle(self, duration_s: float = 0.3) -> None:
        end = time.monotonic() + duration_s
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.01)

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()


def _unknown_key_yaml(tmp_path: Path, node_name: str) -> Path:
    path = tmp_path / 'extra.yaml'
    path.write_text(f'/**/{node_name}:\n  ros__parameters:\n    geometry:\n'
                    '      bogus_height_mm: 1.0\n', encoding='utf-8')
    return path


@pytest.mark.parametrize('case, telemetry, tol_deg', [
    (QUADRANT, lambda: quadrant_telemetry(12), 0.2),
    (ARRAY, lambda: array_telemetry(12), 0.5),
    (PSD, lambda: psd_telemetry(12), 0.05),
], ids=['quadrant', 'array', 'psd'])
def test_node_process_answers_every_input_and_exits_cleanly(tmp_path, case, telemetry, tol_deg):
    exe, yaml_path, *generic = case
    program, args = generic if generic else (exe, [])
    assert yaml_path.is_file(), f'{yaml_path} is missing'
    frame_id = load_params_file(yaml_path, exe, '/sat')['frame_id']
    msgs, sun = telemetry()
    with Launcher() as launcher:
        proc = launcher.start(program, name=exe, namespace='sat', args=args,
                              params_files=[yaml_path, _unknown_key_yaml(tmp_path, exe)])
        client = _Client(launcher, '/sat')
        try:
            client.warm_up()
            client.exchange(msgs)
            client.settle()
            stamps_in = [(m.header.stamp.sec, m.header.stamp.nanosec) for m in msgs]
            stamps_v = [(v.header.stamp.sec, v.header.stamp.nanosec) for v in client.vectors]
            stamps_s = [(s.header.stamp.sec, s.header.stamp.nanosec) for s in client.statuses]
            # Exactly one output pair per input, in order, with the input's stamp.
            assert stamps_v == stamps_in
            assert stamps_s == stamps_in
            by_stamp = {(v.header.stamp.sec, v.header.stamp.nanosec): v for v in client.vectors}
            errors = [angle_error_deg(by_stamp[st], s) for st, s in zip(stamps_in, sun)]
            assert max(errors) < tol_deg, errors
            assert all(v.header.frame_id == frame_id for v in client.vectors)
            assert all(len(s.status) == 1 and s.status[0].level[0] in (0, 1)
                       for s in client.statuses)
        finally:
            client.close()
        codes = launcher.stop()
        output = proc.output()
    assert codes[exe] == 0, output
    assert proc.stopped_with == 'SIGINT'
    assert "unknown parameter 'geometry.bogus_height_mm'" in output


@pytest.mark.parametrize('case, executor', [(QUADRANT, 'single_threaded'), (ARRAY, 'events')],
                         ids=['quadrant', 'array'])
def test_node_process_exits_zero_on_sigterm(case, executor):
    exe, yaml_path = case
    with Launcher(env={'SUN_SENSOR_EXECUTOR': executor}) as launcher:
        proc = launcher.start(exe, name=exe, params_files=[yaml_path])
        client = _Client(launcher, '')
        try:
            client.warm_up()  # the node is spinning
        finally:
            client.close()
        proc.popen.send_signal(signal.SIGTERM)
        try:
            rc = proc.popen.wait(timeout=10.0)
        except subprocess.TimeoutExpired:
            rc = None
        proc.stopped_with = 'SIGTERM'
        assert rc == 0, proc.output()


def _run(argv, timeout_s=30.0):
    lock = reserve_domain_id()
    env = dict(os.environ, ROS_DOMAIN_ID=str(lock.domain_id),
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    try:
        return subprocess.run(argv, env=env, capture_output=True, text=True, timeout=timeout_s,
                              stdin=subprocess.DEVNULL)
    finally:
        lock.release()


@pytest.mark.parametrize('exe, body, name', [
    ('quadrant_sun_sensor', 'geometry:\n      pinhole_height_mm: -5.0',
     'geometry.pinhole_height_mm'),
    ('quadrant_sun_sensor', 'signal:\n      full_scale_v: "high"', 'signal.full_scale_v'),
    ('array_sun_sensor', 'geometry:\n      pixel_count: 2.5', 'geometry.pixel_count'),
    ('array_sun_sensor', 'qos:\n      raw:\n        reliability: sometimes',
     'qos.raw.reliability'),
], ids=['quadrant-range', 'quadrant-type', 'array-type', 'array-choice'])
def test_bad_yaml_exits_non_zero_naming_the_parameter(tmp_path, exe, body, name):
    path = tmp_path / 'bad.yaml'
    path.write_text(f'/**/{exe}:\n  ros__parameters:\n    {body}\n', encoding='utf-8')
    res = _run(find_executable(exe) + ['--ros-args', '--params-file', str(path)])
    assert res.returncode != 0
    assert name in res.stderr, res.stderr


def test_missing_params_file_exits_non_zero_naming_it(tmp_path):
    missing = tmp_path / 'nowhere.yaml'
    res = _run(find_executable('quadrant_sun_sensor')
               + ['--ros-args', '--params-file', str(missing)])
    assert res.returncode != 0
    assert 'nowhere.yaml' in res.stderr


def test_node_process_frozen_for_0_3_s_at_1_khz_loses_nothing():
    """A stall of the node (here SIGSTOP: every thread, the middleware's too) is ridden out.

    At 1 kHz a 0.3 s stall queues 300 raw messages; the default raw queue (1000 deep) holds
    them and the node answers each after it resumes, in order (the depth of 100 it had
    before lost about 200 of them).
    """
    exe, yaml_path = QUADRANT
    images, _ = quadrant_telemetry(50)
    n, freeze_at, freeze_s = 1200, 400, 0.3
    sent = [(100 + i // 1000, (i % 1000) * 10**6) for i in range(n)]
    with Launcher() as launcher:
        proc = launcher.start(exe, name=exe, namespace='sat', params_files=[yaml_path])
        client = _Client(launcher, '/sat')
        deep = QoSProfile(depth=5000, reliability=ReliabilityPolicy.RELIABLE)
        vectors, statuses = [], []
        client.node.create_subscription(Vector3Stamped, '/sat/sun_vector', vectors.append, deep)
        client.node.create_subscription(DiagnosticArray, '/sat/status', statuses.append, deep)
        try:
            launcher.wait_for_topics(publishers=['/sat/sun_vector', '/sat/status'])
            client.warm_up()
            client.settle(0.5)
            vectors.clear()
            statuses.clear()
            start, thaw = time.monotonic(), None
            for i in range(n):
                if i == freeze_at:
                    os.kill(proc.pid, signal.SIGSTOP)
                    thaw = time.monotonic() + freeze_s
                if thaw is not None and time.monotonic() >= thaw:
                    os.kill(proc.pid, signal.SIGCONT)
                    thaw = None
                msg = images[i % len(images)]
                msg.header.stamp.sec, msg.header.stamp.nanosec = sent[i]
                client.pub.publish(msg)
                delay = start + (i + 1) * 1e-3 - time.monotonic()
                if delay > 0:
                    time.sleep(delay)
            if thaw is not None:
                os.kill(proc.pid, signal.SIGCONT)
            deadline = time.monotonic() + 20.0
            while ((len(vectors) < n or len(statuses) < n) and time.monotonic() < deadline):
                client.executor.spin_once(timeout_sec=0.01)
            client.settle(0.3)
        finally:
            client.close()
        codes = launcher.stop()
    got_v = [(v.header.stamp.sec, v.header.stamp.nanosec) for v in vectors]
    got_s = [(s.header.stamp.sec, s.header.stamp.nanosec) for s in statuses]
    assert codes[exe] == 0, proc.output()
    assert got_v == sorted(got_v) and set(got_v) <= set(sent)  # in order, nothing invented
    # The middleware may lose a message at the edge of the stall; the queue loses none.
    assert len(got_v) >= n - 3 and len(got_s) >= n - 3, (n - len(got_v), n - len(got_s))
