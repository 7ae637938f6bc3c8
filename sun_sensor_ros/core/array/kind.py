# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The DESCENT 5-slit linear-array sensor as a sensor kind (the plug-in descriptor)."""

import re
from types import SimpleNamespace
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from sun_sensor_ros.core.array import image
from sun_sensor_ros.core.array.config import ARRAY_PARAMS, ArrayConfig
from sun_sensor_ros.core.array.decode import ArrayDecoder, warm_up
from sun_sensor_ros.core.array.jumps import time_series_check
from sun_sensor_ros.core.array.layout import STATUS_EXTRAS
from sun_sensor_ros.core.errors import MeasurementSetError
from sun_sensor_ros.core.kind import Decoder, SensorKind, StatusExtra
from sun_sensor_ros.core.params import ParamSpec

__all__ = ['ArrayKind', 'KIND']

_PIXEL_RE = re.compile(r'^([xy])(\d+)$')
_AXES = ('x', 'y')


class ArrayKind(SensorKind):
    """Two linear arrays under a 5-slit chirped mask, 1-bit readout (Bolshakov et al.)."""

    name = 'array'
    title = 'DESCENT digital array sun sensor'
    node_name = 'array_sun_sensor'
    params_file = 'descent_array.yaml'
    encodings = image.ENCODINGS
    stateful = True
    raw_columns_text = 'x0 .. x{P-1}, y0 .. y{P-1}'
    calibration_options = ('uncertainty',)
    sweep_range_deg = 50.0
    sweep_step_deg = 0.5
    validation_fov_deg = 45.0

    @property
    def own_specs(self) -> Tuple[ParamSpec, ...]:
        """Return ARRAY_PARAMS."""
        return tuple(ARRAY_PARAMS)

    def config(self, values: Mapping[str, Any]) -> ArrayConfig:
        """Return :meth:`ArrayConfig.from_params` of ``values``."""
        return ArrayConfig.from_params(values)

    @property
    def extras(self) -> Tuple[StatusExtra, ...]:
        """Return the decoder's status extras: edges, angles and sigmas per axis."""
        return STATUS_EXTRAS

    def decoder(self, cfg: ArrayConfig) -> Decoder:
        """Return an :class:`ArrayDecoder` (jump-rejection history between calls)."""
        return ArrayDecoder(cfg)

    def warm_up(self, cfg: ArrayConfig) -> None:
        """Compile or load the decode kernels."""
        warm_up(cfg)

    def from_images(self, values: np.ndarray, encoding: str, cfg: ArrayConfig) -> np.ndarray:
        """Return codes (n, 2, P) or (n, 2, R, P) of mono8 images (module ``image``)."""
        return image.codes_from_images(values, encoding, cfg)

    def to_images(self, raw: np.ndarray, cfg: ArrayConfig) -> Tuple[np.ndarray, str]:
        """Return mono8 images (n, 2R, P) of codes."""
        return image.images_from_codes(raw, cfg)

    def raw_columns(self, sample_shape: Tuple[int, ...]) -> List[str]:
        """Return x0 .. x{P-1}, y0 .. y{P-1} for samples (2, P)."""
        p = int(sample_shape[-1]) if sample_shape else 0
        return [f'{a}{i}' for a in _AXES for i in range(p)]

    def find_raw_columns(self, names: Sequence[str]
                         ) -> Optional[Tuple[List[int], Tuple[int, ...]]]:
        """Return the indices of x0.., y0.. (both arrays complete, or an error), or None."""
        pix: Dict[str, Dict[int, int]] = {a: {} for a in _AXES}
        for i, nm in enumerate(names):
            m = _PIXEL_RE.match(nm)
            if m:
                pix[m.group(1)][int(m.group(2))] = i
        p = max(len(pix['x']), len(pix['y']))
        if p == 0:
            return None
        for axis in _AXES:
            for k in range(p):
                if k not in pix[axis]:
                    raise MeasurementSetError(
                        f"missing column '{axis}{k}' (the {axis.upper()} array needs "
                        f'{axis}0 .. {axis}{p - 1})')
            beyond = [k for k in pix[axis] if k >= p]
            if beyond:
                raise MeasurementSetError(f"column '{axis}{beyond[0]}' beyond the {p} pixels "
                                          'of the other array')
        if p < 2:
            raise MeasurementSetError('array set needs at least 2 pixels per array')
        return [pix[a][k] for a in _AXES for k in range(p)], (2, p)

    def check_raw(self, raw: np.ndarray, columns: Sequence[str]) -> None:
        """Raise naming row and column of a code that is not an integer in 0..255."""
        if raw.ndim != 3 or raw.shape[1] != 2 or raw.shape[2] < 2:
            raise MeasurementSetError(f'raw: shape {raw.shape}, expected (N, 2, P) codes')
        flat = np.asarray(raw, dtype=np.float64).reshape(raw.shape[0], -1)
        bad = (flat < 0) | (flat > 255) | (flat != np.round(flat))
        if bad.any():
            r, c = np.argwhere(bad)[0]
            raise MeasurementSetError(f"row {r}, column '{columns[c]}': code {flat[r, c]} is "
                                      'not an integer in 0..255')

    def measurement_from_images(self, values: np.ndarray, encoding: str) -> np.ndarray:
        """Convert images of any width with codes up to 8 bits (the fit infers the width)."""
        cfg = SimpleNamespace(pixel_count=values.shape[-1], readout_bits=8)
        return image.codes_from_images(values, encoding, cfg)

    def measurement_raw(self, raw: np.ndarray) -> np.ndarray:
        """Return uint8 codes (N, 2, P); of R reads per sample the first is kept."""
        arr = np.asarray(raw)
        if arr.ndim == 4:
            arr = arr[:, :, 0]
        return arr.astype(np.uint8)

    def sim_params(self, cfg: ArrayConfig, **overrides: Any) -> Any:
        """Return :meth:`ArraySimParams.from_config`."""
        from sun_sensor_ros.core.array.sim import ArraySimParams
        return ArraySimParams.from_config(cfg, **overrides)

    def simulate(self, sun: np.ndarray, params: Any,
                 rng: Optional[np.random.Generator] = None,
                 earth_ref: Optional[np.ndarray] = None) -> np.ndarray:
        """Return :func:`simulate_array` codes as (n, 2, P) or (n, 2, R, P)."""
        from sun_sensor_ros.core.array.sim import simulate_array
        cx, cy = simulate_array(sun, params, rng, earth_ref)
        return np.stack([cx, cy], axis=1)

    def corrupt(self, raw: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Return ``raw`` with the X array shifted by 7 pixels per sample."""
        out = np.array(raw)
        out[:, 0] = np.roll(out[:, 0], 7, axis=-1)
        return out

    @property
    def sim_node_specs(self) -> Tuple[ParamSpec, ...]:
        """Return the simulator node's overrides (:data:`SIM_NODE_PARAMS`)."""
        from sun_sensor_ros.core.array.sim import SIM_NODE_PARAMS
        return SIM_NODE_PARAMS

    def sim_node_params(self, cfg: Any, values: Mapping[str, Any]) -> Any:
        """Return :meth:`sim_params` with :func:`sim_node_overrides` of ``values``."""
        from sun_sensor_ros.core.array.sim import sim_node_overrides
        return self.sim_params(cfg, **sim_node_overrides(values))

    def sim_scaled(self, params: Any, factor: float) -> Any:
        """Return ``params`` with ``intensity`` times ``factor``."""
        from dataclasses import replace
        return replace(params, intensity=params.intensity * factor)

    def effect_context(self, sun: np.ndarray, params: Any) -> Dict[str, Any]:
        """Return the pixels lit in more than 5 % of ``sun`` (dead-pixel draws)."""
        from sun_sensor_ros.core.array.effects import effect_context
        return effect_context(sun, params)

    def effects(self) -> Mapping[str, Any]:
        """Return ARRAY_EFFECTS."""
        from sun_sensor_ros.core.array.effects import ARRAY_EFFECTS
        return ARRAY_EFFECTS

    def calibrate(self, ms: Any, base: Mapping[str, Any], fit: Optional[Sequence[str]] = None,
                  clip_sigma: float = 4.0, progress: Optional[Callable[[int], Any]] = None,
                  **options: Any) -> Any:
        """Fit the per-side linear calibration and the mask (:func:`fit_array`)."""
        from sun_sensor_ros.core.array.calibrate import fit_array
        return fit_array(ms, base, fit, clip_sigma, progress, **options)

    def min_calibration_samples(self) -> int:
        """Return the fewest samples an array calibration takes."""
        from sun_sensor_ros.core.array.calibrate import min_samples_array
        return min_samples_array()

    def gap_model(self, ms: Any, values: Mapping[str, Any]) -> Any:
        """Return an :class:`ArrayGapModel` (probit likelihood of the 1-bit codes)."""
        from sun_sensor_ros.core.array.gap_model import ArrayGapModel
        return ArrayGapModel(ms, values)

    def nominal_params(self, **options: Any) -> Tuple[Dict[str, Any], str]:
        """Return the defaults: the identity calibration of the nominal geometry."""
        cfg = ArrayConfig(frame_id='sun_sensor_array')
        header = ('DESCENT array sun sensor: parameters of the array_sun_sensor node, keyed\n'
                  '/**/ so it loads in any namespace. The identity calibration of the nominal\n'
                  'geometry; fit a real sensor with sun_sensor_calibrate.\n')
        values = cfg.to_params()
        return {s.name: values[s.name] for s in ARRAY_PARAMS}, header

    def time_series(self, stamps_ns: np.ndarray, angles_deg: np.ndarray, cfg: ArrayConfig
                    ) -> Tuple[bool, str]:
        """Return :func:`time_series_check` with the decoder's jump parameters."""
        return time_series_check(stamps_ns, angles_deg, cfg.jump_limit_deg,
                                 cfg.max_rate_deg_s, cfg.jump_gap_s)


KIND = ArrayKind()
