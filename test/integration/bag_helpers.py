# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Helpers of the integration tests: read output bags, compare them, inject bad input."""

import math
from typing import Any, Dict, List, Sequence, Tuple

import numpy as np

from sun_sensor_ros.io.bags import BagReader, BagWriter, deserialize, IMAGE, stamp_ns
from sun_sensor_ros.io.cdr import encode_image


def read_topics(path: str, topics: Sequence[str]) -> Dict[str, List[Tuple[int, Any]]]:
    """Return {topic: [(log_time_ns, message), ...]} in bag order."""
    out: Dict[str, List[Tuple[int, Any]]] = {t: [] for t in topics}
    with BagReader(path) as bag:
        for m in bag.messages([t for t in topics if t in bag.topics]):
            out[m.topic].append((m.log_time_ns, deserialize(m.data, m.msgtype, m.topic)))
    return out


def vector_key(msg: Any) -> Tuple:
    """Return the comparable content of a Vector3Stamped (NaN equal to NaN)."""
    v = msg.vector
    return (stamp_ns(msg.header.stamp), msg.header.frame_id,
            tuple('nan' if math.isnan(c) else c for c in (v.x, v.y, v.z)))


def vectors_match(x: Tuple, y: Tuple, atol: float) -> bool:
    """Stamps and frame equal; components equal, or both finite and within ``atol``."""
    if x[:2] != y[:2]:
        return False
    for a, b in zip(x[2], y[2]):
        if a == b:
            continue
        if 'nan' in (a, b) or abs(a - b) > atol:
            return False
    return True


def status_key(msg: Any) -> Tuple:
    """Return the comparable content of a DiagnosticArray."""
    return (stamp_ns(msg.header.stamp), msg.header.frame_id,
            tuple((int(s.level), s.name, s.message, s.hardware_id,
                   tuple((kv.key, kv.value) for kv in s.values)) for s in msg.status))


def assert_same_outputs(live: Dict[str, List], offline: Dict[str, List],
                        topics: Sequence[str], atol: float = 0.0) -> int:
    """Assert equal outputs, message for message, in order (stamps included).

    Status messages must be identical (every key and value string). Vector components must
    be identical (``atol`` 0): both decoders give a sample the same bits whatever batch it
    is decoded in (the node decodes one message at a time, or its backlog; ``process``
    decodes chunks of 4096). Returns the number of vectors that were not bit-identical.
    """
    inexact = 0
    for topic in topics:
        is_vec = topic.endswith('sun_vector')
        key = vector_key if is_vec else status_key
        a = [key(m) for _, m in live[topic]]
        b = [key(m) for _, m in offline[topic]]
        assert len(a) == len(b), f'{topic}: {len(a)} live vs {len(b)} offline messages'
        for i, (x, y) in enumerate(zip(a, b)):
            if x == y:
                continue
            assert is_vec and vectors_match(x, y, atol), \
                f'{topic} message {i}:\nlive    {x}\noffline {y}'
            inexact += 1
    return inexact


def inject_bad_messages(src: str, dst: str) -> Dict[str, int]:
    """Copy bag ``src`` to ``dst`` adding malformed raw images and a repeated stamp.

    After the 10th raw message of each raw topic: a wrong encoding, a wrong size, data
    too short, a non-finite value (quadrant) or an out-of-range code (array), and a copy
    of the 10th message (same stamp). Returns the number of raw messages per topic.
    """
    counts: Dict[str, int] = {}
    with BagReader(src) as bag, BagWriter(dst) as out:
        for name, meta in bag.topics.items():
            out.add_topic(name, meta.msgtype)
        for m in bag.messages():
            out.write(m.topic, m.log_time_ns, m.data)
            if m.msgtype != IMAGE:
                continue
            counts[m.topic] = counts.get(m.topic, 0) + 1
            if counts[m.topic] != 10:
                continue
            img = deserialize(m.data, IMAGE)
            sec, nsec = img.header.stamp.sec, img.header.stamp.nanosec
            fid = img.header.frame_id
            h, w = img.height, img.width
            bad = [encode_image(sec, nsec + 1, fid, h, w, 'rgb8', img.step, bytes(img.data)),
                   encode_image(sec, nsec + 2, fid, h + 1, w, img.encoding, img.step,
                                bytes(img.data) + bytes(img.step)),
                   encode_image(sec, nsec + 3, fid, h, w, img.encoding, img.step,
                                bytes(img.data)[:-1])]
            if img.encoding == '32FC1':
                vals = np.frombuffer(bytes(img.data), '<f4').copy()
                vals[1] = np.nan
                bad.append(encode_image(sec, nsec + 4, fid, h, w, img.encoding, img.step,
                                        vals.tobytes()))
            else:
                codes = np.frombuffer(bytes(img.data), np.uint8).copy()
                codes[3] = 200
                bad.append(encode_image(sec, nsec + 4, fid, h, w, img.encoding, img.step,
                                        codes.tobytes()))
            bad.append(m.data)  # the same message again: a repeated stamp, STAMP_ANOMALY
            for k, data in enumerate(bad):
                out.write(m.topic, m.log_time_ns + k + 1, data)
                counts[m.topic] += 1
    return counts
