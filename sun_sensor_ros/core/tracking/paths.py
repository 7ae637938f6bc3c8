# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Simulated paths for the tracker's tests and bench: truth, gyro rates, the kinds' samples.

A :class:`Path` is the sun direction in the sensor frame over time, from legs in per-axis
angles (``alpha_x``, ``alpha_y``, deg) traversed at given speeds, the corners rounded by a
moving average over ``smooth_s``; the body rate that turns the sun this way is
``w = (ds/dt) x s`` (no roll about the sun line), computed on a grid ``oversample`` times
finer than the samples. :func:`gyro_samples` reads it like an integrating gyro (the mean
rate over the interval ending at each stamp) plus a bias and white noise;
:func:`sensor_samples` runs the kind's simulator (its eclipse: the source scaled to 0) and
its memoryless decoder, as the node would. :func:`raster` builds the sweeps that cross a
whole field.
"""

from dataclasses import dataclass, replace
import math
from typing import Any, Optional, Sequence, Tuple

import numpy as np

from sun_sensor_ros.core.frames import angles_to_vector
from sun_sensor_ros.core.kind import SensorKind
from sun_sensor_ros.core.parts import part, SIMULATION
from sun_sensor_ros.core.result import DecodeResult

__all__ = ['Leg', 'Path', 'gyro_samples', 'make_path', 'raster', 'sensor_samples']

Leg = Tuple[Tuple[float, float], float]   # ((alpha_x, alpha_y) deg to go to, speed deg/s)


@dataclass(frozen=True)
class Path:
    """Truth along a path, one row per sensor sample.

    ``stamps_ns`` (N,) int; ``sun`` (N, 3) unit vectors; ``angles_deg`` (N, 2); ``visible``
    (N,) False in an eclipse; ``fine_t_s`` (M,), ``fine_rate`` (M, 3) the body rate (rad/s,
    sensor frame) on the finer grid (for gyro samples at any rate).
    """

    stamps_ns: np.ndarray
    sun: np.ndarray
    angles_deg: np.ndarray
    visible: np.ndarray
    fine_t_s: np.ndarray
    fine_rate: np.ndarray

    def __len__(self) -> int:
        """Return the number of samples N."""
        return int(self.stamps_ns.shape[0])

    @property
    def t_s(self) -> np.ndarray:
        """Return the sample times (N,) in s."""
        return self.stamps_ns * 1e-9

    def eclipsed(self, start_s: float, end_s: float) -> 'Path':
        """Return the path with the sun dark from ``start_s`` to ``end_s``."""
        t = self.t_s
        return replace(self, visible=self.visible & ~((t >= start_s) & (t < end_s)))


def _polyline(start: Tuple[float, float], legs: Sequence[Leg], dt: float
              ) -> np.ndarray:
    """Positions (M, 2) deg every ``dt`` s along the legs at their speeds."""
    pts = [np.asarray(start, dtype=np.float64)[None]]
    here = np.asarray(start, dtype=np.float64)
    for (target, speed) in legs:
        to = np.asarray(target, dtype=np.float64)
        length = float(np.hypot(*(to - here)))
        steps = max(int(round(length / (speed * dt))), 1)
        f = np.arange(1, steps + 1)[:, None] / steps
        pts.append(here + f * (to - here))
        here = to
    return np.concatenate(pts)


def make_path(start_deg: Tuple[float, float], legs: Sequence[Leg], rate_hz: float = 100.0,
              smooth_s: float = 1.0, oversample: int = 10, hold_s: float = 0.0) -> Path:
    """Return the :class:`Path` from ``start_deg`` along ``legs`` sampled at ``rate_hz``.

    ``hold_s`` holds still at both ends (the moving average then starts and ends at rest).
    """
    dt = 1.0 / (rate_hz * oversample)
    hold = np.zeros((int(round(hold_s / dt)), 2))
    pos = _polyline(start_deg, legs, dt)
    pos = np.concatenate([hold + pos[0], pos, hold + pos[-1]])
    width = max(int(round(smooth_s / dt)), 1)
    if width > 1:
        pad = np.concatenate([np.repeat(pos[:1], width, 0), pos, np.repeat(pos[-1:], width, 0)])
        kernel = np.ones(width) / width
        pos = np.stack([np.convolve(pad[:, k], kernel, mode='same') for k in range(2)],
                       -1)[width:-width]
    t = np.arange(pos.shape[0]) * dt
    s = angles_to_vector(*np.radians(pos).T)
    ds = np.gradient(s, dt, axis=0)
    w = np.cross(ds, s)
    idx = np.arange(0, pos.shape[0], oversample)
    stamps = np.round(t[idx] * 1e9).astype(np.int64)
    return Path(stamps, s[idx], pos[idx], np.ones(idx.size, bool), t, w)


def raster(half_deg: float, spacing_deg: float, speed_deg_s: float = 0.5,
           rate_hz: float = 100.0, axis: str = 'x', smooth_s: float = 1.0,
           centre_deg: Tuple[float, float] = (0.0, 0.0), turn_deg: float = 0.0) -> Path:
    """Return back-and-forth sweeps along ``axis`` over the square ``+-half_deg`` per axis.

    The path starts at ``centre_deg`` and goes to the first corner; the lines are
    ``spacing_deg`` apart, at ``speed_deg_s``, about ``centre_deg``; the
    pattern is turned by ``turn_deg`` about the centre (45: diagonal lines, along which
    both angles change, over the square's inscribed diamond and beyond its corners).
    """
    cx, cy = centre_deg
    offs = np.arange(-half_deg, half_deg + 1e-9, spacing_deg)
    pts = []
    for k, o in enumerate(offs):
        a, b = (-half_deg, half_deg) if k % 2 == 0 else (half_deg, -half_deg)
        pts += [(a, o), (b, o)] if axis == 'x' else [(o, a), (o, b)]
    c, sn = math.cos(math.radians(turn_deg)), math.sin(math.radians(turn_deg))
    pts = [(cx + c * p[0] - sn * p[1], cy + sn * p[0] + c * p[1]) for p in pts]
    # from the centre to the first corner first: the filter acquires where the memoryless
    # decoder sees both axes, as a sensor that has been tracking would
    legs = [(p, speed_deg_s) for p in pts]
    return make_path((cx, cy), legs, rate_hz, smooth_s, hold_s=smooth_s)


def gyro_samples(path: Path, noise_deg_s_rt_hz: float, bias_deg_s: Sequence[float],
                 rng: np.random.Generator, rate_hz: Optional[float] = None,
                 to_frame: Optional[np.ndarray] = None) -> Tuple[np.ndarray, np.ndarray]:
    """Return gyro samples ``(stamps_ns (M,), rates (M, 3) rad/s)`` along ``path``.

    Each rate is the mean body rate over the interval ending at its stamp (an integrating
    gyro), plus ``bias_deg_s`` (3,) and white noise of density ``noise_deg_s_rt_hz``. The
    stamps are the path's (``rate_hz`` None) or every ``1 / rate_hz`` s. ``to_frame``
    (3, 3) turns the sensor-frame rates into the gyro's frame (the mounting matrix for a
    body-frame gyro).
    """
    t_fine = path.fine_t_s
    dt_fine = t_fine[1] - t_fine[0]
    if rate_hz is None:
        stamps = path.stamps_ns
    else:
        stamps = np.round(np.arange(0.0, t_fine[-1] + 1e-12, 1.0 / rate_hz) * 1e9).astype(
            np.int64)
    # the rate's integral on the fine grid, read at the stamps: its differences are the
    # interval means
    mid = 0.5 * (path.fine_rate[1:] + path.fine_rate[:-1]) * dt_fine
    cum = np.concatenate([np.zeros((1, 3)), np.cumsum(mid, 0)])
    ts = stamps * 1e-9
    ang = np.stack([np.interp(ts, t_fine, cum[:, k]) for k in range(3)], -1)
    mean = np.empty_like(ang)
    mean[0] = path.fine_rate[0]
    dts = np.full(ts.shape, 1.0 / rate_hz if rate_hz else dt_fine)
    if ts.size > 1:
        dts[1:] = np.diff(ts)
        dts[0] = dts[1]
        mean[1:] = np.diff(ang, axis=0) / dts[1:, None]
    sigma = math.radians(noise_deg_s_rt_hz) / np.sqrt(dts)
    rates = mean + np.radians(np.asarray(bias_deg_s, dtype=np.float64))[None] \
        + rng.normal(0.0, 1.0, mean.shape) * sigma[:, None]
    if to_frame is not None:
        rates = rates @ np.asarray(to_frame, dtype=np.float64).T
    return stamps, rates


def sensor_samples(kind: SensorKind, cfg: Any, path: Path, rng: np.random.Generator,
                   **sim_overrides: Any) -> Tuple[np.ndarray, DecodeResult]:
    """Return the kind's raw samples along ``path`` and its memoryless decoder's result.

    The simulator is the kind's simulation part at ``sim_params(cfg, **sim_overrides)``
    (the configuration's noise, ADC and source), dark where the path is eclipsed; the
    decoder gets the stamps.
    """
    sim = part(kind, SIMULATION)
    params = sim.sim_params(cfg, **sim_overrides)
    raw = sim.simulate(path.sun, params, rng)
    dark = ~path.visible
    if dark.any():
        raw[dark] = sim.simulate(path.sun[dark], sim.sim_scaled(params, 0.0), rng)
    return raw, kind.decoder(cfg).decode(raw, path.stamps_ns)
