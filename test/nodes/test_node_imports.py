# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""A node carries only what it needs: its import closure, measured in a fresh process.

The process imports the node executable's module, starts a node of every registered kind
(start-up warms the kernels) and sends each one raw message through its callback; then it
reports ``sys.modules``. The tools' libraries (dask, matplotlib, tqdm, rosbags, scipy)
cannot be imported in that process at all (numba takes scipy when it is there, and runs
without it), so the nodes run as on a node-only install; neither the calibration, gap,
fleet or cli layers nor any kind's optional part (:mod:`sun_sensor_ros.core.parts`) may be
among the modules.
"""

import json
import os
from pathlib import Path
import subprocess
import sys

from sun_sensor_ros.core.registry import get_kind, kind_names
from sun_sensor_ros.launching import reserve_domain_id

ROOT = Path(__file__).resolve().parents[2]
TOOL_LIBRARIES = ('dask', 'distributed', 'matplotlib', 'tqdm', 'rosbags', 'scipy')
TOOL_LAYERS = ('sun_sensor_ros.calibration', 'sun_sensor_ros.gap', 'sun_sensor_ros.fleet',
               'sun_sensor_ros.cli')

_RUN_NODES = """
import importlib.abc, json, sys


class _NotInstalled(importlib.abc.MetaPathFinder):
    # As on a node-only install: the tools' libraries are not there.
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in %(blocked)r:
            raise ModuleNotFoundError(f'No module named {name!r} (node-only install)')


sys.meta_path.insert(0, _NotInstalled())
import numpy as np
import rclpy
from rclpy.serialization import serialize_message
from sensor_msgs.msg import Image
import sun_sensor_ros.nodes.executables
from sun_sensor_ros.core.registry import kinds
from sun_sensor_ros.nodes.sensor_node import SensorNode
from sun_sensor_ros.io.image import encoding_dtype
rclpy.init()
handled = {}
for kind in kinds():
    node = SensorNode(kind)
    # One dark sample: the array's raw sample is (2, P) codes, the others' four channels.
    pixels = getattr(node.config, 'pixel_count', None)
    raw = np.zeros((1, 2, int(pixels)) if pixels else (1, 4))
    values, encoding = kind.to_images(raw, node.config)
    data = values[0].astype(encoding_dtype(encoding))
    msg = Image(height=data.shape[0], width=data.shape[1], encoding=encoding,
                step=data.shape[1] * data.itemsize, data=data.tobytes())
    node._on_raw(serialize_message(msg))
    handled[kind.name] = node.inputs_handled
    node.destroy_node()
rclpy.shutdown()
print(json.dumps({'modules': sorted(sys.modules), 'handled': handled}))
"""


def test_a_node_imports_neither_the_tools_nor_the_kinds_parts():
    lock = reserve_domain_id()
    try:
        env = dict(os.environ, ROS_DOMAIN_ID=str(lock.domain_id),
                   ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
                   PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get('PYTHONPATH', '')]))
        code = _RUN_NODES % {'blocked': TOOL_LIBRARIES}
        res = subprocess.run([sys.executable, '-c', code], env=env, cwd=str(ROOT),
                             capture_output=True, text=True, timeout=600)
    finally:
        lock.release()
    assert res.returncode == 0, res.stderr[-3000:]
    report = json.loads(res.stdout.strip().splitlines()[-1])
    modules = report['modules']
    # The nodes ran: each handled its message (a broken run would import less).
    assert report['handled'] == dict.fromkeys(kind_names(), 1)
    assert 'sun_sensor_ros.nodes.sensor_node' in modules and 'numba' in modules
    libraries = sorted({m.split('.')[0] for m in modules} & set(TOOL_LIBRARIES))
    assert not libraries, libraries
    layers = [m for m in modules if m.startswith(TOOL_LAYERS)]
    assert not layers, layers
    parts = []
    for name in kind_names():
        kind = get_kind(name)
        package = type(kind).__module__.rpartition('.')[0]
        for spec in kind.parts.values():
            module = spec.partition(':')[0]
            module = package + module if module.startswith('.') else module
            if module in modules:
                parts.append((name, module))
    assert not parts, parts
