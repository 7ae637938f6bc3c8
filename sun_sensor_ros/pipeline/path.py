# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The sensors' message path, ROS-free: telemetry images in, output rows out.

The live node (:mod:`sun_sensor_ros.nodes.sensor_node`, a thin rclpy wrapper) and
``sun_sensor_bag process`` (:mod:`sun_sensor_ros.pipeline.bags`) run exactly this code,
one linear path for any sensor kind (:mod:`sun_sensor_ros.core.kind`):

1. :func:`build_state`: the kind's configuration and decoder from validated parameter
   values (:data:`NODE_PARAMS` and :func:`resolve_node_params` for the node level);
2. :func:`convert`: images to the kind's raw samples, all at once when they share a
   layout, else one by one so a malformed message is rejected alone with an error that
   names the field;
3. :func:`decode`: one decoder call on the accepted samples, with their stamps;
4. :func:`outputs`: stamp anomalies (:class:`StampChecker`), the output vector (NaN
   components when invalid) and the status contents, as :class:`Outputs`.

The one entry the node and the bag tool call is
:meth:`sun_sensor_ros.pipeline.serialized.SensorPipeline.run` (CDR in, CDR out), which
chains them: :func:`convert_values` on the payloads of a chunk of one layout, else
:func:`convert` on the messages one by one.
"""

from dataclasses import dataclass
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from sun_sensor_ros.core.errors import InputError, ParameterError
from sun_sensor_ros.core.flags import Flag, INVALID
from sun_sensor_ros.core.kind import Decoder, SensorKind
from sun_sensor_ros.core.params import (CALIBRATION_STATUS, DECODER_METHOD, FRAME_ID, ParamSpec,
                                        resolve_params)
from sun_sensor_ros.core.result import DecodeResult
from sun_sensor_ros.core.tracking.config import TRACKING_PARAMS, TrackingConfig
from sun_sensor_ros.io.image import image_to_array, images_to_array
from sun_sensor_ros.io.status import status_columns, StatusColumns

__all__ = [
    'IGNORED_PARAMETERS',
    'NODE_PARAMS',
    'Outputs',
    'SensorState',
    'StampChecker',
    'build_state',
    'convert',
    'convert_values',
    'decode',
    'outputs',
    'resolve_node_params',
    'stamps_ns',
]

_INVALID = int(INVALID)
_STAMP_ANOMALY = int(Flag.STAMP_ANOMALY)
_BAD_INPUT = int(Flag.BAD_INPUT)
_NS = 1_000_000_000
_ONE = np.zeros(1, dtype=np.int64)  # the index of a single accepted message

# -- node-level parameters ----------------------------------------------------------------

# Node-level parameters shared by both sensor nodes (QoS and diagnostics are read once).
# qos.*.depth: a keep-last queue only costs memory when it is used, and a deep one rides out
# a stall instead of dropping: a loaded machine, a scheduler hiccup, or the middleware's own
# 0.26-0.34 s stall when a participant joins the domain (bench_node_latency.py), after
# which the raw queue is drained in batched decodes and the reliable outputs resent.
NODE_PARAMS: Tuple[ParamSpec, ...] = (
    ParamSpec('hardware_id', '', 'hardware identifier in status and /diagnostics '
              '(empty: the frame_id)'),
    ParamSpec('qos.raw.reliability', 'best_effort',
              'reliability of the raw subscription (best_effort = sensor-data QoS, REP 2003)',
              choices=('best_effort', 'reliable'), read_only=True),
    ParamSpec('qos.raw.depth', 1000, 'queue depth of the raw subscription (deep enough for '
              '1 s of 1 kHz telemetry, so bursts are decoded late instead of dropped)',
              min=1, max=100000, read_only=True),
    ParamSpec('qos.raw.history', 'keep_last', 'history policy of the raw subscription',
              choices=('keep_last', 'keep_all'), read_only=True),
    ParamSpec('qos.output.reliability', 'reliable',
              'reliability of the sun_vector and status publishers',
              choices=('best_effort', 'reliable'), read_only=True),
    ParamSpec('qos.output.depth', 1000, 'queue depth of the sun_vector and status publishers '
              '(reliable: a subscriber that stalls up to 1 s at 1 kHz loses nothing)',
              min=1, max=100000, read_only=True),
    ParamSpec('qos.output.history', 'keep_last', 'history policy of the output publishers',
              choices=('keep_last', 'keep_all'), read_only=True),
    ParamSpec('diagnostics.period_s', 1.0, 'period of the /diagnostics report (s)',
              min=0.01, max=3600.0, read_only=True),
    ParamSpec('batch.max_messages', 32, 'most queued raw messages decoded in one call when '
              'the node falls behind (1 = always one at a time)', min=1, max=10000,
              read_only=True),
    ParamSpec('executor', 'events', 'executor: events (rclpy EventsExecutor, fastest) or '
              'single_threaded (env SUN_SENSOR_EXECUTOR overrides)',
              choices=('events', 'single_threaded'), read_only=True),
) + TRACKING_PARAMS

# Names rclpy declares or uses itself: neither ours to validate nor unknown.
IGNORED_PARAMETERS = ('use_sim_time', 'start_type_description_service')
_IGNORED_PREFIXES = ('qos_overrides.',)


def _is_ignored(name: str) -> bool:
    return name in IGNORED_PARAMETERS or name.startswith(_IGNORED_PREFIXES)


def resolve_node_params(specs: Sequence[ParamSpec], overrides: Mapping[str, Any]
                        ) -> Tuple[Dict[str, Any], List[str]]:
    """Validate start-up overrides against ``specs``; return ``(values, unknown names)``.

    Raises:
        ParameterError: naming the first invalid parameter (wrong type, out of range, not
            one of the choices, given twice under its name and an alias).

    """
    arrays = {n for s in specs if s.is_array for n in (s.name, *s.aliases)}
    mine = {}
    for key, value in overrides.items():
        if _is_ignored(key):
            continue
        # rcl reads an empty YAML list ``[]`` as an unset parameter (None).
        mine[key] = [] if value is None and key in arrays else value
    return resolve_params(specs, mine)


# -- state ---------------------------------------------------------------------------------

@dataclass(frozen=True)
class SensorState:
    """Everything the message path needs; replaced whole on a parameter change.

    Attributes:
        kind: the sensor kind.
        cfg: the kind's configuration.
        decoder: the kind's decoder for ``cfg`` (it may keep a history between calls).
        frame_id: header.frame_id of the outputs.
        hardware_id: DiagnosticStatus.hardware_id (the frame_id when the parameter is empty).
        calibration_status: the ``calibration.status`` parameter ('unknown' if none).
        decoder_method: the ``decoder.method`` parameter ('' if none).
        tracking: the ``tracking.*`` configuration (off by default).

    """

    kind: SensorKind
    cfg: Any
    decoder: Decoder
    frame_id: str
    hardware_id: str
    calibration_status: str
    decoder_method: str
    tracking: TrackingConfig = TrackingConfig()


def build_state(kind: SensorKind, values: Mapping[str, Any]) -> SensorState:
    """Build the configuration and decoder from full parameter values (kind and node level).

    Raises:
        ParameterError: naming the parameter when the values do not make a configuration.

    """
    try:
        cfg = kind.config({s.name: values[s.name] for s in kind.specs})
    except ParameterError:
        raise
    except (ValueError, TypeError, KeyError) as exc:
        raise ParameterError('configuration', str(exc)) from None
    frame_id = str(values.get(FRAME_ID, ''))
    return SensorState(kind=kind, cfg=cfg, decoder=kind.decoder(cfg), frame_id=frame_id,
                       hardware_id=str(values.get('hardware_id', '')) or frame_id,
                       calibration_status=str(values.get(CALIBRATION_STATUS, 'unknown')),
                       decoder_method=str(values.get(DECODER_METHOD, '')),
                       tracking=TrackingConfig.from_params(values))


# -- conversion ----------------------------------------------------------------------------

@dataclass
class Converted:
    """n messages turned into raw samples: the accepted ones stacked, the rest explained.

    Attributes:
        n: the number of messages.
        raw: (m, *sample_shape) raw samples of the accepted messages (None if none).
        index: (m,) message index of each accepted sample, increasing.
        problems: (n,) '' or a key for the node's warning throttle ('input:<field>').
        errors: (n,) '' or the text naming the field and the reason.
        values: per accepted message its image values (H, W), for error texts.

    """

    n: int
    raw: Optional[np.ndarray]
    index: np.ndarray
    problems: List[str]
    errors: List[str]
    values: List[np.ndarray]


def _problem(exc: Exception) -> Tuple[str, str]:
    if isinstance(exc, InputError):
        return f'input:{exc.field}', str(exc)
    # Anything else is a bug of the kind's code: it must not take the node down.
    return 'decoder', f'decoder error {type(exc).__name__}: {exc}'


def convert_values(values: np.ndarray, encoding: str, state: SensorState) -> Converted:
    """Convert n images ``(n, H, W)`` float64 of one encoding (values as sent).

    One call of the kind's conversion; if it rejects the batch, every image is converted
    on its own, so each rejection names its own problem.
    """
    n = values.shape[0]
    kind, cfg = state.kind, state.cfg
    try:
        raw = kind.from_images(values, encoding, cfg)
        return Converted(n, raw, np.arange(n), [''] * n, [''] * n, list(values))
    except Exception:  # one by one below, so the error names the message
        pass
    return _convert_each([(v, encoding) for v in values], state)


def _convert_each(items: Sequence[Any], state: SensorState) -> Converted:
    """Convert message by message; ``items`` are (values, encoding) pairs or exceptions."""
    n = len(items)
    problems, errors = [''] * n, [''] * n
    parts: List[np.ndarray] = []
    index: List[int] = []
    values: List[np.ndarray] = []
    for i, item in enumerate(items):
        try:
            if isinstance(item, Exception):
                raise item
            arr, encoding = item
            parts.append(state.kind.from_images(arr[None], encoding, state.cfg))
            index.append(i)
            values.append(arr)
        except Exception as exc:
            problems[i], errors[i] = _problem(exc)
    raw = _stack(parts)
    if raw is None and parts:  # samples of different shapes (array reads): keep them apart
        return _convert_ragged(n, parts, index, values, problems, errors)
    return Converted(n, raw, np.asarray(index, dtype=np.int64), problems, errors, values)


def _stack(parts: List[np.ndarray]) -> Optional[np.ndarray]:
    if not parts:
        return None
    shape = parts[0].shape[1:]
    if any(p.shape[1:] != shape for p in parts):
        return None
    return np.concatenate(parts, axis=0)


def _convert_ragged(n: int, parts: List[np.ndarray], index: List[int],
                    values: List[np.ndarray], problems: List[str], errors: List[str]
                    ) -> Converted:
    """Keep the samples of the most common shape; reject the others naming the height."""
    shapes = [p.shape[1:] for p in parts]
    keep = max(set(shapes), key=shapes.count)
    ok = [k for k, s in enumerate(shapes) if s == keep]
    for k, s in enumerate(shapes):
        if s != keep:
            i = index[k]
            problems[i] = 'input:height'
            errors[i] = (f"field 'height': this message's samples have shape {s}, the others "
                         f'in the same batch {keep}; decode messages of one layout together')
    return Converted(n, np.concatenate([parts[k] for k in ok]),
                     np.asarray([index[k] for k in ok], dtype=np.int64), problems, errors,
                     [values[k] for k in ok])


def convert(images: Sequence[Any], state: SensorState) -> Converted:
    """Convert sensor_msgs/Image-like messages (rclpy, rosbags or CDR views) to raw samples.

    Images of one layout are turned into arrays and converted at once; otherwise, or when
    the batch is rejected, each image alone (errors name the message's own problem).
    """
    if len(images) == 1:  # the node's usual case: no list machinery
        msg = images[0]
        try:
            values = image_to_array(msg)[None]
            raw = state.kind.from_images(values, msg.encoding, state.cfg)
            return Converted(1, raw, _ONE, [''], [''], [values[0]])
        except Exception:  # converted again below, so the error names the problem
            pass
    elif len(images) > 1:
        values = images_to_array(images)
        if values is not None:
            return convert_values(values, images[0].encoding, state)
    items: List[Any] = []
    for msg in images:
        try:
            items.append((image_to_array(msg), msg.encoding))
        except Exception as exc:
            items.append(exc)
    return _convert_each(items, state)


# -- decoding ------------------------------------------------------------------------------

def stamps_ns(stamps: Sequence[Tuple[int, int]]) -> np.ndarray:
    """Return ``(sec, nanosec)`` pairs as (n,) int64 ns."""
    return np.array([sec * _NS + nsec for sec, nsec in stamps], dtype=np.int64)


def _values_text(arr: np.ndarray) -> str:
    values = np.array2string(np.asarray(arr).reshape(-1), precision=6, max_line_width=200)
    return f'raw values rejected by the decoder: {values}'


def decode(conv: Converted, stamps: np.ndarray, state: SensorState) -> DecodeResult:
    """Decode the accepted samples in one decoder call; return one row per message.

    ``stamps`` (n,) int64 ns of all n messages. Rejected messages are BAD_INPUT rows (NaN
    vector and sigma, the kind's extras fills). A decoder exception (a bug) falls back to
    one call per sample so only the failing ones are lost (their problem: 'decoder'); a
    sample the decoder flagged BAD_INPUT itself gets 'input:values' with its values.
    """
    idx = conv.index
    if conv.raw is None or not len(idx):
        return _rejected(conv.n, state)
    try:
        got = state.decoder.decode(conv.raw, stamps[idx])
        if len(got) != len(idx):
            raise RuntimeError(f'decoder returned {len(got)} rows for {len(idx)} samples')
        if len(idx) == conv.n:
            res = got  # every message accepted: the decoder's rows are the result
        else:
            res = _rejected(conv.n, state)
            _put(res, idx, got)
    except Exception:
        res = _rejected(conv.n, state)
        for k, i in enumerate(idx.tolist()):
            try:
                _put(res, idx[k:k + 1], state.decoder.decode(conv.raw[k:k + 1],
                                                             stamps[i:i + 1]))
            except Exception as exc:
                conv.problems[i], conv.errors[i] = _problem(exc)
    flagged = np.flatnonzero(res.flags[idx] & np.uint32(_BAD_INPUT))
    for k in flagged.tolist():
        i = int(idx[k])
        if not conv.problems[i]:
            conv.problems[i] = 'input:values'
            conv.errors[i] = _values_text(conv.values[k])
    return res


def _rejected(n: int, state: SensorState) -> DecodeResult:
    return DecodeResult(np.full((n, 3), np.nan), np.full(n, _BAD_INPUT, np.uint32),
                        np.full(n, np.nan), {e.name: e.column(n) for e in state.kind.extras})


def _put(res: DecodeResult, idx: np.ndarray, got: DecodeResult) -> None:
    res.vector[idx] = got.vector
    res.flags[idx] = got.flags
    res.sigma_deg[idx] = got.sigma_deg
    for k, col in res.extras.items():
        col[idx] = got.extras[k]


# -- outputs -------------------------------------------------------------------------------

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
        ns = sec * _NS + nanosec
        if ns == 0:
            return 'zero'
        last, self._last_ns = self._last_ns, ns
        if ns == last:
            return 'repeated'
        if ns < last:
            return 'backwards'
        return ''


@dataclass
class Outputs:
    """The outputs of n messages, column by column.

    ``flags`` and ``anomalies`` per message, ``vectors`` [x, y, z] (NaN where invalid),
    ``status`` the formatted status contents, ``problems`` / ``errors`` per message.
    """

    flags: List[int]
    anomalies: List[str]
    vectors: List[List[float]]
    status: StatusColumns
    problems: List[str]
    errors: List[str]

    def __len__(self) -> int:
        """Return the number of messages."""
        return len(self.flags)


def outputs(res: DecodeResult, conv: Converted, stamps: Sequence[Tuple[int, int]],
            checker: StampChecker) -> Outputs:
    """Check the stamps in order and build the outputs of every message (``res`` unchanged).

    ``stamps`` holds ``(sec, nanosec)`` per message; STAMP_ANOMALY joins the flags of a
    message whose stamp is zero, repeated or backwards (the vector is still decoded).
    """
    check = checker.check
    anomalies = [check(sec, nanosec) for sec, nanosec in stamps]
    # Plain Python over the n flags: a node's message is a batch of one, where numpy calls
    # cost more than the work.
    flags = [f | _STAMP_ANOMALY if a else f for f, a in zip(res.flags.tolist(), anomalies)]
    vec = res.vector
    invalid = [i for i, f in enumerate(flags) if f & _INVALID]
    if invalid:
        vec = vec.copy()
        vec[invalid] = np.nan
    return Outputs(flags, anomalies, vec.tolist(), status_columns(res, conv.errors, flags),
                   conv.problems, conv.errors)
