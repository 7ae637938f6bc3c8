# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The tracker's test and bench cases: paths, gyro conditions, one run, its scores.

Every case is a :class:`~sun_sensor_ros.core.tracking.paths.Path` and a gyro condition,
run through the kind's simulator, its memoryless decoder and a
:class:`~sun_sensor_ros.core.tracking.tracker.SunTracker` exactly as a node would
(:func:`run_case`); :class:`CaseResult` holds both output row sets and the truth, and
scores them (:mod:`~sun_sensor_ros.core.tracking.scoring`). The issue's conditions are the
defaults: 100 Hz, 0.5 deg/s sweeps, gyro noise 0.005 deg/s/sqrt(Hz), bias 0.05 deg/s.
"""

from dataclasses import dataclass
from typing import Any, Dict, Optional, Tuple

import numpy as np

from sun_sensor_ros.core.frames import angular_error_deg
from sun_sensor_ros.core.kind import SensorKind
from sun_sensor_ros.core.result import DecodeResult
from sun_sensor_ros.core.tracking.config import TrackingConfig
from sun_sensor_ros.core.tracking.paths import (gyro_samples, make_path, Path, raster,
                                                sensor_samples)
from sun_sensor_ros.core.tracking.scoring import nees, reacquisition_samples, wrong
from sun_sensor_ros.core.tracking.tracker import Filtered, SunTracker

__all__ = ['GYRO_BIAS_DEG_S', 'GYRO_NOISE_DEG_S_RT_HZ', 'CaseResult', 'diagonal_sweeps',
           'eclipse_path', 'excursion_path', 'run_case', 'slew_path']

GYRO_NOISE_DEG_S_RT_HZ = 0.005
GYRO_BIAS_DEG_S = (0.05, -0.03, 0.04)
#: A slew the constant-rate model does not expect (deg/s).
SLEW_DEG_S = 10.0


@dataclass
class CaseResult:
    """One case's truth, the memoryless rows and the tracker's two row sets."""

    path: Path
    memoryless: DecodeResult
    measurement: DecodeResult
    filtered: Filtered
    tracker: SunTracker

    def wrong_counts(self) -> Tuple[int, int]:
        """Return the valid rows wrong beyond max(0.5 deg, 5 sigma): (sun_vector, filtered)."""
        m, f, s = self.measurement, self.filtered, self.path.sun
        return (int(wrong(m.vector, m.sigma_deg, m.valid, s).sum()),
                int(wrong(f.vector, f.sigma_deg, f.valid, s).sum()))

    def nees_ratio(self, mask: Optional[np.ndarray] = None) -> float:
        """Return the mean NEES of valid filtered rows (``mask``) over its expectation 2."""
        f = self.filtered
        use = f.valid if mask is None else f.valid & mask
        return float(np.mean(nees(f.vector[use], f.cov_rad2[use], self.path.sun[use])) / 2.0)

    def rms_deg(self, which: str, mask: np.ndarray) -> float:
        """Return the RMS angle error (deg) of one row set over its valid rows in ``mask``.

        ``which``: 'memoryless', 'measurement' or 'filtered'.
        """
        rows = getattr(self, which)
        use = rows.valid & mask
        return float(np.sqrt(np.mean(angular_error_deg(rows.vector[use],
                                                       self.path.sun[use]) ** 2)))

    def reacquired_after(self, back_s: float) -> int:
        """Return the samples after ``back_s`` (the sun's return) to a valid, correct filter."""
        f = self.filtered
        back = int(np.searchsorted(self.path.t_s, back_s))
        ok = ~wrong(f.vector, f.sigma_deg, f.valid, self.path.sun)
        return reacquisition_samples(f.valid, ok, back)


def run_case(kind: SensorKind, cfg: Any, path: Path, seed: int, gyro: bool = True,
             blind_s: Optional[Tuple[float, float]] = None,
             tracking: Optional[Dict[str, Any]] = None) -> CaseResult:
    """Simulate, decode and track ``path``; return the :class:`CaseResult`.

    ``gyro`` False runs the constant-rate model; ``blind_s`` (start, end) s replaces the
    gyro's rates in that window by its bias alone (a gyro that misses a slew);
    ``tracking`` overrides ``tracking.*`` values.
    """
    rng = np.random.default_rng(seed)
    raw, res = sensor_samples(kind, cfg, path, rng)
    values = {'tracking.enabled': True, 'tracking.gyro_topic': 'imu' if gyro else ''}
    values.update(tracking or {})
    tr = SunTracker(kind, cfg, TrackingConfig.from_params(values))
    g_t = g_w = None
    if gyro:
        g_t, g_w = gyro_samples(path, GYRO_NOISE_DEG_S_RT_HZ, GYRO_BIAS_DEG_S, rng)
        if blind_s is not None:
            t = g_t * 1e-9
            inside = (t >= blind_s[0]) & (t < blind_s[1])
            g_w[inside] = np.radians(GYRO_BIAS_DEG_S)
    out = tr.step(path.stamps_ns, res, raw, g_t, g_w)
    return CaseResult(path, res, out.measurement, out.filtered, tr)


def diagonal_sweeps(half_deg: float, spacing_deg: float, speed_deg_s: float = 0.5,
                    rate_hz: float = 100.0) -> Path:
    """Return sweeps along the diagonals (both angles change) over ``+-half_deg``."""
    return raster(half_deg, spacing_deg, speed_deg_s, rate_hz, turn_deg=45.0)


def eclipse_path(eclipse_s: float = 60.0, speed_deg_s: float = 0.5, rate_hz: float = 100.0
                 ) -> Tuple[Path, float]:
    """Return a back-and-forth sweep over +-3 deg dark for ``eclipse_s`` and the return time.

    The sun is lit for 40 s, dark for ``eclipse_s`` (the attitude keeps moving), then lit
    for 40 s.
    """
    legs = [((3.0, 1.0), speed_deg_s), ((-3.0, -1.0), speed_deg_s)] * 20
    path = make_path((-3.0, -1.0), legs, rate_hz)
    end = 40.0 + eclipse_s
    path = path.eclipsed(40.0, end)
    keep = path.t_s < end + 40.0
    return _cut(path, keep), end


def excursion_path(rate_hz: float = 100.0, speed_deg_s: float = 0.5) -> Path:
    """Return a path that leaves the field across each edge and a corner and comes back."""
    out = [(8.0, 0.5), (0.0, 0.0), (-0.5, -8.0), (0.0, 0.0), (-7.0, 7.0), (0.0, 0.0),
           (0.3, 8.0), (0.0, 0.0), (-8.0, -0.3), (0.0, 0.0)]
    return make_path((0.0, 0.0), [(p, speed_deg_s) for p in out], rate_hz, hold_s=2.0)


def slew_path(rate_hz: float = 100.0, speed_deg_s: float = 0.5
              ) -> Tuple[Path, Tuple[float, float]]:
    """Return a slow sweep broken by 10 deg/s slews (across the field, out and back in).

    Returns the path and the time window (s) of the slews (for a gyro that misses them).
    """
    slow = [((4.0, 0.0), speed_deg_s), ((4.3, 4.3), speed_deg_s)]
    fast = [((-4.0, 2.0), SLEW_DEG_S), ((-12.0, 0.0), SLEW_DEG_S), ((-3.0, -4.0), SLEW_DEG_S),
            ((4.8, -4.8), SLEW_DEG_S)]
    tail = [((0.0, 0.0), speed_deg_s)]
    path = make_path((0.0, 0.0), slow + fast + tail, rate_hz, smooth_s=0.1, hold_s=1.0)
    t_slow = 1.0 + 4.0 / speed_deg_s + 4.3 / speed_deg_s
    t_fast = sum(np.hypot(a[0] - b[0], a[1] - b[1]) for (a, _), (b, _) in
                 zip([((4.3, 4.3), 0)] + fast[:-1], fast)) / SLEW_DEG_S
    return path, (t_slow - 0.2, t_slow + t_fast + 0.2)


def _cut(path: Path, keep: np.ndarray) -> Path:
    """Return the rows of ``path`` in ``keep`` (a leading run; the fine grid kept whole)."""
    return Path(path.stamps_ns[keep], path.sun[keep], path.angles_deg[keep],
                path.visible[keep], path.fine_t_s, path.fine_rate)
