# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The fusion node's message path without the node, and the offline fusion of a bag.

:class:`FusionPipeline` takes what the ``sun_sensor_fusion`` node receives (each sensor's
``sun_vector`` and ``status``, the ``imu`` rates) as plain values and returns the CDR bytes
of ``body/sun_vector`` and ``body/status`` (:mod:`sun_sensor_ros.io.cdr`); the node
publishes those bytes as they are, so the live and the offline outputs of one input
sequence are the same bytes. :func:`fuse_bag` runs every fused sensor's raw topic
(``<namespace>/raw``) through its sensor pipeline (the node's decoder path), in bag order,
and the outputs through a :class:`FusionPipeline`, as the live graph of sensor nodes and
the fusion node would.
"""

from dataclasses import dataclass, field
import os
from typing import Any, Dict, List, Mapping, Optional, Tuple

from sun_sensor_ros.core.errors import BagError
from sun_sensor_ros.core.fusion import FusionConfig, FusionCore
from sun_sensor_ros.core.fusion.config import NODE_NAME
from sun_sensor_ros.core.fusion.report import fused_status, SamplePairs
from sun_sensor_ros.io.cdr import decode_vector3_stamped, OutputEncoder
from sun_sensor_ros.io.params import load_params_file
from sun_sensor_ros.io.status import StatusColumns

__all__ = ['FusionPipeline', 'FusionSummary', 'fuse_bag']

Outputs = Optional[Tuple[bytes, bytes]]
IMU = 'sensor_msgs/msg/Imu'


class FusionPipeline:
    """One fusion node's state: sensor samples and rates in, body outputs (CDR) out."""

    def __init__(self, cfg: FusionConfig, status_name: str = '/' + NODE_NAME) -> None:
        """Fuse with ``cfg``; ``status_name`` is the DiagnosticStatus name (the node's)."""
        self.cfg = cfg
        self.core = FusionCore(cfg)
        self.status_name = status_name
        self._pairs = SamplePairs()
        self._trigger = set(cfg.trigger)
        self._encoder = OutputEncoder(cfg.frame_id, status_name, cfg.frame_id)
        self.fused = 0

    def vector(self, name: str, sec: int, nanosec: int, xyz: Tuple[float, float, float]
               ) -> Outputs:
        """Take a sensor's sun_vector; return the body outputs when it completes a trigger."""
        return self._take(self._pairs.vector(name, sec * 1_000_000_000 + nanosec, xyz))

    def status(self, name: str, sec: int, nanosec: int, values: Mapping[str, str]
               ) -> Outputs:
        """Take a sensor's status key/values; return the body outputs as :meth:`vector`."""
        return self._take(self._pairs.status(name, sec * 1_000_000_000 + nanosec, values))

    def imu(self, sec: int, nanosec: int, w_rad_s: Tuple[float, float, float]) -> None:
        """Take a body rate (rad/s); ValueError for a non-finite one."""
        self.core.add_rate(sec * 1_000_000_000 + nanosec, w_rad_s)

    def _take(self, got: Any) -> Outputs:
        if got is None:
            return None
        name, stamp_ns, vec, sigma, no_sun = got
        self.core.add_sample(name, stamp_ns, vec, sigma, no_sun)
        if name not in self._trigger:
            return None
        out = self.core.fuse(stamp_ns)
        sec, nsec = divmod(stamp_ns, 1_000_000_000)
        level, message, values = fused_status(out)
        # one status of its own keys (the residuals differ from sample to sample)
        cols = StatusColumns([level], [message], [k for k, _ in values],
                             [[v] for _, v in values], [''])
        self.fused += 1
        return (self._encoder.encode_vector(sec, nsec, *(float(c) for c in out.vector)),
                self._encoder.encode_statuses([sec], [nsec], cols)[0])


@dataclass
class FusionSummary:
    """What :func:`fuse_bag` did: counts per sensor and the problems met."""

    raw: Dict[str, int] = field(default_factory=dict)
    fused: int = 0
    rates: int = 0
    problems: List[str] = field(default_factory=list)


def _status_values(data: bytes) -> Dict[str, str]:
    from sun_sensor_ros.io.bags import DIAGNOSTIC_ARRAY, deserialize
    msg = deserialize(data, DIAGNOSTIC_ARRAY)
    return {kv.key: kv.value for st in msg.status[:1] for kv in st.values}


def fuse_bag(in_path: str, out_path: str, fusion_params: str,
             sensor_params: Optional[Mapping[str, str]] = None, imu_topic: str = '/imu',
             storage: str = 'sqlite3', overwrite: bool = False) -> FusionSummary:
    """Decode every fused sensor's raw topic of ``in_path`` and fuse, as the live graph does.

    ``fusion_params``: the fusion node's YAML (its sensors are kinds; sensor ``n``'s raw
    topic is ``<n.namespace>/raw``); ``sensor_params`` maps sensor names to their node
    YAMLs (default each kind's shipped file). Writes each sensor's ``sun_vector`` and
    ``status`` and ``/body/sun_vector``, ``/body/status`` to ``out_path``. Raises
    BagError / ParameterError for what prevents it.
    """
    from sun_sensor_ros.core.registry import get_kind
    from sun_sensor_ros.io.bags import (BagReader, BagWriter, deserialize, DIAGNOSTIC_ARRAY,
                                        IMAGE, VECTOR3_STAMPED)
    from sun_sensor_ros.launching import config_file
    from sun_sensor_ros.pipeline.serialized import build_pipeline
    cfg = FusionConfig.from_params(load_params_file(fusion_params, NODE_NAME))
    fusion = FusionPipeline(cfg)
    pipes, topics = {}, {}
    for m in cfg.sensors:
        path = (sensor_params or {}).get(m.name) or str(config_file(get_kind(m.name)
                                                                    .params_file))
        if not os.path.isfile(path):
            raise BagError(f"sensor '{m.name}': parameter file '{path}' does not exist")
        ns = m.namespace.rstrip('/')
        pipes[m.name] = build_pipeline(m.name, path, ns or '/')
        topics[f'{ns}/raw'] = m.name
    summary = FusionSummary(raw=dict.fromkeys(cfg.names, 0))
    with BagReader(in_path) as bag:
        found = [t for t in topics if t in bag.topics]
        if not found:
            raise BagError(f"bag '{in_path}' has none of the raw topics "
                           f"{', '.join(sorted(topics))}")
        for t in found:
            bag.check_type(t, IMAGE)
        read = found + ([imu_topic] if imu_topic in bag.topics else [])
        with BagWriter(out_path, storage=storage, overwrite=overwrite) as out:
            for t in found:
                ns = t[:-len('/raw')]
                out.add_topic(f'{ns}/sun_vector', VECTOR3_STAMPED)
                out.add_topic(f'{ns}/status', DIAGNOSTIC_ARRAY)
            out.add_topic('/body/sun_vector', VECTOR3_STAMPED)
            out.add_topic('/body/status', DIAGNOSTIC_ARRAY)
            for msg in bag.messages(read):
                if msg.topic == imu_topic:
                    try:
                        imu = deserialize(msg.data, IMU, msg.topic)
                        w = imu.angular_velocity
                        fusion.imu(imu.header.stamp.sec, imu.header.stamp.nanosec,
                                   (w.x, w.y, w.z))
                        summary.rates += 1
                    except (BagError, ValueError) as exc:
                        summary.problems.append(f'{msg.topic} at {msg.log_time_ns} ns: {exc}')
                    continue
                name = topics[msg.topic]
                chunk = pipes[name].run([msg.data])
                summary.raw[name] += 1
                if chunk.encoded[0] is None:
                    problem = chunk.unreadable[0] if chunk.unreadable else 'unreadable'
                    summary.problems.append(f'{msg.topic} at {msg.log_time_ns} ns: {problem}')
                    continue
                vec_cdr, stat_cdr = chunk.encoded[0]
                ns = msg.topic[:-len('/raw')]
                out.write(f'{ns}/sun_vector', msg.log_time_ns, vec_cdr)
                out.write(f'{ns}/status', msg.log_time_ns, stat_cdr)
                sec, nsec, x, y, z = decode_vector3_stamped(vec_cdr)
                fusion.vector(name, sec, nsec, (x, y, z))
                body = fusion.status(name, sec, nsec, _status_values(stat_cdr))
                if body is not None:
                    out.write('/body/sun_vector', msg.log_time_ns, body[0])
                    out.write('/body/status', msg.log_time_ns, body[1])
    summary.fused = fusion.fused
    return summary
