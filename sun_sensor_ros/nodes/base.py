# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The generic sun-sensor node: raw telemetry in, sun vector and status out.

A :class:`SensorAdapter` describes one sensor family (parameter specs, config builder,
image-to-core conversion, decoder factory). :class:`SensorNode` wires it to ROS:

* subscribes to the relative topic ``raw`` (sensor_msgs/Image, sensor-data QoS by default);
* for EVERY input message, including malformed ones, publishes ``sun_vector``
  (geometry_msgs/Vector3Stamped: unit vector in the sensor frame, NaN components when
  invalid) and ``status`` (diagnostic_msgs/DiagnosticArray with one DiagnosticStatus), both
  with the input's ``header.stamp`` and the configured ``frame_id``;
* publishes ``/diagnostics`` every ``diagnostics.period_s`` with the input rate, validity
  rate and calibration status.

The per-message path is three plain functions (:func:`decode_message`,
:func:`fill_vector`, :func:`fill_status`) over message objects allocated once, so 1 kHz input
costs little Python. Callbacks never raise: problems become BAD_INPUT outputs and a warning
throttled per kind of problem.
"""

from dataclasses import dataclass
import math
import time
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Vector3Stamped
import numpy as np
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Image

from sun_sensor_ros.core.flags import Flag, INVALID
from sun_sensor_ros.core.result import DecodeResult
from sun_sensor_ros.errors import InputError, ParameterError
from sun_sensor_ros.io.image import image_to_array
from sun_sensor_ros.io.params import ParamSpec
from sun_sensor_ros.io.status import diagnostics_fields, RateCounter, status_fields, StatusFields
from sun_sensor_ros.nodes.parameters import (declare_specs, NODE_PARAMS, read_overrides,
                                             resolve_node_params, RuntimeParameters)
from sun_sensor_ros.nodes.process import run_node, spin_node

__all__ = [
    'NodeState',
    'SensorAdapter',
    'SensorNode',
    'StampChecker',
    'build_state',
    'decode_message',
    'decode_messages',
    'fill_status',
    'fill_vector',
    'qos_from_params',
    'rejected_result',
    'run_node',
    'spin_node',
]

Decoder = Callable[[Any], DecodeResult]

_NAN = float('nan')
_INVALID = int(INVALID)
_STAMP_ANOMALY = int(Flag.STAMP_ANOMALY)
_BAD_INPUT = int(Flag.BAD_INPUT)
_LEVEL_BYTES = (DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR)


@dataclass(frozen=True)
class SensorAdapter:
    """What a sensor family plugs into :class:`SensorNode`.

    Attributes:
        sensor: short family name ('quadrant', 'array').
        node_name: default ROS node name.
        specs: the family's parameter specs (``QUADRANT_PARAMS``, ...).
        build_config: ``values -> config``; raises ParameterError for invalid values.
        convert: ``(array (H, W) float64, encoding, config) -> decoder input``; raises
            InputError naming the field.
        make_decoder: ``config -> (decoder input -> DecodeResult of one sample)``; called
            again after every accepted runtime parameter change.
        invalid_extras: extras of a rejected sample, in status order (for example
            ``{'lit_quadrants': 0, 'saturated_channel': -1}``).
        stack: ``[decoder input, ...] -> one batched decoder input`` (None when the inputs
            cannot be stacked); lets a node that fell behind decode its backlog at once.

    """

    sensor: str
    node_name: str
    specs: Tuple[ParamSpec, ...]
    build_config: Callable[[Mapping[str, Any]], Any]
    convert: Callable[[np.ndarray, str, Any], Any]
    make_decoder: Callable[[Any], Decoder]
    invalid_extras: Mapping[str, float]
    stack: Optional[Callable[[List[Any]], Any]] = None


@dataclass(frozen=True)
class NodeState:
    """Everything the message path needs; replaced whole on a parameter change.

    Attributes:
        cfg: the sensor configuration (``QuadrantConfig``, ``ArrayConfig``).
        decode: the decoder callable built from ``cfg``.
        frame_id: header.frame_id of the outputs.
        hardware_id: DiagnosticStatus.hardware_id (the frame_id when the parameter is empty).
        calibration_status: the ``calibration.status`` parameter ('unknown' if none).
        decoder_method: the ``decoder.method`` parameter ('' if none).

    """

    cfg: Any
    decode: Decoder
    frame_id: str
    hardware_id: str
    calibration_status: str
    decoder_method: str


_State = NodeState  # the name used before NodeState was public


def build_state(adapter: SensorAdapter, values: Mapping[str, Any]) -> NodeState:
    """Build the config and decoder from full parameter values (sensor and node level).

    Raises:
        ParameterError: naming the parameter when the values do not make a configuration.

    """
    sensor_values = {s.name: values[s.name] for s in adapter.specs}
    try:
        cfg = adapter.build_config(sensor_values)
    except ParameterError:
        raise
    except (ValueError, TypeError, KeyError) as exc:
        raise ParameterError('configuration', str(exc)) from None
    frame_id = str(values.get('frame_id', ''))
    return NodeState(cfg=cfg, decode=adapter.make_decoder(cfg), frame_id=frame_id,
                     hardware_id=str(values.get('hardware_id', '')) or frame_id,
                     calibration_status=str(values.get('calibration.status', 'unknown')),
                     decoder_method=str(values.get('decoder.method', '')))


def rejected_result(invalid_extras: Mapping[str, float]) -> DecodeResult:
    """Return a one-sample BAD_INPUT result: NaN vector, NaN sigma, placeholder extras."""
    return DecodeResult(np.full((1, 3), np.nan), np.array([int(Flag.BAD_INPUT)], np.uint32),
                        np.full(1, np.nan),
                        {k: np.array([v]) for k, v in invalid_extras.items()})


Outcome = Tuple[DecodeResult, str, str]


def _rejected(adapter: SensorAdapter, exc: Exception) -> Outcome:
    if isinstance(exc, InputError):
        return rejected_result(adapter.invalid_extras), f'input:{exc.field}', str(exc)
    # Anything else is a decoder bug: it must not take the node down.
    text = f'decoder error {type(exc).__name__}: {exc}'
    return rejected_result(adapter.invalid_extras), 'decoder', text


def _checked(result: DecodeResult, arr: np.ndarray) -> Outcome:
    if int(result.flags[0]) & _BAD_INPUT:
        # The decoder found the values physically impossible (negative, over full scale).
        values = np.array2string(arr.reshape(-1), precision=6, max_line_width=200)
        return result, 'input:values', f'raw values rejected by the decoder: {values}'
    return result, '', ''


def decode_message(msg: Any, adapter: SensorAdapter, state: NodeState) -> Outcome:
    """Decode one raw Image message; never raises.

    Returns:
        ``(result, problem_key, error_text)``: a one-sample result, and for rejected input a
        key for the warning throttle and a text naming the field and reason (else '').

    """
    try:
        arr = image_to_array(msg)
        result = state.decode(adapter.convert(arr, msg.encoding, state.cfg))
    except Exception as exc:
        return _rejected(adapter, exc)
    if len(result) != 1:
        text = f'decoder returned {len(result)} samples for one message'
        return rejected_result(adapter.invalid_extras), 'decoder', text
    return _checked(result, arr)


def decode_messages(msgs: Sequence[Any], adapter: SensorAdapter, state: NodeState
                    ) -> List[Outcome]:
    """Decode several raw messages, in order, with one decoder call when possible; never raises.

    Each message is converted on its own (a malformed one is rejected alone); the accepted
    inputs are stacked with ``adapter.stack`` and decoded as one batch, which costs about as
    much as one sample. If stacking is impossible (shapes differ) or the batch call fails,
    the inputs are decoded one by one.
    """
    if len(msgs) == 1:
        return [decode_message(msgs[0], adapter, state)]
    out: List[Optional[Outcome]] = [None] * len(msgs)
    accepted = []
    for i, msg in enumerate(msgs):
        try:
            arr = image_to_array(msg)
            accepted.append((i, arr, adapter.convert(arr, msg.encoding, state.cfg)))
        except Exception as exc:
            out[i] = _rejected(adapter, exc)
    batch = None
    if len(accepted) > 1 and adapter.stack is not None:
        try:
            stacked = adapter.stack([inp for _, _, inp in accepted])
            if stacked is not None:
                batch = state.decode(stacked)
                if len(batch) != len(accepted):
                    batch = None
        except Exception:
            batch = None
    for k, (i, arr, inp) in enumerate(accepted):
        if batch is not None:
            out[i] = _checked(batch.row(k), arr)
            continue
        try:
            result = state.decode(inp)
        except Exception as exc:
            out[i] = _rejected(adapter, exc)
            continue
        out[i] = _checked(result, arr) if len(result) == 1 else (
            rejected_result(adapter.invalid_extras), 'decoder',
            f'decoder returned {len(result)} samples for one message')
    return out  # type: ignore[return-value]


class StampChecker:
    """Detect zero, repeated and backwards stamps (each compared with the previous one).

    A zero stamp (unset) is not a time: it does not replace the previous stamp, so a stamp
    going backwards right after a zero one is still caught.
    """

    def __init__(self) -> None:
        """Start with no previous stamp."""
        self._last_ns = -1

    def check(self, sec: int, nanosec: int) -> str:
        """Return '' for a normal stamp, else the anomaly ('zero', 'repeated', 'backwards')."""
        ns = sec * 1_000_000_000 + nanosec
        if ns == 0:
            return 'zero'
        last, self._last_ns = self._last_ns, ns
        if ns == last:
            return 'repeated'
        if ns < last:
            return 'backwards'
        return ''


def fill_vector(out: Vector3Stamped, stamp: Any, frame_id: str, result: DecodeResult) -> None:
    """Write sample 0 of ``result`` into ``out`` (NaN components when it is invalid)."""
    out.header.stamp = stamp
    out.header.frame_id = frame_id
    v = out.vector
    if int(result.flags[0]) & _INVALID:
        v.x = v.y = v.z = _NAN
    else:
        x, y, z = result.vector[0].tolist()
        v.x, v.y, v.z = x, y, z


def fill_status(out: DiagnosticArray, stamp: Any, frame_id: str, fields: StatusFields) -> None:
    """Write ``fields`` into the single DiagnosticStatus of ``out``, reusing its KeyValues."""
    out.header.stamp = stamp
    out.header.frame_id = frame_id
    st = out.status[0]
    st.level = _LEVEL_BYTES[fields.level]
    st.message = fields.message
    # Name, hardware id and keys rarely change: compare first, the setters type-check.
    if st.name != fields.name:
        st.name = fields.name
    if st.hardware_id != fields.hardware_id:
        st.hardware_id = fields.hardware_id
    kvs = st.values
    for i, (key, value) in enumerate(fields.values):
        if i < len(kvs):
            kv = kvs[i]
            if kv.key != key:
                kv.key = key
            kv.value = value
        else:
            kvs.append(KeyValue(key=key, value=value))
    del kvs[len(fields.values):]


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
    """A sun-sensor node for one :class:`SensorAdapter` (see the module docstring)."""

    def __init__(self, adapter: SensorAdapter, node_name: Optional[str] = None,
                 **node_kwargs: Any) -> None:
        """Create the node; raises ParameterError naming a bad parameter.

        ``node_kwargs`` go to :class:`rclpy.node.Node` (``namespace``, ``context``,
        ``parameter_overrides``, ``cli_args``, ...).
        """
        super().__init__(node_name or adapter.node_name, **node_kwargs)
        try:
            self._setup(adapter)
        except BaseException:
            self.destroy_node()
            raise

    # -- set-up ---------------------------------------------------------------------------

    def _setup(self, adapter: SensorAdapter) -> None:
        self._adapter = adapter
        self._specs = tuple(adapter.specs) + NODE_PARAMS
        values, unknown = resolve_node_params(self._specs, read_overrides(self))
        self.unknown_parameters = list(unknown)
        for name in unknown:
            self.get_logger().warning(
                f"unknown parameter '{name}' ignored: {self.get_name()} has no such "
                'parameter (check the spelling and the nesting in the YAML)')
        self._state = self._build_state(values)
        declare_specs(self, self._specs, values)
        self._params = RuntimeParameters(self, self._specs, values, self._build_state,
                                         self._apply_state)
        self.executor_kind = str(values['executor'])
        self._status_name = self.get_fully_qualified_name()
        self._stamps = StampChecker()
        self._throttle = _Throttle()
        self._counter = RateCounter(time.monotonic())
        self.inputs_handled = 0
        self.batches_handled = 0
        self._max_batch = int(values['batch.max_messages'])
        self._vector_msg = Vector3Stamped()
        self._status_msg = DiagnosticArray(status=[DiagnosticStatus()])
        out_qos = qos_from_params(values, 'output')
        self._vector_pub = self.create_publisher(Vector3Stamped, 'sun_vector', out_qos)
        self._status_pub = self.create_publisher(DiagnosticArray, 'status', out_qos)
        self._diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self._raw_sub = self.create_subscription(Image, 'raw', self._on_raw,
                                                 qos_from_params(values, 'raw'))
        self._diag_timer = self.create_timer(float(values['diagnostics.period_s']),
                                             self._on_diagnostics)
        self.get_logger().info(
            f'{adapter.sensor} sun sensor ready: raw -> sun_vector, status; frame_id '
            f"'{self._state.frame_id}', decoder '{self._state.decoder_method}', "
            f"calibration '{self._state.calibration_status}'")

    def _build_state(self, values: Mapping[str, Any]) -> NodeState:
        """Build config and decoder from full values; raises ParameterError if invalid."""
        return build_state(self._adapter, values)

    def _apply_state(self, values: Dict[str, Any], state: NodeState) -> None:
        self._state = state
        self.get_logger().info('parameters updated; decoder rebuilt (calibration '
                               f"'{state.calibration_status}')")

    @property
    def values(self) -> Dict[str, Any]:
        """Return the validated parameter values in force (full dotted names)."""
        return dict(self._params.values)

    @property
    def config(self) -> Any:
        """Return the sensor configuration in force."""
        return self._state.cfg

    # -- message path ---------------------------------------------------------------------

    def _on_raw(self, msg: Image) -> None:
        try:
            msgs = [msg]
            if self._max_batch > 1:
                self._drain(msgs)
            self._handle(msgs)
        except Exception as exc:  # never let an exception escape into the executor
            self._warn('callback', f'unexpected error handling a raw message: {exc!r}')

    def _drain(self, msgs: List[Image]) -> None:
        """Take the messages already queued behind ``msgs[0]`` (the node fell behind).

        Both executors take a message per ready event and skip events whose message was
        already taken, so taking them here is safe; it bounds the backlog at high rates.
        """
        handle = self._raw_sub.handle
        with handle:
            while len(msgs) < self._max_batch:
                taken = handle.take_message(Image, False)
                if taken is None:
                    return
                msgs.append(taken[0])

    def _handle(self, msgs: List[Image]) -> None:
        state = self._state
        self.batches_handled += 1
        outcomes = decode_messages(msgs, self._adapter, state)
        for msg, (result, problem, error) in zip(msgs, outcomes):
            self._publish(msg, result, problem, error, state)

    def _publish(self, msg: Image, result: DecodeResult, problem: str, error: str,
                 state: NodeState) -> None:
        stamp = msg.header.stamp
        anomaly = self._stamps.check(stamp.sec, stamp.nanosec)
        if anomaly:
            result.flags[0] |= _STAMP_ANOMALY
        fill_vector(self._vector_msg, stamp, state.frame_id, result)
        self._vector_pub.publish(self._vector_msg)
        fields = status_fields(result, self._status_name, state.hardware_id, error)
        fill_status(self._status_msg, stamp, state.frame_id, fields)
        self._status_pub.publish(self._status_msg)
        self._counter.record(int(result.flags[0]))
        self.inputs_handled += 1
        if problem:
            self._warn(problem, f'raw message rejected (BAD_INPUT): {error}')
        if anomaly:
            self._warn('stamp:' + anomaly, f'input stamp {anomaly} '
                       f'({stamp.sec}.{stamp.nanosec:09d}); output flagged STAMP_ANOMALY')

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
            msg = DiagnosticArray()
            msg.header.stamp = self.get_clock().now().to_msg()
            msg.status = [DiagnosticStatus()]
            fill_status(msg, msg.header.stamp, state.frame_id, fields)
            self._diag_pub.publish(msg)
        except Exception as exc:
            self._warn('diagnostics', f'cannot publish /diagnostics: {exc!r}')
