# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The message path of every sensor node, ROS-free, and its offline run over bags.

:mod:`~sun_sensor_ros.pipeline.path` is the path one message takes (telemetry images ->
the kind's raw samples -> one decoder call -> output columns); its one entry,
:meth:`SensorPipeline.run <sun_sensor_ros.pipeline.serialized.SensorPipeline.run>` (CDR in,
CDR out), is what the node (:mod:`sun_sensor_ros.nodes.sensor_node`) runs live and
:mod:`~sun_sensor_ros.pipeline.bags` over a whole bag (``sun_sensor_bag process``), so live
and offline outputs are the same bits.
"""

from sun_sensor_ros.pipeline.path import (build_state, NODE_PARAMS, Outputs,
                                          resolve_node_params, SensorState, StampChecker)

__all__ = ['NODE_PARAMS', 'Outputs', 'SensorState', 'StampChecker', 'build_state',
           'resolve_node_params']
