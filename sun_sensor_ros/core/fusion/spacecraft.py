# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""A simulated tumbling spacecraft with several sun sensors on its faces (ROS-free).

The body turns at ``rate_deg_s`` about an axis that itself circles the body's +Z at
``precession_deg_s`` and nods ``nod_deg`` about ``mean_tilt_deg`` off it (by default
from 10 to 170 deg, so the sun crosses every face); the orbit (circular,
``orbit_period_s``, the sun ``beta_deg`` off its plane) carries the Earth round the
spacecraft and puts it in eclipse where the Earth disc hides the sun. Each sensor
(:class:`MountedSensor`, any registered kind, mounted by ``rpy_deg``) sees the sun and,
for the CSS, the Earth's albedo through its kind's own simulator and is decoded by its
kind's decoder (the CSS given the Earth direction when ``earth_known``). The gyro
measures the body rate with the random walk ``gyro_noise_deg_s``.

:func:`default_sensors` is the spacecraft of the issue: six CSS faces at 1 % noise, the
quadrant on +X, the array on +Y.
"""

from dataclasses import dataclass, field
import math
from typing import Any, Dict, Mapping, Optional, Sequence, Tuple

import numpy as np

from sun_sensor_ros.core.fusion.align import rotate
from sun_sensor_ros.core.parts import part, SIMULATION
from sun_sensor_ros.core.rates import mounting_matrix
from sun_sensor_ros.core.registry import get_kind
from sun_sensor_ros.core.result import DecodeResult

__all__ = ['MountedSensor', 'Trajectory', 'default_sensors', 'simulate_sensors', 'tumble',
           'fuse_run', 'with_fault']

# Earth radius over the orbit radius at 500 km: the Earth disc's half-angle is its asin.
_EARTH_RATIO = 6371.0 / 6871.0


@dataclass(frozen=True)
class MountedSensor:
    """One sensor on the spacecraft: its name, kind, mounting and simulator overrides."""

    name: str
    kind: str
    rpy_deg: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    sim: Mapping[str, Any] = field(default_factory=dict)
    albedo: bool = False

    @property
    def matrix(self) -> np.ndarray:
        """Return R (3, 3): body = R sensor."""
        return mounting_matrix(self.rpy_deg)


def default_sensors(albedo: float = 0.3) -> Tuple[MountedSensor, ...]:
    """Return six CSS faces (1 % noise, Earth albedo ``albedo``), a quadrant and an array.

    The quadrant looks along +X (pitch 90 deg), the array along +Y (roll -90 deg).
    """
    return (MountedSensor('css', 'css', sim={'earth_albedo': float(albedo)}, albedo=True),
            MountedSensor('quadrant', 'quadrant', (0.0, 90.0, 0.0)),
            MountedSensor('array', 'array', (-90.0, 0.0, 0.0)))


@dataclass(frozen=True)
class Trajectory:
    """Truth of a simulated run (body frame).

    Attributes:
        t_s: (n,) times.
        sun: (n, 3) sun unit vectors.
        earth: (n, 3) unit vectors to the Earth's centre.
        lit: (n,) False in eclipse.
        w_true: (n, 3) body rates (rad/s).
        w_gyro: (n, 3) the gyro's measured rates (rad/s).

    """

    t_s: np.ndarray
    sun: np.ndarray
    earth: np.ndarray
    lit: np.ndarray
    w_true: np.ndarray
    w_gyro: np.ndarray

    @property
    def stamps_ns(self) -> np.ndarray:
        """Return the stamps (n,) int64 ns."""
        return np.round(self.t_s * 1e9).astype(np.int64)


def tumble(n: int, rate_hz: float = 10.0, rate_deg_s: float = 6.0,
           precession_deg_s: float = 1.3, orbit_period_s: float = 5700.0,
           beta_deg: float = 20.0, orbit_phase_deg: float = 0.0,
           gyro_noise_deg_s: float = 0.01, seed: int = 0, mean_tilt_deg: float = 90.0,
           nod_deg: float = 80.0, sun_start: Optional[Sequence[float]] = None) -> Trajectory:
    """Return ``n`` samples at ``rate_hz`` of a tumbling spacecraft in orbit (see module).

    The rate axis nods ``mean_tilt_deg +- nod_deg`` off +Z; ``sun_start`` (3,) is where
    the sun is in the body at the start (default: its inertial direction).
    """
    rng = np.random.default_rng(seed)
    dt = 1.0 / float(rate_hz)
    t = np.arange(n) * dt
    # the axis circles +Z and nods between 10 and 170 deg from it (incommensurate rates)
    ph = np.radians(precession_deg_s) * t
    tilt = np.radians(mean_tilt_deg + nod_deg * np.sin(np.radians(0.77 * precession_deg_s) * t))
    axis = np.column_stack([np.sin(tilt) * np.cos(ph), np.sin(tilt) * np.sin(ph),
                            np.cos(tilt)])
    w = math.radians(rate_deg_s) * axis
    b = math.radians(beta_deg)
    sun_i = np.array([math.cos(b), 0.0, math.sin(b)])     # orbit plane: x, y
    nu = math.radians(orbit_phase_deg) + 2.0 * math.pi * t / float(orbit_period_s)
    earth_i = -np.column_stack([np.cos(nu), np.sin(nu), np.zeros(n)])  # nadir
    c = np.eye(3)                       # body from inertial
    if sun_start is not None:
        to = np.asarray(sun_start, dtype=np.float64) / np.linalg.norm(sun_start)
        ax = np.cross(sun_i, to)
        rv = ax / max(np.linalg.norm(ax), 1e-300) * math.acos(np.clip(sun_i @ to, -1, 1))
        c = np.column_stack([rotate(c[:, j], rv) for j in range(3)])
    sun = np.empty((n, 3))
    earth = np.empty((n, 3))
    for k in range(n):
        if k:
            rv = -0.5 * (w[k] + w[k - 1]) * dt
            c = np.column_stack([rotate(c[:, j], rv) for j in range(3)])
        sun[k] = c @ sun_i
        earth[k] = c @ earth_i[k]
    hidden = np.degrees(np.arccos(np.clip(np.sum(sun * earth, axis=1), -1.0, 1.0)))
    lit = hidden > math.degrees(math.asin(_EARTH_RATIO))
    sigma_w = math.radians(gyro_noise_deg_s) / math.sqrt(dt)
    return Trajectory(t, sun, earth, lit, w, w + rng.normal(0.0, sigma_w, w.shape))


def simulate_sensors(traj: Trajectory, sensors: Sequence[MountedSensor],
                     rng: np.random.Generator, earth_known: bool = True,
                     configs: Optional[Mapping[str, Any]] = None) -> Dict[str, DecodeResult]:
    """Return each sensor's decoded samples (sensor frame) along ``traj``, by name.

    ``configs`` maps names to kind configurations (default: each kind's shipped values).
    """
    out: Dict[str, DecodeResult] = {}
    for s in sensors:
        kind = get_kind(s.kind)
        cfg = (configs or {}).get(s.name) or kind.config({})
        rot = s.matrix
        sun_s = traj.sun @ rot          # rows: R^T s
        earth_s = traj.earth @ rot
        sim = part(kind, SIMULATION)
        params = sim.sim_params(cfg, **dict(s.sim))
        dark = sim.sim_scaled(params, 0.0)
        raw = None
        for lit in (True, False):
            sel = traj.lit == lit
            if not sel.any():
                continue
            p = params if lit else dark
            if s.albedo:    # a simulator that takes the Earth per sample (the css kind)
                got = sim.simulate(sun_s[sel], p, rng, earth=earth_s[sel])
            else:
                got = sim.simulate(sun_s[sel], p, rng)
            if raw is None:
                raw = np.zeros((len(traj.t_s),) + got.shape[1:])
            raw[sel] = got
        dec = kind.decoder(cfg)
        if s.albedo and earth_known:
            out[s.name] = dec.decode(raw, traj.stamps_ns, earth=earth_s)
        else:
            out[s.name] = dec.decode(raw, traj.stamps_ns)
    return out


def with_fault(res: DecodeResult, fault: str, start: int, bias_deg: float = 5.0
               ) -> DecodeResult:
    """Return ``res`` with a fault from sample ``start`` on: 'bias' or 'stuck'.

    'bias': every valid vector turned by ``bias_deg`` (about an axis perpendicular to it);
    'stuck': the last valid vector before ``start`` repeated, valid, with its sigma.
    """
    vec, sig, flags = res.vector.copy(), res.sigma_deg.copy(), res.flags.copy()
    if fault == 'bias':
        for k in range(start, len(vec)):
            if np.isfinite(vec[k, 0]):
                perp = np.cross(vec[k], [0.0, 0.0, 1.0] if abs(vec[k, 2]) < 0.9
                                else [1.0, 0.0, 0.0])
                vec[k] = rotate(vec[k], perp / np.linalg.norm(perp) * math.radians(bias_deg))
    elif fault == 'stuck':
        before = np.flatnonzero(np.isfinite(vec[:start, 0]))
        if not len(before):
            raise ValueError('stuck: no valid sample before the start to repeat')
        k0 = before[-1]
        vec[start:], sig[start:], flags[start:] = vec[k0], sig[k0], flags[k0]
    else:
        raise ValueError(f"fault '{fault}' is not one of bias, stuck")
    return DecodeResult(vec, flags, sig, dict(res.extras))


def fuse_run(core: Any, traj: Trajectory, results: Mapping[str, DecodeResult],
             gyro: bool = True) -> list:
    """Feed a run to a :class:`~sun_sensor_ros.core.fusion.FusionCore`; fuse per step.

    Every step the gyro rate (``gyro``), then each sensor's sample, then one fused sample
    at the step's stamp. Returns the fused samples.
    """
    from sun_sensor_ros.core.flags import Flag
    stamps = traj.stamps_ns
    out = []
    for k, t in enumerate(stamps):
        if gyro:
            core.add_rate(int(t), traj.w_gyro[k])
        for name, r in results.items():
            core.add_sample(name, int(t), r.vector[k], r.sigma_deg[k],
                            bool(r.flags[k] & Flag.NO_SUN))
        out.append(core.fuse(int(t)))
    return out
