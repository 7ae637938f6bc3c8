# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Measurement sets: raw samples of one sensor kind with their reference sun vectors.

What calibration and the gap diagnosis work on; :mod:`sun_sensor_ros.io.measurements` reads
and writes them (CSV, rosbag2). The raw samples have the layout of the kind's decoder and
simulator (:mod:`sun_sensor_ros.core.kind`), so a set decodes and simulates without any
conversion.
"""

from dataclasses import dataclass, field
import difflib
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from sun_sensor_ros.core.errors import CalibrationError, MeasurementSetError
from sun_sensor_ros.core.rates import RATE_COLUMNS

__all__ = ['MeasurementSet', 'SetDecoding', 'TRUTH_COLUMNS', 'UNIT_NORM_TOLERANCE',
           'missing_columns_text', 'require_angle_span', 'set_decoding', 'set_stamps_ns']

#: The columns every set starts with: time (s) and the reference sun unit vector.
TRUTH_COLUMNS = ('t', 'sun_x', 'sun_y', 'sun_z')
#: Largest accepted deviation of ``|sun|`` from 1 (a CSV with 6 significant digits is 1e-6).
UNIT_NORM_TOLERANCE = 1e-3


@dataclass
class MeasurementSet:
    """Raw samples of one sensor kind with their reference sun vectors.

    Attributes:
        sensor: the kind's name (:func:`sun_sensor_ros.core.registry.get_kind`).
        t: (N,) sample times in s.
        sun: (N, 3) reference sun unit vectors in the sensor frame, or None for a
            *truthless* set: one with body rates (extra columns ``w_x, w_y, w_z``, rad/s,
            sensor frame) instead (:mod:`sun_sensor_ros.core.rates`).
        raw: ``(N, *sample_shape)`` raw samples in the kind's layout.
        extra: other per-sample columns, name -> (N,) array (float, or str if not numeric).
        meta: metadata from ``# key: value`` lines (for example the simulator seed).

    """

    sensor: str
    t: np.ndarray
    sun: Optional[np.ndarray]
    raw: np.ndarray
    extra: Dict[str, np.ndarray] = field(default_factory=dict)
    meta: Dict[str, str] = field(default_factory=dict)

    def __len__(self) -> int:
        """Return the number of samples N."""
        return int(self.t.shape[0])

    @property
    def sample_shape(self) -> Tuple[int, ...]:
        """Return the shape of one raw sample."""
        return tuple(int(d) for d in np.shape(self.raw)[1:])

    @property
    def truthless(self) -> bool:
        """Return True when the set has no reference sun vectors (only body rates)."""
        return self.sun is None

    def require_truth(self, what: str) -> None:
        """Raise MeasurementSetError naming ``what`` when the set is truthless."""
        if self.sun is None:
            raise MeasurementSetError(
                'the set has no reference sun vectors (sun_x, sun_y, sun_z), only body rates: '
                f'{what} needs them (the gap diagnosis runs without them)')

    def rates_rad_s(self) -> Optional[np.ndarray]:
        """Return the body rates (N, 3) in rad/s (sensor frame), or None without them."""
        if not all(c in self.extra for c in RATE_COLUMNS):
            return None
        return np.stack([np.asarray(self.extra[c], dtype=np.float64) for c in RATE_COLUMNS],
                        axis=1)

    def angles_deg(self) -> np.ndarray:
        """Return the truth angles (N, 2) in deg: ``atan2(sx, sz)``, ``atan2(sy, sz)``.

        Raises MeasurementSetError for a truthless set (it has no truth angles).
        """
        self.require_truth('this step')
        return np.degrees(np.stack([np.arctan2(self.sun[:, 0], self.sun[:, 2]),
                                    np.arctan2(self.sun[:, 1], self.sun[:, 2])], axis=1))

    def subset(self, index: Union[np.ndarray, Sequence[int], slice]) -> 'MeasurementSet':
        """Return the samples selected by ``index`` (bool mask, indices or slice), copied."""
        def pick(a: Optional[np.ndarray]) -> Optional[np.ndarray]:
            return None if a is None else np.array(a[index])
        return MeasurementSet(self.sensor, pick(self.t), pick(self.sun), pick(self.raw),
                              {k: pick(v) for k, v in self.extra.items()}, dict(self.meta))

    def columns(self) -> List[str]:
        """Return the CSV column names of this set, in file order."""
        from sun_sensor_ros.core.parts import MEASUREMENTS, part
        from sun_sensor_ros.core.registry import get_kind
        head = list(TRUTH_COLUMNS[:1]) if self.sun is None else list(TRUTH_COLUMNS)
        fmt = part(get_kind(self.sensor), MEASUREMENTS)
        return (head + fmt.raw_columns(self.sample_shape)
                + list(self.extra))


def require_angle_span(ms: MeasurementSet, min_span_deg: float, what: str) -> np.ndarray:
    """Return the per-axis span (2,) of the truth angles in deg; raise if both are too small.

    A set whose truth angles span less than ``min_span_deg`` on both axes (all samples at
    one angle) cannot constrain ``what`` (the parameters named in the error).
    """
    ang = ms.angles_deg()
    span = ang.max(axis=0) - ang.min(axis=0)
    if (span < min_span_deg).all():
        raise CalibrationError(
            f'coverage cannot constrain {what}: the truth angles span only '
            f'{span[0]:.3g} x {span[1]:.3g} deg (all samples at one angle?)')
    return span


def missing_columns_text(missing: Sequence[str], names: Sequence[str]) -> str:
    """Return "missing column(s) 'A', 'B'" with a hint for each close name among ``names``.

    ``names`` are the header's columns; a case-insensitive or near match is named as a
    probable misspelling (``(found 'c': misnamed?)``).
    """
    hints = ''
    others = [n for n in names if n not in missing]
    for name in missing:
        close = difflib.get_close_matches(name, others, n=1, cutoff=0.5)
        close = close or [c for c in others if c.lower() == name.lower()][:1]
        if close:
            hints += f" (found '{close[0]}': misnamed?)"
    return f"missing column(s) {', '.join(repr(c) for c in missing)}{hints}"


@dataclass(frozen=True)
class SetDecoding:
    """How a measurement set is decoded: as a time series or sample by sample, and why."""

    time_series: bool
    reason: str = ''

    @property
    def text(self) -> str:
        """Return the line every report prints."""
        if self.time_series:
            return 'decoded as a time series (jump rejection on)'
        return 'decoded sample by sample' + (f' ({self.reason})' if self.reason else '')


def set_stamps_ns(ms: MeasurementSet) -> np.ndarray:
    """Return the sample times ``t`` (s) as int64 stamps in ns (the decoder's stamps)."""
    return np.round(np.asarray(ms.t, dtype=np.float64) * 1e9).astype(np.int64)


def set_decoding(ms: MeasurementSet, cfg: Any) -> SetDecoding:
    """Decide how ``ms`` is decoded with the decoder configuration ``cfg``.

    A stateful decoder (the array's jump rejection) sees a set as a stream only when its
    data say it is one (the measurements part's ``time_series``); any other set is decoded
    sample by sample. Every report shows which. A truthless set (no reference vectors) is decoded
    sample by sample: there are no truth angles to check a stream with.
    """
    from sun_sensor_ros.core.parts import MEASUREMENTS, part
    from sun_sensor_ros.core.registry import get_kind
    if ms.sun is None:
        return SetDecoding(False, 'truthless set: no reference angles to check for a stream')
    fmt = part(get_kind(ms.sensor), MEASUREMENTS)
    ok, why = fmt.time_series(set_stamps_ns(ms), ms.angles_deg(), cfg)
    return SetDecoding(ok, why)
