# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""One tracker per input stream: decoded samples and gyro rates in, two row sets out.

:meth:`SunTracker.step` takes what the memoryless decoder made of a batch of samples (in
stamp order), their raw samples (for the ones a prediction may resolve) and the gyro
samples received since the last call, and returns a :class:`TrackResult`:

* ``measurement``: the decoder's rows, with the samples the prediction resolved valid and
  flagged TRACKED (their own vector and sigma) - what ``sun_vector`` publishes;
* ``filtered``: one :class:`Filtered` row per sample - the filter's estimate, its 1-sigma,
  state, innovation and covariance - what ``filtered/sun_vector`` and ``filtered/status``
  publish.

Gyro samples are consumed in stamp order up to each sensor sample's stamp (each rate for
the interval ending at its stamp); a gyro sample older than a sensor sample already
processed is late and dropped (counted). So the results are the same, bit for bit, for a
sequence given in one call or one sample at a time, as long as every gyro sample stamped
before a sensor sample is given with it or earlier.
"""

from dataclasses import dataclass, field, replace
import math
from typing import Any, Dict, Optional, Tuple

import numpy as np

from sun_sensor_ros.core.errors import InputError
from sun_sensor_ros.core.flags import Flag, INVALID
from sun_sensor_ros.core.kind import SensorKind
from sun_sensor_ros.core.result import DecodeResult
from sun_sensor_ros.core.tracking import filter as kf
from sun_sensor_ros.core.tracking.config import TrackingConfig
from sun_sensor_ros.core.tracking.model import Prediction, track_model

__all__ = ['Filtered', 'MAX_GYRO_BUFFER', 'SunTracker', 'TrackResult']

_TRACKED = np.uint32(int(Flag.TRACKED))
_VALID_STATE = np.isin(np.arange(len(kf.STATE_NAMES)), kf.VALID_STATES)
#: Most gyro samples held for sensor samples still to come (65 s at 1 kHz); older ones
#: are dropped (counted in :attr:`SunTracker.late_gyro`): a gyro without a sensor.
MAX_GYRO_BUFFER = 65536
_INVALID = int(INVALID)


@dataclass
class Filtered:
    """The filter's rows for N samples (NaN where the state is not valid).

    ``vector`` (N, 3) the filtered sun unit vector; ``sigma_deg`` (N,) its 1-sigma angle;
    ``state`` (N,) int codes of :data:`~sun_sensor_ros.core.tracking.filter.STATE_NAMES`;
    ``nis`` (N,) the normalised innovation squared of the sample's measurement (NaN: none
    tested); ``cov_rad2`` (N, 3) the direction's covariance (P11, P12, P22) in the basis of
    :func:`sun_sensor_ros.core.frames.tangent_basis` of ``vector``; ``age_s`` (N,) time
    since the last accepted measurement; ``innovation_rad`` (N, 2) the measured minus the
    predicted per-axis angles of the tested measurement (NaN: none tested); ``rate_rad_s``
    (N, 3) the filter's rate-like state: the gyro bias with a gyro, else the sun
    direction's rate (rad/s, sensor frame; NaN where not valid).
    """

    vector: np.ndarray
    sigma_deg: np.ndarray
    state: np.ndarray
    nis: np.ndarray
    cov_rad2: np.ndarray
    age_s: np.ndarray
    innovation_rad: np.ndarray
    rate_rad_s: np.ndarray

    @property
    def valid(self) -> np.ndarray:
        """(N,) bool: the filtered output is valid."""
        return _VALID_STATE[self.state]

    def state_names(self) -> Tuple[str, ...]:
        """Return the state of each row by name."""
        return tuple(kf.STATE_NAMES[int(s)] for s in self.state)

    def __len__(self) -> int:
        """Return the number of rows N."""
        return int(self.state.shape[0])


@dataclass
class TrackResult:
    """The two row sets of :meth:`SunTracker.step` for the same N samples."""

    measurement: DecodeResult
    filtered: Filtered


@dataclass
class _Counters:
    requested: int = 0
    resolved: int = 0
    bad_gyro: int = 0
    extra: Dict[str, int] = field(default_factory=dict)


def _pack(t: TrackingConfig) -> Tuple[np.ndarray, np.ndarray]:
    """Return the kernel configuration ``(cf, ci)`` of ``t`` (layout: filter.py)."""
    cf = np.zeros(kf.N_CF)
    cf[kf.CF_GYRO_Q] = math.radians(t.gyro_noise_deg_s_rt_hz) ** 2
    cf[kf.CF_BIAS_Q] = math.radians(t.gyro_bias_walk_deg_s_rt_s) ** 2
    cf[kf.CF_BIAS_P0] = math.radians(t.gyro_bias_sigma_deg_s) ** 2
    cf[kf.CF_ACCEL_Q] = math.radians(t.accel_noise_deg_s2_rt_hz) ** 2
    cf[kf.CF_RATE_P0] = math.radians(t.rate_sigma_deg_s) ** 2
    cf[kf.CF_MAX_AGE_S] = t.max_prediction_age_s
    cf[kf.CF_MAX_VAR] = math.radians(t.max_prediction_sigma_deg) ** 2
    cf[kf.CF_GATE] = t.gate_chi2
    cf[kf.CF_GYRO_GAP_S] = t.gyro_max_gap_s
    cf[kf.CF_RESOLVE_VAR] = math.radians(t.resolve_max_sigma_deg) ** 2
    cf[kf.CF_INFLATION2] = t.resolve_prior_inflation ** 2
    cf[kf.CF_MAX_COAST_S] = t.max_coast_s
    ci = np.zeros(kf.N_CI, np.int64)
    ci[kf.CI_GYRO] = int(t.has_gyro)
    ci[kf.CI_RESET_AFTER] = t.reset_after
    ci[kf.CI_LOCK_AFTER] = t.lock_after
    cf.flags.writeable = False
    ci.flags.writeable = False
    return cf, ci


class SunTracker:
    """The tracking estimator of one input stream (a sensor and, optionally, a gyro).

    ``kind`` and ``cfg`` are the stream's sensor kind and configuration (what its decoder
    runs with), ``tracking`` the :class:`TrackingConfig`. Samples must come in stamp order;
    :meth:`reset` forgets everything (a new stream).
    """

    def __init__(self, kind: SensorKind, cfg: Any, tracking: TrackingConfig) -> None:
        """Track samples of ``kind`` decoded with ``cfg``."""
        self.kind = kind
        self.cfg = cfg
        self.tracking = tracking
        self.model = track_model(kind)
        self._cf, self._ci = _pack(tracking)
        self._to_sensor = tracking.gyro_to_sensor()
        self.reset()

    def reset(self) -> None:
        """Start again: no estimate, no gyro history, the bias at its prior."""
        self._sf, self._si, self._p = kf.new_state(float(self._cf[kf.CF_BIAS_P0]))
        self._g_t = np.zeros(0, np.int64)
        self._g_w = np.zeros((0, 3))
        self._dropped = 0
        self.counters = _Counters()

    @property
    def resets(self) -> int:
        """Return how many times the innovation test restarted the filter."""
        return int(self._si[kf.SI_RESETS])

    @property
    def late_gyro(self) -> int:
        """Return how many gyro samples came after a later sensor sample (dropped)."""
        return int(self._si[kf.SI_LATE_GYRO]) + self._dropped

    @property
    def bias_rad_s(self) -> np.ndarray:
        """Return the estimated gyro bias (3,) rad/s in the sensor frame (zero without gyro)."""
        return self._sf[kf.SF_X:kf.SF_X + 3].copy() if self.tracking.has_gyro else np.zeros(3)

    def _add_gyro(self, stamps_ns: Optional[np.ndarray], rates: Optional[np.ndarray]) -> None:
        """Append gyro samples (rates in the gyro frame, rad/s) to the buffer, in order."""
        if stamps_ns is None or len(stamps_ns) == 0:
            return
        t = np.asarray(stamps_ns)
        w = np.asarray(rates, dtype=np.float64)
        if t.ndim != 1 or not np.issubdtype(t.dtype, np.integer):
            raise InputError('gyro_stamps_ns', f'expected (M,) integer stamps, got {t.shape} '
                             f'of {t.dtype}')
        if w.shape != (t.shape[0], 3):
            raise InputError('gyro_rates', f'expected ({t.shape[0]}, 3) rates, got {w.shape}')
        ok = np.isfinite(w).all(axis=1)
        self.counters.bad_gyro += int((~ok).sum())
        w = w[ok] @ self._to_sensor.T
        t = t[ok].astype(np.int64)
        if (self._g_t.shape[0] == 0 and t.shape[0] <= MAX_GYRO_BUFFER
                and (t.shape[0] < 2 or bool(np.all(t[1:] >= t[:-1])))):
            self._g_t, self._g_w = np.ascontiguousarray(t), np.ascontiguousarray(w)
            return                          # the usual case: consumed, then in order
        g_t = np.concatenate([self._g_t, t])
        order = np.argsort(g_t, kind='stable')
        g_w = np.concatenate([self._g_w, w])[order]
        g_t = g_t[order]
        drop = max(g_t.shape[0] - MAX_GYRO_BUFFER, 0)
        self._dropped += drop
        self._g_t = np.ascontiguousarray(g_t[drop:])
        self._g_w = np.ascontiguousarray(g_w[drop:])

    def _codes(self, result: DecodeResult) -> np.ndarray:
        """Return the per-sample measurement codes (filter.M_*)."""
        flags = np.asarray(result.flags, dtype=np.int64)
        bad = flags & _INVALID
        res = self.model.resolvable
        code = np.where(bad == 0, kf.M_VALID, kf.M_NONE)
        if res:
            code = np.where((bad != 0) & (bad & ~res == 0), kf.M_RESOLVABLE, code)
        return code.astype(np.int64)

    def step(self, stamps_ns: np.ndarray, result: DecodeResult, raw: Optional[np.ndarray] = None,
             gyro_stamps_ns: Optional[np.ndarray] = None,
             gyro_rates: Optional[np.ndarray] = None) -> TrackResult:
        """Track N decoded samples (stamp order) after consuming the given gyro samples.

        ``stamps_ns`` (N,) int; ``result`` the memoryless decoder's rows of the samples;
        ``raw`` (N, ...) their raw samples (needed for samples to resolve; None: none is
        resolved); ``gyro_stamps_ns`` (M,) int and ``gyro_rates`` (M, 3) rad/s in the gyro
        frame (``tracking.gyro_frame``): rows with a non-finite rate are dropped (counted).
        """
        st = np.asarray(stamps_ns)
        n = len(result)
        if st.shape != (n,) or not (np.issubdtype(st.dtype, np.integer) or n == 0):
            raise InputError('stamps_ns', f'expected {n} integer stamps (ns), got shape '
                             f'{st.shape} of {st.dtype}')
        self._add_gyro(gyro_stamps_ns, gyro_rates)
        stamps = np.ascontiguousarray(st, dtype=np.int64)
        code = self._codes(result)
        if raw is None:
            code[code == kf.M_RESOLVABLE] = kf.M_UNRESOLVED
        sig, half = self.model.axis_errors(result, self.cfg)
        m_vec = np.ascontiguousarray(result.vector, dtype=np.float64)
        m_sig = np.ascontiguousarray(sig, dtype=np.float64)
        m_half = np.ascontiguousarray(half, dtype=np.float64)
        m_cov = np.full((n, 3), np.nan)
        o_vec, o_sigma = np.empty((n, 3)), np.empty(n)
        o_state = np.empty(n, np.int64)
        o_nis, o_cov, o_age = np.empty(n), np.empty((n, 3)), np.empty(n)
        o_inn = np.empty((n, 2))
        o_x = np.empty((n, 3))
        req = np.empty(5)
        out_vec = np.array(result.vector, dtype=np.float64)
        out_flags = np.array(result.flags, dtype=np.uint32)
        out_sigma = np.array(result.sigma_deg, dtype=np.float64)
        i, gi, resumed = 0, 0, False
        while True:
            i, gi = kf.run(i, resumed, stamps, code, m_vec, m_sig, m_half, m_cov, self._g_t,
                           self._g_w, gi, self._sf, self._si, self._p, self._cf, self._ci,
                           o_vec, o_sigma, o_state, o_nis, o_cov, o_age, o_inn, o_x,
                           req)
            if i >= n:
                break
            self._resolve(i, req, raw, code, m_vec, m_cov, out_vec, out_flags, out_sigma)
            resumed = True
        self._g_t = self._g_t[gi:]
        self._g_w = self._g_w[gi:]
        measurement = replace(result, vector=out_vec, flags=out_flags, sigma_deg=out_sigma)
        return TrackResult(measurement, Filtered(o_vec, o_sigma, o_state, o_nis, o_cov, o_age,
                                                 o_inn, o_x))

    def _resolve(self, i: int, req: np.ndarray, raw: np.ndarray, code: np.ndarray,
                 m_vec: np.ndarray, m_cov: np.ndarray, out_vec: np.ndarray,
                 out_flags: np.ndarray, out_sigma: np.ndarray) -> None:
        """Ask the kind to decode sample ``i`` against the prediction in ``req``."""
        self.counters.requested += 1
        cov = np.array([[req[2], req[3]], [req[3], req[4]]])
        pred = Prediction(req[:2].copy(), cov, self.tracking.resolve_prior_inflation,
                          self.tracking.gate_chi2)
        res = self.model.resolve(raw[i], pred, self.cfg)
        if not res.ok:
            code[i] = kf.M_UNRESOLVED
            return
        self.counters.resolved += 1
        code[i] = kf.M_TRACKED
        m_vec[i] = res.vector
        m_cov[i] = (res.cov_rad2[0, 0], res.cov_rad2[0, 1], res.cov_rad2[1, 1])
        out_vec[i] = res.vector
        out_sigma[i] = res.sigma_deg
        out_flags[i] = (out_flags[i] & np.uint32(~self.model.resolvable & 0xFFFFFFFF)) | _TRACKED
