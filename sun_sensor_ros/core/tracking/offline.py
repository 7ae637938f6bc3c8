# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The tracker over a measurement set, in time order, as a node would run it.

A set's body rates (columns ``w_x, w_y, w_z``, rad/s, sensor frame, as the truthless
diagnosis reads them) are the gyro samples, one at each sample's time: a node that gets the
Imu message of a step before its raw message uses exactly these. :func:`track_set` sorts
the samples by time (stable), runs one :class:`~sun_sensor_ros.core.tracking.tracker.SunTracker`
over them and returns the rows in the set's order.
"""

from dataclasses import replace
from typing import Any

import numpy as np

from sun_sensor_ros.core.errors import MeasurementSetError
from sun_sensor_ros.core.measurements import MeasurementSet
from sun_sensor_ros.core.rates import RATE_COLUMNS
from sun_sensor_ros.core.registry import get_kind
from sun_sensor_ros.core.result import DecodeResult
from sun_sensor_ros.core.tracking.config import TrackingConfig
from sun_sensor_ros.core.tracking.tracker import Filtered, SunTracker, TrackResult

__all__ = ['track_set']


def _take(rows: Any, order: np.ndarray) -> Any:
    """Return the rows of a DecodeResult or Filtered in ``order`` (a permutation)."""
    if isinstance(rows, DecodeResult):
        return replace(rows, vector=rows.vector[order], flags=rows.flags[order],
                       sigma_deg=rows.sigma_deg[order],
                       extras={k: v[order] for k, v in rows.extras.items()})
    return Filtered(*(getattr(rows, f)[order] for f in rows.__dataclass_fields__))


def track_set(ms: MeasurementSet, cfg: Any, tracking: TrackingConfig, result: DecodeResult
              ) -> TrackResult:
    """Track the decoded rows ``result`` of ``ms`` (decoded with ``cfg``) in time order.

    Raises MeasurementSetError when the tracker is configured with a gyro and the set has
    no rate columns (name them), or when the times are not finite.
    """
    rates = ms.rates_rad_s()
    if tracking.has_gyro and rates is None:
        raise MeasurementSetError(
            f"tracking.gyro_topic is '{tracking.gyro_topic}' (a gyro) but the set has no "
            f"{', '.join(RATE_COLUMNS)} columns (rad/s); add them, or set "
            "tracking.gyro_topic '' for the constant-rate model")
    t = np.asarray(ms.t, dtype=np.float64)
    if not np.isfinite(t).all():
        raise MeasurementSetError("column 't': a time is not finite; the tracker needs them")
    order = np.argsort(t, kind='stable')
    back = np.empty_like(order)
    back[order] = np.arange(order.size)
    stamps = np.round(t[order] * 1e9).astype(np.int64)
    tracker = SunTracker(get_kind(ms.sensor), cfg, tracking)
    g_t = stamps if tracking.has_gyro else None
    g_w = rates[order] if tracking.has_gyro else None
    out = tracker.step(stamps, _take(result, order), np.asarray(ms.raw)[order], g_t, g_w)
    return TrackResult(_take(out.measurement, back), _take(out.filtered, back))
