# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The PSD pinhole sun sensor as a sensor kind (the plug-in descriptor)."""

from typing import Any, Callable, Dict, Mapping, Optional, Sequence, Tuple

import numpy as np

from sun_sensor_ros.core.kind import Decoder, StatusExtra
from sun_sensor_ros.core.params import ParamSpec
from sun_sensor_ros.core.psd.config import PSD_PARAMS, PsdConfig
from sun_sensor_ros.core.psd.decode import EXTRAS, PsdDecoder, warm_up
from sun_sensor_ros.core.quadrant.four_channel import FourChannelKind

__all__ = ['KIND', 'PsdKind']


class PsdKind(FourChannelKind):
    """Four electrode currents of a position-sensitive detector under a pinhole."""

    # The telemetry is a 2x2 image of four channels, laid out as the quadrant's.
    channels = ('X1', 'X2', 'Y1', 'Y2')

    name = 'psd'
    title = 'position-sensitive-detector (duo/tetra-lateral) pinhole sun sensor'
    node_name = 'psd_sun_sensor'
    params_file = 'psd_tetra.yaml'
    sweep_range_deg = 20.0
    sweep_step_deg = 1.0
    validation_fov_deg = 20.0
    calibration_options = ('model',)
    calibration_models = ('physical', 'regression')

    @property
    def own_specs(self) -> Tuple[ParamSpec, ...]:
        """Return PSD_PARAMS."""
        return tuple(PSD_PARAMS)

    def config(self, values: Mapping[str, Any]) -> PsdConfig:
        """Return :meth:`PsdConfig.from_params` of ``values``."""
        return PsdConfig.from_params(values)

    @property
    def extras(self) -> Tuple[StatusExtra, ...]:
        """Return the decoder's status extras: the decoded spot centroid."""
        return EXTRAS

    def decoder(self, cfg: PsdConfig) -> Decoder:
        """Return a :class:`PsdDecoder`."""
        return PsdDecoder(cfg)

    def warm_up(self, cfg: PsdConfig) -> None:
        """Compile or load the decode kernel."""
        warm_up(cfg)

    def sim_params(self, cfg: PsdConfig, **overrides: Any) -> Any:
        """Return :meth:`PsdSimParams.from_config`."""
        from sun_sensor_ros.core.psd.sim import PsdSimParams
        return PsdSimParams.from_config(cfg, **overrides)

    def simulate(self, sun: np.ndarray, params: Any,
                 rng: Optional[np.random.Generator] = None,
                 earth_ref: Optional[np.ndarray] = None) -> np.ndarray:
        """Return :func:`simulate_psd` readings (n, 4) (no Earth albedo: ``earth_ref`` unused)."""
        from sun_sensor_ros.core.psd.sim import simulate_psd
        return simulate_psd(sun, params, rng)

    def effect_context(self, sun: np.ndarray, params: Any) -> Dict[str, Any]:
        """Return the noise-free peak channel over ``sun``."""
        from sun_sensor_ros.core.psd.effects import effect_context
        return effect_context(sun, params)

    def effects(self) -> Mapping[str, Any]:
        """Return PSD_EFFECTS."""
        from sun_sensor_ros.core.psd.effects import PSD_EFFECTS
        return PSD_EFFECTS

    def calibrate_physical(self, ms: Any, base: Mapping[str, Any],
                           fit: Optional[Sequence[str]], clip_sigma: float,
                           progress: Optional[Callable[[int], Any]], **options: Any) -> Any:
        """Fit the PSD model (:func:`fit_psd`)."""
        from sun_sensor_ros.core.psd.calibrate import fit_psd
        return fit_psd(ms, base, fit, clip_sigma, progress, **options)

    def min_calibration_samples(self) -> int:
        """Return the fewest samples a PSD calibration takes."""
        from sun_sensor_ros.core.psd.calibrate import MIN_SAMPLES
        return MIN_SAMPLES

    def gap_model(self, ms: Any, values: Mapping[str, Any]) -> Any:
        """Return a :class:`PsdGapModel` (Gaussian channel residuals)."""
        from sun_sensor_ros.core.psd.gap_model import PsdGapModel
        return PsdGapModel(ms, values)

    def model_classes(self) -> Tuple[Any, ...]:
        """Return the PSD physics as a model class (:class:`PsdPinhole`)."""
        from sun_sensor_ros.core.psd.model_class import MODEL
        return (MODEL,)

    def nominal_params(self, **options: Any) -> Tuple[Dict[str, Any], str]:
        """Return :func:`nominal_params` (the nominal tetra-lateral geometry)."""
        from sun_sensor_ros.core.psd.nominal import nominal_params
        return nominal_params(**options)


KIND = PsdKind()
