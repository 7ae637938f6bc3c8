# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The PSD sensor's catalogue of candidate unmodelled effects (gap diagnosis), its gap part.

The effects a pinhole over any four-channel detector has (pinhole offset and height, gain
mismatch, dark offsets, diffuse albedo, a rotation about the boresight) act on the same
:class:`~sun_sensor_ros.core.psd.sim.PsdSimParams` field names
(:mod:`sun_sensor_ros.core.four_channel.effects`); the PSD adds its own: a pincushion
coefficient that differs from the one modelled. Not the source's angular size: a PSD reads
the spot's centroid, independent of the spot's size (the datasheets' point), so a larger
lamp leaves no trace in the data.
"""

from dataclasses import replace
from typing import Any, Dict, Tuple

import numpy as np

from sun_sensor_ros.core.effects import Effect, EffectParam, Theta
from sun_sensor_ros.core.four_channel.effects import four_channel_effects
from sun_sensor_ros.core.four_channel.parts import FourChannelGap

__all__ = ['Gap', 'PSD_EFFECTS']


def _pincushion(base: Any, th: np.ndarray) -> Any:
    return replace(base, pincushion_k=float(base.pincushion_k) + float(th[0]))


def _pincushion_sample(rng: np.random.Generator, base: Any, ctx: Dict[str, float]) -> Theta:
    d = float(rng.uniform(0.05, 0.15))
    return np.array([d if rng.random() < 0.5 else -d])


PSD_EFFECTS: Dict[str, Effect] = {
    **four_channel_effects('psd'),
    'pincushion_error': Effect(
        'pincushion_error', 'psd',
        'the tetra-lateral distortion is stronger or weaker than modelled (electrode '
        'shape, sheet-resistance non-uniformity)',
        (EffectParam('d_pincushion_k', '', 0.0, -0.3, 0.3, 0.05, 0.15, True, 0.02),),
        _pincushion, _pincushion_sample),
}


class Gap(FourChannelGap):
    """The PSD's gap part: :data:`PSD_EFFECTS`, the Gaussian channel likelihood."""

    catalogue = PSD_EFFECTS
    validation_fov_deg = 20.0

    def gap_model(self, ms: Any, values: Any) -> Any:
        """Return a :class:`~sun_sensor_ros.core.psd.gap_model.PsdGapModel`."""
        from sun_sensor_ros.core.psd.gap_model import PsdGapModel
        return PsdGapModel(ms, values)

    def model_classes(self) -> Tuple[Any, ...]:
        """Return the PSD physics as a model class (:class:`PsdPinhole`)."""
        from sun_sensor_ros.core.psd.model_class import MODEL
        return (MODEL,)
