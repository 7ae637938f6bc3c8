# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""spacecraft.launch.py's plan, and the simulated spacecraft run end to end."""

from pathlib import Path
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3Stamped
import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy

from sun_sensor_ros.launch_plan import LaunchError
from sun_sensor_ros.launching import Launcher
from sun_sensor_ros.spacecraft_plan import plan_spacecraft

ROOT = Path(__file__).resolve().parents[1]
CONFIG = str(ROOT / 'config')


def test_the_default_plan_runs_every_sensor_of_the_fusion_yaml_and_the_fusion():
    plan = plan_spacecraft({}, CONFIG)
    assert [(n.executable, n.namespace, n.arguments) for n in plan] == [
        ('sun_sensor_node', 'css', ('css',)), ('sun_sensor_node', 'quadrant', ('quadrant',)),
        ('sun_sensor_node', 'array', ('array',)), ('sun_sensor_fusion', '', ())]
    sim = plan_spacecraft({'sim': 'true'}, CONFIG)
    assert sim[3].executable == 'sun_sensor_sim'
    assert sim[3].params['body_frame_file'].endswith('spacecraft_fusion.yaml')
    assert sim[3].params['sensors'] == ['css', 'quadrant', 'array']
    # sim is read as launch conditions read it (any case, or 1 / 0)
    assert plan_spacecraft({'sim': 'True'}, CONFIG) == sim
    assert plan_spacecraft({'sim': '0'}, CONFIG) == plan


@pytest.mark.parametrize('args, name', [({'sim': 'yes'}, 'sim'),
                                        ({'fusion_params': '/nope.yaml'}, 'fusion_params'),
                                        ({'quadrant_params': '/nope.yaml'}, 'quadrant_params'),
                                        ({'bogus': '1'}, 'bogus')])
def test_bad_arguments_are_named_before_anything_starts(args, name):
    with pytest.raises(LaunchError) as err:
        plan_spacecraft(args, CONFIG)
    assert err.value.argument == name


def test_a_namespace_the_simulator_does_not_publish_is_refused(tmp_path):
    path = tmp_path / 'f.yaml'
    path.write_text('/**/sun_sensor_fusion:\n  ros__parameters:\n    sensors: [css]\n'
                    '    css:\n      namespace: /faces\n', encoding='utf-8')
    assert plan_spacecraft({'fusion_params': str(path)}, CONFIG)[0].namespace == 'faces'
    with pytest.raises(LaunchError, match='namespace /css'):
        plan_spacecraft({'fusion_params': str(path), 'sim': 'true'}, CONFIG)


def test_the_simulated_spacecraft_publishes_a_body_frame_vector_near_the_truth():
    plan = plan_spacecraft({'sim': 'true'}, CONFIG)
    with Launcher() as launcher:
        # the fusion executable is new: run its module (the venv may predate the entry point)
        launcher.start_plan([n for n in plan if n.executable != 'sun_sensor_fusion'])
        fusion = plan[-1]
        launcher.start('sun_sensor_ros.nodes.fusion_node', python_module=True,
                       name=fusion.name, params_files=fusion.params_files)
        ctx = launcher.context()
        node = rclpy.create_node('spacecraft_client', context=ctx,
                                 start_parameter_services=False)
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        vectors, statuses, truth = {}, {}, {}

        def keep(store):
            return lambda m: store.__setitem__((m.header.stamp.sec, m.header.stamp.nanosec), m)
        node.create_subscription(Vector3Stamped, '/body/sun_vector', keep(vectors), qos)
        node.create_subscription(DiagnosticArray, '/body/status', keep(statuses), qos)
        node.create_subscription(Vector3Stamped, '/body/truth', keep(truth), qos)
        executor = SingleThreadedExecutor(context=ctx)
        executor.add_node(node)
        try:
            launcher.wait_for_topics(publishers=['/body/sun_vector', '/body/truth'],
                                     timeout_s=60.0)
            deadline = time.monotonic() + 60.0
            while len(set(vectors) & set(truth)) < 100:
                launcher.check_alive()
                assert time.monotonic() < deadline, 'no fused output'
                executor.spin_once(timeout_sec=0.02)
        finally:
            executor.shutdown()
            node.destroy_node()
        codes = launcher.stop()
    assert set(codes.values()) == {0}, codes
    both = sorted(set(vectors) & set(truth) & set(statuses))
    err, ok = [], 0
    for st in both:
        v, t = vectors[st].vector, truth[st].vector
        a, b = np.array([v.x, v.y, v.z]), np.array([t.x, t.y, t.z])
        if np.isfinite(a).all():
            ok += 1
            sigma = float({kv.key: kv.value for kv in statuses[st].status[0].values}
                          ['sigma_deg'])
            err.append(np.degrees(np.arccos(np.clip(a @ b, -1, 1))) / sigma)
    assert ok >= 0.5 * len(both)        # eclipses and start-up aside
    assert max(err) < 5.0
