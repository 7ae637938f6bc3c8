# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Offline decoding of recorded raw telemetry: what ``sun_sensor_bag process`` runs.

For every raw sensor_msgs/Image of a bag this writes exactly what the live node publishes
for it, the node's own serialized message path
(:class:`~sun_sensor_ros.pipeline.serialized.SensorPipeline`, built from the node's
parameter YAML for its name and namespace): a ``sun_vector`` (geometry_msgs/Vector3Stamped,
NaN components when invalid) and a ``status`` (diagnostic_msgs/DiagnosticArray with one
DiagnosticStatus), both with the input's header stamp and the configured frame_id, written
at the input's log time, in chunks of messages (a stateful decoder's history, the array's
jump rejection, runs in message order across the whole bag). With ``tracking.enabled`` in
the YAML it also writes ``filtered/sun_vector`` and ``filtered/status`` per raw message, and
reads the node's gyro topic (``tracking.gyro_topic`` under the node's namespace,
sensor_msgs/Imu) in bag order: each Imu message is handed to the tracker after the raw
messages logged before it, as the node receives them, so the outputs are the node's byte
for byte. This module does not import rclpy.
"""

import os
from struct import error as struct_error
import sys
import time
from typing import Any, Dict, List, Optional, Tuple

from sun_sensor_ros.core.errors import BagError, ParameterError
from sun_sensor_ros.core.registry import get_kind, kind_names
from sun_sensor_ros.io.params import load_params_file
from sun_sensor_ros.pipeline.serialized import build_pipeline, last_stamp

__all__ = [
    'EXIT_BAG',
    'EXIT_DAMAGED',
    'EXIT_INTERRUPTED',
    'EXIT_OK',
    'EXIT_USAGE',
    'ProcessSummary',
    'filtered_topics',
    'gyro_topic',
    'output_topics',
    'process_bag',
]


def filtered_topics(namespace: str) -> Tuple[str, str]:
    """Return the ``filtered/sun_vector`` and ``filtered/status`` topics of a namespace."""
    base = '' if namespace == '/' else '/' + namespace.strip('/')
    return f'{base}/filtered/sun_vector', f'{base}/filtered/status'


def gyro_topic(namespace: str, name: str) -> str:
    """Return the absolute topic of a node's relative (or absolute) gyro topic name."""
    if name.startswith('/'):
        return name
    base = '' if namespace == '/' else '/' + namespace.strip('/')
    return f'{base}/{name}'


def output_topics(raw_topic: str) -> Tuple[str, str, str]:
    """Return ``(namespace, sun_vector topic, status topic)`` for a raw topic name.

    ``/quadrant/raw`` -> ``('/quadrant', '/quadrant/sun_vector', '/quadrant/status')``; a
    top-level ``/raw`` gives ``'/'`` and ``/sun_vector``.
    """
    name = '/' + raw_topic.strip('/')
    ns = name.rsplit('/', 1)[0] or '/'
    base = '' if ns == '/' else ns
    return ns, f'{base}/sun_vector', f'{base}/status'


# -- a whole bag ---------------------------------------------------------------------------

#: ``sun_sensor_bag`` exit codes (its play and record commands use them too).
EXIT_OK = 0
EXIT_USAGE = 1
EXIT_BAG = 2
EXIT_DAMAGED = 3
EXIT_INTERRUPTED = 130
_BATCH = 4096
_PARALLEL_MIN = 16384  # raw messages below which worker processes do not pay off


class ProcessSummary:
    """What ``process`` did: counts, topics, timing and the problems met."""

    def __init__(self) -> None:
        self.sensor = ''
        self.raw_topic = ''
        self.output_topics: Tuple[str, str] = ('', '')
        self.counts: Dict[str, int] = {}
        self.copied = 0
        self.written = 0
        self.elapsed_s = 0.0
        self.problems: List[str] = []
        self.damaged = False
        self.jobs = 1

    @property
    def rate_msgs_s(self) -> float:
        """Raw messages decoded per second of wall time."""
        n = self.counts.get('inputs', 0)
        return n / self.elapsed_s if self.elapsed_s > 0 else float('nan')

    def text(self) -> str:
        """Human-readable summary."""
        c = self.counts
        n = c.get('inputs', 0)
        frac = f'{100.0 * c.get("valid", 0) / n:.1f}%' if n else 'n/a'
        lines = [
            f'sun_sensor_bag process: {n} raw messages on {self.raw_topic} ({self.sensor}) -> '
            f'{self.output_topics[0]}, {self.output_topics[1]}',
            f'  valid {c.get("valid", 0)} ({frac}), degraded {c.get("degraded", 0)}, '
            f'bad input {c.get("bad_input", 0)}, stamp anomalies '
            f'{c.get("stamp_anomaly", 0)}, unreadable {c.get("unreadable", 0)}',
            f'  wrote {self.written} messages ({self.copied} copied inputs) in '
            f'{self.elapsed_s:.2f} s ({self.rate_msgs_s:,.0f} raw msgs/s, {self.jobs} '
            f"job{'s' if self.jobs > 1 else ''})",
        ]
        lines += [f'  problem: {p}' for p in self.problems]
        return '\n'.join(lines)


def _choose_raw_topic(topics: Dict[str, Any], wanted: Optional[str], sensor: Optional[str],
                      path: str) -> str:
    from sun_sensor_ros.io.bags import IMAGE
    if wanted:
        return '/' + wanted.strip('/')
    images = sorted(t for t, m in topics.items() if m.msgtype == IMAGE and
                    t.rstrip('/').endswith('raw'))
    if sensor:
        mine = [t for t in images if sensor in t]
        images = mine or images
    if len(images) == 1:
        return images[0]
    if not images:
        raise BagError(f"bag '{path}': no sensor_msgs/msg/Image topic named '.../raw'; "
                       'give --raw-topic')
    raise BagError(f"bag '{path}': several raw topics ({', '.join(images)}); give "
                   '--raw-topic or --sensor')


def _detect_sensor(raw_topic: str, params: Optional[str], namespace: str) -> str:
    names = kind_names()
    hits = [s for s in names if s in raw_topic.split('/')]
    if len(hits) == 1:
        return hits[0]
    if params:
        found = [s for s in names if load_params_file(params, get_kind(s).node_name, namespace)]
        if len(found) == 1:
            return found[0]
    raise ParameterError('sensor', f"cannot tell the sensor kind of '{raw_topic}'; give "
                         f"--sensor ({', '.join(names)})")


def process_bag(in_path: str, out_path: str, params: Optional[str],
                sensor: Optional[str] = None, raw_topic: Optional[str] = None,
                copy_inputs: bool = False, storage: str = 'sqlite3',
                namespace: Optional[str] = None, node_name: Optional[str] = None,
                overwrite: bool = False, progress: Optional[bool] = None,
                jobs: int = 0) -> ProcessSummary:
    """Decode every raw message of ``in_path`` and write the outputs to ``out_path``.

    ``jobs`` worker processes decode chunks in parallel for kinds whose decoder keeps no
    state between messages; 0 picks up to 4 for bags of 16,384 raw messages or more; a
    stateful decoder (the array's jump rejection) always runs in order in this process. The
    output is the same byte for byte whatever the number of jobs.

    Raises BagError / ParameterError for what prevents processing; a bag damaged mid-way is
    processed up to the damage and reported in ``summary.problems`` (``damaged`` True).
    ``progress`` None shows a bar for bags of at least 20,000 raw messages on a terminal.
    """
    from tqdm import tqdm

    from sun_sensor_ros.io.bags import (BagReader, BagWriter, DIAGNOSTIC_ARRAY, IMAGE,
                                        VECTOR3_STAMPED)
    summary = ProcessSummary()
    t0 = time.perf_counter()
    with BagReader(in_path) as bag:
        topic = _choose_raw_topic(bag.topics, raw_topic, sensor, in_path)
        bag.check_type(topic, IMAGE)
        ns, vec_topic, stat_topic = output_topics(topic)
        ns = namespace or ns
        sensor = sensor or _detect_sensor(topic, params, ns)
        pipeline = build_pipeline(sensor, params, ns, node_name)
        for name in pipeline.unknown:
            summary.problems.append(f"unknown parameter '{name}' ignored (no such parameter "
                                    f'of the {pipeline.kind.node_name} node)')
        summary.sensor, summary.raw_topic = sensor, topic
        summary.output_topics = (vec_topic, stat_topic)
        clash = [t for t in (vec_topic, stat_topic) if t in bag.topics]
        if clash and copy_inputs:
            raise BagError(f"bag '{in_path}' already has {', '.join(clash)}; cannot copy the "
                           'inputs and add outputs of the same name')
        total = bag.topics[topic].count
        tracking = pipeline.state.tracking
        filt_topics = filtered_topics(ns) if tracking.enabled else ()
        imu_topic = (gyro_topic(ns, tracking.gyro_topic)
                     if tracking.enabled and tracking.has_gyro else '')
        if imu_topic and imu_topic not in bag.topics:
            summary.problems.append(f"no gyro topic '{imu_topic}' in the bag: tracking "
                                    'without rates (the filter goes stale as the node would)')
            imu_topic = ''
        if pipeline.kind.stateful or tracking.enabled:
            jobs = 1  # the decoder's history and the tracker must see every frame in order
        elif jobs <= 0:
            jobs = min(os.cpu_count() or 1, 4) if total >= _PARALLEL_MIN else 1
        show = (total >= 20000 and sys.stderr.isatty()) if progress is None else progress
        bar = tqdm(total=total, unit='msg', desc='process', disable=not show,
                   file=sys.stderr, mininterval=0.5)
        with BagWriter(out_path, storage=storage, overwrite=overwrite) as out:
            out.add_topic(vec_topic, VECTOR3_STAMPED)
            out.add_topic(stat_topic, DIAGNOSTIC_ARRAY)
            if filt_topics:
                out.add_topic(filt_topics[0], VECTOR3_STAMPED)
                out.add_topic(filt_topics[1], DIAGNOSTIC_ARRAY)
            copy_topics = set()
            if copy_inputs:
                for name, meta in sorted(bag.topics.items()):
                    try:
                        out.add_topic(name, meta.msgtype, meta.msgdef, meta.digest)
                        copy_topics.add(name)
                    except BagError as exc:
                        summary.problems.append(f'not copied: {exc}')
            batch_t: List[int] = []
            batch_d: List[bytes] = []
            runner = _Runner(pipeline, jobs, (sensor, params, ns, node_name))

            def write(times: List[int], outputs: List[Any], problems: List[str],
                      filtered: Optional[List[Any]] = None) -> None:
                # One problem per unreadable message, in order: name its topic and time.
                lost = [t for t, p in zip(times, outputs) if p is None]
                summary.problems.extend(f'{topic} message at log time {t} ns: {p}'
                                        for t, p in zip(lost, problems))
                kept = [t for t, p in zip(times, outputs) if p is not None]
                out.write_many(vec_topic, [(t, p[0]) for t, p in zip(times, outputs)
                                           if p is not None])
                out.write_many(stat_topic, [(t, p[1]) for t, p in zip(times, outputs)
                                            if p is not None])
                if filt_topics and filtered is not None:
                    out.write_many(filt_topics[0], [(t, f[0]) for t, f in zip(kept, filtered)])
                    out.write_many(filt_topics[1], [(t, f[1]) for t, f in zip(kept, filtered)])
                bar.update(len(times))

            def flush() -> None:
                # Take the batch first: a batch that fails is never written twice.
                times, datas = batch_t[:], batch_d[:]
                batch_t.clear()
                batch_d.clear()
                for done in runner.submit(times, datas):
                    write(*done)

            read = None if copy_inputs else [topic] + ([imu_topic] if imu_topic else [])
            try:
                for m in bag.messages(read):
                    if m.topic in copy_topics:
                        out.write(m.topic, m.log_time_ns, m.data)
                        summary.copied += 1
                    if m.topic == imu_topic:
                        if batch_d:
                            flush()  # the raw messages before it did not have this rate
                        _add_imu(pipeline, m.data, imu_topic, summary)
                    if m.topic == topic:
                        batch_t.append(m.log_time_ns)
                        batch_d.append(m.data)
                        if len(batch_d) >= _BATCH:
                            flush()
            except BagError as exc:
                summary.damaged = True
                summary.problems.append(str(exc))
            finally:
                try:
                    if batch_d:
                        flush()
                    for done in runner.drain():
                        write(*done)
                finally:
                    runner.close()
                    bar.close()
            summary.written = sum(out.counts.values())
        problems = [e for e in bag.errors if e not in summary.problems]
        summary.problems = problems + summary.problems
        summary.counts = runner.counts
        summary.jobs = runner.jobs
    summary.elapsed_s = time.perf_counter() - t0
    return summary


def _add_imu(pipeline: Any, data: bytes, topic: str, summary: ProcessSummary) -> None:
    """Hand one serialized Imu message to the tracker, read as the node reads it.

    A message the node could not read is a problem here too (named, skipped).
    """
    from sun_sensor_ros.io.cdr import decode_imu_rates
    try:
        stamp, wx, wy, wz = decode_imu_rates(bytes(data))
    except (ValueError, struct_error) as exc:
        summary.problems.append(f"topic '{topic}': Imu message not readable, ignored: {exc}")
        return
    pipeline.add_gyro_sample(stamp, wx, wy, wz)


_WORKER_PIPELINE: Any = None


def _worker_init(spec: Tuple[str, Optional[str], str, Optional[str]]) -> None:
    """Build the pipeline once per worker process; Ctrl-C is the parent's to handle."""
    import signal
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    global _WORKER_PIPELINE
    _WORKER_PIPELINE = build_pipeline(*spec)


def _worker_run(previous: Optional[Tuple[int, int]], datas: List[bytes]
                ) -> Tuple[List[Any], List[str], Dict[str, int]]:
    """Process one chunk in a worker; the stamp check continues from ``previous``."""
    pipe = _WORKER_PIPELINE
    pipe.seed_stamps(previous)
    pipe.counts = dict.fromkeys(pipe.counts, 0)
    chunk = pipe.run(datas)
    return chunk.encoded, chunk.unreadable, pipe.counts


class _Runner:
    """Run chunks through the pipeline, here or in worker processes, results in order."""

    def __init__(self, pipeline: Any, jobs: int, spec: Tuple) -> None:
        self.pipeline = pipeline
        self.jobs = max(1, int(jobs))
        self.counts: Dict[str, int] = dict.fromkeys(pipeline.counts, 0)
        self._pending: List[Tuple[List[int], Any]] = []
        self._previous: Optional[Tuple[int, int]] = None
        self._pool = None
        if self.jobs > 1:
            import concurrent.futures
            import multiprocessing
            self._pool = concurrent.futures.ProcessPoolExecutor(
                self.jobs, mp_context=multiprocessing.get_context('fork'),
                initializer=_worker_init, initargs=(spec,))

    def _add(self, counts: Dict[str, int]) -> None:
        for k, v in counts.items():
            self.counts[k] += v

    def submit(self, times: List[int], datas: List[bytes]) -> List[Tuple]:
        """Queue a chunk; return the chunks finished so far, in bag order."""
        if self._pool is None:
            before = dict(self.pipeline.counts)
            chunk = self.pipeline.run(datas)     # (filtered: None unless tracking)
            self._add({k: v - before[k] for k, v in self.pipeline.counts.items()})
            return [(times, chunk.encoded, chunk.unreadable, chunk.filtered)]
        self._pending.append((times, self._pool.submit(_worker_run, self._previous, datas)))
        self._previous = last_stamp(datas) or self._previous
        done = []
        while self._pending and (len(self._pending) > 2 * self.jobs
                                 or self._pending[0][1].done()):
            done.append(self._collect())
        return done

    def _collect(self) -> Tuple:
        times, future = self._pending.pop(0)
        outputs, problems, counts = future.result()
        self._add(counts)
        return times, outputs, problems

    def drain(self) -> List[Tuple]:
        """Wait for every queued chunk; return them in order."""
        return [self._collect() for _ in range(len(self._pending))]

    def close(self) -> None:
        """Stop the worker processes."""
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None
