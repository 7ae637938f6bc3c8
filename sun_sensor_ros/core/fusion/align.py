# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Bringing samples of different stamps to one time: gyro propagation or nearest in time.

A body-frame sun direction ``s`` of a spacecraft turning at body rate ``w`` moves as
``ds/dt = -w x s`` (the sun is fixed in inertial space). :class:`RateBuffer` keeps the
recent gyro rates (body frame, rad/s) and carries a direction from one stamp to another
by the rotation the rates integrate to (the mean of consecutive rates times the step,
as :mod:`sun_sensor_ros.core.rates` integrates a measurement set). Without rates covering
the interval, a sample is used at another stamp only within a stated tolerance.
"""

import bisect
import math
from typing import List, Optional, Tuple

import numpy as np

__all__ = ['RateBuffer', 'rotate']


def rotate(v: np.ndarray, rotvec: np.ndarray) -> np.ndarray:
    """Return ``v`` (3,) turned by the rotation vector ``rotvec`` (3,) rad (Rodrigues)."""
    ang = float(np.linalg.norm(rotvec))
    if ang == 0.0:
        return v
    k = rotvec / ang
    c, s = math.cos(ang), math.sin(ang)
    return v * c + np.cross(k, v) * s + k * float(k @ v) * (1.0 - c)


class RateBuffer:
    """Recent body rates, in stamp order, to carry directions between stamps."""

    def __init__(self, keep_s: float = 5.0) -> None:
        """Keep rates for ``keep_s`` seconds behind the newest."""
        self._keep_ns = int(keep_s * 1e9)
        self._t: List[int] = []
        self._w: List[np.ndarray] = []

    def __len__(self) -> int:
        """Return the number of rates held."""
        return len(self._t)

    def add(self, stamp_ns: int, w_rad_s: np.ndarray) -> None:
        """Add one rate (3,) rad/s; out-of-order stamps are inserted in place."""
        w = np.asarray(w_rad_s, dtype=np.float64).reshape(3)
        if not np.all(np.isfinite(w)):
            raise ValueError(f'angular_velocity: not finite ({w.tolist()})')
        i = bisect.bisect_right(self._t, int(stamp_ns))
        self._t.insert(i, int(stamp_ns))
        self._w.insert(i, w)
        cut = bisect.bisect_left(self._t, self._t[-1] - self._keep_ns)
        if cut:
            del self._t[:cut], self._w[:cut]

    def _rate_at(self, t_ns: int) -> Optional[np.ndarray]:
        i = bisect.bisect_left(self._t, t_ns)
        if i < len(self._t) and self._t[i] == t_ns:
            return self._w[i]
        if i == 0 or i == len(self._t):
            return None
        t0, t1 = self._t[i - 1], self._t[i]
        a = (t_ns - t0) / (t1 - t0)
        return (1.0 - a) * self._w[i - 1] + a * self._w[i]

    def covers(self, t0_ns: int, t1_ns: int, max_gap_ns: int) -> bool:
        """Return True when rates bracket [t0, t1] with no gap longer than ``max_gap_ns``."""
        lo, hi = min(t0_ns, t1_ns), max(t0_ns, t1_ns)
        if not self._t or self._t[0] > lo + max_gap_ns or self._t[-1] < hi - max_gap_ns:
            return False
        i, j = bisect.bisect_left(self._t, lo), bisect.bisect_right(self._t, hi)
        inner = [lo] + self._t[i:j] + [hi]
        return max(b - a for a, b in zip(inner, inner[1:])) <= 2 * max_gap_ns

    def _knots(self, lo: int, hi: int) -> List[Tuple[int, np.ndarray]]:
        i, j = bisect.bisect_right(self._t, lo), bisect.bisect_left(self._t, hi)
        out = []
        for t in [lo] + self._t[i:j] + [hi]:
            w = self._rate_at(t)
            if w is None:   # beyond the ends (within the allowed gap): the nearest rate
                w = self._w[0] if t < self._t[0] else self._w[-1]
            out.append((t, w))
        return out

    def carry(self, v: np.ndarray, t0_ns: int, t1_ns: int) -> np.ndarray:
        """Return the body-frame direction ``v`` (3,) at ``t0`` carried to ``t1``."""
        if t0_ns == t1_ns or not self._t:
            return v
        lo, hi = min(t0_ns, t1_ns), max(t0_ns, t1_ns)
        knots = self._knots(lo, hi)
        # the rotation of the body over [lo, hi], step by step; the sun turns the other way
        steps = [-(0.5 * (wa + wb)) * ((tb - ta) * 1e-9)
                 for (ta, wa), (tb, wb) in zip(knots, knots[1:])]
        out = np.array(v, dtype=np.float64)
        if t1_ns > t0_ns:
            for rv in steps:
                out = rotate(out, rv)
        else:
            for rv in reversed(steps):
                out = rotate(out, -rv)
        return out
