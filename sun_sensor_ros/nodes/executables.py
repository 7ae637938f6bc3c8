# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Console entry points of the node executables (``setup.py`` names these functions).

Each one installs :class:`~sun_sensor_ros.nodes.signals.StopSignals` first and imports its
node module only then: importing rclpy, numpy and the decoders takes a good part of a
second, and a Ctrl-C in that time must stop the process cleanly too (exit code 0, no
traceback). Only the standard library is imported before the guard is in place.
"""

import importlib

from sun_sensor_ros.nodes.signals import StopSignals

__all__ = ['sun_sensor_fusion', 'sun_sensor_node', 'sun_sensor_sim']


def _run(module: str) -> int:
    """Install the stop guard, import ``module`` and return its ``main(stop=...)``."""
    stop = StopSignals().install()
    return importlib.import_module(module).main(stop=stop)


def sun_sensor_node() -> int:
    """Run a sensor node: ``sun_sensor_node <kind>``, or an executable named like a node.

    ``quadrant_sun_sensor``, ``array_sun_sensor`` and ``psd_sun_sensor`` (one per
    registered kind, ``test/test_setup.py``) are this entry point under their nodes' names
    (:func:`~sun_sensor_ros.nodes.sensor_node.kind_of_executable`).
    """
    return _run('sun_sensor_ros.nodes.sensor_node')


def sun_sensor_sim() -> int:
    """Run the ``sun_sensor_sim`` executable."""
    return _run('sun_sensor_ros.nodes.sim_node')


def sun_sensor_fusion() -> int:
    """Run the ``sun_sensor_fusion`` executable (the body-frame fusion)."""
    return _run('sun_sensor_ros.nodes.fusion_node')
