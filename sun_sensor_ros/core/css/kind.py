# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The coarse sun sensor as a sensor kind (the plug-in descriptor, kept thin).

The raw sample is ``(n, N)`` diode readings, telemetry a 1 x N image; the parts (the
measurement-set columns ``d0 .. d{N-1}``, simulation, calibration, gap) live in the
kind's own modules.
"""

from typing import Any, Mapping, Tuple

import numpy as np

from sun_sensor_ros.core.css import image
from sun_sensor_ros.core.css.config import CSS_PARAMS, CssConfig
from sun_sensor_ros.core.css.decode import CssDecoder, EXTRAS, warm_up
from sun_sensor_ros.core.kind import Decoder, SensorKind, StatusExtra
from sun_sensor_ros.core.params import ParamSpec
from sun_sensor_ros.core.parts import CALIBRATION, GAP, MEASUREMENTS, SIMULATION

__all__ = ['CssKind', 'KIND']


class CssKind(SensorKind):
    """N >= 3 cosine-law photodiodes of any normals (faces, a pyramid, any list)."""

    name = 'css'
    params_file = 'css_six_faces.yaml'
    parts = {MEASUREMENTS: '.columns:Columns', SIMULATION: '.sim:Simulation',
             CALIBRATION: '.calibrate:Calibration', GAP: '.effects:Gap'}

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


KIND = CssKind()
