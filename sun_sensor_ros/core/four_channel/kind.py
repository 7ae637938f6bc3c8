# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The message path every kind of four analog channels in a 2x2 image shares (quadrant, PSD).

A subclass names its channels (:attr:`FourChannelKind.channels`, the measurement-set
columns in raw order) and implements the decoding members; the telemetry image layout is
:mod:`sun_sensor_ros.core.four_channel.image`, and the measurement-set part is the shared
:class:`~sun_sensor_ros.core.four_channel.parts.ChannelColumns`.
"""

from typing import Any, Mapping, Tuple

import numpy as np

from sun_sensor_ros.core.four_channel import image
from sun_sensor_ros.core.kind import SensorKind
from sun_sensor_ros.core.parts import MEASUREMENTS

__all__ = ['FourChannelKind']


class FourChannelKind(SensorKind):
    """A kind whose raw sample is four channels ``(n, 4)`` sent as a 2x2 image."""

    #: The four channel names, in raw order (the measurement-set columns).
    channels: Tuple[str, str, str, str] = ('A', 'B', 'C', 'D')
    #: Inherited by the subclasses, which add their own (module paths are absolute here:
    #: a relative one would resolve against the subclass's package).
    parts: Mapping[str, str] = {
        MEASUREMENTS: 'sun_sensor_ros.core.four_channel.parts:ChannelColumns'}

    def from_images(self, values: np.ndarray, encoding: str, cfg: Any) -> np.ndarray:
        """Return channel readings (n, 4) of 2x2 images (module ``image``)."""
        return image.signals_from_images(values, encoding, cfg)

    def to_images(self, raw: np.ndarray, cfg: Any) -> Tuple[np.ndarray, str]:
        """Return 2x2 32FC1 images of channel readings."""
        return image.images_from_signals(raw, cfg)
