# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The message path on serialized messages: CDR sensor_msgs/Image in, CDR outputs out.

What the live node runs on every message it takes from ``raw`` and what ``sun_sensor_bag
process`` runs on every raw message of a bag: :class:`SensorPipeline` splits the CDR
Images (:mod:`sun_sensor_ros.io.cdr`, all at once when they share a layout), runs the
message path of :mod:`sun_sensor_ros.pipeline.path` (convert, decode with the header
stamps, with ``tracking.enabled`` the tracking stage of
:mod:`sun_sensor_ros.pipeline.tracking`, outputs with the stamp check) and encodes
``sun_vector`` (Vector3Stamped) and ``status`` (DiagnosticArray) as CDR, and with tracking
``filtered/sun_vector`` and ``filtered/status``: the bytes the node publishes and the bag
tool writes. Gyro samples (:meth:`SensorPipeline.add_gyro`) are used by the next raw
messages, as received.
So the node and the bag tool produce the same bytes for the same input. No rclpy here.
"""

from dataclasses import dataclass, field
from struct import error as struct_error
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from sun_sensor_ros.core.flags import DEGRADED, Flag, INVALID
from sun_sensor_ros.core.kind import SensorKind
from sun_sensor_ros.core.registry import get_kind
from sun_sensor_ros.io.cdr import decode_image, decode_images_uniform, OutputEncoder
from sun_sensor_ros.io.image import payload_to_array
from sun_sensor_ros.io.params import load_params_file
from sun_sensor_ros.pipeline.path import (build_state, convert, convert_values, decode,
                                          NODE_PARAMS, Outputs, outputs, resolve_node_params,
                                          SensorState, StampChecker, stamps_ns)
from sun_sensor_ros.pipeline.tracking import TrackingStage

__all__ = ['Chunk', 'SensorPipeline', 'build_pipeline', 'last_stamp']

_INVALID = int(INVALID)
_DEGRADED = int(DEGRADED)
_STAMP_ANOMALY = int(Flag.STAMP_ANOMALY)
_BAD_INPUT = int(Flag.BAD_INPUT)


@dataclass
class Chunk:
    """What one call of :meth:`SensorPipeline.run` made of n serialized messages.

    Attributes:
        encoded: per input ``(sun_vector_cdr, status_cdr)``, or None for bytes that are no
            sensor_msgs/Image at all (no stamp to answer with).
        outputs: the outputs of the readable inputs, in order (:class:`Outputs`).
        stamps: ``(sec, nanosec)`` of the readable inputs.
        unreadable: one problem text per unreadable input, in order.
        filtered: with tracking, per readable input ``(filtered_vector_cdr,
            filtered_status_cdr)``, in order; else None.

    """

    encoded: List[Optional[Tuple[bytes, bytes]]]
    outputs: Outputs
    stamps: List[Tuple[int, int]]
    unreadable: List[str]
    filtered: Optional[List[Tuple[bytes, bytes]]] = None


@dataclass
class SensorPipeline:
    """The node's message path for one sensor, without the node.

    Attributes:
        kind: the sensor kind.
        state: the node's state (cfg, decoder, frame_id, hardware_id, ...).
        status_name: the node's fully qualified name (DiagnosticStatus.name).
        unknown: parameter names in the YAML section that match nothing (warned about).
        counts: inputs, valid, degraded, bad_input, stamp_anomaly, unreadable so far.

    """

    kind: SensorKind
    state: SensorState
    status_name: str
    unknown: List[str] = field(default_factory=list)
    counts: Dict[str, int] = field(default_factory=lambda: dict.fromkeys(
        ('inputs', 'valid', 'degraded', 'bad_input', 'stamp_anomaly', 'unreadable'), 0))
    _stamps: Any = None
    _encoder: Optional[OutputEncoder] = None
    _tracking: Optional[TrackingStage] = None

    @property
    def frame_id(self) -> str:
        """Return the output frame_id."""
        return str(self.state.frame_id)

    @property
    def cfg(self) -> Any:
        """Return the sensor configuration."""
        return self.state.cfg

    def set_state(self, state: SensorState) -> None:
        """Decode with ``state`` from the next message on (a runtime parameter change).

        The stamp check goes on across the change; the outputs' frame_id and hardware id
        are those of the new state; a tracker starts again (its model may have changed).
        """
        self.state = state
        self._encoder = None
        self._tracking = None

    @property
    def tracking(self) -> Optional[TrackingStage]:
        """Return the tracking stage (created on first use), None when tracking is off."""
        if self._tracking is None and self.state.tracking.enabled:
            self._tracking = TrackingStage(self.kind, self.state.cfg, self.state.tracking)
        return self._tracking

    def add_gyro(self, stamps_ns: np.ndarray, rates_rad_s: np.ndarray) -> None:
        """Queue gyro samples (M,) int ns, (M, 3) rad/s for the next messages (tracking).

        Ignored when tracking is off or the tracker runs without a gyro.
        """
        stage = self.tracking
        if stage is not None and self.state.tracking.has_gyro:
            stage.add_gyro(stamps_ns, rates_rad_s)

    def add_gyro_sample(self, stamp_ns: int, wx: float, wy: float, wz: float) -> None:
        """Queue one gyro sample (the node's Imu callback: no array per message)."""
        stage = self.tracking
        if stage is not None and self.state.tracking.has_gyro:
            stage.add_gyro_sample(stamp_ns, wx, wy, wz)

    def seed_stamps(self, previous: Optional[Tuple[int, int]]) -> None:
        """Restart the stamp check as if the message before the next one had ``previous``.

        Lets chunks of one bag be processed independently (in worker processes) with the
        same STAMP_ANOMALY flags as one sequential pass; None starts afresh.
        """
        self._stamps = StampChecker()
        if previous is not None:
            self._stamps.check(*previous)

    def run(self, raw: Sequence[bytes]) -> Chunk:
        """Decode a chunk of serialized raw Images, in order (call chunks in stream order).

        The one entry into the message path, for the node and the bag tool alike: the
        Images are split (at once when they share a layout), converted, decoded in one
        call with their stamps, stamp-checked, encoded and counted. Per input the
        :class:`Chunk` holds ``(sun_vector_cdr, status_cdr)``, or None for bytes that are
        no sensor_msgs/Image at all (no stamp to answer with; counted as unreadable and
        described in ``Chunk.unreadable``).
        """
        if self._stamps is None:
            self._stamps = StampChecker()
        if self._encoder is None:
            self._encoder = OutputEncoder(self.frame_id, self.status_name,
                                          str(self.state.hardware_id))
        uniform = decode_images_uniform(raw) if len(raw) > 1 else None
        if uniform is not None:
            first, secs, nanosecs, payload = uniform
            values = payload_to_array(first, payload)
            if values is not None:
                stamps = list(zip(secs, nanosecs))
                conv = convert_values(values, first.encoding, self.state)
                return self._finish(conv, stamps, None, [])
        problems: List[str] = []
        msgs: List[Any] = []
        for data in raw:
            try:
                msgs.append(decode_image(data))
            except (ValueError, IndexError, UnicodeDecodeError, TypeError, struct_error):
                msgs.append(_slow_image(data, problems))
        readable = [m for m in msgs if m is not None]
        stamps = [(int(m.header.stamp.sec), int(m.header.stamp.nanosec)) for m in readable]
        return self._finish(convert(readable, self.state), stamps,
                            [m is not None for m in msgs], problems)

    def _finish(self, conv: Any, stamps: List[Tuple[int, int]],
                readable: Optional[List[bool]], problems: List[str]) -> Chunk:
        """Decode (and track), stamp-check, encode and count the converted messages."""
        t_ns = stamps_ns(stamps)
        res = decode(conv, t_ns, self.state)
        stage = self.tracking
        filt = None
        if stage is not None:
            res, filt = stage.apply(res, conv.raw, conv.index, t_ns)
        out = outputs(res, conv, stamps, self._stamps)
        encoded = self._encode(out.vectors, out.status, stamps)
        filtered = None
        if stage is not None:
            n = len(stamps)
            filtered = self._encode(stage.vectors(filt, n), stage.status(filt, n), stamps)
        self._count(out.flags, 0)
        if readable is not None and not all(readable):
            it = iter(encoded)
            self.counts['unreadable'] += len(readable) - len(encoded)
            encoded = [next(it) if ok else None for ok in readable]
        return Chunk(encoded, out, stamps, problems, filtered)

    def _encode(self, vectors: Sequence[Tuple[float, float, float]], status: Any,
                stamps: List[Tuple[int, int]]) -> List[Optional[Tuple[bytes, bytes]]]:
        """Return the CDR ``(sun_vector, status)`` of every message (one output pair)."""
        encode_vector = self._encoder.encode_vector
        secs = [sec for sec, _ in stamps]
        nanosecs = [nanosec for _, nanosec in stamps]
        statuses = self._encoder.encode_statuses(secs, nanosecs, status)
        return [(encode_vector(sec, nanosec, x, y, z), st) for sec, nanosec, (x, y, z), st
                in zip(secs, nanosecs, vectors, statuses)]

    def _count(self, flags: List[int], unreadable: int) -> None:
        # Plain Python: a node's chunk is one message, where numpy calls cost more.
        c = self.counts
        c['inputs'] += len(flags)
        for f in flags:
            if not f & _INVALID:
                c['valid'] += 1
                if f & _DEGRADED:
                    c['degraded'] += 1
            if f & _BAD_INPUT:
                c['bad_input'] += 1
            if f & _STAMP_ANOMALY:
                c['stamp_anomaly'] += 1
        c['unreadable'] += unreadable


def last_stamp(raw: Sequence[bytes]) -> Optional[Tuple[int, int]]:
    """Return ``(sec, nanosec)`` of the last readable Image in ``raw`` (None if none)."""
    for data in reversed(raw):
        try:
            m = decode_image(data)
        except (ValueError, IndexError, UnicodeDecodeError, TypeError, struct_error):
            m = _slow_image(data, [])
        if m is not None:
            return int(m.header.stamp.sec), int(m.header.stamp.nanosec)
    return None


def _slow_image(data: bytes, problems: List[str]) -> Any:
    """Deserialize with rosbags (any valid CDR); None and a problem if impossible."""
    from sun_sensor_ros.core.errors import BagError
    from sun_sensor_ros.io.bags import deserialize, IMAGE
    try:
        return deserialize(data, IMAGE, 'raw')
    except BagError as exc:
        problems.append(str(exc))
        return None


def build_pipeline(sensor: str, params_path: Optional[str], namespace: str = '/',
                   node_name: Optional[str] = None,
                   overrides: Optional[Mapping[str, Any]] = None) -> SensorPipeline:
    """Build the message path a node ``<namespace>/<node_name>`` runs with ``params_path``.

    ``sensor`` is a kind name; ``overrides`` (flat dotted names) are applied over the YAML,
    like ``-p`` arguments. Raises ParameterError naming a bad parameter, the YAML file, or
    an unknown kind.
    """
    kind = get_kind(sensor)
    node_name = node_name or kind.node_name
    given: Dict[str, Any] = {}
    if params_path:
        given.update(load_params_file(params_path, node_name, namespace))
    given.update(overrides or {})
    values, unknown = resolve_node_params(kind.specs + NODE_PARAMS, given)
    # The node's own state builder (config, decoder, frame_id, hardware_id).
    state = build_state(kind, values)
    kind.warm_up(state.cfg)
    ns = '/' + namespace.strip('/') if namespace.strip('/') else ''
    return SensorPipeline(kind=kind, state=state, status_name=f'{ns}/{node_name}',
                          unknown=unknown)
