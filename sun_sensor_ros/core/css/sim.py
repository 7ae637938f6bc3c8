# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Physics simulator of the coarse sun sensor (N cosine-law photodiodes).

Signal chain per sample (every effect switchable through :class:`CssSimParams`):

1. Each diode's normal ``n_k`` (the assembly turned by ``rotation_rpy_deg``) sees a point
   source in direction ``d`` with the response ``max(n_k . d, 0)^(1 + cosine_exponent)``
   (0: the cosine law; > 0 a response falling faster at grazing incidence, as Fresnel
   reflection makes it), zero beyond ``field_stop_deg`` from the normal (a housing).
2. The sun: ``intensity`` (times a per-sample ``sun_scale``, 0 in eclipse) times the
   response to the sun direction. The Earth albedo (:mod:`sun_sensor_ros.core.albedo`):
   ``earth_albedo`` times the lit fraction ``(1 - cos psi) / 2`` times the mean response
   over the Earth disc (``earth_diameter_deg``, quadrature ``earth_order``), its centre
   either given per sample (``earth``, the spacecraft's nadir in the sensor frame) or at
   ``earth_direction_deg`` from the sun as the other kinds' catalogues place it.
3. The light times ``exp(gain_gradient . n_k)`` (a responsivity that varies across the
   spacecraft, e.g. with temperature) times ``full_sun_v * channel_gain_k``, plus
   ``albedo_v`` (diffuse light, the same on every diode).
4. The front end (:func:`~sun_sensor_ros.core.frontend.front_end_output`): dark level,
   polarity, channel map, Gaussian noise, ADC.
"""

from dataclasses import dataclass, replace
from typing import Any, Dict, Mapping, Optional, Tuple

import numpy as np

from sun_sensor_ros.core.albedo import earth_centres, earth_phase
from sun_sensor_ros.core.css.config import CssConfig, SIX_FACES
from sun_sensor_ros.core.frames import angular_error_deg
from sun_sensor_ros.core.frontend import front_end_output
from sun_sensor_ros.core.params import ParamSpec
from sun_sensor_ros.core.rates import mounting_matrix
from sun_sensor_ros.core.source import source_directions

__all__ = ['CssSimParams', 'SIM_NODE_PARAMS', 'Simulation', 'diode_light',
           'sim_node_overrides', 'simulate_css']

_N6 = 6


@dataclass(frozen=True)
class CssSimParams:
    """Simulator parameters; the defaults are the nominal six-face CSS without albedo.

    Signals in the raw unit (V), angles in deg; per-diode tuples in normal order.
    """

    normals: Tuple[float, ...] = SIX_FACES
    rotation_rpy_deg: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    intensity: float = 1.0
    full_sun_v: float = 2.0
    channel_gain: Tuple[float, ...] = (1.0,) * _N6
    gain_gradient: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    cosine_exponent: float = 0.0
    field_stop_deg: float = 90.0
    albedo_v: float = 0.0
    earth_albedo: float = 0.0
    earth_direction_deg: Tuple[float, float] = (0.0, 90.0)
    earth_diameter_deg: float = 136.0
    earth_order: Tuple[int, int] = (6, 16)
    dark_offset_v: Tuple[float, ...] = (0.0,) * _N6
    noise_sigma_v: float = 0.0
    adc_bits: int = 0
    full_scale_v: float = 3.3
    polarity: Tuple[int, ...] = (1,) * _N6
    channel_map: Tuple[int, ...] = tuple(range(_N6))

    @classmethod
    def from_config(cls, cfg: CssConfig, **overrides: Any) -> 'CssSimParams':
        """Return a simulator matching a decoder configuration; ``overrides`` replace fields.

        The Earth albedo stays off (0) unless overridden: a configuration says how bright
        the Earth is for the correction, a simulation says where it is.
        """
        p = cls(normals=tuple(cfg.normals), full_sun_v=cfg.full_sun_v,
                channel_gain=tuple(cfg.channel_gain), dark_offset_v=tuple(cfg.dark_offset_v),
                earth_diameter_deg=cfg.earth_diameter_deg, noise_sigma_v=cfg.noise_sigma_v,
                adc_bits=cfg.adc_bits, full_scale_v=cfg.full_scale_v,
                polarity=tuple(cfg.polarity), channel_map=tuple(cfg.channel_map))
        return replace(p, **overrides) if overrides else p

    @property
    def unit_normals(self) -> np.ndarray:
        """Return the normals (N, 3) as built: normalised, turned by ``rotation_rpy_deg``."""
        nrm = np.asarray(self.normals, dtype=np.float64).reshape(-1, 3)
        nrm = nrm / np.linalg.norm(nrm, axis=1, keepdims=True)
        return nrm @ mounting_matrix(self.rotation_rpy_deg).T

    def replace(self, **changes: Any) -> 'CssSimParams':
        """Return a copy with some fields changed."""
        return replace(self, **changes)


def _response(cosine: np.ndarray, p: CssSimParams) -> np.ndarray:
    """Return the diodes' response to cosines of incidence (any shape)."""
    c = np.where(cosine >= np.cos(np.radians(p.field_stop_deg)), cosine, 0.0)
    c = np.maximum(c, 0.0)
    return c if p.cosine_exponent == 0.0 else c ** (1.0 + p.cosine_exponent)


def diode_light(sun: np.ndarray, p: CssSimParams, earth: Optional[np.ndarray] = None,
                earth_ref: Optional[np.ndarray] = None,
                sun_scale: Optional[np.ndarray] = None) -> np.ndarray:
    """Return each diode's light (n, N) as a fraction of the sun (before gains).

    ``sun`` (n, 3), ``earth`` (n, 3) the Earth centre per sample (else the disc sits at
    ``earth_direction_deg`` from the sun, azimuth frame ``earth_ref``), ``sun_scale`` (n,)
    the sun's visible fraction (eclipse). All directions in the sensor frame.
    """
    s = np.asarray(sun, dtype=np.float64).reshape(-1, 3)
    s = s / np.linalg.norm(s, axis=1, keepdims=True)
    nrm = p.unit_normals
    scale = np.ones(len(s)) if sun_scale is None else np.asarray(sun_scale, dtype=np.float64)
    light = (p.intensity * scale)[:, None] * _response(s @ nrm.T, p)
    if p.earth_albedo > 0.0:
        if earth is None:
            centre = earth_centres(s, p.earth_direction_deg, earth_ref)
            phase = np.full(len(s), earth_phase(p.earth_direction_deg))
        else:
            centre = np.asarray(earth, dtype=np.float64).reshape(-1, 3)
            centre = centre / np.linalg.norm(centre, axis=1, keepdims=True)
            psi_deg = angular_error_deg(s, centre)
            phase = np.array([earth_phase((0.0, a)) for a in psi_deg])
        dirs, w = source_directions(centre, p.earth_diameter_deg, *p.earth_order)
        disc = np.einsum('nmk,m->nk', _response(dirs @ nrm.T, p), w)
        light = light + (p.earth_albedo * phase)[:, None] * disc
    return light * np.exp(nrm @ np.asarray(p.gain_gradient, dtype=np.float64))[None, :]


def simulate_css(sun: np.ndarray, p: CssSimParams, rng: Optional[np.random.Generator] = None,
                 earth_ref: Optional[np.ndarray] = None, earth: Optional[np.ndarray] = None,
                 sun_scale: Optional[np.ndarray] = None) -> np.ndarray:
    """Simulate raw readings (n, N) for sun vectors (n, 3) (see :func:`diode_light`).

    Noise needs ``rng`` when ``noise_sigma_v > 0`` (a ValueError otherwise).
    """
    sun = np.atleast_2d(np.asarray(sun, dtype=np.float64))
    if sun.ndim != 2 or sun.shape[1] != 3:
        raise ValueError(f'sun must be (n, 3), got {sun.shape}')
    light = diode_light(sun, p, earth, earth_ref, sun_scale)
    sig = light * (p.full_sun_v * np.asarray(p.channel_gain, dtype=np.float64))[None, :]
    sig = sig + p.albedo_v
    return front_end_output(sig, p.dark_offset_v, p.polarity, p.noise_sigma_v, p.adc_bits,
                            p.full_scale_v, rng, 'simulate_css', p.channel_map)


#: The simulator node's overrides of a CSS (without the kind prefix).
SIM_NODE_PARAMS: Tuple[ParamSpec, ...] = (
    ParamSpec('noise_sigma_v', -1.0, "per-diode noise 1-sigma (signal.unit); < 0: the YAML's "
              'signal.noise_sigma_v', read_only=True),
    ParamSpec('adc_bits', -1, 'ADC bits (0 = analog); < 0: the YAML value', min=-1, max=24,
              read_only=True),
    ParamSpec('earth_albedo', 0.0, 'Earth albedo of the disc at earth_direction_deg from '
              'the sun (fraction of the sun)', min=0.0, max=1.0, read_only=True),
    ParamSpec('albedo_v', 0.0, 'diffuse light added to every diode (signal.unit)', min=0.0,
              read_only=True),
)


def sim_node_overrides(values: Mapping[str, Any]) -> Dict[str, Any]:
    """Return :class:`CssSimParams` overrides from :data:`SIM_NODE_PARAMS` values."""
    over: Dict[str, Any] = {'albedo_v': float(values['albedo_v']),
                            'earth_albedo': float(values['earth_albedo'])}
    for name, cast in (('noise_sigma_v', float), ('adc_bits', int)):
        if values[name] >= 0:
            over[name] = cast(values[name])
    return over


class Simulation:
    """The CSS's simulation part (:mod:`sun_sensor_ros.core.parts`)."""

    sweep_range_deg = 80.0
    sweep_step_deg = 2.0
    sim_node_specs = SIM_NODE_PARAMS

    def __init__(self, kind: Any) -> None:
        """Simulate the css kind."""
        self.kind = kind

    def sim_params(self, cfg: CssConfig, **overrides: Any) -> CssSimParams:
        """Return :meth:`CssSimParams.from_config`."""
        return CssSimParams.from_config(cfg, **overrides)

    def simulate(self, sun: np.ndarray, params: CssSimParams,
                 rng: Optional[np.random.Generator] = None,
                 earth_ref: Optional[np.ndarray] = None,
                 earth: Optional[np.ndarray] = None) -> np.ndarray:
        """Return :func:`simulate_css` readings (n, N).

        ``earth`` (n, 3), beyond the protocol: the Earth's centre per sample in the CSS
        frame (a spacecraft's nadir), for the albedo of a real orbit.
        """
        return simulate_css(sun, params, rng, earth_ref, earth=earth)

    def sim_scaled(self, params: CssSimParams, factor: float) -> CssSimParams:
        """Return ``params`` with the sun's intensity times ``factor`` (0: eclipse)."""
        return replace(params, intensity=params.intensity * factor)

    def sim_node_params(self, cfg: CssConfig, values: Mapping[str, Any]) -> CssSimParams:
        """Return :meth:`sim_params` with :func:`sim_node_overrides` of ``values``."""
        return self.sim_params(cfg, **sim_node_overrides(values))

    def corrupt(self, raw: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Return ``raw`` with one diode a quarter of the full scale higher per sample."""
        out = np.array(raw, dtype=np.float64)
        out[np.arange(len(out)), rng.integers(0, out.shape[1], len(out))] += 0.8
        return out
