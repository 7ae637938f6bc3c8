# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The HORYU-IV quadrant-photodiode pinhole sensor as a sensor kind (the plug-in descriptor)."""

from typing import Any, Callable, Dict, Mapping, Optional, Sequence, Tuple

import numpy as np

from sun_sensor_ros.core.kind import Decoder, StatusExtra
from sun_sensor_ros.core.params import ParamSpec
from sun_sensor_ros.core.quadrant.config import QUADRANT_PARAMS, QuadrantConfig
from sun_sensor_ros.core.quadrant.decode import EXTRAS, QuadrantDecoder, warm_up
from sun_sensor_ros.core.quadrant.four_channel import FourChannelKind

__all__ = ['KIND', 'QuadrantKind']


class QuadrantKind(FourChannelKind):
    """Four photodiode channels under a pinhole (Faizullin, Hiraki, Cho 2017)."""

    channels = ('A', 'B', 'C', 'D')

    name = 'quadrant'
    title = 'HORYU-IV quadrant-photodiode pinhole sun sensor'
    node_name = 'quadrant_sun_sensor'
    params_file = 'horyu4_quadrant.yaml'
    sweep_range_deg = 5.0
    sweep_step_deg = 0.25
    validation_fov_deg = 5.0
    calibration_options = ('model',)
    calibration_models = ('physical', 'regression')

    @property
    def own_specs(self) -> Tuple[ParamSpec, ...]:
        """Return QUADRANT_PARAMS."""
        return tuple(QUADRANT_PARAMS)

    def config(self, values: Mapping[str, Any]) -> QuadrantConfig:
        """Return :meth:`QuadrantConfig.from_params` of ``values``."""
        return QuadrantConfig.from_params(values)

    @property
    def extras(self) -> Tuple[StatusExtra, ...]:
        """Return the decoder's status extras: lit quadrants, saturated channel, spot."""
        return EXTRAS

    def decoder(self, cfg: QuadrantConfig) -> Decoder:
        """Return a :class:`QuadrantDecoder`."""
        return QuadrantDecoder(cfg)

    def warm_up(self, cfg: QuadrantConfig) -> None:
        """Compile or load the decode kernels."""
        warm_up(cfg)

    def sim_params(self, cfg: QuadrantConfig, **overrides: Any) -> Any:
        """Return :meth:`QuadrantSimParams.from_config`."""
        from sun_sensor_ros.core.quadrant.sim import QuadrantSimParams
        return QuadrantSimParams.from_config(cfg, **overrides)

    def simulate(self, sun: np.ndarray, params: Any,
                 rng: Optional[np.random.Generator] = None,
                 earth_ref: Optional[np.ndarray] = None) -> np.ndarray:
        """Return :func:`simulate_quadrant` volts (n, 4)."""
        from sun_sensor_ros.core.quadrant.sim import simulate_quadrant
        return simulate_quadrant(sun, params, rng, earth_ref)

    def effect_context(self, sun: np.ndarray, params: Any) -> Dict[str, Any]:
        """Return the noise-free peak channel (V) over ``sun`` (saturation draws)."""
        from sun_sensor_ros.core.quadrant.effects import effect_context
        return effect_context(sun, params)

    def effects(self) -> Mapping[str, Any]:
        """Return QUADRANT_EFFECTS."""
        from sun_sensor_ros.core.quadrant.effects import QUADRANT_EFFECTS
        return QUADRANT_EFFECTS

    def calibrate_physical(self, ms: Any, base: Mapping[str, Any],
                           fit: Optional[Sequence[str]], clip_sigma: float,
                           progress: Optional[Callable[[int], Any]], **options: Any) -> Any:
        """Fit the pinhole model (:func:`fit_quadrant`) after the orientation check."""
        from sun_sensor_ros.core.quadrant.calibrate import fit_quadrant
        base, finding = self._oriented(ms, base)
        out = fit_quadrant(ms, base, fit, clip_sigma, progress, **options)
        out.notes.insert(0, finding)
        return out

    @staticmethod
    def _oriented(ms: Any, base: Mapping[str, Any]) -> Tuple[Dict[str, Any], str]:
        """Return ``base`` with the polarity and channel map the data show, where clear."""
        from sun_sensor_ros.core.frontend import CHANNEL_MAP, fix_polarity
        from sun_sensor_ros.core.quadrant.orientation import find_orientation
        from sun_sensor_ros.core.regression.calibrate import light_of
        out, polarity = fix_polarity(ms.raw, base)
        cmap, finding = find_orientation(light_of(ms.raw, out), ms.angles_deg())
        if cmap is not None and tuple(cmap) != (0, 1, 2, 3):
            old = list(out[CHANNEL_MAP])
            out[CHANNEL_MAP] = [old[k] for k in cmap]
            finding += f': {CHANNEL_MAP} {old} -> {out[CHANNEL_MAP]} applied'
        return out, (f'{polarity}; ' if polarity else '') + 'orientation: ' + finding

    def min_calibration_samples(self) -> int:
        """Return the fewest samples a quadrant calibration takes."""
        from sun_sensor_ros.core.quadrant.calibrate import min_samples_quadrant
        return min_samples_quadrant()

    def gap_model(self, ms: Any, values: Mapping[str, Any]) -> Any:
        """Return a :class:`QuadrantGapModel` (Gaussian channel residuals)."""
        from sun_sensor_ros.core.quadrant.gap_model import QuadrantGapModel
        return QuadrantGapModel(ms, values)

    def nominal_params(self, **options: Any) -> Tuple[Dict[str, Any], str]:
        """Return :func:`nominal_params` (the polynomials fitted to the nominal simulator)."""
        from sun_sensor_ros.core.quadrant.nominal import nominal_params
        return nominal_params(**options)


KIND = QuadrantKind()
