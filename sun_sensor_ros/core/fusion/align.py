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
from typing import List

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


def _rotation(rotvec: np.ndarray) -> np.ndarray:
    """Return the rotation matrix of a rotation vector (3,) rad."""
    return np.column_stack([rotate(e, rotvec) for e in np.eye(3)])


class RateBuffer:
    """Recent body rates, in stamp order, to carry directions between stamps.

    Each rate's stamp also holds the body's attitude since the first rate held (the product
    of the steps' rotations), so carrying a direction costs two look-ups, not a walk over
    every rate between the stamps.
    """

    def __init__(self, keep_s: float = 5.0) -> None:
        """Keep rates for ``keep_s`` seconds behind the newest."""
        self._keep_ns = int(keep_s * 1e9)
        self._t: List[int] = []
        self._w: List[np.ndarray] = []
        self._c: List[np.ndarray] = []      # sun-frame turn from the first rate to this one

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
        self._c.insert(i, np.eye(3))
        for k in range(max(i, 1), len(self._t)):    # the attitudes from the new one on
            self._c[k] = self._step(k - 1, self._t[k], self._w[k])
        cut = bisect.bisect_left(self._t, self._t[-1] - self._keep_ns)
        if cut:
            del self._t[:cut], self._w[:cut], self._c[:cut]

    def _step(self, a: int, t_ns: int, w: np.ndarray) -> np.ndarray:
        """Return the turn at ``t`` (rate ``w``) from knot ``a``'s (the mean rate's step)."""
        rv = -(0.5 * (self._w[a] + w)) * ((t_ns - self._t[a]) * 1e-9)
        return _rotation(rv) @ self._c[a]

    def _turn_at(self, t_ns: int) -> np.ndarray:
        """Return the turn at ``t`` (within the rates, or the nearest rate beyond them)."""
        i = bisect.bisect_right(self._t, t_ns)
        if i == 0:          # before the first rate: back with the first rate
            return _rotation(self._w[0] * ((self._t[0] - t_ns) * 1e-9)) @ self._c[0]
        a = i - 1
        if self._t[a] == t_ns:
            return self._c[a]
        if i == len(self._t):
            return self._step(a, t_ns, self._w[a])
        t0, t1 = self._t[a], self._t[i]
        f = (t_ns - t0) / (t1 - t0)
        return self._step(a, t_ns, (1.0 - f) * self._w[a] + f * self._w[i])

    def covers(self, t0_ns: int, t1_ns: int, max_gap_ns: int) -> bool:
        """Return True when rates bracket [t0, t1] with no gap longer than ``max_gap_ns``."""
        lo, hi = min(t0_ns, t1_ns), max(t0_ns, t1_ns)
        if not self._t or self._t[0] > lo + max_gap_ns or self._t[-1] < hi - max_gap_ns:
            return False
        i, j = bisect.bisect_left(self._t, lo), bisect.bisect_right(self._t, hi)
        if j - i > 1:
            inner = np.diff(self._t[i:j])
            if len(inner) and int(inner.max()) > 2 * max_gap_ns:
                return False
        if j == i:          # no rate inside: the two around it
            return self._t[min(j, len(self._t) - 1)] - self._t[max(i - 1, 0)] <= 2 * max_gap_ns
        return (self._t[i] - lo <= 2 * max_gap_ns and hi - self._t[j - 1] <= 2 * max_gap_ns)

    def carry(self, v: np.ndarray, t0_ns: int, t1_ns: int) -> np.ndarray:
        """Return the body-frame direction ``v`` (3,) at ``t0`` carried to ``t1``."""
        if t0_ns == t1_ns or not self._t:
            return v
        return self._turn_at(t1_ns) @ (self._turn_at(t0_ns).T @ np.asarray(v, np.float64))
