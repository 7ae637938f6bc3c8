# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""What a dask worker runs for one bag: a report row, never an exception.

:func:`process_task` runs :func:`sun_sensor_ros.pipeline.bags.process_bag` (what
``sun_sensor_bag process`` runs, in one process: the cluster is the parallelism) and
compares the outputs with the input's reference topic; :func:`gap_task` runs the
diagnosis function it is given (what ``sun_sensor_gap`` runs for one set) and decodes the
set as the node does for its valid fraction and error (a truthless set, with body rates and
no reference vectors, has no error: its row says ``gap_mode: truthless`` and which effects
the diagnosis could not observe without truth). Whatever fails becomes the row's
``status: failed`` and ``error``.
"""

import os
from pathlib import Path
import socket
import time
from typing import Any, Callable, Dict, Mapping, Optional, Tuple

import numpy as np

from sun_sensor_ros.core.errors import SunSensorError
from sun_sensor_ros.fleet.discovery import FleetItem
from sun_sensor_ros.fleet.reference import bag_reference_error, error_summary

__all__ = ['ROW_FIELDS', 'describe_error', 'failed_row', 'gap_task', 'new_row',
           'process_task']

#: The scalar fields of a report row, in fleet.csv column order.
ROW_FIELDS = ('satellite', 'day', 'input', 'output', 'sensor', 'status', 'error', 'n_inputs',
              'valid_fraction', 'n_reference', 'n_compared', 'error_rms_deg',
              'error_p95_deg', 'error_max_deg', 'gap_verdict', 'significant_gap',
              'top_effect', 'gap_effects', 'unexplained_fraction', 'gap_mode',
              'gap_unobservable', 'elapsed_s')

#: ``(doc, measurement set, resolved values)`` of one diagnosis written to a folder.
DiagnoseOne = Callable[[str, str], Tuple[Mapping[str, Any], Any, Mapping[str, Any]]]


def new_row(item: FleetItem, output: Path) -> Dict[str, Any]:
    """Return an empty row (every :data:`ROW_FIELDS` present) for ``item``.

    ``worker`` (JSON only) is ``host:pid`` of the process that ran it: the first task of
    each worker also pays its imports and its kernel load, the bench separates that.
    """
    row: Dict[str, Any] = dict.fromkeys(ROW_FIELDS)
    row.update(satellite=item.satellite, day=item.day, input=str(item.path),
               output=str(output), status='ok', problems=[],
               worker=f'{socket.gethostname()}:{os.getpid()}')
    return row


def describe_error(exc: BaseException) -> str:
    """Return the text of a row's error: the message, with the type when unexpected."""
    if isinstance(exc, SunSensorError):
        return str(exc)
    return f'{type(exc).__name__}: {exc}'


def failed_row(item: FleetItem, output: Path, exc: BaseException) -> Dict[str, Any]:
    """Return the row of an item whose task did not finish (``status: failed``)."""
    row = new_row(item, output)
    row.update(status='failed', error=describe_error(exc), worker=None)  # made by the client
    return row


def process_task(item: FleetItem, out_root: str, options: Mapping[str, Any],
                 truth_topic: Optional[str] = None) -> Dict[str, Any]:
    """Process one bag to ``out_root / item.rel``; return its report row.

    ``options`` are :func:`process_bag` keyword arguments (params, sensor, raw_topic,
    copy_inputs, storage, namespace, node_name, overwrite); the bag is decoded in this
    process (``jobs=1``), which gives the same bytes as any number of jobs.
    """
    from sun_sensor_ros.pipeline.bags import process_bag
    out = Path(out_root) / item.rel
    row = new_row(item, out)
    t0 = time.perf_counter()
    try:
        summary = process_bag(os.fspath(item.path), os.fspath(out), progress=False, jobs=1,
                              **options)
        c = summary.counts
        n = c.get('inputs', 0)
        row.update(sensor=summary.sensor, status='damaged' if summary.damaged else 'ok',
                   n_inputs=n, valid_fraction=c.get('valid', 0) / n if n else None,
                   counts=dict(c), problems=summary.problems[:20])
        try:
            ref = bag_reference_error(item.path, out, summary.raw_topic,
                                      summary.output_topics[0], truth_topic)
        except SunSensorError as exc:
            row['problems'].append(f'reference: {exc}')
            ref = None
        if ref is not None:
            row.update(ref)
    except Exception as exc:  # noqa: BLE001 - a failed bag is a row, never the job's end
        row.update(status='failed', error=describe_error(exc))
    row['elapsed_s'] = time.perf_counter() - t0
    return row


def _gap_fields(doc: Mapping[str, Any]) -> Dict[str, Any]:
    """Return the verdict, the selected effects and the first of them (None if no gap).

    Also the mode (``reference`` or ``truthless``) and, for a truthless set, the effects
    left out of its verdict as unobservable ('+'-joined, None if none).
    """
    selected = list(doc['selected']['effects']) if doc['significant_gap'] else []
    hidden = sorted(doc['truthless']['unobservable']) if 'truthless' in doc else []
    return {'gap_verdict': doc['verdict'], 'significant_gap': bool(doc['significant_gap']),
            'top_effect': selected[0] if selected else None,
            'gap_effects': '+'.join(selected) or None,
            'unexplained_fraction': doc['unexplained_fraction'],
            'gap_mode': 'truthless' if 'truthless' in doc else 'reference',
            'gap_unobservable': '+'.join(hidden) or None}


def gap_task(item: FleetItem, report_root: str, diagnose_one: DiagnoseOne
             ) -> Dict[str, Any]:
    """Diagnose one measurement set into ``report_root / item.rel``; return its row.

    ``diagnose_one(data, report_folder)`` is the single-set run (it reads the set,
    resolves the parameters, diagnoses and writes the report) returning ``(report doc,
    measurement set, resolved values)``; the set is then decoded as the node does
    (:func:`~sun_sensor_ros.calibration.common.decode_set`) for the valid fraction and the
    error against the set's reference vectors (none for a truthless set: ``n_reference``
    0 and no error fields).
    """
    from sun_sensor_ros.calibration.common import decode_set, sample_errors
    out = Path(report_root) / item.rel
    row = new_row(item, out)
    t0 = time.perf_counter()
    try:
        doc, ms, values = diagnose_one(os.fspath(item.path), os.fspath(out))
        res = decode_set(ms, values)
        valid = np.asarray(res.valid, dtype=bool)
        # A truthless set has no reference to compare with: no error, none compared.
        err = np.full(0, np.nan) if ms.truthless else np.where(
            valid, sample_errors(ms, res)['err_deg'], np.nan)
        row.update(sensor=ms.sensor, n_inputs=len(ms), n_reference=0 if ms.truthless
                   else len(ms), valid_fraction=float(np.mean(valid)) if len(ms) else None,
                   **error_summary(err), **_gap_fields(doc))
    except Exception as exc:  # noqa: BLE001 - a failed set is a row, never the job's end
        row.update(status='failed', error=describe_error(exc))
    row['elapsed_s'] = time.perf_counter() - t0
    return row
