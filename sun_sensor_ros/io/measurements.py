# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Measurement sets: raw sensor data with the reference sun vector, from CSV or a rosbag2.

A measurement set is what calibration (``sun_sensor_calibrate``) and the sim-to-real
diagnosis (``sun_sensor_gap``) read. The CSV layout is one header row, then one row per
sample:

- ``t`` (s), ``sun_x, sun_y, sun_z``: the reference sun unit vector in the sensor frame
  (+Z boresight; from a rate table, turntable or simulation truth);
- quadrant sensor: ``A, B, C, D`` in volts (A(-x,+y), B(+x,+y), C(+x,-y), D(-x,-y));
- array sensor: ``x0 .. x{P-1}, y0 .. y{P-1}``, the raw codes (integers 0..255) of the X and
  Y arrays, pixel 0 at -X (resp. -Y);
- any other column (for example ``temperature_c``) is carried along in ``extra``.

Lines starting with ``#`` before the header are metadata (``# key: value``), kept in
``meta``. Every error names the row (1-based data row and file line) and the column.
"""

import csv
from dataclasses import dataclass, field
import difflib
import io
import math
import os
from pathlib import Path
import re
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from sun_sensor_ros.errors import MeasurementSetError
from sun_sensor_ros.io.atomic import atomic_path

__all__ = [
    'MeasurementSet',
    'QUADRANT_COLUMNS',
    'TRUTH_COLUMNS',
    'UNIT_NORM_TOLERANCE',
    'read_measurements',
    'read_measurements_csv',
    'validate_measurements',
    'write_measurements_bag',
    'write_measurements_csv',
]

TRUTH_COLUMNS = ('t', 'sun_x', 'sun_y', 'sun_z')
QUADRANT_COLUMNS = ('A', 'B', 'C', 'D')
#: Largest accepted deviation of ``|sun|`` from 1 (a CSV with 6 significant digits is 1e-6).
UNIT_NORM_TOLERANCE = 1e-3
_PIXEL_RE = re.compile(r'^([xy])(\d+)$')
PathLike = Union[str, os.PathLike]


@dataclass
class MeasurementSet:
    """Raw samples of one sensor with their reference sun vectors.

    Attributes:
        sensor: 'quadrant' or 'array'.
        t: (N,) sample times in s.
        sun: (N, 3) reference sun unit vectors in the sensor frame.
        raw: quadrant only, (N, 4) volts in [A, B, C, D] order; None for the array.
        codes_x: array only, (N, P) raw codes of the X array (pixel 0 at -X); else None.
        codes_y: array only, (N, P) raw codes of the Y array; else None.
        extra: other per-sample columns, name -> (N,) array (float, or str if not numeric).
        meta: metadata from ``# key: value`` lines (for example the simulator seed).

    """

    sensor: str
    t: np.ndarray
    sun: np.ndarray
    raw: Optional[np.ndarray] = None
    codes_x: Optional[np.ndarray] = None
    codes_y: Optional[np.ndarray] = None
    extra: Dict[str, np.ndarray] = field(default_factory=dict)
    meta: Dict[str, str] = field(default_factory=dict)

    def __len__(self) -> int:
        """Return the number of samples N."""
        return int(self.t.shape[0])

    @property
    def pixel_count(self) -> int:
        """Pixels per array (array sets), 0 for the quadrant sensor."""
        return 0 if self.codes_x is None else int(self.codes_x.shape[1])

    def angles_deg(self) -> np.ndarray:
        """Return the truth angles (N, 2) in deg: ``atan2(sx, sz)``, ``atan2(sy, sz)``."""
        return np.degrees(np.stack([np.arctan2(self.sun[:, 0], self.sun[:, 2]),
                                    np.arctan2(self.sun[:, 1], self.sun[:, 2])], axis=1))

    def subset(self, index: Union[np.ndarray, Sequence[int], slice]) -> 'MeasurementSet':
        """Return the samples selected by ``index`` (bool mask, indices or slice), copied."""
        def pick(a: Optional[np.ndarray]) -> Optional[np.ndarray]:
            return None if a is None else np.array(a[index])
        return MeasurementSet(self.sensor, pick(self.t), pick(self.sun), pick(self.raw),
                              pick(self.codes_x), pick(self.codes_y),
                              {k: pick(v) for k, v in self.extra.items()}, dict(self.meta))

    def columns(self) -> List[str]:
        """Return the CSV column names of this set, in file order."""
        cols = list(TRUTH_COLUMNS)
        if self.sensor == 'quadrant':
            cols += list(QUADRANT_COLUMNS)
        else:
            p = self.pixel_count
            cols += [f'x{i}' for i in range(p)] + [f'y{i}' for i in range(p)]
        return cols + list(self.extra)


def validate_measurements(ms: MeasurementSet, min_samples: int = 1) -> MeasurementSet:
    """Check shapes, finiteness, unit truth vectors and sample count; return ``ms``.

    Raises :class:`MeasurementSetError` naming the first offending row (0-based sample
    index, ``row i``) and column.
    """
    if ms.sensor not in ('quadrant', 'array'):
        raise MeasurementSetError(f"sensor: '{ms.sensor}' is not 'quadrant' or 'array'")
    n = len(ms)
    if n < min_samples:
        raise MeasurementSetError(f'too few samples: {n}, at least {min_samples} needed')
    shapes = {'t': (n,), 'sun': (n, 3)}
    if ms.sensor == 'quadrant':
        if ms.raw is None:
            raise MeasurementSetError('quadrant set without raw A, B, C, D columns')
        shapes['raw'] = (n, 4)
    else:
        if ms.codes_x is None or ms.codes_y is None:
            raise MeasurementSetError('array set without x0.. / y0.. code columns')
        p = ms.codes_x.shape[-1] if ms.codes_x.ndim == 2 else -1
        shapes['codes_x'] = (n, p)
        shapes['codes_y'] = (n, p)
        if p < 2:
            raise MeasurementSetError('array set needs at least 2 pixels per array')
    for name, shape in shapes.items():
        a = getattr(ms, name)
        if a.shape != shape:
            raise MeasurementSetError(f'{name}: shape {a.shape}, expected {shape}')
    blocks: List[Tuple[np.ndarray, Sequence[str]]] = [
        (ms.t[:, None], ('t',)), (ms.sun, TRUTH_COLUMNS[1:])]
    if ms.sensor == 'quadrant':
        blocks.append((ms.raw, QUADRANT_COLUMNS))
    else:
        p = ms.pixel_count
        blocks.append((ms.codes_x, [f'x{i}' for i in range(p)]))
        blocks.append((ms.codes_y, [f'y{i}' for i in range(p)]))
    for block, names in blocks:
        bad = ~np.isfinite(np.asarray(block, dtype=np.float64))
        if bad.any():
            r, c = np.argwhere(bad)[0]
            raise MeasurementSetError(
                f"row {r}, column '{names[c]}': value is {block[r, c]} (NaN or infinite); "
                'remove the row or fix the value')
    if ms.sensor == 'array':
        for block, axis in ((ms.codes_x, 'x'), (ms.codes_y, 'y')):
            bad = (block < 0) | (block > 255) | (block != np.round(block))
            if bad.any():
                r, c = np.argwhere(bad)[0]
                raise MeasurementSetError(
                    f"row {r}, column '{axis}{c}': code {block[r, c]} is not an integer "
                    'in 0..255')
    norm = np.linalg.norm(ms.sun, axis=1)
    bad = np.abs(norm - 1.0) > UNIT_NORM_TOLERANCE
    if bad.any():
        r = int(np.argmax(bad))
        raise MeasurementSetError(
            f"row {r}, columns 'sun_x, sun_y, sun_z': truth vector has length {norm[r]:.6g}, "
            f'not a unit vector (tolerance {UNIT_NORM_TOLERANCE:g}); '
            f'{int(bad.sum())} row(s) affected')
    return ms


def _suggest(name: str, candidates: Sequence[str]) -> str:
    close = difflib.get_close_matches(name, candidates, n=1, cutoff=0.5)
    if not close:
        low = [c for c in candidates if c.lower() == name.lower()]
        close = low[:1]
    return f" (found '{close[0]}': misnamed?)" if close else ''


def _parse_header(header: List[str], sensor: Optional[str], where: str
                  ) -> Tuple[str, Dict[str, int], List[int], List[int], List[str]]:
    """Map the header to column indices; returns (sensor, truth/ABCD idx, xs, ys, extras)."""
    names = [h.strip() for h in header]
    seen: Dict[str, int] = {}
    for i, nm in enumerate(names):
        if not nm:
            raise MeasurementSetError(f'{where}: header column {i + 1} has no name')
        if nm in seen:
            raise MeasurementSetError(f"{where}: column '{nm}' appears twice "
                                      f'(columns {seen[nm] + 1} and {i + 1})')
        seen[nm] = i
    pix: Dict[str, Dict[int, int]] = {'x': {}, 'y': {}}
    for nm, i in seen.items():
        m = _PIXEL_RE.match(nm)
        if m:
            pix[m.group(1)][int(m.group(2))] = i
    if sensor is None:
        if any(c in seen for c in QUADRANT_COLUMNS):
            sensor = 'quadrant'
        elif pix['x'] or pix['y']:
            sensor = 'array'
        else:
            raise MeasurementSetError(
                f"{where}: no raw data columns: expected 'A, B, C, D' (quadrant) or "
                f"'x0 .. x{{P-1}}, y0 .. y{{P-1}}' (array); found {', '.join(names)}")
    if sensor not in ('quadrant', 'array'):
        raise MeasurementSetError(f"sensor '{sensor}' is not 'quadrant' or 'array'")
    required = list(TRUTH_COLUMNS) + (list(QUADRANT_COLUMNS) if sensor == 'quadrant' else [])
    missing = [c for c in required if c not in seen]
    if missing:
        hints = ''.join(_suggest(c, [n for n in names if n not in required]) for c in missing)
        raise MeasurementSetError(
            f"{where}: missing column(s) {', '.join(repr(c) for c in missing)}{hints}; "
            f"the header must hold {', '.join(required)}"
            + (' then x0 .. x{P-1}, y0 .. y{P-1}' if sensor == 'array' else ''))
    idx = {c: seen[c] for c in required}
    xs: List[int] = []
    ys: List[int] = []
    used = set(idx.values())
    if sensor == 'array':
        p = max(len(pix['x']), len(pix['y']))
        if p == 0:
            raise MeasurementSetError(f"{where}: array set without 'x0 ..' / 'y0 ..' columns")
        for axis in ('x', 'y'):
            for k in range(p):
                if k not in pix[axis]:
                    raise MeasurementSetError(
                        f"{where}: missing column '{axis}{k}' (the {axis.upper()} array needs "
                        f'{axis}0 .. {axis}{p - 1})')
            extra_idx = [k for k in pix[axis] if k >= p]
            if extra_idx:
                raise MeasurementSetError(f"{where}: column '{axis}{extra_idx[0]}' beyond the "
                                          f'{p} pixels of the other array')
        xs = [pix['x'][k] for k in range(p)]
        ys = [pix['y'][k] for k in range(p)]
        used |= set(xs) | set(ys)
    extras = [nm for nm in names if seen[nm] not in used]
    return sensor, idx, xs, ys, extras


def read_measurements_csv(path: PathLike, sensor: Optional[str] = None,
                          min_samples: int = 1) -> MeasurementSet:
    """Read a measurement-set CSV (layout in the module docstring) and validate it.

    ``sensor`` ('quadrant' | 'array') forces the expected layout; by default it is taken
    from the columns. Raises :class:`MeasurementSetError` naming the file, row and column.
    """
    p = Path(path)
    if not p.is_file():
        raise MeasurementSetError(f"no such measurement file: '{p}'")
    try:
        text = p.read_text(encoding='utf-8')
    except (OSError, UnicodeDecodeError) as exc:
        raise MeasurementSetError(f"cannot read '{p}': {exc}") from None
    meta: Dict[str, str] = {}
    lines = text.splitlines()
    first = 0
    while first < len(lines) and (lines[first].startswith('#') or not lines[first].strip()):
        body = lines[first].lstrip('#').strip()
        if ':' in body:
            k, v = body.split(':', 1)
            meta[k.strip()] = v.strip()
        first += 1
    if first >= len(lines):
        raise MeasurementSetError(f"'{p}': empty file, no header row")
    rows = list(csv.reader(io.StringIO('\n'.join(lines[first:]))))
    header, data = rows[0], rows[1:]
    sensor, idx, xs, ys, extras = _parse_header(header, sensor, f"'{p}'")
    data = [r for r in data if any(c.strip() for c in r)]
    n = len(data)
    if n < max(1, min_samples):
        raise MeasurementSetError(f"'{p}': too few samples: {n} data row(s), at least "
                                  f'{max(1, min_samples)} needed')
    ncol = len(header)
    col_of = {h.strip(): i for i, h in enumerate(header)}
    numeric_cols = [idx[c] for c in idx] + xs + ys
    mat = np.empty((n, ncol), dtype=np.float64)
    mat.fill(np.nan)
    for r, row in enumerate(data):
        if len(row) != ncol:
            raise MeasurementSetError(f"'{p}': row {r} (line {first + r + 2}): {len(row)} "
                                      f'fields, the header has {ncol}')
    names = [h.strip() for h in header]
    for c in numeric_cols:
        for r, row in enumerate(data):
            s = row[c].strip()
            try:
                v = float(s)
            except ValueError:
                raise MeasurementSetError(
                    f"'{p}': row {r} (line {first + r + 2}), column '{names[c]}': "
                    f'{s!r} is not a number') from None
            if not math.isfinite(v):
                raise MeasurementSetError(
                    f"'{p}': row {r} (line {first + r + 2}), column '{names[c]}': value is "
                    f'{s!r} (NaN or infinite); remove the row or fix the value')
            mat[r, c] = v
    extra: Dict[str, np.ndarray] = {}
    for nm in extras:
        c = col_of[nm]
        vals = [row[c].strip() for row in data]
        try:
            extra[nm] = np.array([float(v) if v else np.nan for v in vals])
        except ValueError:
            extra[nm] = np.array(vals, dtype=str)
    sun = mat[:, [idx['sun_x'], idx['sun_y'], idx['sun_z']]]
    ms = MeasurementSet(sensor, mat[:, idx['t']].copy(), sun, extra=extra, meta=meta)
    if sensor == 'quadrant':
        ms.raw = mat[:, [idx[c] for c in QUADRANT_COLUMNS]]
    else:
        ms.codes_x = mat[:, xs]
        ms.codes_y = mat[:, ys]
    try:
        validate_measurements(ms, min_samples)
    except MeasurementSetError as exc:
        msg = str(exc)
        m = re.match(r'row (\d+)', msg)
        if m:
            r = int(m.group(1))
            msg = f'row {r} (line {first + r + 2}){msg[m.end():]}'
        raise MeasurementSetError(f"'{p}': {msg}") from None
    if sensor == 'array':
        ms.codes_x = ms.codes_x.astype(np.uint8)
        ms.codes_y = ms.codes_y.astype(np.uint8)
    return ms


def _fmt(v: Any) -> str:
    if isinstance(v, (float, np.floating)):
        return '' if not np.isfinite(v) else format(float(v), '.12g')
    return str(v)


def write_measurements_csv(path: PathLike, ms: MeasurementSet) -> None:
    """Validate ``ms`` and write it as a measurement-set CSV, atomically.

    Values keep 12 significant digits; array codes are written as integers. An interrupted
    write leaves any previous file untouched.
    """
    validate_measurements(ms)
    cols = ms.columns()
    n = len(ms)
    parts: List[np.ndarray] = [ms.t[:, None], ms.sun]
    if ms.sensor == 'quadrant':
        parts.append(ms.raw)
    num = np.hstack([np.asarray(a, dtype=np.float64) for a in parts])
    codes = None
    if ms.sensor == 'array':
        codes = np.hstack([ms.codes_x, ms.codes_y]).astype(np.int64)
    with atomic_path(path) as tmp:
        with open(tmp, 'w', encoding='utf-8', newline='') as fh:
            for k, v in ms.meta.items():
                fh.write(f'# {k}: {v}\n')
            w = csv.writer(fh, lineterminator='\n')
            w.writerow(cols)
            for r in range(n):
                row = [format(v, '.12g') for v in num[r]]
                if codes is not None:
                    row += [str(c) for c in codes[r]]
                row += [_fmt(ms.extra[k][r]) for k in ms.extra]
                w.writerow(row)
            fh.flush()
            os.fsync(fh.fileno())


def read_measurements(path: PathLike, sensor: Optional[str] = None, min_samples: int = 1,
                      raw_topic: Optional[str] = None, truth_topic: Optional[str] = None
                      ) -> MeasurementSet:
    """Read a measurement set from a CSV file or a rosbag2 (folder, .db3 or .mcap).

    A bag holds the raw telemetry topic (sensor_msgs/Image) and a truth topic
    (geometry_msgs/Vector3Stamped) matched by stamp; it is read through
    :mod:`sun_sensor_ros.io.bags`. Raises :class:`MeasurementSetError` on malformed data.
    """
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix == '.csv' or (p.is_file() and suffix not in ('.db3', '.mcap')):
        return read_measurements_csv(p, sensor, min_samples)
    if not p.exists():
        raise MeasurementSetError(f"no such measurement set: '{p}'")
    return _read_bag(p, sensor, min_samples, raw_topic, truth_topic)


def _pick_topic(types: Dict[str, str], msgtype: str, hint: str, what: str, p: Path) -> str:
    cands = [t for t, ty in types.items() if ty == msgtype]
    pref = [t for t in cands if t.rstrip('/').split('/')[-1] == hint] or \
        [t for t in cands if hint in t]
    if len(pref) == 1:
        return pref[0]
    if len(cands) == 1:
        return cands[0]
    raise MeasurementSetError(
        f"'{p}': cannot tell the {what} topic ({msgtype}): candidates "
        f"{', '.join(cands) or 'none'}; name it explicitly")


def _read_bag(p: Path, sensor: Optional[str], min_samples: int, raw_topic: Optional[str],
              truth_topic: Optional[str], counts_to_v: float = 3.3 / 4095.0) -> MeasurementSet:
    from sun_sensor_ros.errors import BagError, InputError
    from sun_sensor_ros.io import bags
    from sun_sensor_ros.io.image import image_to_array, QUADRANT_COUNT_ENCODINGS
    try:
        types = bags.read_topic_types(p)
        raw_topic = raw_topic or _pick_topic(types, bags.IMAGE, 'raw', 'raw telemetry', p)
        truth_topic = truth_topic or _pick_topic(types, bags.VECTOR3_STAMPED, 'truth',
                                                 'truth', p)
        matched, problems = bags.read_raw_and_truth(p, raw_topic, truth_topic)
    except BagError as exc:
        raise MeasurementSetError(str(exc)) from None
    rows = []
    for i, msg in enumerate(matched.raw):
        try:
            arr = image_to_array(msg)
        except InputError as exc:
            raise MeasurementSetError(f"'{p}': topic '{raw_topic}' message {i}: {exc}"
                                      ) from None
        if msg.encoding in QUADRANT_COUNT_ENCODINGS:
            arr = arr * counts_to_v
        rows.append(arr)
    shapes = {a.shape for a in rows}
    if len(shapes) != 1:
        raise MeasurementSetError(f"'{p}': topic '{raw_topic}': images of different sizes "
                                  f'{sorted(shapes)}')
    (h, w), = shapes
    if sensor is None:
        sensor = 'quadrant' if (h, w) == (2, 2) else 'array'
    stack = np.stack(rows)
    t = matched.stamp_ns.astype(np.float64) * 1e-9
    meta = {'source': str(p), 'raw_topic': raw_topic, 'truth_topic': truth_topic}
    if problems:
        meta['skipped'] = '; '.join(problems)[:500]
    ms = MeasurementSet(sensor, t, matched.sun.copy(), meta=meta)
    if sensor == 'quadrant':
        if (h, w) != (2, 2):
            raise MeasurementSetError(f"'{p}': topic '{raw_topic}': quadrant images are 2x2, "
                                      f'got {h}x{w}')
        ms.raw = stack.reshape(-1, 4)[:, [0, 1, 3, 2]]  # image [A, B, D, C] -> [A, B, C, D]
    else:
        if h % 2:
            raise MeasurementSetError(f"'{p}': topic '{raw_topic}': array images have height "
                                      f'2 or 2R, got {h}')
        if h > 2:  # R reads: keep the first (a measurement set holds one read per sample)
            meta['reads_in_bag'] = str(h // 2)
        ms.codes_x = stack[:, 0, :].astype(np.float64)
        ms.codes_y = stack[:, 1, :].astype(np.float64)
    try:
        validate_measurements(ms, min_samples)
    except MeasurementSetError as exc:
        raise MeasurementSetError(f"'{p}': {exc}") from None
    if sensor == 'array':
        ms.codes_x = ms.codes_x.astype(np.uint8)
        ms.codes_y = ms.codes_y.astype(np.uint8)
    return ms


def write_measurements_bag(path: PathLike, ms: MeasurementSet, raw_topic: str = '/raw',
                           truth_topic: str = '/truth', storage: str = 'sqlite3',
                           frame_id: str = 'sun_sensor') -> None:
    """Write ``ms`` as a rosbag2: raw telemetry (Image) plus truth (Vector3Stamped) topics.

    Quadrant images are 2x2 32FC1 (row 0 = [A, B], row 1 = [D, C]); array images are
    2xP mono8. Both messages of a sample carry the stamp ``t``. Written atomically by
    :class:`sun_sensor_ros.io.bags.BagWriter`.
    """
    from sun_sensor_ros.io import bags
    validate_measurements(ms)
    types = bags.typestore().types
    image_t, vec_t = types[bags.IMAGE], types[bags.VECTOR3_STAMPED]
    header_t = types['std_msgs/msg/Header']
    time_t = types['builtin_interfaces/msg/Time']
    v3_t = types['geometry_msgs/msg/Vector3']
    with bags.BagWriter(path, storage=storage) as bw:
        bw.add_topic(raw_topic, bags.IMAGE)
        bw.add_topic(truth_topic, bags.VECTOR3_STAMPED)
        for i in range(len(ms)):
            ns = int(round(float(ms.t[i]) * 1e9))
            hdr = header_t(stamp=time_t(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000),
                           frame_id=frame_id)
            if ms.sensor == 'quadrant':
                a, b, c, d = ms.raw[i]
                data = np.array([[a, b], [d, c]], dtype='<f4').tobytes()
                img = image_t(header=hdr, height=2, width=2, encoding='32FC1', is_bigendian=0,
                              step=8, data=np.frombuffer(data, dtype=np.uint8))
            else:
                p = ms.pixel_count
                data = np.stack([ms.codes_x[i], ms.codes_y[i]]).astype(np.uint8)
                img = image_t(header=hdr, height=2, width=p, encoding='mono8', is_bigendian=0,
                              step=p, data=data.ravel())
            vec = vec_t(header=hdr, vector=v3_t(x=float(ms.sun[i, 0]), y=float(ms.sun[i, 1]),
                                                z=float(ms.sun[i, 2])))
            bw.write(raw_topic, ns, bags.serialize(img, bags.IMAGE))
            bw.write(truth_topic, ns, bags.serialize(vec, bags.VECTOR3_STAMPED))
