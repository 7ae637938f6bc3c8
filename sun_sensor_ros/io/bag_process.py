# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Offline decoding of recorded raw telemetry: what ``sun_sensor_bag process`` runs.

For every raw sensor_msgs/Image of a bag this produces exactly what the live node publishes
for it: a ``sun_vector`` (geometry_msgs/Vector3Stamped, NaN components when invalid) and a
``status`` (diagnostic_msgs/DiagnosticArray with one DiagnosticStatus), both with the
input's header stamp and the configured frame_id, written at the input's log time.

It does not re-implement the node: it runs the nodes' own ROS-free message path
(:mod:`sun_sensor_ros.pipeline`) on deserialized messages:

1. the parameter YAML through :func:`~sun_sensor_ros.io.params.load_params_file` for the
   node's name and namespace, validated by ``resolve_node_params`` against the sensor's
   ``*_PARAMS`` plus the node-level ``NODE_PARAMS``, and the configuration / decoder
   construction (``build_state``);
2. ``decode_batch`` with the sensor's ``SensorAdapter``: one batched image conversion and
   one batched decoder call per chunk of messages (the array decoder's jump-rejection
   history runs in message order across the whole bag), BAD_INPUT results with the error
   text for rejected messages;
3. ``output_batch``: the ``StampChecker`` (zero, repeated, backwards -> STAMP_ANOMALY), in
   order, and the status contents with the node's fully qualified name
   (``<namespace>/<node_name>``) and hardware id.

Only the transport differs: messages are (de)serialized by :mod:`sun_sensor_ros.io.cdr`
instead of rclpy. This module does not import rclpy.
"""

from dataclasses import dataclass, field
from struct import error as struct_error
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from sun_sensor_ros.core.flags import DEGRADED, Flag, INVALID
from sun_sensor_ros.io.cdr import decode_image, decode_images_uniform, OutputEncoder
from sun_sensor_ros.io.params import load_params_file
from sun_sensor_ros.pipeline import (adapter_for, build_state, decode_batch, decode_uniform,
                                     NODE_PARAMS, output_batch, resolve_node_params, SENSORS,
                                     StampChecker)

__all__ = [
    'SENSORS',
    'SensorPipeline',
    'STATELESS',
    'build_pipeline',
    'last_stamp',
    'node_name_of',
    'output_topics',
]

# Sensors whose decoder keeps no state between messages: chunks may be decoded in parallel.
# (The array decoder's jump rejection compares each frame with the previous ones.)
STATELESS = ('quadrant',)

_INVALID = int(INVALID)
_DEGRADED = int(DEGRADED)
_STAMP_ANOMALY = int(Flag.STAMP_ANOMALY)
_BAD_INPUT = int(Flag.BAD_INPUT)


def node_name_of(sensor: str) -> str:
    """Return the default node name of a sensor family."""
    return adapter_for(sensor).node_name


@dataclass
class SensorPipeline:
    """The node's message path for one sensor, without the node.

    Attributes:
        sensor: 'quadrant' or 'array'.
        adapter: the node's SensorAdapter.
        state: the node's state (cfg, decoder, frame_id, hardware_id, ...).
        status_name: the node's fully qualified name (DiagnosticStatus.name).
        unknown: parameter names in the YAML section that match nothing (warned about).
        counts: inputs, valid, degraded, bad_input, stamp_anomaly, unreadable so far.

    """

    sensor: str
    adapter: Any
    state: Any
    status_name: str
    unknown: List[str] = field(default_factory=list)
    counts: Dict[str, int] = field(default_factory=lambda: dict.fromkeys(
        ('inputs', 'valid', 'degraded', 'bad_input', 'stamp_anomaly', 'unreadable'), 0))
    _stamps: Any = None
    _encoder: Optional[OutputEncoder] = None

    @property
    def frame_id(self) -> str:
        """Return the output frame_id."""
        return str(self.state.frame_id)

    @property
    def cfg(self) -> Any:
        """Return the sensor configuration."""
        return self.state.cfg

    def seed_stamps(self, previous: Optional[Tuple[int, int]]) -> None:
        """Restart the stamp check as if the message before the next one had ``previous``.

        Lets chunks of one bag be processed independently (in worker processes) with the
        same STAMP_ANOMALY flags as one sequential pass; None starts afresh.
        """
        self._stamps = StampChecker()
        if previous is not None:
            self._stamps.check(*previous)

    def process(self, raw: Sequence[bytes]) -> Tuple[List[Optional[Tuple[bytes, bytes]]],
                                                     List[str]]:
        """Decode a chunk of serialized raw Images, in order (call chunks in bag order).

        Returns ``(outputs, problems)``: per input either ``(sun_vector_cdr, status_cdr)``
        or None when the bytes are not a sensor_msgs/Image at all (no stamp to answer
        with; counted as unreadable and described in ``problems``).
        """
        if self._stamps is None:
            self._stamps = StampChecker()
        if self._encoder is None:
            self._encoder = OutputEncoder(self.frame_id, self.status_name,
                                          str(self.state.hardware_id))
        uniform = decode_images_uniform(raw) if len(raw) > 1 else None
        if uniform is not None:
            first, secs, nanosecs, payload = uniform
            decoded = decode_uniform(first, payload, self.adapter, self.state)
            if decoded is not None:
                return self._encode(decoded, list(zip(secs, nanosecs)), None), []
        problems: List[str] = []
        msgs: List[Any] = []
        for data in raw:
            try:
                msgs.append(decode_image(data))
            except (ValueError, IndexError, UnicodeDecodeError, TypeError, struct_error):
                msgs.append(_slow_image(data, problems))
        readable = [m for m in msgs if m is not None]
        decoded = decode_batch(readable, self.adapter, self.state)
        stamps = [(int(m.header.stamp.sec), int(m.header.stamp.nanosec)) for m in readable]
        return self._encode(decoded, stamps, [m is not None for m in msgs]), problems

    def _encode(self, decoded: Any, stamps: List[Tuple[int, int]],
                readable: Optional[List[bool]]) -> List[Optional[Tuple[bytes, bytes]]]:
        """Stamp-check, encode and count the decoded messages (None where unreadable)."""
        out = output_batch(decoded, stamps, self._stamps)
        vector = self._encoder.vector
        secs = [sec for sec, _ in stamps]
        nanosecs = [nanosec for _, nanosec in stamps]
        statuses = self._encoder.status_many(secs, nanosecs, out.status)
        encoded = [(vector(sec, nanosec, x, y, z), st) for sec, nanosec, (x, y, z), st
                   in zip(secs, nanosecs, out.vectors, statuses)]
        self._count(out.flags, 0)
        if readable is None or all(readable):
            return encoded
        it = iter(encoded)
        self.counts['unreadable'] += len(readable) - len(encoded)
        return [next(it) if ok else None for ok in readable]

    def _count(self, flags: List[int], unreadable: int) -> None:
        f = np.asarray(flags, dtype=np.uint32)
        valid = (f & _INVALID) == 0
        c = self.counts
        c['inputs'] += int(f.size)
        c['valid'] += int(valid.sum())
        c['degraded'] += int((valid & ((f & _DEGRADED) != 0)).sum())
        c['bad_input'] += int(((f & _BAD_INPUT) != 0).sum())
        c['stamp_anomaly'] += int(((f & _STAMP_ANOMALY) != 0).sum())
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
    from sun_sensor_ros.errors import BagError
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

    ``overrides`` (flat dotted names) are applied over the YAML, like ``-p`` arguments.
    Raises ParameterError naming a bad parameter, or the YAML file.
    """
    adapter = adapter_for(sensor)  # ParameterError for an unknown sensor
    node_name = node_name or adapter.node_name
    given: Dict[str, Any] = {}
    if params_path:
        given.update(load_params_file(params_path, node_name, namespace))
    given.update(overrides or {})
    values, unknown = resolve_node_params(tuple(adapter.specs) + NODE_PARAMS, given)
    # The node's own state builder (config, decoder, frame_id, hardware_id).
    state = build_state(adapter, values)
    ns = '/' + namespace.strip('/') if namespace.strip('/') else ''
    return SensorPipeline(sensor=sensor, adapter=adapter, state=state,
                          status_name=f'{ns}/{node_name}', unknown=unknown)


def output_topics(raw_topic: str) -> Tuple[str, str, str]:
    """Return ``(namespace, sun_vector topic, status topic)`` for a raw topic name.

    ``/quadrant/raw`` -> ``('/quadrant', '/quadrant/sun_vector', '/quadrant/status')``; a
    top-level ``/raw`` gives ``'/'`` and ``/sun_vector``.
    """
    name = '/' + raw_topic.strip('/')
    ns = name.rsplit('/', 1)[0] or '/'
    base = '' if ns == '/' else ns
    return ns, f'{base}/sun_vector', f'{base}/status'
