# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The tracking stage of the message path (``tracking.enabled``), ROS-free.

Between the decoder and the outputs: :class:`TrackingStage` runs the input's
:class:`~sun_sensor_ros.core.tracking.tracker.SunTracker` on the decoded rows (in message
order, with the gyro samples received so far) and returns

* the ``sun_vector`` rows: the decoder's, with the samples the prediction resolved
  (flag TRACKED, their own sigma);
* the ``filtered/sun_vector`` vectors (NaN where the filter has no valid estimate) and the
  ``filtered/status`` contents (:class:`~sun_sensor_ros.io.status.StatusColumns`:
  level OK while tracking, WARN right after a start, a reset or while coasting, ERROR
  without a valid estimate; the message is the filter's state; values ``state``,
  ``sigma_deg``, ``nis`` (the innovation test's normalised innovation squared),
  ``innovation_x_deg`` / ``innovation_y_deg`` (measured minus predicted per-axis angles),
  ``age_s`` (since the last accepted measurement), the filter's rate-like state
  (``gyro_bias_{x,y,z}_deg_s`` with a gyro, ``sun_rate_{x,y,z}_deg_s`` without; sensor
  frame) and the running counts of ``resets`` and ``resolved`` samples up to the sample:
  every value is the sample's own, whatever the batching).

The live node and ``sun_sensor_bag process`` call the same stage
(:class:`~sun_sensor_ros.pipeline.serialized.SensorPipeline`), so both write the same
bytes. A failure inside the tracker (a bug) never reaches the caller: the sample's
``sun_vector`` row stays the decoder's and its filtered row is invalid ('error').
"""

import math
from typing import Any, List, Optional, Tuple

import numpy as np

from sun_sensor_ros.core.flags import Flag
from sun_sensor_ros.core.kind import SensorKind
from sun_sensor_ros.core.parts import find_part, MEASUREMENTS
from sun_sensor_ros.core.result import DecodeResult
from sun_sensor_ros.core.tracking import filter as kf
from sun_sensor_ros.core.tracking.config import TrackingConfig
from sun_sensor_ros.core.tracking.tracker import Filtered, SunTracker
from sun_sensor_ros.io.status import StatusColumns

__all__ = ['FILTERED_KEYS', 'TrackingStage']

#: The keys of the ``filtered/status`` values, in order (``{rate}``: ``gyro_bias`` with a
#: gyro, ``sun_rate`` without).
FILTERED_KEYS = ('state', 'sigma_deg', 'nis', 'innovation_x_deg', 'innovation_y_deg',
                 'age_s', '{rate}_x_deg_s', '{rate}_y_deg_s', '{rate}_z_deg_s', 'resets',
                 'resolved')
_TRACKED = int(Flag.TRACKED)
_LEVEL = {kf.S_TRACKING: 0, kf.S_ACQUIRED: 1, kf.S_RESET: 1, kf.S_COASTING: 1}


def _num(x: float) -> str:
    return f'{x:.6g}' if math.isfinite(x) else 'nan'


def warm_up(kind: SensorKind, cfg: Any, tracking: TrackingConfig) -> None:
    """Run a throw-away tracker once, so the first real sample waits for no compiler.

    A stream of one dark sample (every kind), and for a kind of one fixed sample shape a
    sample decoded, tracked and handed to the kind's resolver against a made-up prediction
    (the quadrant's edge fit, the slowest path).
    """
    from sun_sensor_ros.core.tracking.model import Prediction
    tr = SunTracker(kind, cfg, tracking)
    dark = DecodeResult(np.full((1, 3), math.nan), np.full(1, int(Flag.NO_SUN), np.uint32),
                        np.full(1, math.nan), {e.name: e.column(1) for e in kind.extras})
    tr.step(np.array([1], dtype=np.int64), dark, None, np.array([1], dtype=np.int64),
            np.zeros((1, 3)))
    fmt = find_part(kind, MEASUREMENTS)
    shape = None if fmt is None else fmt.fixed_sample_shape
    if shape is None:
        return
    raw = np.full((1,) + tuple(shape), 0.5)
    try:
        res = kind.decoder(cfg).decode(raw, np.array([2], dtype=np.int64))
        tr.step(np.array([2], dtype=np.int64), res, raw)
        pred = Prediction(np.array([0.08, 0.0]), np.eye(2) * 1e-8,
                          tracking.resolve_prior_inflation, tracking.gate_chi2)
        tr.model.resolve(raw[0], pred, cfg)
    except Exception:  # a warm-up must never stop a node; the first sample pays instead
        pass


class TrackingStage:
    """The tracker of one input stream and the formatting of its outputs."""

    def __init__(self, kind: SensorKind, cfg: Any, tracking: TrackingConfig) -> None:
        """Track samples of ``kind`` decoded with ``cfg`` (compiled code loaded first)."""
        warm_up(kind, cfg, tracking)
        self.tracker = SunTracker(kind, cfg, tracking)
        self._gyro_t: List[np.ndarray] = []
        self._gyro_w: List[np.ndarray] = []
        self._one_t: List[int] = []
        self._one_w: List[Tuple[float, float, float]] = []
        self.errors = 0
        rate = 'gyro_bias' if tracking.has_gyro else 'sun_rate'
        self.keys = [k.format(rate=rate) for k in FILTERED_KEYS]
        self._resets = 0
        self._resolved = 0
        self._counts: Tuple[List[str], List[str]] = ([], [])

    def add_gyro(self, stamps_ns: np.ndarray, rates_rad_s: np.ndarray) -> None:
        """Queue gyro samples (M,) int ns and (M, 3) rad/s for the next :meth:`apply`."""
        self._flush_samples()
        self._gyro_t.append(np.asarray(stamps_ns, dtype=np.int64).reshape(-1))
        self._gyro_w.append(np.asarray(rates_rad_s, dtype=np.float64).reshape(-1, 3))

    def add_gyro_sample(self, stamp_ns: int, wx: float, wy: float, wz: float) -> None:
        """Queue one gyro sample (kept as Python numbers until :meth:`apply`)."""
        self._one_t.append(stamp_ns)
        self._one_w.append((wx, wy, wz))

    def _flush_samples(self) -> None:
        """Move the single samples into the array queue, in arrival order."""
        if self._one_t:
            self._gyro_t.append(np.array(self._one_t, dtype=np.int64))
            self._gyro_w.append(np.array(self._one_w, dtype=np.float64).reshape(-1, 3))
            self._one_t, self._one_w = [], []

    def apply(self, res: DecodeResult, raw: Optional[np.ndarray], index: np.ndarray,
              stamps_ns: np.ndarray) -> Tuple[DecodeResult, Optional[Filtered]]:
        """Track n decoded messages; return (``sun_vector`` rows, filtered rows or None).

        ``raw`` holds the accepted messages' samples, ``index`` their message indices
        (rejected messages are BAD_INPUT rows, never resolved); ``stamps_ns`` (n,).
        """
        self._flush_samples()
        g_t = np.concatenate(self._gyro_t) if self._gyro_t else None
        g_w = np.concatenate(self._gyro_w) if self._gyro_w else None
        self._gyro_t, self._gyro_w = [], []
        full = None
        if raw is not None and len(index):
            full = np.zeros((len(res),) + raw.shape[1:], dtype=raw.dtype)
            full[index] = raw
        try:
            out = self.tracker.step(stamps_ns, res, full, g_t, g_w)
        except Exception:  # a bug must not take the message path down
            self.errors += 1
            n = len(res)
            self._counts = ([str(self._resets)] * n, [str(self._resolved)] * n)
            return res, None
        resets = self._resets + np.cumsum(out.filtered.state == kf.S_RESET)
        resolved = self._resolved + np.cumsum((out.measurement.flags & _TRACKED) != 0)
        if len(res):
            self._resets, self._resolved = int(resets[-1]), int(resolved[-1])
        self._counts = ([str(v) for v in resets.tolist()], [str(v) for v in resolved.tolist()])
        return out.measurement, out.filtered

    def vectors(self, filtered: Optional[Filtered], n: int) -> List[List[float]]:
        """Return the ``filtered/sun_vector`` components (NaN where not valid)."""
        if filtered is None:
            return [[math.nan] * 3 for _ in range(n)]
        vec = np.where(filtered.valid[:, None], filtered.vector, np.nan)
        return vec.tolist()

    def status(self, filtered: Optional[Filtered], n: int) -> StatusColumns:
        """Return the ``filtered/status`` contents of the n messages of the last apply."""
        counts = list(self._counts)
        if filtered is None:
            cols = [['error'] * n] + [['nan'] * n for _ in range(8)] + counts
            return StatusColumns([2] * n, ['tracker error'] * n, list(self.keys), cols,
                                 [''] * n)
        names = filtered.state_names()
        states = filtered.state.tolist()
        levels = [_LEVEL.get(s, 2) for s in states]
        inn = np.degrees(filtered.innovation_rad)
        cols = [list(names), [_num(x) for x in filtered.sigma_deg.tolist()],
                [_num(x) for x in filtered.nis.tolist()],
                [_num(x) for x in inn[:, 0].tolist()], [_num(x) for x in inn[:, 1].tolist()],
                [_num(x) for x in filtered.age_s.tolist()]]
        rate = np.degrees(filtered.rate_rad_s)
        cols += [[_num(x) for x in rate[:, k].tolist()] for k in range(3)] + counts
        return StatusColumns(levels, list(names), list(self.keys), cols, [''] * n)
