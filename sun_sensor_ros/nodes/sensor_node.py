# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The sun-sensor node of any sensor kind: raw telemetry in, sun vector and status out.

The message path itself is ROS-free and shared with ``sun_sensor_bag process``
(:mod:`sun_sensor_ros.pipeline`); this module only wires it to ROS. :class:`SensorNode`:

* subscribes to the relative topic ``raw`` (sensor_msgs/Image, sensor-data QoS by default);
* for EVERY input message, including malformed ones, publishes ``sun_vector``
  (geometry_msgs/Vector3Stamped: unit vector in the sensor frame, NaN components when
  invalid) and ``status`` (diagnostic_msgs/DiagnosticArray with one DiagnosticStatus), both
  with the input's ``header.stamp`` and the configured ``frame_id``;
* with a decoder that corrects for the Earth's albedo (the CSS kind), subscribes to the
  optional ``earth_vector`` (Vector3Stamped, body frame;
  :mod:`sun_sensor_ros.nodes.earth_input`);
* publishes ``/diagnostics`` every ``diagnostics.period_s`` with the input rate, validity
  rate and calibration status;
* with ``tracking.enabled`` (off by default) runs the tracking estimator
  (:mod:`sun_sensor_ros.pipeline.tracking`): it subscribes to the body rates of
  ``tracking.gyro_topic`` (sensor_msgs/Imu, default ``imu``, relative; '' = no gyro) and
  publishes, for every input message, ``filtered/sun_vector`` and ``filtered/status``
  (Vector3Stamped and DiagnosticArray, the input's stamp); ``sun_vector`` then also
  carries the samples the prediction resolved (flag TRACKED).

Messages are taken serialized and already queued ones behind the one that woke the
callback are taken too; they go through the bag tool's serialized path
(:class:`~sun_sensor_ros.pipeline.serialized.SensorPipeline`: one decoder call) and the CDR
outputs are published as they are. Callbacks never raise: problems become BAD_INPUT
outputs and a warning throttled per kind of problem. The decoder's compiled kernels are
loaded before the node subscribes, so the first message costs what every message costs.

Run: ``ros2 run sun_sensor_ros sun_sensor_node <kind> --ros-args --params-file <yaml>``
(``quadrant_sun_sensor`` and ``array_sun_sensor`` are the same executable for those kinds).
"""

import math
import os
import struct
import sys
import time
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Vector3Stamped
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Image, Imu

from sun_sensor_ros.core.errors import InputError, ParameterError
from sun_sensor_ros.core.kind import SensorKind
from sun_sensor_ros.core.params import CALIBRATION_STATUS, MOUNTING_RPY_DEG, UNCALIBRATED
from sun_sensor_ros.core.registry import get_kind, kinds
from sun_sensor_ros.io.cdr import decode_imu_rates
from sun_sensor_ros.io.status import diagnostics_fields, RateCounter, StatusFields
from sun_sensor_ros.nodes.earth_input import earth_setter, EARTH_TOPIC, EarthInput
from sun_sensor_ros.nodes.latency_trace import trace_from_env
from sun_sensor_ros.nodes.parameters import declare_specs, read_overrides, RuntimeParameters
from sun_sensor_ros.nodes.process import run_node
from sun_sensor_ros.nodes.signals import StopSignals
from sun_sensor_ros.pipeline.path import build_state, NODE_PARAMS, resolve_node_params, SensorState
from sun_sensor_ros.pipeline.serialized import SensorPipeline

__all__ = ['SensorNode', 'diagnostic_array', 'kind_of_executable', 'main', 'qos_from_params']

_LEVEL_BYTES = (DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR)


def diagnostic_array(stamp: Any, frame_id: str, fields: StatusFields) -> DiagnosticArray:
    """Return a DiagnosticArray holding ``fields`` as its one status (for ``/diagnostics``)."""
    out = DiagnosticArray()
    out.header.stamp = stamp
    out.header.frame_id = frame_id
    out.status = [DiagnosticStatus(level=_LEVEL_BYTES[fields.level], name=fields.name,
                                   message=fields.message, hardware_id=fields.hardware_id,
                                   values=[KeyValue(key=k, value=v) for k, v in fields.values])]
    return out


def qos_from_params(values: Mapping[str, Any], prefix: str) -> QoSProfile:
    """Build the QoS profile of ``qos.<prefix>.{reliability,depth,history}``."""
    reliability = (ReliabilityPolicy.BEST_EFFORT if values[f'qos.{prefix}.reliability']
                   == 'best_effort' else ReliabilityPolicy.RELIABLE)
    history = (HistoryPolicy.KEEP_ALL if values[f'qos.{prefix}.history'] == 'keep_all'
               else HistoryPolicy.KEEP_LAST)
    return QoSProfile(depth=int(values[f'qos.{prefix}.depth']), history=history,
                      reliability=reliability)


class _Throttle:
    """At most one warning per problem key per period; counts the suppressed ones."""

    def __init__(self, period_s: float = 2.0) -> None:
        self._period_s = period_s
        self._last: Dict[str, Tuple[float, int]] = {}

    def due(self, key: str) -> Optional[int]:
        """Return the number suppressed since the last warning when one is due, else None."""
        now = time.monotonic()
        last, suppressed = self._last.get(key, (-math.inf, 0))
        if now - last >= self._period_s:
            self._last[key] = (now, 0)
            return suppressed
        self._last[key] = (last, suppressed + 1)
        return None


class SensorNode(Node):
    """A sun-sensor node for one :class:`~sun_sensor_ros.core.kind.SensorKind`."""

    def __init__(self, kind: SensorKind, node_name: Optional[str] = None,
                 **node_kwargs: Any) -> None:
        """Create the node; raises ParameterError naming a bad parameter.

        ``node_kwargs`` go to :class:`rclpy.node.Node` (``namespace``, ``context``,
        ``parameter_overrides``, ``cli_args``, ...).
        """
        super().__init__(node_name or kind.node_name, **node_kwargs)
        try:
            self._setup(kind)
        except BaseException:
            self.destroy_node()
            raise

    # -- set-up ---------------------------------------------------------------------------

    def _setup(self, kind: SensorKind) -> None:
        self.kind = kind
        self._specs = tuple(kind.specs) + NODE_PARAMS
        values, unknown = resolve_node_params(self._specs, read_overrides(self))
        self.unknown_parameters = list(unknown)
        for name in unknown:
            self.get_logger().warning(
                f"unknown parameter '{name}' ignored: {self.get_name()} has no such "
                'parameter (check the spelling and the nesting in the YAML)')
        self._state = self._build_state(values)
        # Before subscribing: the first message must not wait for the compiler.
        kind.warm_up(self._state.cfg)
        declare_specs(self, self._specs, values)
        self._params = RuntimeParameters(self, self._specs, values, self._build_state,
                                         self._apply_state)
        self.executor_kind = str(values['executor'])
        self._status_name = self.get_fully_qualified_name()
        self._throttle = _Throttle()
        self._counter = RateCounter(time.monotonic())
        self.inputs_handled = 0
        self.batches_handled = 0
        self._max_batch = int(values['batch.max_messages'])
        self._pipeline = SensorPipeline(kind=kind, state=self._state,
                                        status_name=self._status_name)
        self._trace = trace_from_env()
        out_qos = qos_from_params(values, 'output')
        self._vector_pub = self.create_publisher(Vector3Stamped, 'sun_vector', out_qos)
        self._status_pub = self.create_publisher(DiagnosticArray, 'status', out_qos)
        self._diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self._setup_tracking(values, out_qos)
        # Serialized in and out: the node runs the bag tool's CDR path (the same bytes) and
        # skips rclpy's conversion of every message to and from Python objects.
        self._raw_sub = self.create_subscription(Image, 'raw', self._on_raw,
                                                 qos_from_params(values, 'raw'), raw=True)
        self._diag_timer = self.create_timer(float(values['diagnostics.period_s']),
                                             self._on_diagnostics)
        self._earth = self._earth_input(values)
        self.get_logger().info(
            f'{kind.name} sun sensor ready: raw -> sun_vector, status; frame_id '
            f"'{self._state.frame_id}', decoder '{self._state.decoder_method}', "
            f"calibration '{self._state.calibration_status}'")
        self._warn_if_uncalibrated()

    def _setup_tracking(self, values: Mapping[str, Any], out_qos: QoSProfile) -> None:
        """Create the filtered publishers and the gyro subscription (tracking.enabled)."""
        self._filtered_pubs: Optional[Tuple[Any, Any]] = None
        self._imu_sub = None
        self.gyro_received = 0
        tracking = self._state.tracking
        if not tracking.enabled:
            return
        self._pipeline.tracking  # build the tracker now: its compiled code loads before spin
        self._filtered_pubs = (
            self.create_publisher(Vector3Stamped, 'filtered/sun_vector', out_qos),
            self.create_publisher(DiagnosticArray, 'filtered/status', out_qos))
        if tracking.has_gyro:
            # serialized: the stamp and the three rates are read straight from the CDR
            self._imu_sub = self.create_subscription(
                Imu, tracking.gyro_topic, self._on_imu, qos_from_params(values, 'raw'),
                raw=True)

    def _on_imu(self, data: bytes) -> None:
        try:
            stamp, wx, wy, wz = decode_imu_rates(data)
            self._pipeline.add_gyro_sample(stamp, wx, wy, wz)
            self.gyro_received += 1
        except (ValueError, struct.error) as exc:
            self._warn('imu', f'Imu message not readable, ignored: {exc}')
        except Exception as exc:  # never let an exception escape into the executor
            self._warn('imu', f'unexpected error handling an Imu message: {exc!r}')

    def _earth_input(self, values: Mapping[str, Any]) -> Optional[EarthInput]:
        """Subscribe to ``earth_vector`` when the decoder corrects for the Earth's albedo."""
        if earth_setter(self._state.decoder) is None:
            return None
        rpy_deg = list(values.get(MOUNTING_RPY_DEG, []))
        if len(rpy_deg) != 3:
            self.get_logger().warning(
                f'{EARTH_TOPIC} not subscribed: {MOUNTING_RPY_DEG} is empty, so a body-frame '
                'Earth direction cannot be turned into the sensor frame (no albedo '
                'correction)')
            return None
        earth = EarthInput(rpy_deg)
        self._earth_sub = self.create_subscription(Vector3Stamped, EARTH_TOPIC,
                                                   self._on_earth, 10)
        return earth

    def _on_earth(self, msg: Vector3Stamped) -> None:
        try:
            self._earth.on_message(msg, self._state.decoder)
        except InputError as exc:
            self._warn('earth', f'{EARTH_TOPIC} ignored: {exc}')
        except Exception as exc:  # never let an exception escape into the executor
            self._warn('earth', f'unexpected error handling {EARTH_TOPIC}: {exc!r}')

    def _build_state(self, values: Mapping[str, Any]) -> SensorState:
        """Build config and decoder from full values; raises ParameterError if invalid."""
        return build_state(self.kind, values)

    def _apply_state(self, values: Dict[str, Any], state: SensorState,
                     changed: List[str]) -> None:
        self._state = state
        if self._earth is not None:
            self._earth.apply_to(state.decoder)
        self._pipeline.set_state(state)
        self.get_logger().info(f"parameters updated ({', '.join(changed)}); decoder rebuilt "
                               f"(calibration '{state.calibration_status}')")
        if CALIBRATION_STATUS in changed:
            self._warn_if_uncalibrated()

    def _warn_if_uncalibrated(self) -> None:
        """Say at WARN that the node runs on built-in defaults, and how to calibrate it."""
        if self._state.calibration_status != UNCALIBRATED:
            return
        shipped = f' (shipped: config/{self.kind.params_file})' if self.kind.params_file else ''
        self.get_logger().warning(
            f"running uncalibrated ({CALIBRATION_STATUS} '{UNCALIBRATED}'): the decoder uses "
            'built-in defaults, not a calibration of this sensor; start it with --ros-args '
            f'--params-file <its YAML>{shipped} or fit one with sun_sensor_calibrate')

    @property
    def values(self) -> Dict[str, Any]:
        """Return the validated parameter values in force (full dotted names)."""
        return dict(self._params.values)

    @property
    def config(self) -> Any:
        """Return the sensor configuration in force."""
        return self._state.cfg

    # -- message path ---------------------------------------------------------------------

    def _on_raw(self, data: bytes) -> None:
        try:
            datas = [data]
            if self._max_batch > 1:
                self._drain(datas)
            self._handle(datas)
        except Exception as exc:  # never let an exception escape into the executor
            self._warn('callback', f'unexpected error handling a raw message: {exc!r}')

    def _drain(self, datas: List[bytes]) -> None:
        """Take the messages already queued behind ``datas[0]`` (the node fell behind).

        Both executors take a message per ready event and skip events whose message was
        already taken, so taking them here is safe; it bounds the backlog at high rates.
        """
        handle = self._raw_sub.handle
        with handle:
            while len(datas) < self._max_batch:
                taken = handle.take_message(Image, True)
                if taken is None:
                    return
                datas.append(taken[0])

    def _handle(self, datas: List[bytes]) -> None:
        start_ns = time.time_ns() if self._trace is not None else 0
        self.batches_handled += 1
        chunk = self._pipeline.run(datas)
        out = chunk.outputs
        problems = iter(chunk.unreadable)
        filtered = iter(chunk.filtered or ())
        pubs = self._filtered_pubs if chunk.filtered is not None else None
        i = 0
        for encoded in chunk.encoded:
            if encoded is None:  # not an Image at all: no stamp to answer with
                self._warn('unreadable', f'raw message is no sensor_msgs/Image: {next(problems)}')
                continue
            self._vector_pub.publish(encoded[0])
            self._status_pub.publish(encoded[1])
            if pubs is not None:
                f_vec, f_status = next(filtered)
                pubs[0].publish(f_vec)
                pubs[1].publish(f_status)
            flags = out.flags[i]
            self._counter.record(flags)
            self.inputs_handled += 1
            if out.problems[i]:
                self._warn(out.problems[i], f'raw message rejected (BAD_INPUT): {out.errors[i]}')
            if out.anomalies[i]:
                sec, nanosec = chunk.stamps[i]
                self._warn('stamp:' + out.anomalies[i], f'input stamp {out.anomalies[i]} '
                           f'({sec}.{nanosec:09d}); output flagged STAMP_ANOMALY')
            i += 1
        if self._trace is not None:
            self._trace.callback(start_ns, len(datas))

    def on_finished(self) -> None:
        """Write the trace, if one is recorded (run_node calls this at every stop)."""
        error = self._trace.save() if self._trace is not None else None
        if error is not None:
            self.get_logger().warning(error)

    def _warn(self, key: str, text: str) -> None:
        suppressed = self._throttle.due(key)
        if suppressed is None:
            return
        more = f' ({suppressed} similar suppressed)' if suppressed else ''
        try:
            self.get_logger().warning(text + more)
        except Exception:  # logging must never break the callback
            pass

    def _on_diagnostics(self) -> None:
        try:
            state = self._state
            snap = self._counter.snapshot(time.monotonic())
            fields = diagnostics_fields(snap, self._status_name, state.hardware_id,
                                        state.calibration_status, state.decoder_method)
            self._diag_pub.publish(diagnostic_array(self.get_clock().now().to_msg(),
                                                    state.frame_id, fields))
        except Exception as exc:
            self._warn('diagnostics', f'cannot publish /diagnostics: {exc!r}')


def kind_of_executable(argv: Sequence[str]) -> Tuple[SensorKind, List[str]]:
    """Return the kind an executable runs and the arguments left for rclpy.

    ``<node_name> [args]`` (an executable named like a kind's node, e.g.
    ``quadrant_sun_sensor``) runs that kind; ``sun_sensor_node <kind> [args]`` the kind
    named first. Raises ParameterError('sensor') naming the kinds for anything else.
    """
    exe = os.path.basename(argv[0]) if argv else ''
    by_node = {k.node_name: k for k in kinds()}
    if exe in by_node:
        return by_node[exe], list(argv)
    if len(argv) > 1 and not argv[1].startswith('-'):
        return get_kind(argv[1]), [argv[0]] + list(argv[2:])
    names = ', '.join(k.name for k in kinds())
    raise ParameterError('sensor', 'name the sensor kind: sun_sensor_node <kind> '
                         f'[--ros-args ...] with <kind> one of {names}')


def main(args: Optional[List[str]] = None, stop: Optional[StopSignals] = None) -> int:
    """Run the node process of the kind the command line names (:func:`kind_of_executable`).

    Returns the exit code of :func:`~sun_sensor_ros.nodes.process.run_node`; 1 when no kind
    is named.
    """
    argv = list(sys.argv if args is None else args)
    try:
        kind, rest = kind_of_executable(argv)
    except ParameterError as exc:
        print(f'sun_sensor_node: error: {exc}', file=sys.stderr)
        return 1
    return run_node(lambda: SensorNode(kind), rest, prog=kind.node_name, stop=stop)


if __name__ == '__main__':  # python -m sun_sensor_ros.nodes.sensor_node <kind> [--ros-args]
    raise SystemExit(main(stop=StopSignals().install()))
