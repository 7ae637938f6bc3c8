# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The HORYU-IV quadrant-photodiode pinhole sensor as a sensor kind (the plug-in descriptor)."""

from typing import Any, Mapping, Tuple

from sun_sensor_ros.core.four_channel.kind import FourChannelKind
from sun_sensor_ros.core.kind import Decoder, StatusExtra
from sun_sensor_ros.core.params import ParamSpec
from sun_sensor_ros.core.parts import CALIBRATION, GAP, SIMULATION
from sun_sensor_ros.core.quadrant.config import QUADRANT_PARAMS, QuadrantConfig
from sun_sensor_ros.core.quadrant.decode import EXTRAS, QuadrantDecoder, warm_up

__all__ = ['KIND', 'QuadrantKind']


class QuadrantKind(FourChannelKind):
    """Four photodiode channels under a pinhole (Faizullin, Hiraki, Cho 2017)."""

    channels = ('A', 'B', 'C', 'D')
    name = 'quadrant'
    params_file = 'horyu4_quadrant.yaml'
    parts = {**FourChannelKind.parts, SIMULATION: '.sim:Simulation',
             CALIBRATION: '.calibration:Calibration', GAP: '.effects:Gap'}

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


KIND = QuadrantKind()
