# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Tests for sun_sensor_ros.launch_plan, and its plan started end to end with the Launcher."""

from pathlib import Path
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3Stamped
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy

from sun_sensor_ros.core.registry import get_kind, kind_names
from sun_sensor_ros.launch_plan import BOOLEAN_VALUES, launch_arguments, LaunchError, plan_launch
from sun_sensor_ros.launching import Launcher

CONFIG = str(Path(__file__).resolve().parents[1] / 'config')


def _by_name(plan):
    return {n.name: n for n in plan}


def test_boolean_arguments_declare_no_exact_choices():
    args = {a.name: a for a in launch_arguments(CONFIG)}
    assert args['sim'].boolean and args['use_sim_time'].boolean
    assert all(not a.choices for a in args.values())   # launch would compare exactly
    assert all(a.default.lower() in BOOLEAN_VALUES for a in args.values() if a.boolean)
    for name in [f'{k}_params' for k in kind_names()] + ['sim_params']:
        assert not args[name].boolean and Path(args[name].default).is_file()


@pytest.mark.parametrize('text, value', [('true', True), ('True', True), ('TRUE', True),
                                         ('1', True), ('false', False), ('False', False),
                                         ('0', False), (' true ', True)])
def test_boolean_arguments_take_what_launch_conditions_take(text, value):
    plan = _by_name(plan_launch({'sim': text, 'use_sim_time': text}, CONFIG))
    assert ('sun_sensor_sim' in plan) is value
    assert plan['quadrant_sun_sensor'].params['use_sim_time'] is value


def test_default_plan_starts_every_sensor_node_with_its_yaml():
    plan = _by_name(plan_launch({}, CONFIG))
    assert set(plan) == {get_kind(k).node_name for k in kind_names()}
    q, a = plan['quadrant_sun_sensor'], plan['array_sun_sensor']
    assert (q.namespace, a.namespace) == ('quadrant', 'array')
    # one executable for every kind, told the kind on its command line
    assert (q.executable, q.arguments) == ('sun_sensor_node', ('quadrant',))
    assert (a.executable, a.arguments) == ('sun_sensor_node', ('array',))
    assert q.params_files == (str(Path(CONFIG, 'horyu4_quadrant.yaml')),)
    assert a.params_files == (str(Path(CONFIG, 'descent_array.yaml')),)
    assert q.params == a.params == {'use_sim_time': False}


def test_sim_time_with_the_simulator_makes_it_publish_the_clock(tmp_path):
    fit = tmp_path / 'fit.yaml'
    fit.write_text('/**/quadrant_sun_sensor:\n  ros__parameters: {}\n', encoding='utf-8')
    plan = _by_name(plan_launch({'sim': 'true', 'use_sim_time': 'true',
                                'quadrant_params': str(fit)}, CONFIG))
    sim = plan['sun_sensor_sim']
    assert sim.params['publish_clock'] is True
    assert sim.params['use_sim_time'] is False  # its own timer drives the clock
    assert sim.params['quadrant.params_file'] == str(fit)
    assert plan['quadrant_sun_sensor'].params_files == (str(fit),)
    assert plan['quadrant_sun_sensor'].params['use_sim_time'] is True
    # Without sim time the simulator keeps its YAML's clock setting.
    sim = _by_name(plan_launch({'sim': 'true'}, CONFIG))['sun_sensor_sim']
    assert 'publish_clock' not in sim.params and 'use_sim_time' not in sim.params


@pytest.mark.parametrize('args, argument, text', [
    ({'sim': 'yes'}, 'sim', "'yes' is not a boolean"),
    ({'use_sim_time': '2'}, 'use_sim_time', 'not a boolean'),
    ({'quadrant_params': '/nonexistent.yaml'}, 'quadrant_params',
     "'/nonexistent.yaml' does not exist"),
    ({'array_params': ''}, 'array_params', 'no parameter file'),
    ({'sim': 'true', 'sim_params': '/nope/sim.yaml'}, 'sim_params', 'does not exist'),
    ({'sim_tim': 'true'}, 'sim_tim', 'unknown'),
], ids=['sim-choice', 'sim-time-choice', 'missing-quadrant', 'empty-array', 'missing-sim',
        'unknown'])
def test_bad_arguments_stop_the_plan_naming_them(args, argument, text):
    with pytest.raises(LaunchError) as err:
        plan_launch(args, CONFIG)
    assert err.value.argument == argument
    assert f"launch argument '{argument}'" in str(err.value) and text in str(err.value)


def test_sim_params_not_needed_without_the_simulator():
    assert len(plan_launch({'sim_params': '/nope/sim.yaml'}, CONFIG)) == len(kind_names())


def _stamp_s(stamp) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


def test_sim_time_plan_end_to_end_diagnostics_arrive_stamped_in_sim_time(colcon_install):
    """``use_sim_time:=true sim:=true`` from the install: the plan's three processes."""
    config = str(colcon_install.share / 'config')
    plan = plan_launch({'sim': 'true', 'use_sim_time': 'true'}, config)
    diagnostics, vectors = [], []
    with Launcher(env=colcon_install.env) as launcher:
        launcher.start_plan(plan, exe_dir=colcon_install.lib)
        node = rclpy.create_node('plan_probe', context=launcher.context(),
                                 start_parameter_services=False)
        qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
        node.create_subscription(DiagnosticArray, '/diagnostics', diagnostics.append, 10)
        node.create_subscription(Vector3Stamped, '/quadrant/sun_vector', vectors.append, qos)
        executor = SingleThreadedExecutor(context=node.context)
        executor.add_node(node)
        names = {'/quadrant/quadrant_sun_sensor', '/array/array_sun_sensor'}
        try:
            deadline = time.monotonic() + 30.0
            while not (vectors and names <= {st.name for d in diagnostics for st in d.status}):
                launcher.check_alive()
                assert time.monotonic() < deadline, (len(vectors), len(diagnostics))
                executor.spin_once(timeout_sec=0.05)
        finally:
            executor.shutdown()
            node.destroy_node()
        codes = launcher.stop()
    assert codes == dict.fromkeys(_by_name(plan), 0)
    wall_s = time.time()
    # The simulator starts its clock at start_time_s (1000 s in the shipped YAML): every
    # stamp is sim time, nowhere near the wall clock.
    for stamp in [d.header.stamp for d in diagnostics] + [v.header.stamp for v in vectors]:
        assert 1000.0 <= _stamp_s(stamp) < 1000.0 + 120.0 < wall_s


def test_tracking_argument_enables_the_estimator_on_every_sensor_node():
    plan = _by_name(plan_launch({'sim': 'true', 'tracking': 'true'}, CONFIG))
    sensors = [n for n in plan.values() if n.executable == 'sun_sensor_node']
    assert sensors and all(n.params['tracking.enabled'] is True for n in sensors)
    assert 'tracking.enabled' not in plan['sun_sensor_sim'].params
    assert launch_arguments(CONFIG)[0].name  # declared with the others
    assert {a.name: a for a in launch_arguments(CONFIG)}['tracking'].default == 'false'
