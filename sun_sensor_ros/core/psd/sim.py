# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Physics simulator of the PSD pinhole sun sensor.

Signal chain per sample (every effect switchable through :class:`PsdSimParams`):

1. The source is a uniform disc of angular diameter ``source_diameter_deg`` around the sun
   vector (:mod:`sun_sensor_ros.core.source`); each quadrature direction ``d`` is a point
   source; ``d_z <= 0`` (behind the face) gives no light.
2. The detector frame is rotated by ``rotation_about_boresight_deg`` about +Z; in it the
   spot centroid is ``pinhole_offset_mm - (h + height_error_mm) (d_x, d_y) / d_z``
   (:func:`~sun_sensor_ros.core.psd.physics.psd_spot`). A spot beyond the active area
   (``|xi|`` or ``|eta| > 1``) gives no photocurrent.
3. The electrode currents of :func:`~sun_sensor_ros.core.psd.physics.psd_currents`, scaled
   so that ``intensity_v`` is the four-channel sum at normal incidence, times ``d_z``
   (``cosine_factor``); then ``channel_gain * s + albedo_v``, clipped at ``saturation_v``.
4. The front end (:func:`~sun_sensor_ros.core.frontend.front_end_output`): dark offset,
   polarity, channel map, Gaussian noise, ADC.
"""

from dataclasses import dataclass, replace
import math
from typing import Any, Optional, Tuple

import numpy as np

from sun_sensor_ros.core.four_channel.parts import FourChannelSimulation
from sun_sensor_ros.core.frontend import front_end_output
from sun_sensor_ros.core.psd.config import PsdConfig
from sun_sensor_ros.core.psd.physics import psd_currents, psd_spot
from sun_sensor_ros.core.source import source_directions

__all__ = ['PsdSimParams', 'Simulation', 'simulate_psd']

# Four-channel sum of psd_currents per unit photocurrent: each duo layer carries it whole.
_CURRENT_SUM = {'duo': 2.0, 'tetra': 1.0}


@dataclass(frozen=True)
class PsdSimParams:
    """Simulator parameters; the defaults are the nominal PSD sensor, point source.

    Lengths in mm, angles in deg, signals in V; channel tuples [X1, X2, Y1, Y2].
    ``source_order`` (n_radial, n_angular) of (0, 0) selects a rule from the diameter.
    """

    lateral: str = 'tetra'
    pinhole_height_mm: float = 5.0
    active_length_mm: float = 5.0
    pincushion_k: float = 0.3
    pinhole_offset_mm: Tuple[float, float] = (0.0, 0.0)
    height_error_mm: float = 0.0
    rotation_about_boresight_deg: float = 0.0
    source_diameter_deg: float = 0.0
    source_order: Tuple[int, int] = (0, 0)
    cosine_factor: bool = True
    intensity_v: float = 2.0
    channel_gain: Tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)
    dark_offset_v: Tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    albedo_v: float = 0.0
    saturation_v: float = math.inf
    noise_sigma_v: float = 0.0
    adc_bits: int = 0
    full_scale_v: float = 3.3
    polarity: Tuple[int, int, int, int] = (1, 1, 1, 1)
    channel_map: Tuple[int, int, int, int] = (0, 1, 2, 3)

    @classmethod
    def from_config(cls, cfg: PsdConfig, **overrides: Any) -> 'PsdSimParams':
        """Return a simulator matching a decoder configuration; ``overrides`` replace fields.

        The intensity is the nominal 2.0 (four-channel sum at normal incidence, raw unit)
        scaled by the full scale's ratio to 3.3, so any unit lands in the same place.
        """
        p = cls(lateral=cfg.lateral, pinhole_height_mm=cfg.pinhole_height_mm,
                active_length_mm=cfg.active_length_mm, pincushion_k=cfg.pincushion_k,
                pinhole_offset_mm=cfg.pinhole_offset_mm, intensity_v=2.0 * cfg.full_scale_v / 3.3,
                channel_gain=tuple(cfg.channel_gain), dark_offset_v=tuple(cfg.dark_offset_v),
                noise_sigma_v=cfg.noise_sigma_v, adc_bits=cfg.adc_bits,
                full_scale_v=cfg.full_scale_v, polarity=tuple(cfg.polarity),
                channel_map=tuple(cfg.channel_map))
        return replace(p, **overrides) if overrides else p

    def replace(self, **changes: Any) -> 'PsdSimParams':
        """Return a copy with some fields changed."""
        return replace(self, **changes)


def _point_signals(dirs: np.ndarray, p: PsdSimParams) -> np.ndarray:
    """Return the electrode signals (M, 4) of point sources in directions (M, 3)."""
    a = math.radians(p.rotation_about_boresight_deg)
    c, s = math.cos(a), math.sin(a)
    d = np.stack([c * dirs[:, 0] + s * dirs[:, 1], -s * dirs[:, 0] + c * dirs[:, 1],
                  dirs[:, 2]], axis=1)
    front = d[:, 2] > 0.0
    safe = np.where(front[:, None], d, np.array([0.0, 0.0, 1.0]))
    spot = psd_spot(safe, p.pinhole_height_mm + p.height_error_mm, 0.5 * p.active_length_mm,
                    p.pinhole_offset_mm)
    on = front & np.all(np.abs(spot) <= 1.0, axis=1)
    scale = p.intensity_v / _CURRENT_SUM[p.lateral] * (safe[:, 2] if p.cosine_factor else 1.0)
    cur = psd_currents(spot[:, 0], spot[:, 1], p.lateral, p.pincushion_k)
    return np.where(on[:, None], cur * scale[:, None], 0.0)


def simulate_psd(sun: np.ndarray, p: PsdSimParams,
                 rng: np.random.Generator = None) -> np.ndarray:
    """Simulate raw readings (N, 4) ``[X1, X2, Y1, Y2]`` for sun vectors (N, 3).

    ``sun`` points from the sensor to the sun (normalised here). Noise needs ``rng`` when
    ``noise_sigma_v > 0`` (a ValueError otherwise).
    """
    sun = np.atleast_2d(np.asarray(sun, dtype=np.float64))
    if sun.ndim != 2 or sun.shape[1] != 3:
        raise ValueError(f'sun must be (N, 3), got {sun.shape}')
    n = sun.shape[0]
    dirs, w = source_directions(sun, p.source_diameter_deg, *p.source_order)
    sig = _point_signals(dirs.reshape(n * dirs.shape[1], 3), p).reshape(n, dirs.shape[1], 4)
    sig = np.einsum('nmc,m->nc', sig, w)
    s = sig * np.asarray(p.channel_gain, dtype=np.float64)[None, :] + p.albedo_v
    s = np.minimum(s, p.saturation_v)
    return front_end_output(s, p.dark_offset_v, p.polarity, p.noise_sigma_v, p.adc_bits,
                            p.full_scale_v, rng, 'simulate_psd', p.channel_map)


class Simulation(FourChannelSimulation):
    """The PSD's simulation part (:mod:`sun_sensor_ros.core.parts`)."""

    params_class = PsdSimParams
    sweep_range_deg = 20.0
    sweep_step_deg = 1.0

    def simulate(self, sun: np.ndarray, params: Any,
                 rng: Optional[np.random.Generator] = None,
                 earth_ref: Optional[np.ndarray] = None) -> np.ndarray:
        """Return :func:`simulate_psd` readings (n, 4) (no Earth albedo: ``earth_ref`` unused)."""
        return simulate_psd(sun, params, rng)
