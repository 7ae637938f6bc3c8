# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Physics simulator of the DESCENT array sun sensor (two linear arrays under a slit mask).

Optics (per array, exact ray geometry, no paraxial approximation):

* The mask is a plate of thickness ``t`` whose bottom face is at ``h + dh`` (height error
  ``dh``) above the pixels, rotated by ``phi`` about the boresight and shifted by the mask
  offset. A ray from direction ``d`` reaching X-array pixel coordinate ``u`` crosses height
  ``z`` at ``(u + z d_x/d_z, z d_y/d_z)``; its mask coordinate across the slits is
  ``x' = x cos(phi) + y sin(phi)``, so a slit edge ``e`` maps to
  ``u = e / cos(phi) - z (tan_x + tan_y tan(phi))``. The ray is lit when it is inside the
  slit at both faces (``z = h + dh`` and ``z = h + dh + t``), which gives each slit's lit
  interval; slits narrow with the angle and close when ``t |tan| >= width``. The Y array
  is the same with ``y' = -x sin(phi) + y cos(phi)``.
* The source is a uniform disc (sun 0.53 deg, lamp 3.3 deg) integrated by the quadrature
  of :mod:`sun_sensor_ros.core.source`; a pixel's signal is the lit fraction of its active
  width (47 um of the 50 um pitch), averaged over the disc, times ``intensity``
  (times ``cos`` of the incidence when ``cosine_factor``; off by default, modelling the
  sensor's exposure control that keeps lit pixels at full scale, so that the 1-bit 0.5
  threshold sits at half the lit level at every angle).
* Stray light is a uniform diffuse background (Earth albedo, lab walls) seen through the
  slits: each pixel receives ``stray_light`` times its view factor of the open slits
  (:func:`diffuse_view_factor`, 0.27-0.40 for the default mask; 1 = the mask removed), and,
  under exposure control, times the exposure gain ``1 / cos`` of the sun's incidence
  (capped at ``exposure_gain_max``; beyond the cap the sun-lit level itself falls as
  ``exposure_gain_max cos``): the background does not fall off with the sun's
  incidence, so relative to the sun-lit level it grows towards the edge of the FOV. A
  reflection adds a weak ghost of the pattern displaced by ``reflection_shift_mm``.
* Earth albedo as an extended source (:mod:`sun_sensor_ros.core.albedo`): a disc tens of
  degrees wide at a fixed offset from the sun, traced through the slits like the sun's
  disc (:func:`earth_albedo_irradiance`): a broad band of pixels under each slit.

Detector: per read, Gaussian noise (``noise_sigma``, fraction of full scale), dead pixels
read 0, hot pixels full scale, then the readout: 1 bit = comparator at ``threshold +
threshold_offset``; 2..8 bits = ``round(value * (2^bits - 1))`` clipped. Random readout
errors flip a burst of 1..``readout_error_burst`` neighbouring pixels of a read with
probability ``readout_error_rate``. Every effect is off at its null value.
"""

from dataclasses import dataclass, fields, replace
import math
from typing import Any, Dict, Mapping, Optional, Tuple

import numpy as np

from sun_sensor_ros.core.albedo import earth_directions, earth_phase
from sun_sensor_ros.core.array.config import ArrayConfig
from sun_sensor_ros.core.array.mask import AxisGeometry, edge_tan, lit_intervals_mm
from sun_sensor_ros.core.params import ParamSpec
from sun_sensor_ros.core.source import source_directions

__all__ = [
    'ArraySimParams',
    'Simulation',
    'array_irradiance',
    'diffuse_irradiance',
    'diffuse_view_factor',
    'simulate_array',
]


_NOMINAL = AxisGeometry()


@dataclass(frozen=True)
class ArraySimParams:
    """Simulator parameters; defaults = DESCENT nominal with the default mask.

    Lengths in mm, angles in deg, signals as fractions of the readout full scale.
    ``slit_edges_y_mm`` / ``mask_height_y_mm`` / ``mask_thickness_y_mm`` override the Y
    array where the axes differ (empty / 0 = same as X). ``source_order`` is the disc
    quadrature (n_radial, n_angular); (0, 0) picks the default for the diameter.
    """

    # The nominal geometry is AxisGeometry's (one place for the DESCENT numbers).
    slit_edges_mm: Tuple[float, ...] = _NOMINAL.slit_edges_mm
    mask_height_mm: float = _NOMINAL.mask_height_mm
    mask_thickness_mm: float = _NOMINAL.mask_thickness_mm
    pixel_pitch_mm: float = _NOMINAL.pixel_pitch_mm
    pixel_width_mm: float = _NOMINAL.pixel_width_mm
    pixel_count: int = _NOMINAL.pixel_count
    mask_offset_mm: Tuple[float, float] = (0.0, 0.0)
    mask_height_error_mm: float = 0.0
    mask_rotation_deg: float = 0.0
    source_diameter_deg: float = 0.53
    readout_bits: int = 1
    threshold: float = 0.5
    threshold_offset: float = 0.0
    intensity: float = 1.0
    stray_light: float = 0.0
    reflection: float = 0.0
    dead_pixels_x: Tuple[int, ...] = ()
    dead_pixels_y: Tuple[int, ...] = ()
    hot_pixels_x: Tuple[int, ...] = ()
    hot_pixels_y: Tuple[int, ...] = ()
    readout_error_rate: float = 0.0
    noise_sigma: float = 0.01
    n_reads: int = 1
    # additive extensions (docs/ARCHITECTURE.md)
    slit_edges_y_mm: Tuple[float, ...] = ()
    mask_height_y_mm: float = 0.0
    mask_thickness_y_mm: float = 0.0
    reflection_shift_mm: float = 0.3
    readout_error_burst: int = 4
    cosine_factor: bool = False
    source_order: Tuple[int, int] = (0, 0)
    exposure_gain_max: float = 4.0
    # Earth albedo as an extended source (core/albedo.py): flux of the fully lit disc as a
    # fraction of the sun's, its centre relative to the sun (azimuth, angle) and angular
    # diameter, deg.
    earth_albedo: float = 0.0
    earth_direction_deg: Tuple[float, float] = (0.0, 40.0)
    earth_diameter_deg: float = 60.0

    def __post_init__(self) -> None:
        """Reject impossible values (names the field)."""
        if not 1 <= int(self.readout_bits) <= 8:
            raise ValueError(f'readout_bits: {self.readout_bits} is not 1..8')
        for name in ('slit_edges_mm', 'slit_edges_y_mm'):
            e = getattr(self, name)
            if name == 'slit_edges_y_mm' and not len(e):
                continue
            if len(e) < 2 or len(e) % 2 or any(b <= a for a, b in zip(e, e[1:])):
                raise ValueError(f'{name}: expected an even number of increasing edges')
        if self.n_reads < 1:
            raise ValueError(f'n_reads: {self.n_reads} < 1')
        if self.pixel_count < 3:
            raise ValueError(f'pixel_count: {self.pixel_count} < 3')
        if not self.exposure_gain_max >= 1.0:
            raise ValueError(f'exposure_gain_max: {self.exposure_gain_max} < 1')

    @classmethod
    def from_config(cls, cfg: ArrayConfig, **overrides: Any) -> 'ArraySimParams':
        """Nominal simulator matching a decoder configuration, with field overrides."""
        x, y = cfg.x, cfg.y
        base = cls(
            slit_edges_mm=tuple(x.slit_edges_mm), mask_height_mm=x.mask_height_mm,
            mask_thickness_mm=x.mask_thickness_mm, pixel_pitch_mm=x.pixel_pitch_mm,
            pixel_width_mm=x.pixel_width_mm, pixel_count=x.pixel_count,
            mask_offset_mm=(x.mask_offset_mm, y.mask_offset_mm),
            readout_bits=cfg.readout_bits, threshold=cfg.threshold,
            dead_pixels_x=tuple(cfg.dead_pixels_x), dead_pixels_y=tuple(cfg.dead_pixels_y),
            slit_edges_y_mm=(tuple(y.slit_edges_mm) if y.slit_edges_mm != x.slit_edges_mm
                             else ()),
            mask_height_y_mm=(y.mask_height_mm if y.mask_height_mm != x.mask_height_mm
                              else 0.0),
            mask_thickness_y_mm=(y.mask_thickness_mm
                                 if y.mask_thickness_mm != x.mask_thickness_mm else 0.0))
        names = {f.name for f in fields(cls)}
        for k in overrides:
            if k not in names:
                raise ValueError(f"ArraySimParams has no field '{k}'")
        return replace(base, **overrides)

    def axis_geometry(self, axis: str) -> AxisGeometry:
        """Mask geometry of axis 'x' or 'y' as built: height error and offset included.

        The light paths use the mask geometry of the decoder
        (:mod:`sun_sensor_ros.core.array.mask`) on this as-built geometry.
        """
        y = axis == 'y'
        edges = self.slit_edges_y_mm if (y and len(self.slit_edges_y_mm)) \
            else self.slit_edges_mm
        h = self.mask_height_y_mm if (y and self.mask_height_y_mm > 0) else self.mask_height_mm
        t = self.mask_thickness_y_mm if (y and self.mask_thickness_y_mm > 0) \
            else self.mask_thickness_mm
        return AxisGeometry(slit_edges_mm=tuple(float(e) for e in edges),
                            mask_height_mm=h + self.mask_height_error_mm, mask_thickness_mm=t,
                            pixel_pitch_mm=self.pixel_pitch_mm,
                            pixel_width_mm=self.pixel_width_mm, pixel_count=self.pixel_count,
                            mask_offset_mm=float(self.mask_offset_mm[1 if y else 0]))

    def pixel_centres_mm(self) -> np.ndarray:
        """(P,) pixel centres (mm), pixel 0 at the negative end."""
        return (np.arange(self.pixel_count) - 0.5 * (self.pixel_count - 1)) * self.pixel_pitch_mm


def _coverage(lo: np.ndarray, hi: np.ndarray, px_lo: np.ndarray, px_hi: np.ndarray
              ) -> np.ndarray:
    """Lit length of each pixel (N, P) from slit intervals lo/hi (N, S) (mm)."""
    ov = (np.minimum(hi[:, :, None], px_hi[None, None, :])
          - np.maximum(lo[:, :, None], px_lo[None, None, :]))
    return np.clip(ov, 0.0, None).sum(axis=1)


def _axis_pattern(dirs: np.ndarray, w: np.ndarray, p: ArraySimParams, axis: str,
                  shift_mm: float) -> np.ndarray:
    """Disc-averaged lit fraction (N, P) of one array; pixels displaced by ``shift_mm``.

    In the rotated mask frame the ray's tangent across the slits is ``k`` and the slit's lit
    interval is the mask's (:func:`~sun_sensor_ros.core.array.mask.lit_intervals_mm`),
    stretched by ``1 / cos(phi)`` onto the array.
    """
    geom = p.axis_geometry(axis)
    phi = math.radians(p.mask_rotation_deg)
    c, s = math.cos(phi), math.sin(phi)
    x = p.pixel_centres_mm() - shift_mm
    px_lo = x - 0.5 * p.pixel_width_mm
    px_hi = x + 0.5 * p.pixel_width_mm
    n = dirs.shape[0]
    out = np.zeros((n, p.pixel_count))
    for m in range(dirs.shape[1]):
        d = dirs[:, m, :]
        with np.errstate(invalid='ignore', divide='ignore'):
            tx = d[:, 0] / d[:, 2]
            ty = d[:, 1] / d[:, 2]
        k = tx * c + ty * s if axis == 'x' else ty * c - tx * s        # (N,)
        ok = d[:, 2] > 0
        k = np.where(ok, k, 0.0)
        lo, hi = lit_intervals_mm(geom, k)
        cov = _coverage(lo / c, hi / c, px_lo, px_hi) / p.pixel_width_mm
        weight = w[m] * (np.where(ok, d[:, 2], 0.0) if p.cosine_factor else ok)
        out += cov * weight[:, None]
    return out


def diffuse_view_factor(p: ArraySimParams, axis: str) -> np.ndarray:
    """(P,) fraction of a uniform diffuse background each pixel of one array sees.

    Every slit is a long strip parallel to the pixel columns; the view factor of such a
    strip from a point at lateral distances ``d0 < d1`` and height ``z`` is
    ``(sin(atan(d1 / z)) - sin(atan(d0 / z))) / 2`` (Lambertian radiance, the 2-D strip
    form), with the ray required to pass both faces of the mask: its tangent lies between
    those that graze the slit's two edges (:func:`~sun_sensor_ros.core.array.mask.edge_tan`).
    1 would be the open half-space. Distances are across the slits in the rotated mask
    frame (pixel at mask coordinate ``u cos(phi)``), evaluated at the pixel centre (the
    view factor varies by < 1 % over one pixel).
    """
    if axis not in ('x', 'y'):
        raise ValueError(f"axis: expected 'x' or 'y', got {axis!r}")
    geom = p.axis_geometry(axis)
    u = p.pixel_centres_mm() * math.cos(math.radians(p.mask_rotation_deg))
    out = np.zeros_like(u)
    for j in range(geom.n_slits):
        k_lo = edge_tan(geom, 2 * j, u)
        k_hi = edge_tan(geom, 2 * j + 1, u)
        s_lo = k_lo / np.sqrt(1.0 + k_lo * k_lo)
        s_hi = k_hi / np.sqrt(1.0 + k_hi * k_hi)
        out += np.where(k_hi > k_lo, 0.5 * (s_hi - s_lo), 0.0)
    return out


def _cos_sun(s: np.ndarray) -> np.ndarray:
    """(N,) cosine of the sun's incidence for sun vectors (N, 3), 0 for a zero vector."""
    norm = np.linalg.norm(s, axis=1)
    with np.errstate(invalid='ignore', divide='ignore'):
        return np.where(norm > 0, s[:, 2] / np.where(norm > 0, norm, 1.0), 0.0)


def _exposure_gain(s: np.ndarray, p: ArraySimParams) -> np.ndarray:
    """(N,) exposure gain ``min(1 / cos, exposure_gain_max)`` of the sun, 0 behind."""
    c = _cos_sun(s)
    on = c > 0
    return np.where(on, np.minimum(1.0 / np.where(on, c, 1.0), float(p.exposure_gain_max)),
                    0.0)


def diffuse_irradiance(sun: np.ndarray, p: ArraySimParams) -> Tuple[np.ndarray, np.ndarray]:
    """Stray-light signals ``(sx, sy)`` (N, P) of a unit diffuse background.

    ``sun`` (N, 3), sensor frame. The level is the view factor (:func:`diffuse_view_factor`)
    times the exposure gain ``min(1 / cos(theta_sun), exposure_gain_max)`` when the
    exposure control holds the sun-lit level (``cosine_factor`` off), 1 otherwise; 0 when
    the sun is not in front of the sensor (``s_z <= 0``, a dark frame). Multiply by
    ``stray_light`` for the simulator's signal.
    """
    s = np.atleast_2d(np.asarray(sun, dtype=np.float64))
    gain = (_cos_sun(s) > 0).astype(np.float64) if p.cosine_factor else _exposure_gain(s, p)
    return (gain[:, None] * diffuse_view_factor(p, 'x')[None, :],
            gain[:, None] * diffuse_view_factor(p, 'y')[None, :])


def array_irradiance(sun: np.ndarray, p: ArraySimParams,
                     earth_ref: Optional[np.ndarray] = None) -> Tuple[np.ndarray, np.ndarray]:
    """Analog pixel signals ``(ix, iy)``, each (N, P), as fractions of full scale.

    ``sun`` (N, 3) sun vectors in the sensor frame (normalised here; ``s_z <= 0`` gives a
    dark frame). Includes the disc, mask, stray light, reflection and Earth albedo
    (``earth_ref``: :func:`earth_albedo_irradiance`); no noise.
    """
    s = np.atleast_2d(np.asarray(sun, dtype=np.float64))
    if s.ndim != 2 or s.shape[1] != 3:
        raise ValueError(f'sun: expected shape (N, 3), got {np.shape(sun)}')
    n_r, n_a = p.source_order
    dirs, w = source_directions(s, p.source_diameter_deg, n_r, n_a)
    stray = diffuse_irradiance(s, p) if p.stray_light else (0.0, 0.0)
    # The exposure control holds the sun-lit level up to its longest exposure: beyond
    # 1 / cos = exposure_gain_max the lit level falls as exposure_gain_max * cos.
    held = None if p.cosine_factor else _exposure_gain(s, p) * _cos_sun(s)
    out = []
    for k, axis in enumerate(('x', 'y')):
        sig = p.intensity * _axis_pattern(dirs, w, p, axis, 0.0)
        if p.reflection:
            sig = sig + p.reflection * p.intensity * _axis_pattern(
                dirs, w, p, axis, p.reflection_shift_mm)
        if held is not None and np.any(held < 1.0):
            sig = sig * np.minimum(held, 1.0)[:, None]
        out.append(sig + p.stray_light * stray[k])
    if p.earth_albedo:
        ex, ey = earth_albedo_irradiance(s, p, earth_ref)
        out = [out[0] + ex, out[1] + ey]
    return out[0], out[1]


def earth_albedo_irradiance(sun: np.ndarray, p: ArraySimParams,
                            earth_ref: Optional[np.ndarray] = None
                            ) -> Tuple[np.ndarray, np.ndarray]:
    """Return the extended Earth albedo signals ``(ix, iy)`` (N, P) for sun vectors (N, 3).

    ``earth_ref`` (N, 3): the frame of the Earth's azimuth
    (:func:`sun_sensor_ros.core.albedo.earth_centres`).

    Each direction of the disc is traced through the slits with its own incidence cosine
    (a wide disc is no point: each part of it lights its own pixels); under exposure
    control the signal is multiplied by the sun's exposure gain, as the stray light.
    """
    s = np.atleast_2d(np.asarray(sun, dtype=np.float64))
    dirs, w = earth_directions(s, p.earth_direction_deg, p.earth_diameter_deg, earth_ref)
    lit = replace(p, cosine_factor=True)
    gain = (_cos_sun(s) > 0).astype(np.float64) if p.cosine_factor else _exposure_gain(s, p)
    level = (p.intensity * p.earth_albedo * earth_phase(p.earth_direction_deg)) * gain
    return tuple(level[:, None] * _axis_pattern(dirs, w, lit, axis, 0.0)
                 for axis in ('x', 'y'))


def _readout(analog: np.ndarray, p: ArraySimParams, dead: Tuple[int, ...],
             hot: Tuple[int, ...], rng: np.random.Generator) -> np.ndarray:
    """Codes (N, R, P) uint8 from analog signals (N, P)."""
    n, n_px = analog.shape
    r = p.n_reads
    v = np.repeat(analog[:, None, :], r, axis=1)
    if p.noise_sigma > 0:
        v = v + rng.normal(0.0, p.noise_sigma, v.shape)
    if len(dead):
        v[:, :, np.asarray(dead, int)] = 0.0
    if len(hot):
        v[:, :, np.asarray(hot, int)] = 1.0
    max_code = (1 << int(p.readout_bits)) - 1
    if p.readout_bits == 1:
        codes = (v >= p.threshold + p.threshold_offset).astype(np.uint8)
    else:
        codes = np.clip(np.rint(v * max_code), 0, max_code).astype(np.uint8)
    if p.readout_error_rate > 0:
        hit = rng.random((n, r)) < p.readout_error_rate
        fi, ri = np.nonzero(hit)
        length = rng.integers(1, max(int(p.readout_error_burst), 1) + 1, fi.size)
        start = rng.integers(0, n_px, fi.size)
        for f, rr, s0, ln in zip(fi, ri, start, length):
            sl = slice(int(s0), min(int(s0 + ln), n_px))
            codes[f, rr, sl] = max_code - codes[f, rr, sl]
    return codes


def simulate_array(sun: np.ndarray, p: ArraySimParams,
                   rng: Optional[np.random.Generator] = None,
                   earth_ref: Optional[np.ndarray] = None
                   ) -> Tuple[np.ndarray, np.ndarray]:
    """Raw codes ``(codes_x, codes_y)`` uint8 for sun vectors (N, 3).

    ``earth_ref`` (N, 3): the frame of the Earth's azimuth (:func:`earth_albedo_irradiance`).

    Shape (N, P) for one read per frame, (N, R, P) for ``n_reads = R > 1``. ``rng``
    (seeded generator) drives noise and readout errors; None uses a fixed seed 0.
    """
    rng = rng if rng is not None else np.random.default_rng(0)
    ix, iy = array_irradiance(sun, p, earth_ref)
    cx = _readout(ix, p, tuple(p.dead_pixels_x), tuple(p.hot_pixels_x), rng)
    cy = _readout(iy, p, tuple(p.dead_pixels_y), tuple(p.hot_pixels_y), rng)
    if p.n_reads == 1:
        return cx[:, 0, :], cy[:, 0, :]
    return cx, cy


#: The simulator node's overrides of this kind's simulator (``array.<name>``); a negative
#: value keeps what the sensor's parameter YAML (or the simulator default) says.
SIM_NODE_PARAMS: Tuple[ParamSpec, ...] = (
    ParamSpec('noise_sigma', -1.0, 'pixel noise 1-sigma (fraction of full scale); < 0: '
              'simulator default', read_only=True),
    ParamSpec('readout_bits', -1, 'readout bits (1, 2, 4 or 8); < 0: the YAML value', min=-1,
              max=8, read_only=True),
    ParamSpec('n_reads', 1, 'reads per frame (image height 2R)', min=1, max=64,
              read_only=True),
    ParamSpec('readout_error_rate', 0.0, 'probability of a flipped pixel code', min=0.0,
              max=1.0, read_only=True),
    ParamSpec('stray_light', 0.0, 'diffuse background seen through the slits (fraction of '
              'full scale a pixel would get with the mask removed)', min=0.0, max=3.0,
              read_only=True),
)


def sim_node_overrides(values: Mapping[str, Any]) -> Dict[str, Any]:
    """Return :class:`ArraySimParams` overrides from :data:`SIM_NODE_PARAMS` values."""
    over: Dict[str, Any] = {'n_reads': int(values['n_reads']),
                            'readout_error_rate': float(values['readout_error_rate']),
                            'stray_light': float(values['stray_light'])}
    if values['noise_sigma'] >= 0:
        over['noise_sigma'] = float(values['noise_sigma'])
    if values['readout_bits'] >= 0:
        over['readout_bits'] = int(values['readout_bits'])
    return over


class Simulation:
    """The array's simulation part (:mod:`sun_sensor_ros.core.parts`)."""

    sweep_range_deg = 50.0
    sweep_step_deg = 0.5
    sim_node_specs = SIM_NODE_PARAMS

    def __init__(self, kind: Any) -> None:
        """Simulate the array kind."""
        self.kind = kind

    def sim_params(self, cfg: ArrayConfig, **overrides: Any) -> ArraySimParams:
        """Return :meth:`ArraySimParams.from_config`."""
        return ArraySimParams.from_config(cfg, **overrides)

    def simulate(self, sun: np.ndarray, params: ArraySimParams,
                 rng: Optional[np.random.Generator] = None,
                 earth_ref: Optional[np.ndarray] = None) -> np.ndarray:
        """Return :func:`simulate_array` codes as (n, 2, P) or (n, 2, R, P)."""
        cx, cy = simulate_array(sun, params, rng, earth_ref)
        return np.stack([cx, cy], axis=1)

    def sim_scaled(self, params: ArraySimParams, factor: float) -> ArraySimParams:
        """Return ``params`` with ``intensity`` times ``factor``."""
        return replace(params, intensity=params.intensity * factor)

    def sim_node_params(self, cfg: ArrayConfig, values: Mapping[str, Any]) -> ArraySimParams:
        """Return :meth:`sim_params` with :func:`sim_node_overrides` of ``values``."""
        return self.sim_params(cfg, **sim_node_overrides(values))

    def corrupt(self, raw: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Return ``raw`` with the X array shifted by 7 pixels per sample."""
        out = np.array(raw)
        out[:, 0] = np.roll(out[:, 0], 7, axis=-1)
        return out
