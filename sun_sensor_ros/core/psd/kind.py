# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""A position-sensitive detector under a pinhole as a sensor kind (the plug-in descriptor)."""

from typing import Any, Mapping, Tuple

from sun_sensor_ros.core.four_channel.kind import FourChannelKind
from sun_sensor_ros.core.kind import Decoder, StatusExtra
from sun_sensor_ros.core.params import ParamSpec
from sun_sensor_ros.core.parts import CALIBRATION, GAP, SIMULATION
from sun_sensor_ros.core.psd.config import PSD_PARAMS, PsdConfig
from sun_sensor_ros.core.psd.decode import EXTRAS, PsdDecoder, warm_up

__all__ = ['KIND', 'PsdKind']


class PsdKind(FourChannelKind):
    """Four electrode currents of a position-sensitive detector under a pinhole."""

    # The telemetry is a 2x2 image of four channels, laid out as the quadrant's.
    channels = ('X1', 'X2', 'Y1', 'Y2')
    name = 'psd'
    params_file = 'psd_tetra.yaml'
    parts = {**FourChannelKind.parts, SIMULATION: '.sim:Simulation',
             CALIBRATION: '.calibrate:Calibration', GAP: '.effects:Gap'}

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


KIND = PsdKind()
