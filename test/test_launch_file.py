# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The ROS launch file is valid, import-safe Python (``launch`` is not installed here)."""

import ast
import importlib.util
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
LAUNCH = ROOT / 'launch' / 'sun_sensors.launch.py'


def test_launch_file_compiles_and_defines_generate_launch_description():
    source = LAUNCH.read_text(encoding='utf-8')
    compile(source, str(LAUNCH), 'exec')
    tree = ast.parse(source)
    funcs = [n for n in tree.body if isinstance(n, ast.FunctionDef)]
    assert [f.name for f in funcs] == ['generate_launch_description']
    # Import-safe: no top-level import of launch / launch_ros / ament_index.
    top_imports = [a.name for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom))
                   for a in n.names]
    assert all(not name.startswith(('launch', 'ament')) for name in top_imports)
    spec = importlib.util.spec_from_file_location('sun_sensors_launch', LAUNCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert callable(module.generate_launch_description)


def test_launch_file_names_shipped_executables_and_configs():
    source = LAUNCH.read_text(encoding='utf-8')
    setup = (ROOT / 'setup.py').read_text(encoding='utf-8')
    for exe in ('quadrant_sun_sensor', 'array_sun_sensor', 'sun_sensor_sim'):
        assert f"executable='{exe}'" in source and f"'{exe} = " in setup
    for cfg in ('horyu4_quadrant.yaml', 'descent_array.yaml', 'sun_sensor_sim.yaml'):
        assert f"'{cfg}'" in source and (ROOT / 'config' / cfg).is_file()


def test_sim_yaml_loads_and_validates():
    from sun_sensor_ros.io.params import load_params_file, resolve_params
    from sun_sensor_ros.nodes.sim_node import SIM_PARAMS
    path = ROOT / 'config' / 'sun_sensor_sim.yaml'
    assert 'ros__parameters' in yaml.safe_load(path.read_text())['/**/sun_sensor_sim']
    given = load_params_file(path, 'sun_sensor_sim', '/any')
    values, unknown = resolve_params(SIM_PARAMS, given)
    assert unknown == []
    assert values['motion.kind'] == 'cone' and values['sensors'] == ['quadrant', 'array']
