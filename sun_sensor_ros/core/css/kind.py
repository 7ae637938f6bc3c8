# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The coarse sun sensor as a sensor kind (the plug-in descriptor, kept thin).

Every method hands over to the kind's modules; the raw sample is ``(n, N)`` diode
readings, measurement-set columns ``d0 .. d{N-1}``, telemetry a 1 x N image.
"""

from dataclasses import replace
import re
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from sun_sensor_ros.core.css import image
from sun_sensor_ros.core.css.config import CSS_PARAMS, CssConfig
from sun_sensor_ros.core.css.decode import CssDecoder, EXTRAS, warm_up
from sun_sensor_ros.core.errors import MeasurementSetError
from sun_sensor_ros.core.kind import Decoder, SensorKind, StatusExtra
from sun_sensor_ros.core.measurements import missing_columns_text
from sun_sensor_ros.core.params import ParamSpec

__all__ = ['CssKind', 'KIND']

_DIODE_RE = re.compile(r'^d(\d+)$')


class CssKind(SensorKind):
    """N >= 3 cosine-law photodiodes of any normals (faces, a pyramid, any list)."""

    name = 'css'
    title = 'coarse sun sensor (cosine-law photodiodes)'
    node_name = 'css_sun_sensor'
    params_file = 'css_six_faces.yaml'
    encodings = image.ENCODINGS
    stateful = False
    raw_columns_text = 'd0 .. d{N-1}'
    calibration_models = ('cosine',)
    sweep_range_deg = 80.0
    sweep_step_deg = 2.0
    validation_fov_deg = 60.0

    @property
    def own_specs(self) -> Tuple[ParamSpec, ...]:
        """Return CSS_PARAMS."""
        return tuple(CSS_PARAMS)

    def config(self, values: Mapping[str, Any]) -> CssConfig:
        """Return :meth:`CssConfig.from_params` of ``values``."""
        return CssConfig.from_params(values)

    @property
    def extras(self) -> Tuple[StatusExtra, ...]:
        """Return the status extras: lit diodes, chi-square, intensity, Earth corrected."""
        return EXTRAS

    def decoder(self, cfg: CssConfig) -> Decoder:
        """Return a :class:`CssDecoder` (its decode takes an optional Earth direction)."""
        return CssDecoder(cfg)

    def warm_up(self, cfg: CssConfig) -> None:
        """Compile or load the decode kernel."""
        warm_up(cfg)

    def from_images(self, values: np.ndarray, encoding: str, cfg: CssConfig) -> np.ndarray:
        """Return diode readings (n, N) of 1 x N images (module ``image``)."""
        return image.readings_from_images(values, encoding, cfg)

    def to_images(self, raw: np.ndarray, cfg: CssConfig) -> Tuple[np.ndarray, str]:
        """Return 1 x N 32FC1 images of diode readings."""
        return image.images_from_readings(raw, cfg)

    def measurement_from_images(self, values: np.ndarray, encoding: str) -> np.ndarray:
        """Return readings of recorded images of any width (the images carry N)."""
        width = int(values.shape[2]) if values.ndim == 3 else 0
        return image.readings_from_images(values, encoding, self.config({}), width)

    def raw_columns(self, sample_shape: Tuple[int, ...]) -> List[str]:
        """Return d0 .. d{N-1} for samples (N,)."""
        from sun_sensor_ros.core.css.calibrate import diode_names
        return diode_names(int(sample_shape[0]) if sample_shape else 0)

    def find_raw_columns(self, names: Sequence[str]
                         ) -> Optional[Tuple[List[int], Tuple[int, ...]]]:
        """Return the indices of d0 .. d{N-1} (contiguous from d0, or an error), or None."""
        found = {int(m.group(1)): i for i, nm in enumerate(names)
                 for m in [_DIODE_RE.match(nm)] if m}
        if not found:
            return None
        n = max(found) + 1
        missing = [f'd{k}' for k in range(n) if k not in found]
        if missing:
            raise MeasurementSetError(f'{missing_columns_text(missing, names)}; the css '
                                      f'sensor needs d0 .. d{n - 1}')
        if n < 3:
            raise MeasurementSetError(f'the css sensor needs at least 3 diode columns '
                                      f'(d0, d1, d2), got {n}')
        return [found[k] for k in range(n)], (n,)

    def check_raw(self, raw: np.ndarray, columns: Sequence[str]) -> None:
        """Accept any finite readings of shape (n, N) (the generic check already ran)."""
        if raw.ndim != 2 or raw.shape[1] < 3:
            raise MeasurementSetError(f'raw: shape {raw.shape}, expected (n, N >= 3) '
                                      f'[{self.raw_columns_text}]')

    def sim_params(self, cfg: CssConfig, **overrides: Any) -> Any:
        """Return :meth:`CssSimParams.from_config`."""
        from sun_sensor_ros.core.css.sim import CssSimParams
        return CssSimParams.from_config(cfg, **overrides)

    def simulate(self, sun: np.ndarray, params: Any,
                 rng: Optional[np.random.Generator] = None,
                 earth_ref: Optional[np.ndarray] = None) -> np.ndarray:
        """Return :func:`simulate_css` readings (n, N)."""
        from sun_sensor_ros.core.css.sim import simulate_css
        return simulate_css(sun, params, rng, earth_ref)

    def corrupt(self, raw: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Return ``raw`` with one diode a quarter of the full scale higher per sample."""
        out = np.array(raw, dtype=np.float64)
        out[np.arange(len(out)), rng.integers(0, out.shape[1], len(out))] += 0.8
        return out

    @property
    def sim_node_specs(self) -> Tuple[ParamSpec, ...]:
        """Return the simulator node's overrides (noise, ADC, albedo)."""
        from sun_sensor_ros.core.css.sim import SIM_NODE_PARAMS
        return SIM_NODE_PARAMS

    def sim_node_params(self, cfg: Any, values: Mapping[str, Any]) -> Any:
        """Return :meth:`sim_params` with :func:`sim_node_overrides` of ``values``."""
        from sun_sensor_ros.core.css.sim import sim_node_overrides
        return self.sim_params(cfg, **sim_node_overrides(values))

    def sim_scaled(self, params: Any, factor: float) -> Any:
        """Return ``params`` with the sun's intensity times ``factor`` (0: eclipse)."""
        return replace(params, intensity=params.intensity * factor)

    def effect_context(self, sun: np.ndarray, params: Any) -> Dict[str, Any]:
        """Return the noise-free peak diode signal over ``sun``."""
        from sun_sensor_ros.core.css.effects import effect_context
        return effect_context(sun, params)

    def effects(self) -> Mapping[str, Any]:
        """Return CSS_EFFECTS."""
        from sun_sensor_ros.core.css.effects import CSS_EFFECTS
        return CSS_EFFECTS

    def calibrate(self, ms: Any, base: Mapping[str, Any], fit: Optional[Sequence[str]] = None,
                  clip_sigma: float = 4.0, progress: Optional[Callable[[int], Any]] = None,
                  **options: Any) -> Any:
        """Fit normals, gains and dark levels (:func:`fit_css`)."""
        from sun_sensor_ros.core.css.calibrate import fit_css
        options.pop('model', None)       # one model class: the cosine law
        return fit_css(ms, base, fit, clip_sigma, progress, **options)

    def min_calibration_samples(self) -> int:
        """Return the fewest samples a CSS calibration takes."""
        from sun_sensor_ros.core.css.calibrate import MIN_SAMPLES
        return MIN_SAMPLES

    def gap_model(self, ms: Any, values: Mapping[str, Any]) -> Any:
        """Return a :class:`CssGapModel` (Gaussian diode residuals)."""
        from sun_sensor_ros.core.css.gap_model import CssGapModel
        return CssGapModel(ms, values)

    def nominal_params(self, **options: Any) -> Tuple[Dict[str, Any], str]:
        """Return :func:`nominal_params` (six faces)."""
        from sun_sensor_ros.core.css.nominal import nominal_params
        return nominal_params(**options)


KIND = CssKind()
