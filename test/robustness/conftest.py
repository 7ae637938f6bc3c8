# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Fixtures of the robustness tests: the node tests' harness and ROS context, reused.

``test/nodes`` holds the spin harness (``node_harness.py``) and the ``ros_context``
fixture (its ``conftest.py``); both are imported from there rather than copied.
"""

import importlib.util
from pathlib import Path
import sys

_NODES = Path(__file__).resolve().parents[1] / 'nodes'
if str(_NODES) not in sys.path:
    sys.path.insert(0, str(_NODES))

_spec = importlib.util.spec_from_file_location('_nodes_conftest', _NODES / 'conftest.py')
_nodes_conftest = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_nodes_conftest)

ros_context = _nodes_conftest.ros_context
