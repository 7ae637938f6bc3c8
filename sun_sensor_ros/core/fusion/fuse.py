# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""One body-frame sun vector from every sensor's latest sample, with exclusion of faults.

Per fused stamp ``t`` (:meth:`FusionCore.fuse`):

1. Each sensor's latest valid sample is turned into the body frame by its mounting and
   brought to ``t`` (:mod:`sun_sensor_ros.core.fusion.align`: carried by the gyro when
   rates cover the interval, its sigma grown by the gyro's random walk; else used only
   within ``time_tolerance_s``). Its per-axis variance is ``(sigma_deg^2 +
   sigma_floor_deg^2) / 2`` (a kind's ``sigma_deg`` is the total of two axes).
2. The fused direction is the normalised inverse-variance weighted sum of the members'
   unit vectors (the maximum-likelihood direction of isotropic small errors); its per-axis
   variance ``1 / sum(1 / var_i)``, its covariance that times ``I - f f^T``.
3. Consistency: each member against the fusion of the others (leave one out), the squared
   angle over the sum of the two variances, a chi-square of 2 dof; the worst above the gate
   (``gate_probability``) is excluded and the test repeated. The last fused vector carried
   by the gyro to ``t`` (when it is younger than ``prior_max_age_s``) takes part as a
   member of the test only, never of the output: it names the faulty one of two sensors
   that disagree (a bias or a stuck reading from the sample it starts), and one sensor
   that leaves its own carried past is excluded for it (the output is then the carried
   past, state 'propagated', until ``prior_max_age_s`` after the last sensor-confirmed
   output). Two sensors left that disagree with no third to say which is wrong: both
   are kept, named suspect, and the fused sigma grown to cover their disagreement (state
   'inconsistent', WARN); so are excluded sensors when nothing else is left, with the
   sigma grown by their last disagreement.
4. With rates, a sensor whose sample leaves its own oldest sample of ``track_window_s``
   carried by the gyro is excluded too (stuck: each step may be below its sigma, the
   window is not), and is never used alone then; so is one whose reading has repeated bit
   for bit while the gyro turned the body by more than half its sigma (frozen telemetry:
   a noisy reading never repeats exactly).
5. An excluded sensor stays out until it agrees with the fused output (the same test)
   ``rejoin_samples`` fused samples in a row.
"""

from dataclasses import dataclass, field
import math
from typing import Dict, List, Optional, Tuple

import numpy as np

from sun_sensor_ros.core.fusion.align import RateBuffer
from sun_sensor_ros.core.fusion.config import FusionConfig

__all__ = ['FusedSample', 'FusionCore', 'STATES']

#: Fused states: ok (level OK); inconsistent and propagated (WARN); no_sun and no_sensor
#: (ERROR, invalid).
STATES = ('ok', 'inconsistent', 'propagated', 'no_sun', 'no_sensor')
_PRIOR = '(prior)'


@dataclass(frozen=True)
class FusedSample:
    """One fused output.

    Attributes:
        stamp_ns: the fused stamp.
        vector: (3,) body-frame sun unit vector; NaN when not valid.
        sigma_deg: total 1-sigma angle error (deg), as the kinds report it; NaN if invalid.
        covariance: (3, 3) covariance of the unit vector (rad^2, tangent plane).
        state: one of :data:`STATES`.
        contributors: names of the sensors the vector is made of.
        excluded: names of the sensors left out for disagreeing.
        suspects: names of two disagreeing sensors neither of which could be excluded.
        propagated: names of the contributors carried to the stamp by the gyro.
        residuals_deg: angle (deg) of each sensor with a sample at the stamp from the vector.

    """

    stamp_ns: int
    vector: np.ndarray
    sigma_deg: float
    covariance: np.ndarray
    state: str
    contributors: Tuple[str, ...] = ()
    excluded: Tuple[str, ...] = ()
    suspects: Tuple[str, ...] = ()
    propagated: Tuple[str, ...] = ()
    residuals_deg: Dict[str, float] = field(default_factory=dict)

    @property
    def valid(self) -> bool:
        """Return True when the vector is usable (state ok or inconsistent)."""
        return self.state in ('ok', 'inconsistent', 'propagated')

    @property
    def level(self) -> int:
        """Return the status level: 0 OK, 1 WARN, 2 ERROR."""
        return {'ok': 0, 'inconsistent': 1, 'propagated': 1}.get(self.state, 2)


@dataclass
class _Latest:
    stamp_ns: int
    body: np.ndarray          # unit vector, body frame; NaN when the sample is invalid
    var: float                # per-axis variance (rad^2)
    no_sun: bool


@dataclass
class _Member:
    name: str
    b: np.ndarray
    var: float
    carried: bool


def _mean(members: List[_Member]) -> Tuple[np.ndarray, float]:
    w = np.array([1.0 / m.var for m in members])
    v = np.sum([wi * m.b for wi, m in zip(w, members)], axis=0)
    return v / np.linalg.norm(v), 1.0 / float(np.sum(w))


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    return math.atan2(float(np.linalg.norm(np.cross(a, b))), float(a @ b))


class FusionCore:
    """The fusion of a :class:`FusionConfig`'s sensors (samples in, fused samples out)."""

    def __init__(self, cfg: FusionConfig) -> None:
        """Fuse the sensors of ``cfg``."""
        self.cfg = cfg
        self._mount = {s.name: (s.matrix, math.radians(s.sigma_floor_deg) ** 2 / 2.0)
                       for s in cfg.sensors}
        self._latest: Dict[str, _Latest] = {}
        # name -> [fused samples in a row it agreed with, its largest disagreement (rad),
        # (stamp, vector) of its first agreeing sample or None]
        self._excluded: Dict[str, list] = {}
        self._last_confirmed_ns = 0
        self._track: Dict[str, List[Tuple[int, np.ndarray, float]]] = {}
        self.rates = RateBuffer(keep_s=max(5.0, 2.0 * cfg.max_propagation_s,
                                           cfg.track_window_s + 1.0))
        self._last: Optional[FusedSample] = None

    def reset(self) -> None:
        """Forget every sample, rate, exclusion and the last fused vector."""
        self.__init__(self.cfg)

    def add_sample(self, name: str, stamp_ns: int, vector: np.ndarray, sigma_deg: float,
                   no_sun: bool = False) -> None:
        """Record sensor ``name``'s sample: sensor-frame ``vector`` (NaN: invalid) and sigma.

        Raises KeyError for a sensor the configuration does not name.
        """
        rot, floor_var = self._mount[name]
        v = np.asarray(vector, dtype=np.float64).reshape(3)
        norm = float(np.linalg.norm(v))
        sig = math.radians(float(sigma_deg)) if sigma_deg is not None else math.nan
        ok = math.isfinite(norm) and norm > 0.0 and math.isfinite(sig) and sig > 0.0
        body = rot @ (v / norm) if ok else np.full(3, np.nan)
        var = sig * sig / 2.0 + floor_var if ok else math.nan
        prev = self._latest.get(name)
        if not ok and prev is not None and np.isfinite(prev.body[0]) and \
                int(stamp_ns) < prev.stamp_ns:
            return      # an older invalid sample does not hide a newer valid one
        self._latest[name] = _Latest(int(stamp_ns), body, var, bool(no_sun) and not ok)
        track = self._track.setdefault(name, [])
        if ok:
            track.append((int(stamp_ns), body, var))
            window_ns = int(self.cfg.track_window_s * 1e9)
            while track and track[0][0] < int(stamp_ns) - window_ns:
                track.pop(0)
        else:
            track.clear()       # a track is consecutive valid samples

    def add_rate(self, stamp_ns: int, w_body_rad_s: np.ndarray) -> None:
        """Record a body rate (3,) rad/s (an Imu's angular_velocity in the body frame)."""
        self.rates.add(stamp_ns, w_body_rad_s)

    def _bring(self, body: np.ndarray, var: float, t0: int, t: int
               ) -> Optional[Tuple[np.ndarray, float, bool]]:
        """Return (vector, variance, carried) of a direction at ``t0`` brought to ``t``."""
        dt_s = abs(t - t0) * 1e-9
        if dt_s <= self.cfg.time_tolerance_s and not len(self.rates):
            return body, var, False
        gap_ns = int(self.cfg.rate_max_age_s * 1e9)
        if dt_s <= self.cfg.max_propagation_s and self.rates.covers(t0, t, gap_ns):
            grow = math.radians(self.cfg.gyro_noise_deg_s) ** 2 * dt_s
            return self.rates.carry(body, t0, t), var + grow, t0 != t
        if dt_s <= self.cfg.time_tolerance_s:
            return body, var, False
        return None

    def _members(self, t: int) -> List[_Member]:
        out = []
        for name in self.cfg.names:
            s = self._latest.get(name)
            if s is None or not np.isfinite(s.body[0]):
                continue
            got = self._bring(s.body, s.var, s.stamp_ns, t)
            if got is not None:
                out.append(_Member(name, *got))
        return out

    def _prior(self, t: int) -> Optional[_Member]:
        last = self._last
        if last is None or not last.valid or not len(self.rates):
            return None
        if abs(t - self._last_confirmed_ns) * 1e-9 > self.cfg.prior_max_age_s:
            return None
        var = math.radians(last.sigma_deg) ** 2 / 2.0
        gap_ns = int(self.cfg.rate_max_age_s * 1e9)
        if not self.rates.covers(last.stamp_ns, t, gap_ns):
            return None
        grow = math.radians(self.cfg.gyro_noise_deg_s) ** 2 * abs(t - last.stamp_ns) * 1e-9
        return _Member(_PRIOR, self.rates.carry(last.vector, last.stamp_ns, t), var + grow,
                       True)

    def _off_track(self, m: _Member, t: int, gate: float) -> bool:
        """Return True when ``m`` left its own oldest sample of the window carried by the gyro.

        (A stuck sensor: the turning body moves its true direction away from the repeated
        one by the rate times the window, however small each step is against its sigma.)
        """
        track = self._track.get(m.name) or []
        gap_ns = int(self.cfg.rate_max_age_s * 1e9)
        if len(track) < 2 or not len(self.rates):
            return False
        t2, b2, var2 = track[-1]
        k = len(track) - 1
        while k > 0 and np.array_equal(track[k - 1][1], b2):
            k -= 1
        t1 = track[k][0]
        if t1 != t2 and self.rates.covers(t1, t2, gap_ns):
            # frozen: the same bits since t1 while the body turned by more than half a
            # sigma (a noisy reading never repeats exactly)
            if _angle(self.rates.carry(b2, t1, t2), b2) > 0.5 * math.sqrt(var2):
                return True
        if not self.rates.covers(track[0][0], t, gap_ns):
            return False
        t0, b0, var0 = track[0]
        grow = math.radians(self.cfg.gyro_noise_deg_s) ** 2 * abs(t - t0) * 1e-9
        past = self.rates.carry(b0, t0, t)
        return _angle(m.b, past) ** 2 / (m.var + var0 + grow) > gate

    def _z2(self, m: _Member, others: List[_Member]) -> float:
        f, var = _mean(others)
        return _angle(m.b, f) ** 2 / (m.var + var)

    def fuse(self, stamp_ns: int) -> FusedSample:
        """Return the fused sample at ``stamp_ns`` (see the module docstring)."""
        t = int(stamp_ns)
        gate = self.cfg.gate_chi2
        members = self._members(t)
        prior = self._prior(t)
        newly: List[str] = []
        for m in members:
            if m.name not in self._excluded and self._off_track(m, t, gate):
                newly.append(m.name)
                self._excluded[m.name] = [0, 0.0, None]
        tested = [m for m in members if m.name not in self._excluded]
        if prior is not None:
            tested.append(prior)
        tie = False
        while len(tested) >= 2:
            z2 = [self._z2(m, [o for o in tested if o is not m]) for m in tested]
            worst = int(np.argmax(z2))
            if z2[worst] <= gate:
                break
            if len(tested) == 2 and prior is None:
                tie = True
                break
            if len(tested) == 2:        # one sensor against its own carried past: the past
                worst = 0 if tested[1] is prior else 1
            gone = tested.pop(worst)
            if gone.name != _PRIOR:
                newly.append(gone.name)
                self._excluded[gone.name] = [0, 0.0, None]
        used = [m for m in tested if m.name != _PRIOR]
        suspects: Tuple[str, ...] = ()
        state = 'ok'
        if used:
            f, var = _mean(used)
            if tie:
                a, b = tested
                var += _angle(a.b, b.b) ** 2 / 2.0     # cover the disagreement
                suspects, state = tuple(m.name for m in tested), 'inconsistent'
            self._last_confirmed_ns = t
        elif tested:                    # the prior alone: carried by the gyro
            f, var, state = tested[0].b, tested[0].var, 'propagated'
        else:
            out_of = [m for m in members if m.name in self._excluded
                      and not self._off_track(m, t, gate)]
            if not out_of:
                self._last = self._invalid(t, members)
                return self._last
            # nothing but excluded sensors: theirs, with their last disagreement as sigma
            f, var = _mean(out_of)
            var += max(self._excluded[m.name][1] for m in out_of) ** 2 / 2.0
            suspects, state, used = tuple(m.name for m in out_of), 'inconsistent', out_of
        if state != 'inconsistent' or tie:   # never judged against their own output
            self._update_excluded(members, f, var, gate, newly)
        out = FusedSample(t, f, math.degrees(math.sqrt(2.0 * var)),
                          var * (np.eye(3) - np.outer(f, f)), state,
                          tuple(m.name for m in used), tuple(sorted(self._excluded)),
                          suspects, tuple(m.name for m in used if m.carried),
                          {m.name: math.degrees(_angle(m.b, f)) for m in members})
        self._last = out
        return out

    def _update_excluded(self, members: List[_Member], f: np.ndarray, var: float,
                         gate: float, newly: List[str]) -> None:
        """Count the excluded sensors' agreements with the output; rejoin after enough.

        With rates, an agreeing sensor must also follow its own sample at the start of
        the agreements carried by the gyro (a stuck sensor that the turning sun crosses
        agrees with a coarse output for a moment, never with its own past).
        """
        gap_ns = int(self.cfg.rate_max_age_s * 1e9)
        for m in members:
            entry = self._excluded.get(m.name)
            if entry is None:
                continue
            angle = _angle(m.b, f)
            entry[1] = max(angle, entry[1])
            if m.name in newly:
                continue
            t = self._latest[m.name].stamp_ns
            agrees = angle ** 2 / (m.var + var) <= gate and not self._off_track(m, t, gate)
            if agrees and entry[2] is not None and self.rates.covers(entry[2][0], t, gap_ns):
                past = self.rates.carry(entry[2][1], entry[2][0], t)
                agrees = _angle(m.b, past) ** 2 / (2.0 * m.var) <= gate
            if not agrees:
                entry[0], entry[2] = 0, None
                continue
            if entry[2] is None:
                entry[2] = (t, m.b)
            entry[0] += 1
            if entry[0] >= self.cfg.rejoin_samples:
                del self._excluded[m.name]

    def _invalid(self, t: int, members: List[_Member]) -> FusedSample:
        latest = [self._latest.get(n) for n in self.cfg.names]
        no_sun = any(s is not None and s.no_sun for s in latest) and not members
        return FusedSample(t, np.full(3, np.nan), math.nan, np.full((3, 3), np.nan),
                           'no_sun' if no_sun else 'no_sensor',
                           excluded=tuple(sorted(self._excluded)))
