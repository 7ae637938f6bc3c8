# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The ROS launch file, executed against a recording STAND-IN of launch / launch_ros.

``launch`` and ``launch_ros`` cannot be installed here. The stand-in below provides the
few classes the launch file uses, with their real keyword signatures (a misspelt keyword
is a TypeError, as with the real classes), and does what launch does with them: every
DeclareLaunchArgument is checked in order (a value outside its ``choices`` stops the launch
before anything else runs), then the OpaqueFunction runs and returns the Node actions. It
is not launch: it only catches what the file itself gets wrong (a missing ``choices``, a
typo, nodes that differ from the plan, an error that still lets nodes start).
"""

import ast
import importlib.util
from pathlib import Path
import sys
import types

import pytest
import yaml

from sun_sensor_ros.launch_plan import launch_arguments, LaunchError, plan_launch

ROOT = Path(__file__).resolve().parents[1]
LAUNCH = ROOT / 'launch' / 'sun_sensors.launch.py'
# Keywords launch_ros.actions.Node passes on to ExecuteProcess that this file may use.
_EXECUTE_PROCESS_KEYWORDS = {'output', 'emulate_tty', 'respawn', 'respawn_delay',
                             'sigterm_timeout', 'sigkill_timeout', 'condition'}


class _DeclareLaunchArgument:
    def __init__(self, name, *, default_value=None, description=None, choices=None):
        if choices is not None and default_value is not None and default_value not in choices:
            raise ValueError(f"'{name}': default '{default_value}' not in choices")
        self.name, self.default_value = name, default_value
        self.description, self.choices = description, choices

    def execute(self, context):
        value = context.launch_configurations.get(self.name, self.default_value)
        if value is None:
            raise RuntimeError(f"Required launch argument '{self.name}' was not provided")
        if self.choices is not None and value not in self.choices:
            raise RuntimeError(f"Argument '{self.name}' provided value '{value}' is not "
                               f'valid. Valid options are: {self.choices}')
        context.launch_configurations[self.name] = value


class _OpaqueFunction:
    def __init__(self, *, function, args=None, kwargs=None):
        self.function, self.args, self.kwargs = function, args or [], kwargs or {}

    def execute(self, context):
        return self.function(context, *self.args, **self.kwargs)


class _LaunchConfiguration:
    def __init__(self, variable_name, *, default=None):
        self.variable_name, self.default = variable_name, default

    def perform(self, context):
        return context.launch_configurations[self.variable_name]


class _Node:
    def __init__(self, *, executable, package=None, name=None, namespace=None,
                 exec_name=None, parameters=None, remappings=None, ros_arguments=None,
                 arguments=None, **kwargs):
        unknown = set(kwargs) - _EXECUTE_PROCESS_KEYWORDS
        if unknown:
            raise TypeError(f'Node() got unexpected keyword arguments {sorted(unknown)}')
        self.package, self.executable, self.name = package, executable, name
        self.namespace, self.parameters = namespace, parameters


class _LaunchDescription:
    def __init__(self, initial_entities=None):
        self.entities = list(initial_entities or [])


class _Context:
    def __init__(self, arguments):
        self.launch_configurations = dict(arguments)


def _stand_in_modules(share: Path):
    mods = {name: types.ModuleType(name) for name in (
        'launch', 'launch.actions', 'launch.substitutions', 'launch_ros', 'launch_ros.actions',
        'ament_index_python', 'ament_index_python.packages')}
    mods['launch'].LaunchDescription = _LaunchDescription
    mods['launch.actions'].DeclareLaunchArgument = _DeclareLaunchArgument
    mods['launch.actions'].OpaqueFunction = _OpaqueFunction
    mods['launch.substitutions'].LaunchConfiguration = _LaunchConfiguration
    mods['launch_ros.actions'].Node = _Node

    def get_package_share_directory(package):
        assert package == 'sun_sensor_ros'
        return str(share)
    mods['ament_index_python.packages'].get_package_share_directory = \
        get_package_share_directory
    return mods


def _launch(monkeypatch, arguments):
    """Run the launch file in the stand-in as ``ros2 launch ... k:=v`` would.

    Returns ``(description, nodes)``; raises what launch would report as the error.
    """
    for name, module in _stand_in_modules(ROOT).items():
        monkeypatch.setitem(sys.modules, name, module)
    spec = importlib.util.spec_from_file_location('sun_sensors_launch', LAUNCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    description = module.generate_launch_description()
    context = _Context(arguments)
    nodes = []
    for entity in description.entities:
        nodes += entity.execute(context) or []
    return description, nodes


def test_launch_file_compiles_and_imports_launch_only_when_called():
    source = LAUNCH.read_text(encoding='utf-8')
    tree = ast.parse(source)
    assert [n.name for n in tree.body if isinstance(n, ast.FunctionDef)] == [
        'generate_launch_description']
    top_imports = [a.name for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom))
                   for a in n.names]
    assert all(not name.startswith(('launch', 'ament')) for name in top_imports)


def test_arguments_are_declared_as_planned_with_choices(monkeypatch):
    description, _ = _launch(monkeypatch, {})
    declared = [e for e in description.entities if isinstance(e, _DeclareLaunchArgument)]
    want = launch_arguments(str(ROOT / 'config'))
    assert [(d.name, d.default_value, d.description) for d in declared] == [
        (a.name, a.default, a.description) for a in want]
    assert [tuple(d.choices or ()) for d in declared] == [a.choices for a in want]
    # No exact choices for a boolean: launch would reject sim:=True, which its conditions take.
    assert {d.name: d.choices for d in declared}['sim'] is None
    # Nodes come after every argument (an OpaqueFunction, so errors stop them all).
    assert isinstance(description.entities[-1], _OpaqueFunction)


@pytest.mark.parametrize('arguments', [{}, {'sim': 'true', 'use_sim_time': 'true'}],
                         ids=['default', 'sim-time'])
def test_nodes_are_the_plan(monkeypatch, arguments):
    _, nodes = _launch(monkeypatch, arguments)
    config = str(ROOT / 'config')
    plan = plan_launch(arguments, config)
    assert [(n.package, n.executable, n.name, n.namespace, n.parameters) for n in nodes] == [
        ('sun_sensor_ros', p.executable, p.name, p.namespace or None,
         [*p.params_files, p.params]) for p in plan]
    setup = (ROOT / 'setup.py').read_text(encoding='utf-8')
    assert all(f"'{n.executable} = " in setup for n in nodes)


def test_bad_boolean_stops_the_launch_before_any_node(monkeypatch):
    with pytest.raises(LaunchError, match="'sim': 'yes' is not a boolean"):
        _launch(monkeypatch, {'sim': 'yes'})
    _, nodes = _launch(monkeypatch, {'sim': 'True', 'use_sim_time': '1'})
    assert 'sun_sensor_sim' in [n.executable for n in nodes]


def test_missing_params_file_stops_the_launch_before_any_node(monkeypatch):
    with pytest.raises(LaunchError, match="'quadrant_params'.*'/nonexistent.yaml'"):
        _launch(monkeypatch, {'quadrant_params': '/nonexistent.yaml'})


def test_sim_yaml_loads_and_validates():
    from sun_sensor_ros.core.params import resolve_params
    from sun_sensor_ros.io.params import load_params_file
    from sun_sensor_ros.nodes.sim_node import SIM_PARAMS
    path = ROOT / 'config' / 'sun_sensor_sim.yaml'
    assert 'ros__parameters' in yaml.safe_load(path.read_text())['/**/sun_sensor_sim']
    given = load_params_file(path, 'sun_sensor_sim', '/any')
    values, unknown = resolve_params(SIM_PARAMS, given)
    assert unknown == []
    from sun_sensor_ros.core.registry import kind_names
    # the kinds simulated by default are the registry's (the YAML does not list them)
    assert values['motion.kind'] == 'cone' and values['sensors'] == list(kind_names())
    assert 'psd' in values['sensors']
