# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Decode a measurement set exactly as the node would, and score it against the truth.

The node path is ``load_params_file`` -> ``resolve_params(SPECS, ...)`` ->
``Config.from_params`` -> the core decoder; :func:`load_sensor_params` and
:func:`decode_set` follow it step by step, so a calibration is scored by the same code that
will run on the spacecraft.

The array decoder's jump rejection compares a readout with the last accepted one, by
time. It only means something on a time series, so a set is decoded as one (the stamps
``t`` passed, jump rejection on) when its data say it is one
(:func:`~sun_sensor_ros.core.array.jumps.time_series_check`: ``t`` strictly increasing and
every step between samples closer than ``decoder.jump_gap_s`` moving the truth by at most
half the allowed jump); otherwise (a grid, a shuffled or merged set) every sample is
decoded on its own. :func:`set_decoding` says which, and every report shows it.
"""

from dataclasses import dataclass
import os
from typing import Any, Dict, List, Mapping, Optional, Tuple, Union

import numpy as np

from sun_sensor_ros.core.errors import CalibrationError, ParameterError
from sun_sensor_ros.core.frames import angular_error_deg
from sun_sensor_ros.core.measurements import (MeasurementSet, set_decoding, set_stamps_ns,
                                              SetDecoding)
from sun_sensor_ros.core.params import resolve_params
from sun_sensor_ros.core.registry import get_kind
from sun_sensor_ros.core.result import DecodeResult
from sun_sensor_ros.io.params import load_params_file

__all__ = [
    'ErrorStats',
    'check_values',
    'decode_set',
    'error_stats',
    'load_sensor_params',
    'make_config',
    'sample_errors',
    'stated_params',
]


def load_sensor_params(path: Optional[Union[str, os.PathLike]], sensor: str,
                       overrides: Optional[Mapping[str, Any]] = None
                       ) -> Tuple[Dict[str, Any], List[str]]:
    """Resolve a kind's parameters from a YAML file (or the defaults if ``path`` is None).

    The file's section is the kind's node (``/**/<node_name>``). Returns ``(values,
    unknown)`` as :func:`resolve_params` does; raises ParameterError.
    """
    kind = get_kind(sensor)
    flat: Dict[str, Any] = {}
    if path is not None:
        flat = load_params_file(path, kind.node_name)
    if overrides:
        flat.update(overrides)
    return resolve_params(kind.specs, flat)


def stated_params(path: Optional[Union[str, os.PathLike]], sensor: str) -> List[str]:
    """Return the parameter names a YAML states for ``sensor``'s node (aliases resolved).

    No file states nothing: the calibration then reads the whole front end from the data.
    """
    if path is None:
        return []
    kind = get_kind(sensor)
    alias_of = {a: s.name for s in kind.specs for a in s.aliases}
    return sorted({alias_of.get(k, k) for k in load_params_file(path, kind.node_name)})


def make_config(sensor: str, values: Mapping[str, Any]) -> Any:
    """Build the kind's configuration from ``values``, as the node does."""
    return get_kind(sensor).config(values)


def decode_set(ms: MeasurementSet, values: Mapping[str, Any], cfg: Optional[Any] = None,
               decoding: Optional[SetDecoding] = None) -> DecodeResult:
    """Decode every sample of ``ms`` with the node's decoder and the resolved ``values``.

    A set that is a time series for a stateful decoder (``decoding``, default
    :func:`set_decoding`) is decoded in file order with its stamps, the history (the
    array's jump rejection) running across the samples exactly as the node sees a stream;
    any other set sample by sample.
    """
    kind = get_kind(ms.sensor)
    cfg = kind.config(values) if cfg is None else cfg
    decoding = set_decoding(ms, cfg) if decoding is None else decoding
    stamps = set_stamps_ns(ms) if decoding.time_series else None
    return kind.decoder(cfg).decode(ms.raw, stamps)


def sample_errors(ms: MeasurementSet, res: DecodeResult) -> Dict[str, np.ndarray]:
    """Per-sample errors: 'err_x_deg', 'err_y_deg' (decoded minus truth angle), 'err_deg'."""
    truth = ms.angles_deg()
    v = res.vector
    with np.errstate(invalid='ignore'):
        dec = np.degrees(np.stack([np.arctan2(v[:, 0], v[:, 2]),
                                   np.arctan2(v[:, 1], v[:, 2])], axis=1))
    return {'err_x_deg': dec[:, 0] - truth[:, 0], 'err_y_deg': dec[:, 1] - truth[:, 1],
            'err_deg': angular_error_deg(v, ms.sun)}


@dataclass
class ErrorStats:
    """Error statistics (deg) over the valid samples of a set."""

    n: int
    n_valid: int
    rms_x: float
    rms_y: float
    rms: float
    mean_x: float
    mean_y: float
    mean: float
    max_x: float
    max_y: float
    max: float

    @property
    def valid_fraction(self) -> float:
        """Fraction of samples decoded as valid."""
        return self.n_valid / self.n if self.n else float('nan')

    def as_dict(self) -> Dict[str, float]:
        """JSON-friendly dict (rms/mean/max per axis and total, valid fraction)."""
        d = dict(self.__dict__)
        d['valid_fraction'] = self.valid_fraction
        return {k: (None if isinstance(v, float) and not np.isfinite(v) else v)
                for k, v in d.items()}

    def line(self) -> str:
        """One-line summary."""
        return (f'RMS {self.rms:.4f} deg (x {self.rms_x:.4f}, y {self.rms_y:.4f}), mean '
                f'{self.mean:.4f}, max {self.max:.4f} deg, valid {self.n_valid}/{self.n} '
                f'({100 * self.valid_fraction:.1f}%)')


def error_stats(ms: MeasurementSet, res: DecodeResult,
                mask: Optional[np.ndarray] = None) -> ErrorStats:
    """Statistics of :func:`sample_errors` over the valid samples (optionally a subset).

    Per-axis mean is the signed mean (bias); total mean and max are of the angle between the
    decoded and the truth vectors; RMS is the root mean square.
    """
    sel = np.ones(len(ms), dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
    e = sample_errors(ms, res)
    ok = sel & res.valid & np.isfinite(e['err_deg'])
    n = int(sel.sum())
    nv = int(ok.sum())
    if nv == 0:
        nan = float('nan')
        return ErrorStats(n, 0, nan, nan, nan, nan, nan, nan, nan, nan, nan)
    ex, ey, et = e['err_x_deg'][ok], e['err_y_deg'][ok], e['err_deg'][ok]

    def rms(a: np.ndarray) -> float:
        return float(np.sqrt(np.mean(a ** 2)))
    return ErrorStats(n, nv, rms(ex), rms(ey), rms(et), float(ex.mean()), float(ey.mean()),
                      float(et.mean()), float(np.abs(ex).max()), float(np.abs(ey).max()),
                      float(et.max()))


def check_values(sensor: str, values: Mapping[str, Any]) -> Dict[str, Any]:
    """Validate fitted values against the spec (ParameterError -> CalibrationError)."""
    try:
        out, unknown = resolve_params(get_kind(sensor).specs, values)
    except ParameterError as exc:
        raise CalibrationError(f'fitted value rejected by the parameter spec: {exc}') from None
    if unknown:
        raise CalibrationError(f"internal: unknown parameter(s) {', '.join(unknown)}")
    return out
