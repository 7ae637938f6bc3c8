# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""``sun_sensor_sim`` as a process: layouts, stamps, truth, /clock, exit codes."""

import subprocess
import sys
import time

import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy

from sun_sensor_ros.core.frames import angles_to_vector
from sun_sensor_ros.launching import Launcher


def test_sim_publishes_raw_truth_and_clock_then_exits_zero():
    from geometry_msgs.msg import Vector3Stamped
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Image
    got = {k: [] for k in ('qraw', 'qtruth', 'araw', 'atruth', 'clock')}
    with Launcher(stop_timeout_s=5.0) as launcher:
        ctx = launcher.context()
        node = rclpy.create_node('probe', context=ctx)
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        node.create_subscription(Image, '/sat/quadrant/raw', got['qraw'].append, qos)
        node.create_subscription(Vector3Stamped, '/sat/quadrant/truth', got['qtruth'].append,
                                 qos)
        node.create_subscription(Image, '/sat/array/raw', got['araw'].append, qos)
        node.create_subscription(Vector3Stamped, '/sat/array/truth', got['atruth'].append, qos)
        node.create_subscription(Clock, '/clock', got['clock'].append, 100)
        executor = SingleThreadedExecutor(context=ctx)
        executor.add_node(node)
        sim = launcher.start('sun_sensor_sim', name='sim', namespace='sat', params={
            'sensors': ['quadrant', 'array'],  # the subscribed ones (default: every kind)
            'rate_hz': 50.0, 'duration_s': 1.0, 'publish_clock': True, 'start_time_s': 50.0,
            'wait_for_subscribers': True, 'motion.kind': 'fixed',
            'motion.fixed_angles_deg': [2.0, -1.0], 'motion.eclipse_windows_s': [0.5, 0.7]})
        deadline = time.monotonic() + 60.0
        while sim.poll() is None and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        end = time.monotonic() + 1.0
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.05)
        executor.shutdown()
        node.destroy_node()
        assert launcher.stop() == {'sim': 0}, sim.output()
    assert len(got['qraw']) == len(got['qtruth']) == len(got['araw']) == 50
    q = got['qraw'][0]
    assert (q.height, q.width, q.encoding, q.step, len(q.data)) == (2, 2, '32FC1', 8, 16)
    a = got['araw'][0]
    assert a.encoding == 'mono8' and a.height == 2 and a.step == a.width == len(a.data) // 2
    stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in got['qraw']]
    assert stamps == [50 * 10**9 + k * 20_000_000 for k in range(50)]
    assert stamps == [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec
                      for m in got['qtruth']]
    assert got['clock'] and got['clock'][0].clock.sec == 50
    want = angles_to_vector(np.radians(2.0), np.radians(-1.0))
    t = got['qtruth'][3].vector
    np.testing.assert_allclose([t.x, t.y, t.z], want, atol=1e-12)
    # Quadrant row 0 = [A, B], row 1 = [D, C]; the sun at +x, -y puts the spot at -x, +y,
    # so A (-x, +y) is the brightest channel; in eclipse every channel is dark.
    v = np.frombuffer(bytes(got['qraw'][3].data), '<f4')
    assert v.argmax() == 0 and v.sum() > 1.0
    dark = np.frombuffer(bytes(got['qraw'][30].data), '<f4')  # t = 0.6 s, eclipse
    assert dark.sum() < 0.1 * v.sum()


def test_bad_parameter_exits_one_naming_it():
    with Launcher() as launcher:
        sim = launcher.start('sun_sensor_sim', name='sim', params={'motion.kind': 'wobble'})
        deadline = time.monotonic() + 30.0
        while sim.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        assert sim.poll() == 1
        assert 'motion.kind' in sim.output()


def test_default_sensors_are_every_registered_kind():
    # No 'sensors' parameter: the simulator serves the registry's kinds, the PSD included.
    from sun_sensor_ros.core.registry import kind_names
    assert 'psd' in kind_names()
    with Launcher(stop_timeout_s=10.0) as launcher:
        launcher.start('sun_sensor_sim', name='sim')
        launcher.wait_for_topics(publishers=[f'/{k}/{t}' for k in kind_names()
                                             for t in ('raw', 'truth')], timeout_s=60.0)
        assert launcher.stop() == {'sim': 0}


def test_sigint_exits_zero():
    with Launcher(stop_timeout_s=10.0) as launcher:
        sim = launcher.start('sun_sensor_sim', name='sim', params={'sensors': ['quadrant']})
        launcher.wait_for_topics(publishers=['/quadrant/raw', '/quadrant/truth'])
        assert launcher.stop() == {'sim': 0}
        assert sim.stopped_with == 'SIGINT'


@pytest.mark.parametrize('args', [['play', '/no/such/bag'], ['play', '.', '--rate', '0']])
def test_play_errors(args):
    r = subprocess.run([sys.executable, '-m', 'sun_sensor_ros.cli.bag', *args],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode in (1, 2) and 'error' in r.stderr


def test_sim_publishes_gyro_rates_with_bias_and_noise():
    from geometry_msgs.msg import Vector3Stamped
    from sensor_msgs.msg import Image, Imu

    from sun_sensor_ros.nodes.sim_node import body_rate
    got = {k: [] for k in ('raw', 'truth', 'imu')}
    with Launcher(stop_timeout_s=5.0) as launcher:
        ctx = launcher.context()
        node = rclpy.create_node('probe', context=ctx)
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        node.create_subscription(Image, '/sat/quadrant/raw', got['raw'].append, qos)
        node.create_subscription(Vector3Stamped, '/sat/quadrant/truth', got['truth'].append,
                                 qos)
        node.create_subscription(Imu, '/sat/quadrant/imu', got['imu'].append, qos)
        executor = SingleThreadedExecutor(context=ctx)
        executor.add_node(node)
        sim = launcher.start('sun_sensor_sim', name='sim', namespace='sat', params={
            'sensors': ['quadrant'], 'rate_hz': 50.0, 'duration_s': 4.0,
            'publish_clock': True, 'wait_for_subscribers': True, 'motion.kind': 'tumble',
            'motion.tumble_rate_deg_s': 3.0, 'imu.bias_deg_s': [0.5, -0.3, 0.2]})
        deadline = time.monotonic() + 60.0
        while sim.poll() is None and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        end = time.monotonic() + 1.0
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.05)
        executor.shutdown()
        node.destroy_node()
        assert launcher.stop() == {'sim': 0}, sim.output()
    assert len(got['imu']) == len(got['raw']) == 200
    stamp = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in got['imu']]
    assert stamp == [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in got['raw']]
    assert got['imu'][0].orientation_covariance[0] == -1.0
    truth = np.array([[m.vector.x, m.vector.y, m.vector.z] for m in got['truth']])
    w = np.array([[m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z]
                  for m in got['imu']])
    want = np.array([body_rate(a, b, 0.02) for a, b in zip(truth[:-1], truth[1:])])
    err = np.degrees(w[1:] - want)
    # bias per axis, white noise of 0.005 deg/s/sqrt(Hz): 0.035 deg/s per 50 Hz sample
    np.testing.assert_allclose(err.mean(axis=0), [0.5, -0.3, 0.2], atol=0.02)
    np.testing.assert_allclose(err.std(axis=0), 0.005 / np.sqrt(0.02), rtol=0.3)
    assert np.abs(np.degrees(want)).max() > 1.0         # the sun moves: rates are not zero
