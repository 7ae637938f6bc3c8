# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The layers the tree shows are the layers the imports have (docs/ARCHITECTURE.md).

Every import statement of the package, found with ast (also the ones inside functions):

* ``core`` imports nothing of the package outside ``core``;
* ``io`` does not import the layers above it;
* rclpy and the ROS message packages are imported only under ``nodes/`` and by
  ``launching.py``;
* dask is imported only under ``fleet/`` (many bags on a cluster), which sits above the
  library layers and below the tools;
* nothing imports ``cli`` (the tools are the top).
"""

import ast
from pathlib import Path
from typing import Iterator, Tuple

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / 'sun_sensor_ros'
ROS = ('rclpy', 'rcl_interfaces', 'sensor_msgs', 'geometry_msgs', 'diagnostic_msgs',
       'rosgraph_msgs', 'std_msgs', 'builtin_interfaces', 'launch', 'launch_ros')


def _imports() -> Iterator[Tuple[str, str, int]]:
    """Yield ``(module of the file, imported module, line)`` for every import."""
    for path in PACKAGE.rglob('*.py'):
        rel = path.relative_to(PACKAGE.parent).with_suffix('')
        module = '.'.join(rel.parts).removesuffix('.__init__')
        for node in ast.walk(ast.parse(path.read_text(encoding='utf-8'))):
            if isinstance(node, ast.Import):
                for alias in node.names:
                    yield module, alias.name, node.lineno
            elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
                yield module, node.module, node.lineno


def _layer(module: str) -> str:
    parts = module.split('.')
    return parts[1] if len(parts) > 1 else ''


IMPORTS = list(_imports())


def test_the_scan_sees_the_package():
    # the imports the rules below are about are found at all (a broken scan passes nothing)
    assert len(IMPORTS) > 300
    assert any(m == 'sun_sensor_ros.nodes.sensor_node' and i.startswith('rclpy')
               for m, i, _ in IMPORTS)
    assert any(m.startswith('sun_sensor_ros.core.') and i == 'sun_sensor_ros.core.kind'
               for m, i, _ in IMPORTS)


@pytest.mark.parametrize('layer, forbidden', [
    ('core', ('io', 'pipeline', 'calibration', 'gap', 'fleet', 'nodes', 'cli', 'launching',
              'launch_plan')),
    ('io', ('pipeline', 'calibration', 'gap', 'fleet', 'nodes', 'cli', 'launching',
            'launch_plan')),
    ('pipeline', ('calibration', 'gap', 'fleet', 'nodes', 'cli')),
    ('calibration', ('nodes', 'cli', 'pipeline', 'fleet')),
    ('gap', ('nodes', 'cli', 'pipeline', 'fleet')),
    ('fleet', ('nodes', 'cli', 'launching')),
])
def test_lower_layers_do_not_import_upper_ones(layer, forbidden):
    bad = [(m, i, n) for m, i, n in IMPORTS if _layer(m) == layer
           and i.startswith('sun_sensor_ros.') and _layer(i) in forbidden]
    assert not bad, bad


def test_rclpy_only_in_nodes_and_the_launcher():
    bad = [(m, i, n) for m, i, n in IMPORTS if i.split('.')[0] in ROS
           and _layer(m) not in ('nodes', 'launching')]
    assert not bad, bad


def test_dask_only_in_fleet():
    users = {m for m, i, _ in IMPORTS if i.split('.')[0] in ('dask', 'distributed')}
    assert users and all(_layer(m) == 'fleet' for m in users), users


def test_nothing_imports_the_tools():
    bad = [(m, i, n) for m, i, n in IMPORTS if i.startswith('sun_sensor_ros.cli')
           and _layer(m) != 'cli']
    assert not bad, bad


def _kind_packages():
    """Return ``{kind name: its package}`` from the registry (the kinds' folders)."""
    from sun_sensor_ros.core.registry import kinds
    return {k.name: type(k).__module__.rpartition('.')[0] for k in kinds()}


def _in(module: str, package: str) -> bool:
    return module == package or module.startswith(package + '.')


def test_no_kind_imports_a_sibling_kind():
    # What kinds share lives in a shared package (core/four_channel, core/regression, ...),
    # never in one kind that the others import.
    packages = _kind_packages()
    assert {'quadrant', 'psd', 'array'} <= set(packages)
    bad = [(m, i, n) for m, i, n in IMPORTS for own in packages.values() if _in(m, own)
           for other in packages.values() if other != own and _in(i, other)]
    assert not bad, bad


def test_a_kinds_parts_live_in_its_folder_or_a_shared_package():
    from sun_sensor_ros.core.registry import get_kind
    packages = _kind_packages()
    for name, own in packages.items():
        for part_name, spec in get_kind(name).parts.items():
            module = spec.partition(':')[0]
            module = own + module if module.startswith('.') else module
            others = [p for p in packages.values() if p != own and _in(module, p)]
            assert not others, (name, part_name, spec)
