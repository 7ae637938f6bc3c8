# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Physics simulator of the HORYU-IV quadrant-photodiode pinhole sun sensor.

Signal chain for each sample (every effect switchable through :class:`QuadrantSimParams`):

1. The source is a uniform disc of angular diameter ``source_diameter_deg`` around the sun
   vector (:mod:`sun_sensor_ros.core.source`); each quadrature direction ``d`` is a point
   source. Directions with ``d_z <= 0`` (sun behind the face) give no light.
2. The detector frame is rotated by ``rotation_about_boresight_deg`` about +Z relative to
   the sensor frame (and, with ``mirror_axis_deg`` set, mirrored about the detector-plane
   axis at that angle: a detector mounted upside down); in it the spot centre is
   ``pinhole_offset_mm - (h + height_error_mm) * (d_x, d_y) / d_z``.
3. Element signal = ``intensity_v * cos(theta) * area_i / (pi r^2)`` with exact disc /
   square overlap areas (gaps included), ``cos(theta) = d_z`` when ``cosine_factor``.
   ``intensity_v`` is the signal of the whole unobstructed spot at normal incidence.
4. ``s_i = channel_gain_i * signal_i + albedo_v`` (diffuse light adds equally to all).
5. Saturation at ``saturation_v``: the output is clipped and the excess
   ``s_i - saturation_v`` leaks ``crosstalk_k / 2`` into each of the two neighbours (A:
   B, D; B: A, C; C: B, D; D: A, C); the rest is lost; the neighbours clip too.
6. The front end (:func:`~sun_sensor_ros.core.frontend.front_end_output`): the reading is
   ``dark_offset_v + polarity * s_i`` (``polarity`` -1: an inverting stage, ``dark_offset_v``
   its reference level) in raw column ``channel_map[i]``, plus Gaussian noise
   ``noise_sigma_v`` (per channel, independent), then the ADC: codes ``round(v / lsb)``
   clipped to ``[0, 2^bits - 1]`` with ``lsb = full_scale_v / (2^bits - 1)``, returned in
   the raw unit (``adc_bits`` 0: analog).
"""

from dataclasses import dataclass, replace
from functools import lru_cache
import math
from typing import Any, Optional, Tuple

import numpy as np

from sun_sensor_ros.core.albedo import earth_directions, earth_phase
from sun_sensor_ros.core.four_channel.parts import FourChannelSimulation
from sun_sensor_ros.core.frontend import front_end_output
from sun_sensor_ros.core.quadrant.config import QuadrantConfig
from sun_sensor_ros.core.quadrant.geometry import quadrant_areas
from sun_sensor_ros.core.source import source_directions

__all__ = [
    'QuadrantSimParams',
    'Simulation',
    'apply_saturation',
    'lit_area_fraction',
    'quadrant_crb_deg',
    'simulate_quadrant',
]


def lit_area_fraction(pinhole_diameter_mm: float, element_size_mm: float,
                      gap_mm: float) -> float:
    """Fraction of the spot area falling on the four elements at normal incidence."""
    r = 0.5 * pinhole_diameter_mm
    a = quadrant_areas(np.zeros((1, 2)), r, element_size_mm, gap_mm)
    return float(a.sum() / (math.pi * r * r))


@lru_cache(maxsize=1)
def _nominal_intensity_v() -> float:
    """Intensity (V) of a four-channel sum of 2.0 V at normal incidence, nominal geometry."""
    return 2.0 / lit_area_fraction(1.0, 1.45, 0.1)


@dataclass(frozen=True)
class QuadrantSimParams:
    """Simulator parameters; the defaults are the nominal HORYU-IV sensor, point source.

    Lengths in mm, angles in deg, signals in V. Channel tuples are [A, B, C, D].
    ``source_order`` (n_radial, n_angular) of (0, 0) selects a rule from the diameter.
    ``intensity_v`` None (the default) is the nominal sensor's: a four-channel sum of
    2.0 V at normal incidence (resolved on construction; the areas are computed then, not
    at import).
    """

    pinhole_diameter_mm: float = 1.0
    pinhole_height_mm: float = 5.0
    element_size_mm: float = 1.45
    gap_mm: float = 0.1
    pinhole_offset_mm: Tuple[float, float] = (0.0, 0.0)
    height_error_mm: float = 0.0
    rotation_about_boresight_deg: float = 0.0
    source_diameter_deg: float = 0.0
    cosine_factor: bool = True
    intensity_v: Optional[float] = None
    channel_gain: Tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)
    dark_offset_v: Tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    albedo_v: float = 0.0
    saturation_v: float = math.inf
    crosstalk_k: float = 0.0
    noise_sigma_v: float = 0.0
    adc_bits: int = 0
    full_scale_v: float = 3.3
    source_order: Tuple[int, int] = (0, 0)
    polarity: Tuple[int, int, int, int] = (1, 1, 1, 1)
    channel_map: Tuple[int, int, int, int] = (0, 1, 2, 3)
    # A detector mounted mirrored (about the detector-plane axis at this angle), None: not.
    mirror_axis_deg: Optional[float] = None
    # Earth albedo as an extended source (core/albedo.py): flux of the fully lit disc as a
    # fraction of the sun's, its centre relative to the sun (azimuth, angle) and angular
    # diameter, deg.
    earth_albedo: float = 0.0
    earth_direction_deg: Tuple[float, float] = (0.0, 40.0)
    earth_diameter_deg: float = 60.0

    def __post_init__(self) -> None:
        """Resolve the default intensity."""
        if self.intensity_v is None:
            object.__setattr__(self, 'intensity_v', _nominal_intensity_v())

    @classmethod
    def from_config(cls, cfg: QuadrantConfig, **overrides: Any) -> 'QuadrantSimParams':
        """Return a simulator matching a decoder configuration (geometry, source, signal).

        The intensity is chosen so that the median unsaturated four-channel sum over the
        fine FOV equals ``cfg.u_max_v`` (the paper's U_max, see
        :func:`~sun_sensor_ros.core.quadrant.forward.intensity_from_u_max`); saturation,
        crosstalk, noise, ADC, gains and offsets are copied.
        Keyword ``overrides`` replace any field afterwards.
        """
        from sun_sensor_ros.core.quadrant.forward import intensity_from_u_max

        p = cls(pinhole_diameter_mm=cfg.pinhole_diameter_mm,
                pinhole_height_mm=cfg.pinhole_height_mm,
                element_size_mm=cfg.element_size_mm, gap_mm=cfg.gap_mm,
                pinhole_offset_mm=cfg.pinhole_offset_mm,
                source_diameter_deg=cfg.source_diameter_deg,
                intensity_v=intensity_from_u_max(cfg),
                channel_gain=tuple(cfg.channel_gain), dark_offset_v=tuple(cfg.dark_offset_v),
                saturation_v=cfg.u_sat_v, crosstalk_k=cfg.crosstalk_k,
                noise_sigma_v=cfg.noise_sigma_v, adc_bits=cfg.adc_bits,
                full_scale_v=cfg.full_scale_v, polarity=tuple(cfg.polarity),
                channel_map=tuple(cfg.channel_map))
        return replace(p, **overrides) if overrides else p

    def replace(self, **changes: Any) -> 'QuadrantSimParams':
        """Return a copy with some fields changed."""
        return replace(self, **changes)

    @property
    def lsb_v(self) -> float:
        """ADC step (V), 0 without ADC."""
        return self.full_scale_v / float(2 ** self.adc_bits - 1) if self.adc_bits > 0 else 0.0


def apply_saturation(s: np.ndarray, saturation_v: float, crosstalk_k: float) -> np.ndarray:
    """Clip (N, 4) channel signals at ``saturation_v`` with crosstalk into neighbours.

    The excess of each clipped channel leaks ``k / 2`` into each neighbour (channels
    ``i - 1`` and ``i + 1`` modulo 4 in the order A, B, C, D); neighbours clip as well.
    """
    if not math.isfinite(saturation_v):
        return s
    excess = np.maximum(s - saturation_v, 0.0)
    leak = 0.5 * crosstalk_k * (np.roll(excess, 1, axis=1) + np.roll(excess, -1, axis=1))
    return np.minimum(np.minimum(s, saturation_v) + leak, saturation_v)


def _spot_signals(dirs: np.ndarray, p: QuadrantSimParams) -> np.ndarray:
    """Noise-free element signals (N, 4) in V for point-source directions (N, 3)."""
    psi = math.radians(p.rotation_about_boresight_deg)
    c, s = math.cos(psi), math.sin(psi)
    dx = c * dirs[:, 0] + s * dirs[:, 1]          # direction in the detector frame
    dy = -s * dirs[:, 0] + c * dirs[:, 1]
    if p.mirror_axis_deg is not None:
        # A reflection about the axis at angle phi: [[cos 2phi, sin 2phi], [sin 2phi, -cos 2phi]].
        c2, s2 = math.cos(2.0 * math.radians(p.mirror_axis_deg)), \
            math.sin(2.0 * math.radians(p.mirror_axis_deg))
        dx, dy = c2 * dx + s2 * dy, s2 * dx - c2 * dy
    dz = dirs[:, 2]
    lit = dz > 1e-9
    dzs = np.where(lit, dz, 1.0)
    h = p.pinhole_height_mm + p.height_error_mm
    spot = np.stack([p.pinhole_offset_mm[0] - h * dx / dzs,
                     p.pinhole_offset_mm[1] - h * dy / dzs], axis=-1)
    r = 0.5 * p.pinhole_diameter_mm
    areas = quadrant_areas(spot, r, p.element_size_mm, p.gap_mm)
    scale = p.intensity_v / (math.pi * r * r) * np.where(lit, 1.0, 0.0)
    if p.cosine_factor:
        scale = scale * np.where(lit, dz, 0.0)
    return areas * scale[:, None]


def earth_albedo_signals(sun: np.ndarray, p: QuadrantSimParams,
                         earth_ref: Optional[np.ndarray] = None) -> np.ndarray:
    """Return the element signals (N, 4) in V of the extended Earth albedo for suns (N, 3).

    ``earth_ref`` (N, 3): the frame of the Earth's azimuth
    (:func:`sun_sensor_ros.core.albedo.earth_centres`). Each direction of the Earth disc
    (:mod:`sun_sensor_ros.core.albedo`) is a point source through the pinhole (spots off
    the detector give nothing), so a disc near the edge of the field lights the quadrants
    unevenly, and the pattern moves with the sun.
    """
    sun = np.atleast_2d(np.asarray(sun, dtype=np.float64))
    dirs, w = earth_directions(sun, p.earth_direction_deg, p.earth_diameter_deg, earth_ref)
    n, m = dirs.shape[:2]
    sig = np.einsum('nmc,m->nc', _spot_signals(dirs.reshape(n * m, 3), p).reshape(n, m, 4), w)
    return p.earth_albedo * earth_phase(p.earth_direction_deg) * sig


def simulate_quadrant(sun: np.ndarray, p: QuadrantSimParams,
                      rng: Optional[np.random.Generator] = None,
                      earth_ref: Optional[np.ndarray] = None) -> np.ndarray:
    """Simulate raw channel voltages (N, 4) [A, B, C, D] for sun vectors (N, 3).

    ``sun`` points from the sensor to the sun in the sensor frame (normalised here);
    ``earth_ref`` (N, 3) is the frame of the Earth's azimuth (:func:`earth_albedo_signals`).
    Noise needs ``rng`` when ``noise_sigma_v > 0`` (a ValueError otherwise, so that no
    result is silently unseeded).
    """
    sun = np.atleast_2d(np.asarray(sun, dtype=np.float64))
    if sun.ndim != 2 or sun.shape[1] != 3:
        raise ValueError(f'sun must be (N, 3), got {sun.shape}')
    n = sun.shape[0]
    dirs, w = source_directions(sun, p.source_diameter_deg, *p.source_order)
    m = dirs.shape[1]
    sig = _spot_signals(dirs.reshape(n * m, 3), p).reshape(n, m, 4)
    sig = np.einsum('nmc,m->nc', sig, w)
    if p.earth_albedo:
        sig = sig + earth_albedo_signals(sun, p, earth_ref)
    s = sig * np.asarray(p.channel_gain, dtype=np.float64)[None, :] + p.albedo_v
    s = apply_saturation(s, p.saturation_v, p.crosstalk_k)
    return front_end_output(s, p.dark_offset_v, p.polarity, p.noise_sigma_v, p.adc_bits,
                            p.full_scale_v, rng, 'simulate_quadrant', p.channel_map)


def quadrant_crb_deg(sun: np.ndarray, p: QuadrantSimParams,
                     intensity_known: bool = False) -> np.ndarray:
    """Cramer-Rao bound (N,) in degrees of the sun direction for simulator params ``p``.

    Uses the noise-free simulator (no noise, no ADC rounding) for the Jacobian and the
    per-channel variance ``noise_sigma_v^2 + lsb^2 / 12``; see
    :func:`sun_sensor_ros.core.quadrant.crb.crb_deg`.
    """
    from sun_sensor_ros.core.quadrant.crb import crb_deg

    clean = replace(p, noise_sigma_v=0.0, adc_bits=0)

    def sim(s: np.ndarray, scale: float) -> np.ndarray:
        return simulate_quadrant(s, replace(clean, intensity_v=clean.intensity_v * scale))

    sigma = math.sqrt(p.noise_sigma_v ** 2 + p.lsb_v ** 2 / 12.0)
    return crb_deg(sim, sun, sigma, intensity_known)


class Simulation(FourChannelSimulation):
    """The quadrant's simulation part (:mod:`sun_sensor_ros.core.parts`)."""

    params_class = QuadrantSimParams
    sweep_range_deg = 5.0
    sweep_step_deg = 0.25

    def simulate(self, sun: np.ndarray, params: Any,
                 rng: Optional[np.random.Generator] = None,
                 earth_ref: Optional[np.ndarray] = None) -> np.ndarray:
        """Return :func:`simulate_quadrant` volts (n, 4)."""
        return simulate_quadrant(sun, params, rng, earth_ref)
