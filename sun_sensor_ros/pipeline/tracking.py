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
  ``age_s`` (since the last accepted measurement), the gyro bias (deg/s, sensor frame)
  and the running counts of resets and resolved samples).

The live node and ``sun_sensor_bag process`` call the same stage
(:class:`~sun_sensor_ros.pipeline.serialized.SensorPipeline`), so both write the same
bytes. A failure inside the tracker (a bug) never reaches the caller: the sample's
``sun_vector`` row stays the decoder's and its filtered row is invalid ('error').
"""

import math
from typing import Any, List, Optional, Tuple

import numpy as np

from sun_sensor_ros.core.kind import SensorKind
from sun_sensor_ros.core.result import DecodeResult
from sun_sensor_ros.core.tracking import filter as kf
from sun_sensor_ros.core.tracking.config import TrackingConfig
from sun_sensor_ros.core.tracking.tracker import Filtered, SunTracker
from sun_sensor_ros.io.status import StatusColumns

__all__ = ['FILTERED_KEYS', 'TrackingStage']

#: The keys of the ``filtered/status`` values, in order.
FILTERED_KEYS = ('state', 'sigma_deg', 'nis', 'innovation_x_deg', 'innovation_y_deg',
                 'age_s', 'gyro_bias_x_deg_s', 'gyro_bias_y_deg_s', 'gyro_bias_z_deg_s',
                 'resets', 'resolved')
_LEVEL = {kf.S_TRACKING: 0, kf.S_ACQUIRED: 1, kf.S_RESET: 1, kf.S_COASTING: 1}


def _num(x: float) -> str:
    return f'{x:.6g}' if math.isfinite(x) else 'nan'


class TrackingStage:
    """The tracker of one input stream and the formatting of its outputs."""

    def __init__(self, kind: SensorKind, cfg: Any, tracking: TrackingConfig) -> None:
        """Track samples of ``kind`` decoded with ``cfg``."""
        self.tracker = SunTracker(kind, cfg, tracking)
        self._gyro_t: List[np.ndarray] = []
        self._gyro_w: List[np.ndarray] = []
        self.errors = 0

    def add_gyro(self, stamps_ns: np.ndarray, rates_rad_s: np.ndarray) -> None:
        """Queue gyro samples (M,) int ns and (M, 3) rad/s for the next :meth:`apply`."""
        self._gyro_t.append(np.asarray(stamps_ns, dtype=np.int64).reshape(-1))
        self._gyro_w.append(np.asarray(rates_rad_s, dtype=np.float64).reshape(-1, 3))

    def apply(self, res: DecodeResult, raw: Optional[np.ndarray], index: np.ndarray,
              stamps_ns: np.ndarray) -> Tuple[DecodeResult, Optional[Filtered]]:
        """Track n decoded messages; return (``sun_vector`` rows, filtered rows or None).

        ``raw`` holds the accepted messages' samples, ``index`` their message indices
        (rejected messages are BAD_INPUT rows, never resolved); ``stamps_ns`` (n,).
        """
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
            return res, None
        return out.measurement, out.filtered

    def vectors(self, filtered: Optional[Filtered], n: int) -> List[List[float]]:
        """Return the ``filtered/sun_vector`` components (NaN where not valid)."""
        if filtered is None:
            return [[math.nan] * 3 for _ in range(n)]
        vec = np.where(filtered.valid[:, None], filtered.vector, np.nan)
        return vec.tolist()

    def status(self, filtered: Optional[Filtered], n: int) -> StatusColumns:
        """Return the ``filtered/status`` contents of n messages (module docstring)."""
        tr = self.tracker
        bias = np.degrees(tr.bias_rad_s) if tr.tracking.has_gyro else np.full(3, math.nan)
        counts = [str(tr.resets), str(tr.counters.resolved)]
        bias_s = [_num(float(b)) for b in bias]
        if filtered is None:
            cols = [['error'] * n] + [['nan'] * n for _ in range(5)] + \
                [[b] * n for b in bias_s] + [[c] * n for c in counts]
            return StatusColumns([2] * n, ['tracker error'] * n, list(FILTERED_KEYS), cols,
                                 [''] * n)
        names = filtered.state_names()
        states = filtered.state.tolist()
        levels = [_LEVEL.get(s, 2) for s in states]
        inn = np.degrees(filtered.innovation_rad)
        cols = [list(names), [_num(x) for x in filtered.sigma_deg.tolist()],
                [_num(x) for x in filtered.nis.tolist()],
                [_num(x) for x in inn[:, 0].tolist()], [_num(x) for x in inn[:, 1].tolist()],
                [_num(x) for x in filtered.age_s.tolist()]]
        cols += [[b] * n for b in bias_s] + [[c] * n for c in counts]
        return StatusColumns(levels, list(names), list(FILTERED_KEYS), cols, [''] * n)
