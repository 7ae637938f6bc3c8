# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The DESCENT 5-slit linear-array sensor as a sensor kind (the plug-in descriptor)."""

from typing import Any, Mapping, Tuple

import numpy as np

from sun_sensor_ros.core.array import image
from sun_sensor_ros.core.array.config import ARRAY_PARAMS, ArrayConfig
from sun_sensor_ros.core.array.decode import ArrayDecoder, warm_up
from sun_sensor_ros.core.array.layout import STATUS_EXTRAS
from sun_sensor_ros.core.kind import Decoder, SensorKind, StatusExtra
from sun_sensor_ros.core.params import ParamSpec
from sun_sensor_ros.core.parts import CALIBRATION, GAP, MEASUREMENTS, SIMULATION

__all__ = ['ArrayKind', 'KIND']


class ArrayKind(SensorKind):
    """Two linear arrays under a 5-slit chirped mask, 1-bit readout (Bolshakov et al.)."""

    name = 'array'
    params_file = 'descent_array.yaml'
    stateful = True
    parts = {MEASUREMENTS: '.columns:Columns', SIMULATION: '.sim:Simulation',
             CALIBRATION: '.calibrate:Calibration', GAP: '.effects:Gap'}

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


KIND = ArrayKind()
