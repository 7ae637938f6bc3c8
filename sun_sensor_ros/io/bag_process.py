# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Offline decoding of recorded raw telemetry: what ``sun_sensor_bag process`` runs, no rclpy.

For every raw sensor_msgs/Image of a bag this produces exactly what the live node publishes
for it (:mod:`sun_sensor_ros.nodes.base`): a ``sun_vector`` (geometry_msgs/Vector3Stamped,
NaN components when invalid) and a ``status`` (diagnostic_msgs/DiagnosticArray with one
DiagnosticStatus), both with the input's header stamp and the configured frame_id, written
at the input's log time. It uses the same pieces as the node, in the same order:

1. the parameter YAML through :func:`~sun_sensor_ros.io.params.load_params_file` for the
   node's name and namespace, validated by :func:`~sun_sensor_ros.io.params.resolve_params`
   against the sensor's ``*_PARAMS`` and built with ``Config.from_params``;
2. :func:`~sun_sensor_ros.io.image.image_to_array` and the per-sensor conversion
   (``quadrant_signals_from_image`` / ``array_codes_from_image``); a rejected message gets
   the BAD_INPUT result and the ``error`` text, as in the node;
3. the core decoder (``decode_quadrant``, or one ``ArrayDecoder`` for the whole bag, whose
   jump-rejection history runs in message order), called on batches of messages;
4. the stamp check (zero, repeated, backwards -> STAMP_ANOMALY) over every message in order;
5. :func:`~sun_sensor_ros.io.status.status_fields` with the node's fully qualified name
   (``<namespace>/<node_name>``) and hardware id.

Only the transport differs: messages are (de)serialized by :mod:`sun_sensor_ros.io.cdr`.
"""

from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from sun_sensor_ros.core.flags import DEGRADED, Flag, INVALID
from sun_sensor_ros.core.result import DecodeResult
from sun_sensor_ros.errors import InputError, ParameterError
from sun_sensor_ros.io.cdr import decode_image, OutputEncoder
from sun_sensor_ros.io.image import (array_codes_from_image, image_to_array,
                                     quadrant_signals_from_image)
from sun_sensor_ros.io.params import load_params_file, ParamSpec, resolve_params
from sun_sensor_ros.io.status import status_fields

__all__ = [
    'NODE_NAMES',
    'SENSORS',
    'SensorPipeline',
    'StampChecker',
    'build_pipeline',
    'output_topics',
]

SENSORS = ('quadrant', 'array')
NODE_NAMES = {'quadrant': 'quadrant_sun_sensor', 'array': 'array_sun_sensor'}
# Node-level parameters of the sensor nodes (nodes/parameters.py NODE_PARAMS) that the
# offline path reads, and the prefixes / names it ignores because they only shape the
# live transport (QoS, diagnostics period, executor, sim time).
_HARDWARE_ID = ParamSpec('hardware_id', '', 'hardware identifier in status')
_TRANSPORT_ONLY = ('qos.', 'qos_overrides.', 'diagnostics.', 'executor', 'use_sim_time',
                   'start_type_description_service')

_INVALID = int(INVALID)
_DEGRADED = int(DEGRADED)
_STAMP_ANOMALY = int(Flag.STAMP_ANOMALY)
_BAD_INPUT = int(Flag.BAD_INPUT)
_NAN = float('nan')


class StampChecker:
    """Detect zero, repeated and backwards stamps, each compared with the previous one.

    The same rule as the node's (nodes/base.py ``StampChecker``).
    """

    def __init__(self) -> None:
        """Start with no previous stamp."""
        self._last_ns = -1

    def check(self, sec: int, nanosec: int) -> str:
        """Return '' for a normal stamp, else 'zero', 'repeated' or 'backwards'."""
        ns = sec * 1_000_000_000 + nanosec
        last, self._last_ns = self._last_ns, ns
        if ns == 0:
            return 'zero'
        if ns == last:
            return 'repeated'
        if ns < last:
            return 'backwards'
        return ''


@dataclass
class SensorPipeline:
    """Configuration and decoder of one sensor, as a node would build them.

    Attributes:
        sensor: 'quadrant' or 'array'.
        cfg: the sensor configuration (QuadrantConfig / ArrayConfig).
        frame_id: output frame_id.
        status_name: the node's fully qualified name (DiagnosticStatus.name).
        hardware_id: DiagnosticStatus.hardware_id (the frame_id when not set).
        unknown: parameter names in the YAML section that match nothing (warned about).

    """

    sensor: str
    cfg: Any
    frame_id: str
    status_name: str
    hardware_id: str
    convert: Callable[[np.ndarray, str, Any], Any]
    decode_batch: Callable[[List[Any]], DecodeResult]
    invalid_extras: Mapping[str, int]
    unknown: List[str] = field(default_factory=list)
    counts: Dict[str, int] = field(default_factory=lambda: dict.fromkeys(
        ('inputs', 'valid', 'degraded', 'bad_input', 'stamp_anomaly', 'unreadable'), 0))
    _stamps: StampChecker = field(default_factory=StampChecker)
    _encoder: Optional[OutputEncoder] = None

    def process(self, raw: Sequence[bytes]) -> Tuple[List[Optional[Tuple[bytes, bytes]]],
                                                     List[str]]:
        """Decode a batch of serialized raw Images, in order.

        Returns ``(outputs, problems)``: per input either ``(sun_vector_cdr, status_cdr)``
        or None when the bytes are not a sensor_msgs/Image at all (no stamp to answer
        with; counted in ``problems``).
        """
        problems: List[str] = []
        msgs: List[Any] = []
        for i, data in enumerate(raw):
            try:
                msgs.append(decode_image(data))
            except (ValueError, IndexError, UnicodeDecodeError, TypeError):
                msgs.append(_slow_image(data, problems))
        inputs: List[Any] = []
        good: List[int] = []
        errors: Dict[int, str] = {}
        for i, msg in enumerate(msgs):
            if msg is None:
                continue
            try:
                inputs.append(self.convert(image_to_array(msg), msg.encoding, self.cfg))
                good.append(i)
            except InputError as exc:
                errors[i] = str(exc)
        rows = self._decode(inputs, good, errors)
        enc = self._encoder
        if enc is None:
            enc = self._encoder = OutputEncoder(self.frame_id, self.status_name,
                                                self.hardware_id)
        outputs: List[Optional[Tuple[bytes, bytes]]] = []
        all_flags: List[int] = []
        check = self._stamps.check
        name, hw = self.status_name, self.hardware_id
        vector, status = enc.vector, enc.status
        for i, msg in enumerate(msgs):
            if msg is None:
                outputs.append(None)
                continue
            st = msg.header.stamp
            sec, nanosec = int(st.sec), int(st.nanosec)
            row = rows.get(i)
            if row is None:
                row = _rejected(self.invalid_extras)
            if check(sec, nanosec):
                row.flags[0] |= _STAMP_ANOMALY
            flags = row.flags[0]
            all_flags.append(flags)
            if flags & _INVALID:
                x = y = z = _NAN
            else:
                x, y, z = row.vector[0]
            f = status_fields(row, name, hw, errors.get(i, ''))
            outputs.append((vector(sec, nanosec, x, y, z),
                            status(sec, nanosec, f.level, f.message, f.values)))
        self._count(all_flags, len(msgs) - len(all_flags))
        return outputs, problems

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

    def _decode(self, inputs: List[Any], good: List[int], errors: Dict[int, str]
                ) -> Dict[int, DecodeResult]:
        """Decode ``inputs`` as batches; fall back to one by one if a batch fails."""
        out: Dict[int, DecodeResult] = {}
        if not inputs:
            return out
        try:
            result = self.decode_batch(inputs)
            if len(result) != len(inputs):
                raise RuntimeError(f'decoder returned {len(result)} samples for '
                                   f'{len(inputs)}')
        except Exception:  # isolate the failing message exactly as the node would see it
            for idx, inp in zip(good, inputs):
                try:
                    r = self.decode_batch([inp])
                    if len(r) != 1:
                        raise RuntimeError(f'decoder returned {len(r)} samples for one '
                                           'message')
                    out[idx] = DecodeResult(r.vector.tolist(), r.flags.tolist(),
                                            r.sigma_deg.tolist(),
                                            {k: v.tolist() for k, v in r.extras.items()})
                except Exception as exc:
                    errors[idx] = f'decoder error {type(exc).__name__}: {exc}'
            return out
        # One-sample rows holding Python lists (what status_fields reads: flags[0],
        # sigma_deg[0], extras[k][0]) are far cheaper than numpy slices per message.
        vec = result.vector.tolist()
        flags = result.flags.tolist()
        sigma = result.sigma_deg.tolist()
        extras = {k: v.tolist() for k, v in result.extras.items()}
        for k, idx in enumerate(good):
            out[idx] = DecodeResult([vec[k]], [flags[k]], [sigma[k]],
                                    {name: [col[k]] for name, col in extras.items()})
        return out


def _slow_image(data: bytes, problems: List[str]) -> Any:
    """Deserialize with rosbags (any valid CDR); None and a problem if impossible."""
    from sun_sensor_ros.errors import BagError
    from sun_sensor_ros.io.bags import deserialize, IMAGE
    try:
        return deserialize(data, IMAGE, 'raw')
    except BagError as exc:
        problems.append(str(exc))
        return None


def _rejected(invalid_extras: Mapping[str, int]) -> DecodeResult:
    """The node's BAD_INPUT result (nodes/base.py ``rejected_result``), as lists."""
    return DecodeResult([[_NAN, _NAN, _NAN]], [_BAD_INPUT], [_NAN],
                        {k: [v] for k, v in invalid_extras.items()})


def _quadrant_parts() -> Tuple[Sequence[ParamSpec], Callable, Callable, Callable, Dict]:
    from sun_sensor_ros.core.quadrant import decode_quadrant, QUADRANT_PARAMS, QuadrantConfig

    def make(cfg: Any) -> Callable[[List[Any]], DecodeResult]:
        def decode(inputs: List[Any]) -> DecodeResult:
            return decode_quadrant(np.concatenate(inputs, axis=0), cfg)
        return decode
    return (tuple(QUADRANT_PARAMS), QuadrantConfig.from_params, quadrant_signals_from_image,
            make, {'lit_quadrants': 0, 'saturated_channel': -1})


def _array_parts() -> Tuple[Sequence[ParamSpec], Callable, Callable, Callable, Dict]:
    from sun_sensor_ros.core.array import ARRAY_PARAMS, ArrayConfig, ArrayDecoder

    def make(cfg: Any) -> Callable[[List[Any]], DecodeResult]:
        decoder = ArrayDecoder(cfg)  # one history for the whole bag, in message order

        def decode(inputs: List[Any]) -> DecodeResult:
            parts = []
            start = 0
            # Consecutive frames with the same shape (reads per frame) form one batch.
            while start < len(inputs):
                shape = inputs[start][0].shape
                end = start
                while end < len(inputs) and inputs[end][0].shape == shape:
                    end += 1
                cx = np.concatenate([c[0] for c in inputs[start:end]], axis=0)
                cy = np.concatenate([c[1] for c in inputs[start:end]], axis=0)
                parts.append(decoder.decode(cx, cy))
                start = end
            if len(parts) == 1:
                return parts[0]
            return DecodeResult(
                np.concatenate([p.vector for p in parts]),
                np.concatenate([p.flags for p in parts]),
                np.concatenate([p.sigma_deg for p in parts]),
                {k: np.concatenate([p.extras[k] for p in parts]) for k in parts[0].extras})
        return decode
    return (tuple(ARRAY_PARAMS), ArrayConfig.from_params, array_codes_from_image, make,
            {'edges_x': 0, 'edges_y': 0})


def build_pipeline(sensor: str, params_path: Optional[str], namespace: str = '/',
                   node_name: Optional[str] = None,
                   overrides: Optional[Mapping[str, Any]] = None) -> SensorPipeline:
    """Build the pipeline a node ``<namespace>/<node_name>`` would run with ``params_path``.

    ``overrides`` (flat dotted names) are applied over the YAML, like ``-p`` arguments.
    Raises ParameterError naming a bad parameter, or the YAML file.
    """
    if sensor not in SENSORS:
        raise ParameterError('sensor', f"'{sensor}' is not one of {', '.join(SENSORS)}")
    node_name = node_name or NODE_NAMES[sensor]
    specs, build, convert, make, invalid_extras = (
        _quadrant_parts() if sensor == 'quadrant' else _array_parts())
    given: Dict[str, Any] = {}
    if params_path:
        given.update(load_params_file(params_path, node_name, namespace))
    given.update(overrides or {})
    arrays = {n for s in specs if s.is_array for n in (s.name, *s.aliases)}
    mine = {}
    for key, value in given.items():
        if key in _TRANSPORT_ONLY or key.startswith(_TRANSPORT_ONLY):
            continue
        # rcl reads an empty YAML list as an unset parameter; the node treats it as [].
        mine[key] = [] if value is None and key in arrays else value
    values, unknown = resolve_params(tuple(specs) + (_HARDWARE_ID,), mine)
    sensor_values = {s.name: values[s.name] for s in specs}
    try:
        cfg = build(sensor_values)
    except ParameterError:
        raise
    except (ValueError, TypeError, KeyError) as exc:
        raise ParameterError('configuration', str(exc)) from None
    frame_id = str(values.get('frame_id', ''))
    ns = '/' + namespace.strip('/') if namespace.strip('/') else ''
    return SensorPipeline(
        sensor=sensor, cfg=cfg, frame_id=frame_id, status_name=f'{ns}/{node_name}',
        hardware_id=str(values['hardware_id']) or frame_id, convert=convert,
        decode_batch=make(cfg), invalid_extras=invalid_extras, unknown=unknown)


def output_topics(raw_topic: str) -> Tuple[str, str, str]:
    """Return ``(namespace, sun_vector topic, status topic)`` for a raw topic name.

    ``/quadrant/raw`` -> ``('/quadrant', '/quadrant/sun_vector', '/quadrant/status')``; a
    top-level ``/raw`` gives ``'/'`` and ``/sun_vector``.
    """
    name = '/' + raw_topic.strip('/')
    ns = name.rsplit('/', 1)[0] or '/'
    base = '' if ns == '/' else ns
    return ns, f'{base}/sun_vector', f'{base}/status'
