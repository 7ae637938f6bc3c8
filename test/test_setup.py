# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""setup.py's console scripts: one executable per registered kind's node, like ros2 run wants.

``ros2 run sun_sensor_ros <node_name>`` finds ``lib/sun_sensor_ros/<node_name>``; the
shipped parameter files are keyed for that node name, so every kind needs its executable.
"""

import ast
from pathlib import Path
from typing import Dict

from sun_sensor_ros.core.registry import kinds
from sun_sensor_ros.nodes.sensor_node import kind_of_executable

ROOT = Path(__file__).resolve().parents[1]
NODE_ENTRY = 'sun_sensor_ros.nodes.executables:sun_sensor_node'


def _console_scripts() -> Dict[str, str]:
    """Return ``{executable: 'module:function'}`` of setup.py (read, not run)."""
    tree = ast.parse((ROOT / 'setup.py').read_text(encoding='utf-8'))
    for node in ast.walk(tree):
        if isinstance(node, ast.Dict):
            for key, value in zip(node.keys, node.values):
                if isinstance(key, ast.Constant) and key.value == 'console_scripts':
                    rows = [ast.literal_eval(e) for e in value.elts]
                    return dict((s.strip() for s in r.split('=', 1)) for r in rows)
    raise AssertionError('no console_scripts in setup.py')


def test_every_kind_has_an_executable_named_like_its_node():
    scripts = _console_scripts()
    assert scripts['sun_sensor_node'] == NODE_ENTRY
    names = [k.node_name for k in kinds()]
    assert 'psd_sun_sensor' in names
    for kind in kinds():
        assert scripts.get(kind.node_name) == NODE_ENTRY, kind.node_name
        # The executable's name alone says which kind it runs.
        got, rest = kind_of_executable([f'/install/lib/sun_sensor_ros/{kind.node_name}',
                                        '--ros-args'])
        assert got is kind and rest[1:] == ['--ros-args']


def _setup_list(name: str):
    """Return the list literal assigned to ``name`` at setup.py's top level."""
    tree = ast.parse((ROOT / 'setup.py').read_text(encoding='utf-8'))
    for node in tree.body:
        if isinstance(node, ast.Assign) and [t.id for t in node.targets] == [name]:
            return ast.literal_eval(node.value)
    raise AssertionError(f'no {name} in setup.py')


def test_the_tools_extra_holds_what_only_the_tools_import_at_the_pins_of_requirements():
    tools = _setup_list('TOOLS_REQUIRE')
    pins = [line.strip() for line in (ROOT / 'requirements.txt').read_text().splitlines()
            if line.strip() and not line.startswith('#')]
    assert all(t in pins for t in tools), (tools, pins)
    names = {t.split('>')[0].split('=')[0].split('<')[0] for t in tools}
    # What test/nodes/test_node_imports.py shows a node never imports.
    assert names == {'scipy', 'rosbags', 'matplotlib', 'tqdm', 'distributed'}
    # ... and the setup() call installs them as the 'tools' extra.
    assert "extras_require={'tools': TOOLS_REQUIRE}" in (ROOT / 'setup.py').read_text()
