# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""``sun_sensor_fusion``: one body-frame sun vector from any number of sun-sensor nodes.

Reads one fusion YAML (:mod:`sun_sensor_ros.core.fusion.config`: ``sensors``, each
sensor's ``<name>.namespace`` and ``<name>.mounting.rpy_deg``) and subscribes, per sensor,
to ``<namespace>/sun_vector`` and ``<namespace>/status``, plus the optional relative
``imu`` (sensor_msgs/Imu, ``angular_velocity`` in the body frame) that carries samples of
other stamps to the fused one. Each sample of a ``trigger`` sensor is fused at its stamp
(:class:`~sun_sensor_ros.core.fusion.FusionCore`) and published as ``body/sun_vector``
(Vector3Stamped, unit vector in the body frame, NaN when invalid) and ``body/status``
(DiagnosticArray: :func:`~sun_sensor_ros.core.fusion.report.fused_status`), both stamped
with that sample's stamp and the YAML's ``frame_id`` (``base_link`` by default).

Callbacks never raise: a malformed input is a warning and nothing else.

Run: ``ros2 run sun_sensor_ros sun_sensor_fusion --ros-args --params-file <fusion yaml>``.
"""

from typing import Any, List, Optional, Tuple

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3Stamped
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu

from sun_sensor_ros.core.fusion import FusionConfig
from sun_sensor_ros.core.fusion.config import fusion_specs, NODE_NAME
from sun_sensor_ros.nodes.parameters import declare_specs, read_overrides
from sun_sensor_ros.nodes.process import run_node
from sun_sensor_ros.nodes.signals import StopSignals
from sun_sensor_ros.pipeline.fusion import FusionPipeline
from sun_sensor_ros.pipeline.path import resolve_node_params

__all__ = ['FusionNode', 'main']


class FusionNode(Node):
    """The fusion node (see the module docstring)."""

    def __init__(self, node_name: str = NODE_NAME, **node_kwargs: Any) -> None:
        """Create the node; raises ParameterError naming a bad parameter."""
        super().__init__(node_name, **node_kwargs)
        try:
            self._setup()
        except BaseException:
            self.destroy_node()
            raise

    def _setup(self) -> None:
        overrides = read_overrides(self)
        names = FusionConfig.from_params(
            {k: v for k, v in overrides.items() if k == 'sensors'}).names
        specs = fusion_specs(names)
        values, unknown = resolve_node_params(specs, overrides)
        for name in unknown:
            if name != 'use_sim_time':
                self.get_logger().warning(f"unknown parameter '{name}' ignored")
        self.cfg = FusionConfig.from_params(values)
        declare_specs(self, specs, values)
        # The bag tool's path (the same bytes offline); the node only wires it to ROS.
        self.pipeline = FusionPipeline(self.cfg, self.get_fully_qualified_name())
        qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
        self._vec_pub = self.create_publisher(Vector3Stamped, 'body/sun_vector', qos)
        self._status_pub = self.create_publisher(DiagnosticArray, 'body/status', qos)
        self._subs = []
        for s in self.cfg.sensors:
            ns = s.namespace.rstrip('/')
            self._subs.append(self.create_subscription(
                Vector3Stamped, f'{ns}/sun_vector',
                lambda msg, n=s.name: self._guard(self._on_vector, n, msg), qos))
            self._subs.append(self.create_subscription(
                DiagnosticArray, f'{ns}/status',
                lambda msg, n=s.name: self._guard(self._on_status, n, msg), qos))
        self._imu_sub = self.create_subscription(Imu, 'imu', self._on_imu, qos)
        self.get_logger().info(
            f"fusing {', '.join(self.cfg.names)} (trigger {', '.join(self.cfg.trigger)}) -> "
            f"body/sun_vector, body/status in frame '{self.cfg.frame_id}'")

    @property
    def fused(self) -> int:
        """Return the number of fused outputs published."""
        return self.pipeline.fused

    def _guard(self, handler: Any, name: str, msg: Any) -> None:
        try:
            self._publish(handler(name, msg))
        except Exception as exc:  # never let an exception escape into the executor
            self.get_logger().warning(f'{name}: input ignored: {exc!r}',
                                      throttle_duration_sec=2.0)

    def _on_vector(self, name: str, msg: Vector3Stamped) -> Optional[Tuple[bytes, bytes]]:
        st = msg.header.stamp
        return self.pipeline.vector(name, st.sec, st.nanosec,
                                    (msg.vector.x, msg.vector.y, msg.vector.z))

    def _on_status(self, name: str, msg: DiagnosticArray) -> Optional[Tuple[bytes, bytes]]:
        values = {kv.key: kv.value for st in msg.status[:1] for kv in st.values}
        st = msg.header.stamp
        return self.pipeline.status(name, st.sec, st.nanosec, values)

    def _on_imu(self, msg: Imu) -> None:
        try:
            w = msg.angular_velocity
            self.pipeline.imu(msg.header.stamp.sec, msg.header.stamp.nanosec, (w.x, w.y, w.z))
        except Exception as exc:
            self.get_logger().warning(f'imu ignored: {exc}', throttle_duration_sec=2.0)

    def _publish(self, encoded: Optional[Tuple[bytes, bytes]]) -> None:
        if encoded is not None:
            self._vec_pub.publish(encoded[0])
            self._status_pub.publish(encoded[1])


def main(args: Optional[List[str]] = None, stop: Optional[StopSignals] = None) -> int:
    """Run ``sun_sensor_fusion``; returns the exit code (0 after SIGINT / SIGTERM)."""
    return run_node(FusionNode, args, prog=NODE_NAME, stop=stop)


if __name__ == '__main__':  # python -m sun_sensor_ros.nodes.fusion_node --ros-args ...
    raise SystemExit(main(stop=StopSignals().install()))
