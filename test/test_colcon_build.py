# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Build the package with colcon into a temporary folder and run a node from the install.

The node is located as ``ros2 run`` locates it: the ament index's package prefix (with
AMENT_PREFIX_PATH pointing at the install) plus ``lib/sun_sensor_ros/<executable>``. This
is the slowest packaging check (a few seconds) and it always runs in ``make test``.
"""

import os
from pathlib import Path
import time

from ament_index_python.packages import get_package_prefix, get_package_share_directory
from diagnostic_msgs.msg import DiagnosticArray
import numpy as np
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Image

from sun_sensor_ros.core.registry import kinds
from sun_sensor_ros.launching import Launcher

ROOT = Path(__file__).resolve().parents[1]


def test_colcon_sees_an_ament_python_package(colcon_cli, tmp_path):
    res = colcon_cli(['list', '--base-paths', str(ROOT)], tmp_path)
    assert res.returncode == 0, res.stderr
    rows = [line.split('\t') for line in res.stdout.splitlines() if line.strip()]
    assert [(r[0], r[-1]) for r in rows] == [('sun_sensor_ros', '(ros.ament_python)')]


def test_install_layout(colcon_install):
    install_dir = colcon_install.base
    lib = install_dir / 'sun_sensor_ros' / 'lib' / 'sun_sensor_ros'
    for exe in [k.node_name for k in kinds()] + ['sun_sensor_sim']:
        assert (lib / exe).is_file() and os.access(lib / exe, os.X_OK)
    share = install_dir / 'sun_sensor_ros' / 'share'
    assert (share / 'ament_index' / 'resource_index' / 'packages' / 'sun_sensor_ros').is_file()
    assert (share / 'sun_sensor_ros' / 'package.xml').is_file()
    assert (share / 'sun_sensor_ros' / 'config' / 'horyu4_quadrant.yaml').is_file()
    assert (share / 'sun_sensor_ros' / 'launch' / 'sun_sensors.launch.py').is_file()
    assert (share / 'sun_sensor_ros' / 'rosdep' / 'sun_sensor_ros.yaml').is_file()
    site = next((install_dir / 'sun_sensor_ros' / 'lib').glob('python3*/site-packages'))
    for module in ('nodes/sensor_node.py', 'pipeline/path.py', 'core/quadrant/kind.py',
                   'io/image.py', 'core/flags.py'):
        assert (site / 'sun_sensor_ros' / module).is_file(), module


def test_node_runs_from_the_install_located_like_ros2_run(colcon_install, monkeypatch):
    install_dir = colcon_install.base
    monkeypatch.setenv('AMENT_PREFIX_PATH', str(install_dir / 'sun_sensor_ros'))
    prefix = Path(get_package_prefix('sun_sensor_ros'))
    assert prefix == install_dir / 'sun_sensor_ros'
    exe = prefix / 'lib' / 'sun_sensor_ros' / 'quadrant_sun_sensor'
    params = Path(get_package_share_directory('sun_sensor_ros')) / 'config' / \
        'horyu4_quadrant.yaml'
    site = next((prefix / 'lib').glob('python3*/site-packages'))
    # What sourcing install/setup.sh would set.
    env = {'AMENT_PREFIX_PATH': str(prefix),
           'PYTHONPATH': os.pathsep.join([str(site), os.environ.get('PYTHONPATH', '')])}
    with Launcher(env=env) as launcher:
        proc = launcher.start(str(exe), name='installed', params_files=[params])
        launcher.wait_for_topics(publishers=['/sun_vector', '/status'], subscribers=['/raw'])
        out = _one_exchange(launcher)
        codes = launcher.stop()
    assert out is not None, proc.output()
    assert len(out.status) == 1
    assert codes['installed'] == 0, proc.output()
    # Note: in the venv the editable install's import hook wins over PYTHONPATH, so the
    # installed script imports the source tree's modules; on a ROS machine (no editable
    # install) it imports the copy checked in test_install_layout.


def _one_exchange(launcher):
    ctx = launcher.context()
    node = rclpy.create_node('colcon_test_client', context=ctx)
    got = []
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    node.create_subscription(DiagnosticArray, '/status', got.append, qos)
    pub = node.create_publisher(Image, '/raw', qos)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    msg = Image(height=2, width=2, encoding='32FC1', step=8,
                data=np.array([[0.5, 0.5], [0.5, 0.5]], np.float32).tobytes())
    msg.header.stamp.sec = 42
    deadline = time.monotonic() + 20.0
    try:
        while not got and time.monotonic() < deadline:
            if pub.get_subscription_count():
                pub.publish(msg)
            end = time.monotonic() + 0.2
            while not got and time.monotonic() < end:
                ex.spin_once(timeout_sec=0.02)
        return got[0] if got and got[0].header.stamp.sec == 42 else None
    finally:
        ex.shutdown()
        node.destroy_node()
