# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The fusion node as a process: body-frame vector, contributors, a biased sensor named."""

import math
from pathlib import Path
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Vector3Stamped
import numpy as np
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy

from sun_sensor_ros.core.fusion.align import rotate
from sun_sensor_ros.core.fusion.config import NODE_NAME
from sun_sensor_ros.core.rates import mounting_matrix
from sun_sensor_ros.launching import Launcher

ROOT = Path(__file__).resolve().parents[2]
# three sensors that all see a sun near +X: the CSS in the body axes, quadrant and array on +X
MOUNT = {'css': (0.0, 0.0, 0.0), 'quadrant': (0.0, 90.0, 0.0), 'array': (0.0, 90.0, 30.0)}
SIGMA = {'css': 1.0, 'quadrant': 0.05, 'array': 0.1}


def _yaml(tmp_path: Path) -> Path:
    text = f'/**/{NODE_NAME}:\n  ros__parameters:\n    sensors: [css, quadrant, array]\n'
    for name, rpy in MOUNT.items():
        text += f'    {name}:\n      namespace: /{name}\n      mounting:\n' \
                f'        rpy_deg: {list(rpy)}\n'
    path = tmp_path / 'fusion.yaml'
    path.write_text(text, encoding='utf-8')
    return path


class _Client:
    def __init__(self, launcher: Launcher) -> None:
        ctx = launcher.context()
        self.node = rclpy.create_node('fusion_test_client', context=ctx,
                                      start_parameter_services=False)
        qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
        self.vectors, self.statuses = {}, {}
        self.node.create_subscription(Vector3Stamped, '/body/sun_vector', self._vec, qos)
        self.node.create_subscription(DiagnosticArray, '/body/status', self._st, qos)
        self.pubs = {n: (self.node.create_publisher(Vector3Stamped, f'/{n}/sun_vector', qos),
                         self.node.create_publisher(DiagnosticArray, f'/{n}/status', qos))
                     for n in MOUNT}
        self.executor = SingleThreadedExecutor(context=ctx)
        self.executor.add_node(self.node)
        self.launcher = launcher
        launcher.wait_for_topics(publishers=['/body/sun_vector', '/body/status'],
                                 subscribers=[f'/{n}/{t}' for n in MOUNT
                                              for t in ('sun_vector', 'status')])
        self.spin_until(lambda: all(p.get_subscription_count() >= 1
                                    for pair in self.pubs.values() for p in pair))

    def _vec(self, msg):
        self.vectors[(msg.header.stamp.sec, msg.header.stamp.nanosec)] = msg

    def _st(self, msg):
        self.statuses[(msg.header.stamp.sec, msg.header.stamp.nanosec)] = msg

    def spin_until(self, cond, timeout_s: float = 20.0) -> None:
        deadline = time.monotonic() + timeout_s
        while not cond():
            self.launcher.check_alive()
            assert time.monotonic() < deadline, 'no answer from the fusion node'
            self.executor.spin_once(timeout_sec=0.01)

    def send(self, sec: int, body_sun: np.ndarray, bias_deg=None, bad_status=None):
        """Publish every sensor's pair at ``sec`` (the CSS, the trigger, last); return status."""
        for name in ('quadrant', 'array', 'css'):
            v = mounting_matrix(MOUNT[name]).T @ body_sun
            if bias_deg and name in bias_deg:
                v = rotate(v, np.array([1.0, 0.0, 0.0]) * math.radians(bias_deg[name]))
            msg = Vector3Stamped()
            msg.header.stamp.sec = sec
            msg.vector.x, msg.vector.y, msg.vector.z = (float(c) for c in v)
            st = DiagnosticArray()
            st.header.stamp.sec = sec
            sigma = 'oops' if bad_status == name else f'{SIGMA[name]}'
            st.status = [DiagnosticStatus(name=name, values=[
                KeyValue(key='flag_names', value=''), KeyValue(key='sigma_deg', value=sigma)])]
            self.pubs[name][0].publish(msg)
            self.pubs[name][1].publish(st)
        self.spin_until(lambda: (sec, 0) in self.statuses and (sec, 0) in self.vectors)
        return self.statuses[(sec, 0)], self.vectors[(sec, 0)]

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()


def _values(status):
    return {kv.key: kv.value for kv in status.status[0].values}


def test_fusion_node_fuses_in_the_body_frame_and_names_a_biased_sensor(tmp_path):
    sun = np.array([1.0, 0.03, -0.02])
    sun /= np.linalg.norm(sun)
    with Launcher() as launcher:
        proc = launcher.start('sun_sensor_ros.nodes.fusion_node', python_module=True,
                              name='fusion', params_files=[_yaml(tmp_path)])
        client = _Client(launcher)
        try:
            # the topics of one stamp are not ordered between them: a new stamp until all
            # three are in (the CSS, the trigger, is published last)
            sec = 10
            while True:
                status, vec = client.send(sec, sun)
                if _values(status)['contributors'] == 'css,quadrant,array' or sec > 60:
                    break
                sec += 1
            values = _values(status)
            assert values['contributors'] == 'css,quadrant,array', values
            assert vec.header.frame_id == 'base_link' and status.status[0].level == b'\x00'
            got = np.array([vec.vector.x, vec.vector.y, vec.vector.z])
            assert math.degrees(math.acos(min(1.0, got @ sun))) < 1e-3
            assert float(values['sigma_deg']) < 0.05
            # the quadrant biased by 5 deg: excluded and named, the others carry the vector
            named = None
            for k in range(50):
                status, vec = client.send(100 + k, sun, bias_deg={'quadrant': 5.0})
                if 'quadrant' in _values(status)['excluded']:
                    named = _values(status)
                    break
            assert named is not None and 'quadrant' not in named['contributors'], named
            assert float(named['residual_deg.quadrant']) > 4.0
            # a status without a readable sigma: that sample is left out, nothing breaks
            status, vec = client.send(200, sun, bad_status='array')
            assert 'array' not in _values(status)['contributors']
        finally:
            client.close()
        codes = launcher.stop()
        output = proc.output()
    assert codes['fusion'] == 0, output


def test_live_outputs_are_the_offline_pipelines_bytes(tmp_path):
    from sun_sensor_ros.core.fusion import FusionConfig
    from sun_sensor_ros.io.params import load_params_file
    from sun_sensor_ros.pipeline.fusion import FusionPipeline
    path = _yaml(tmp_path)
    # every sensor a trigger: each pair answers, so the node's input order is the test's
    path.write_text(path.read_text(encoding='utf-8') + '    trigger: [css, quadrant, array]\n',
                    encoding='utf-8')
    offline = FusionPipeline(FusionConfig.from_params(load_params_file(path, NODE_NAME)),
                             '/' + NODE_NAME)
    rng = np.random.default_rng(9)
    expected, got = [], []
    with Launcher() as launcher:
        launcher.start('sun_sensor_ros.nodes.fusion_node', python_module=True,
                       name='fusion', params_files=[path])
        client = _Client(launcher)
        raw = []
        client.node.create_subscription(DiagnosticArray, '/body/status', raw.append,
                                        QoSProfile(depth=1000,
                                                   reliability=ReliabilityPolicy.RELIABLE),
                                        raw=True)
        client.spin_until(lambda: client.node.count_publishers('/body/status') >= 1)
        try:
            for k in range(30):
                sun = np.array([1.0, 0.03, -0.02]) + rng.normal(0.0, 0.01, 3)
                sun /= np.linalg.norm(sun)
                for name in ('quadrant', 'array', 'css'):
                    v = mounting_matrix(MOUNT[name]).T @ sun
                    if k >= 20 and name == 'quadrant':
                        v = rotate(v, np.array([1.0, 0.0, 0.0]) * math.radians(5.0))
                    msg = Vector3Stamped()
                    msg.header.stamp.sec, msg.header.stamp.nanosec = 50 + k, 1000 * k
                    msg.vector.x, msg.vector.y, msg.vector.z = (float(c) for c in v)
                    st = DiagnosticArray()
                    st.header = msg.header
                    st.status = [DiagnosticStatus(name=name, values=[
                        KeyValue(key='flag_names', value=''),
                        KeyValue(key='sigma_deg', value=f'{SIGMA[name]}')])]
                    before = len(raw)
                    client.pubs[name][0].publish(msg)
                    client.pubs[name][1].publish(st)
                    client.spin_until(lambda: len(raw) > before)
                    offline.vector(name, 50 + k, 1000 * k, tuple(float(c) for c in v))
                    expected.append(offline.status(name, 50 + k, 1000 * k,
                                                   {'flag_names': '',
                                                    'sigma_deg': f'{SIGMA[name]}'})[1])
            got = list(raw)
        finally:
            client.close()
        codes = launcher.stop()
    assert codes['fusion'] == 0
    assert len(got) == len(expected) == 90
    # the same bytes; the middleware pads a payload to 4 bytes (zeros, CDR ignores them)
    for a, b in zip(got, expected):
        assert a[:len(b)] == b and a[len(b):] == bytes(len(a) - len(b)) and len(a) - len(b) < 4
