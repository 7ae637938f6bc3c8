# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Measurement sets from and to CSV files and rosbag2, for every sensor kind.

A measurement set (:class:`~sun_sensor_ros.core.measurements.MeasurementSet`) is what
calibration (``sun_sensor_calibrate``) and the sim-to-real diagnosis (``sun_sensor_gap``)
read. The CSV layout is one header row, then one row per sample:

- ``t`` (s), ``sun_x, sun_y, sun_z``: the reference sun unit vector in the sensor frame
  (+Z boresight; from a rate table, turntable or simulation truth); a *truthless* set has
  body rates ``w_x, w_y, w_z`` (rad/s, sensor frame, :mod:`sun_sensor_ros.core.rates`)
  instead (kept in ``extra``; ``sun`` is None);
- the kind's raw columns (:meth:`~sun_sensor_ros.core.parts.MeasurementFormat.raw_columns`,
  the kind's measurements part), for
  example ``A, B, C, D`` in volts (quadrant) or ``x0 .. x{P-1}, y0 .. y{P-1}`` raw codes
  (array);
- any other column (for example ``temperature_c``) is carried along in ``extra``.

Lines starting with ``#`` before the header are metadata (``# key: value``), kept in
``meta``. Every error names the row (0-based data row and file line) and the column. The
kind is taken from the columns (the first registered kind whose raw columns the header
holds) unless it is given.
"""

import csv
import io
import math
import os
from pathlib import Path
import re
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from sun_sensor_ros.core.errors import MeasurementSetError, ParameterError
from sun_sensor_ros.core.kind import SensorKind
from sun_sensor_ros.core.measurements import (MeasurementSet, missing_columns_text, TRUTH_COLUMNS,
                                              UNIT_NORM_TOLERANCE)
from sun_sensor_ros.core.parts import (find_part, MeasurementFormat, MEASUREMENTS, MissingPart,
                                       part)
from sun_sensor_ros.core.rates import RATE_COLUMNS
from sun_sensor_ros.core.registry import get_kind, kinds
from sun_sensor_ros.io.atomic import atomic_path

__all__ = [
    'read_measurements',
    'read_measurements_csv',
    'validate_measurements',
    'write_measurements_bag',
    'write_measurements_csv',
]

PathLike = Union[str, os.PathLike]


def _kind(sensor: str) -> SensorKind:
    try:
        return get_kind(sensor)
    except ParameterError as exc:
        raise MeasurementSetError(str(exc)) from None


def _format(kind: SensorKind) -> MeasurementFormat:
    """Return the kind's measurements part; MeasurementSetError naming both if it has none."""
    try:
        return part(kind, MEASUREMENTS)
    except MissingPart as exc:
        raise MeasurementSetError(str(exc)) from None


def _formats() -> List[Tuple[SensorKind, MeasurementFormat]]:
    """Return every registered kind that has measurement sets, with its format."""
    return [(k, f) for k in kinds() for f in (find_part(k, MEASUREMENTS),) if f is not None]


def validate_measurements(ms: MeasurementSet, min_samples: int = 1) -> MeasurementSet:
    """Check shapes, finiteness, unit truth vectors, raw values and sample count; return ``ms``.

    Raises :class:`MeasurementSetError` naming the first offending row (0-based sample
    index, ``row i``) and column.
    """
    kind = _kind(ms.sensor)
    n = len(ms)
    if n < min_samples:
        raise MeasurementSetError(f'too few samples: {n}, at least {min_samples} needed')
    if ms.sun is None and ms.rates_rad_s() is None:
        missing = [c for c in RATE_COLUMNS if c not in ms.extra]
        raise MeasurementSetError(
            f'no reference sun vectors and no body rates: missing column(s) '
            f"{', '.join(repr(c) for c in TRUTH_COLUMNS[1:] + tuple(missing))}; a set needs "
            f"sun_x, sun_y, sun_z or (truthless) {', '.join(RATE_COLUMNS)}")
    checks = (('t', (n,)),) + ((('sun', (n, 3)),) if ms.sun is not None else ())
    for name, shape in checks:
        a = getattr(ms, name)
        if a.shape != shape:
            raise MeasurementSetError(f'{name}: shape {a.shape}, expected {shape}')
    raw = np.asarray(ms.raw)
    if raw.ndim < 2 or raw.shape[0] != n:
        raise MeasurementSetError(f'raw: shape {raw.shape}, expected ({n}, ...) raw samples')
    fmt = _format(kind)
    columns = fmt.raw_columns(ms.sample_shape)
    blocks: List[Tuple[np.ndarray, Sequence[str]]] = [(ms.t[:, None], ('t',))]
    if ms.sun is not None:
        blocks.append((ms.sun, TRUTH_COLUMNS[1:]))
    rates = ms.rates_rad_s()
    if rates is not None:
        if rates.shape != (n, 3):
            raise MeasurementSetError(f'rates: shape {rates.shape}, expected {(n, 3)}')
        blocks.append((rates, RATE_COLUMNS))
    blocks.append((raw.reshape(n, -1), columns))
    for block, names in blocks:
        bad = ~np.isfinite(np.asarray(block, dtype=np.float64))
        if bad.any():
            r, c = np.argwhere(bad)[0]
            raise MeasurementSetError(
                f"row {r}, column '{names[c]}': value is {block[r, c]} (NaN or infinite); "
                'remove the row or fix the value')
    fmt.check_raw(raw, columns)
    if ms.sun is None:
        return ms
    norm = np.linalg.norm(ms.sun, axis=1)
    bad = np.abs(norm - 1.0) > UNIT_NORM_TOLERANCE
    if bad.any():
        r = int(np.argmax(bad))
        raise MeasurementSetError(
            f"row {r}, columns 'sun_x, sun_y, sun_z': truth vector has length {norm[r]:.6g}, "
            f'not a unit vector (tolerance {UNIT_NORM_TOLERANCE:g}); '
            f'{int(bad.sum())} row(s) affected')
    return ms


def _parse_header(header: List[str], sensor: Optional[str], where: str
                  ) -> Tuple[SensorKind, Dict[str, int], List[int], Tuple[int, ...], List[str]]:
    """Map the header to columns: (kind, truth idx, raw idx, sample shape, extra names)."""
    names = [h.strip() for h in header]
    seen: Dict[str, int] = {}
    for i, nm in enumerate(names):
        if not nm:
            raise MeasurementSetError(f'{where}: header column {i + 1} has no name')
        if nm in seen:
            raise MeasurementSetError(f"{where}: column '{nm}' appears twice "
                                      f'(columns {seen[nm] + 1} and {i + 1})')
        seen[nm] = i
    try:
        found = None
        if sensor is not None:
            kind = _kind(sensor)
            found = _format(kind).find_raw_columns(names)
        else:
            for kind, fmt in _formats():
                found = fmt.find_raw_columns(names)
                if found is not None:
                    break
    except MeasurementSetError as exc:
        raise MeasurementSetError(f'{where}: {exc}') from None
    if found is None:
        expected = '; '.join(f'{k.name}: {f.raw_columns_text}' for k, f in _formats())
        raise MeasurementSetError(
            f'{where}: no raw data columns of '
            + (f"kind '{sensor}'" if sensor else 'any sensor kind')
            + f' ({expected}); found {", ".join(names)}')
    raw_idx, shape = found
    required = list(TRUTH_COLUMNS)
    missing = [c for c in required if c not in seen]
    if (set(missing) == set(TRUTH_COLUMNS[1:])
            and all(c in seen for c in RATE_COLUMNS)):
        required = ['t']          # truthless: body rates instead of the reference
        missing = []
    if missing:
        rates = [c for c in RATE_COLUMNS if c not in seen]
        raise MeasurementSetError(
            f'{where}: {missing_columns_text(missing, names)}; '
            f"the header must hold {', '.join(required)} then the raw columns (a truthless "
            f"set: t, the raw columns and {', '.join(RATE_COLUMNS)}; missing "
            f"{', '.join(repr(c) for c in rates)})")
    idx = {c: seen[c] for c in required}
    used = set(idx.values()) | set(raw_idx)
    extras = [nm for nm in names if seen[nm] not in used]
    return kind, idx, list(raw_idx), shape, extras


def read_measurements_csv(path: PathLike, sensor: Optional[str] = None,
                          min_samples: int = 1) -> MeasurementSet:
    """Read a measurement-set CSV (layout in the module docstring) and validate it.

    ``sensor`` (a kind name) forces the expected layout; by default it is taken from the
    columns. Raises :class:`MeasurementSetError` naming the file, row and column.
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
    kind, idx, raw_idx, shape, extras = _parse_header(header, sensor, f"'{p}'")
    data = [r for r in data if any(c.strip() for c in r)]
    n = len(data)
    col_of = {h.strip(): i for i, h in enumerate(header)}
    if n < max(1, min_samples):
        raise MeasurementSetError(f"'{p}': too few samples: {n} data row(s), at least "
                                  f'{max(1, min_samples)} needed')
    ncol = len(header)
    numeric_cols = [idx[c] for c in idx] + raw_idx + [col_of[c] for c in RATE_COLUMNS
                                                      if c in col_of]
    mat = np.full((n, ncol), np.nan)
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
    sun = mat[:, [idx['sun_x'], idx['sun_y'], idx['sun_z']]] if 'sun_x' in idx else None
    raw = mat[:, raw_idx].reshape((n,) + shape)
    ms = MeasurementSet(kind.name, mat[:, idx['t']].copy(), sun, raw, extra=extra, meta=meta)
    try:
        validate_measurements(ms, min_samples)
    except MeasurementSetError as exc:
        msg = str(exc)
        m = re.match(r'row (\d+)', msg)
        if m:
            r = int(m.group(1))
            msg = f'row {r} (line {first + r + 2}){msg[m.end():]}'
        raise MeasurementSetError(f"'{p}': {msg}") from None
    ms.raw = _format(kind).measurement_raw(ms.raw)
    return ms


def _fmt(v: Any) -> str:
    if isinstance(v, (float, np.floating)):
        return '' if not np.isfinite(v) else format(float(v), '.12g')
    return str(v)


def write_measurements_csv(path: PathLike, ms: MeasurementSet) -> None:
    """Validate ``ms`` and write it as a measurement-set CSV, atomically.

    Values keep 12 significant digits (integer raw values are written as integers). An
    interrupted write leaves any previous file untouched.
    """
    validate_measurements(ms)
    cols = ms.columns()
    n = len(ms)
    num = (ms.t[:, None] if ms.sun is None else np.hstack([ms.t[:, None], ms.sun])
           ).astype(np.float64)
    raw = np.asarray(ms.raw).reshape(n, -1)
    as_int = raw.dtype.kind in 'iub'
    with atomic_path(path) as tmp:
        with open(tmp, 'w', encoding='utf-8', newline='') as fh:
            for k, v in ms.meta.items():
                fh.write(f'# {k}: {v}\n')
            w = csv.writer(fh, lineterminator='\n')
            w.writerow(cols)
            for r in range(n):
                row = [format(v, '.12g') for v in num[r]]
                row += ([str(int(c)) for c in raw[r]] if as_int
                        else [format(float(v), '.12g') for v in raw[r]])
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


#: Name (last part) of the body-rate topic of a truthless bag (Vector3Stamped, rad/s).
RATES_TOPIC_HINT = 'rates'


def _is_truthless_bag(types: Dict[str, str], vec_type: str) -> bool:
    """Return True when the bag's only vector topics are body rates (no truth topic)."""
    vecs = [t.rstrip('/').split('/')[-1] for t, ty in types.items() if ty == vec_type]
    return RATES_TOPIC_HINT in vecs and not any('truth' in v for v in vecs)


def _read_bag(p: Path, sensor: Optional[str], min_samples: int, raw_topic: Optional[str],
              truth_topic: Optional[str]) -> MeasurementSet:
    from sun_sensor_ros.core.errors import BagError, InputError
    from sun_sensor_ros.io import bags
    from sun_sensor_ros.io.image import image_to_array
    try:
        types = bags.read_topic_types(p)
        raw_topic = raw_topic or _pick_topic(types, bags.IMAGE, 'raw', 'raw telemetry', p)
        truthless = truth_topic is None and _is_truthless_bag(types, bags.VECTOR3_STAMPED)
        truth_topic = truth_topic or _pick_topic(
            types, bags.VECTOR3_STAMPED, RATES_TOPIC_HINT if truthless else 'truth',
            'body rates' if truthless else 'truth', p)
        matched, problems = bags.read_raw_and_truth(p, raw_topic, truth_topic)
    except BagError as exc:
        raise MeasurementSetError(str(exc)) from None
    rows = []
    for i, msg in enumerate(matched.raw):
        try:
            rows.append((image_to_array(msg), msg.encoding))
        except InputError as exc:
            raise MeasurementSetError(f"'{p}': topic '{raw_topic}' message {i}: {exc}"
                                      ) from None
    layouts = {(a.shape, enc) for a, enc in rows}
    if len(layouts) != 1:
        raise MeasurementSetError(f"'{p}': topic '{raw_topic}': images of different layouts "
                                  f'{sorted(layouts)}')
    (_, encoding), = layouts
    stack = np.stack([a for a, _ in rows])
    candidates = [(k, _format(k)) for k in (_kind(sensor),)] if sensor else _formats()
    errors = []
    for kind, fmt in candidates:
        try:
            raw = fmt.measurement_from_images(stack, encoding)
            break
        except InputError as exc:
            errors.append(f'{kind.name}: {exc}')
    else:
        raise MeasurementSetError(f"'{p}': topic '{raw_topic}': not the telemetry of "
                                  + ('; '.join(errors)))
    t = matched.stamp_ns.astype(np.float64) * 1e-9
    meta = {'source': str(p), 'raw_topic': raw_topic,
            ('rates_topic' if truthless else 'truth_topic'): truth_topic}
    if problems:
        meta['skipped'] = '; '.join(problems)[:500]
    vec = matched.sun.copy()
    extra = {c: vec[:, j].copy() for j, c in enumerate(RATE_COLUMNS)} if truthless else {}
    ms = MeasurementSet(kind.name, t, None if truthless else vec, fmt.measurement_raw(raw),
                        extra=extra, meta=meta)
    try:
        validate_measurements(ms, min_samples)
    except MeasurementSetError as exc:
        raise MeasurementSetError(f"'{p}': {exc}") from None
    return ms


def write_measurements_bag(path: PathLike, ms: MeasurementSet, raw_topic: str = '/raw',
                           truth_topic: str = '/truth', storage: str = 'sqlite3',
                           frame_id: str = 'sun_sensor') -> None:
    """Write ``ms`` as a rosbag2: raw telemetry (Image) plus truth (Vector3Stamped) topics.

    A truthless set writes its body rates (rad/s) on ``/rates`` instead of the truth.

    The images are the kind's telemetry layout (:meth:`SensorKind.to_images` with the
    default configuration). Both messages of a sample carry the stamp ``t``. Written
    atomically by :class:`sun_sensor_ros.io.bags.BagWriter`.
    """
    from sun_sensor_ros.io import bags
    from sun_sensor_ros.io.image import encoding_dtype
    validate_measurements(ms)
    kind = _kind(ms.sensor)
    values, encoding = kind.to_images(np.asarray(ms.raw), kind.config({}))
    types = bags.typestore().types
    image_t, vec_t = types[bags.IMAGE], types[bags.VECTOR3_STAMPED]
    header_t = types['std_msgs/msg/Header']
    time_t = types['builtin_interfaces/msg/Time']
    v3_t = types['geometry_msgs/msg/Vector3']
    dtype = encoding_dtype(encoding)
    _, height, width = values.shape
    # A truthless set writes its body rates where the truth would go.
    vectors = ms.rates_rad_s() if ms.sun is None else ms.sun
    if ms.sun is None and truth_topic == '/truth':
        truth_topic = '/' + RATES_TOPIC_HINT
    with bags.BagWriter(path, storage=storage) as bw:
        bw.add_topic(raw_topic, bags.IMAGE)
        bw.add_topic(truth_topic, bags.VECTOR3_STAMPED)
        for i in range(len(ms)):
            ns = int(round(float(ms.t[i]) * 1e9))
            hdr = header_t(stamp=time_t(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000),
                           frame_id=frame_id)
            data = values[i].astype(dtype).tobytes()
            img = image_t(header=hdr, height=height, width=width, encoding=encoding,
                          is_bigendian=0, step=width * dtype.itemsize,
                          data=np.frombuffer(data, dtype=np.uint8))
            vec = vec_t(header=hdr, vector=v3_t(x=float(vectors[i, 0]),
                                                y=float(vectors[i, 1]),
                                                z=float(vectors[i, 2])))
            bw.write(raw_topic, ns, bags.serialize(img, bags.IMAGE))
            bw.write(truth_topic, ns, bags.serialize(vec, bags.VECTOR3_STAMPED))
