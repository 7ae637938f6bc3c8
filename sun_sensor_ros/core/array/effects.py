# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The DESCENT array sensor's catalogue of candidate unmodelled effects, its gap part.

Each effect modifies :class:`~sun_sensor_ros.core.array.sim.ArraySimParams` with
``dataclasses.replace`` (see :mod:`sun_sensor_ros.core.effects` for the conventions).
:class:`Gap` is the kind's gap part (:mod:`sun_sensor_ros.core.parts`).
"""

from dataclasses import replace
from typing import Any, Dict, Mapping, Tuple

import numpy as np

from sun_sensor_ros.core.effects import (add2, apply_earth_albedo, EARTH_ALBEDO_PARAMS, Effect,
                                         EffectParam, random_offset_mm, sample_earth_albedo,
                                         Theta)

#: The validation's extended albedo lights its brightest pixel (boresight sun) with this
#: fraction of the lit level: as visible as the stray light's samples, below the threshold.
EARTH_SAMPLE_LEVEL = (0.08, 0.2)


def _a_source(base: Any, th: np.ndarray) -> Any:
    return replace(base, source_diameter_deg=float(base.source_diameter_deg) + float(th[0]))


def _a_stray(base: Any, th: np.ndarray) -> Any:
    return replace(base, stray_light=float(base.stray_light) + float(th[0]))


def _a_dead(base: Any, th: Theta) -> Any:
    x, y = th
    dx = tuple(sorted({int(i) for i in base.dead_pixels_x} | {int(i) for i in x}))
    dy = tuple(sorted({int(i) for i in base.dead_pixels_y} | {int(i) for i in y}))
    return replace(base, dead_pixels_x=dx, dead_pixels_y=dy)


def _a_dead_sample(rng: np.random.Generator, base: Any, ctx: Dict[str, Any]) -> Theta:
    out = []
    for axis in ('x', 'y'):
        lit = np.asarray(ctx.get(f'lit_pixels_{axis}', np.arange(int(base.pixel_count))))
        k = int(rng.integers(1, 4))
        out.append(tuple(sorted(int(i) for i in rng.choice(lit, size=k, replace=False))))
    return (out[0], out[1])


def earth_peak(params: Any) -> float:
    """Return the largest extended-albedo pixel signal (full scale) at the boresight sun."""
    from sun_sensor_ros.core.array.sim import earth_albedo_irradiance
    ix, iy = earth_albedo_irradiance(np.array([[0.0, 0.0, 1.0]]), params)
    return float(max(np.max(ix), np.max(iy)))


def _a_earth_sample(rng: np.random.Generator, base: Any, ctx: Dict[str, Any]) -> Theta:
    return sample_earth_albedo(rng, base, earth_peak, EARTH_SAMPLE_LEVEL, float(base.intensity))


def _a_readout(base: Any, th: np.ndarray) -> Any:
    return replace(base, readout_error_rate=float(base.readout_error_rate) + float(th[0]))


def _a_threshold(base: Any, th: np.ndarray) -> Any:
    return replace(base, threshold_offset=float(base.threshold_offset) + float(th[0]))


def _a_offset(base: Any, th: np.ndarray) -> Any:
    return replace(base, mask_offset_mm=add2(base.mask_offset_mm, th))


def _a_offset_sample(rng: np.random.Generator, base: Any, ctx: Dict[str, float]) -> Theta:
    return random_offset_mm(rng, 0.03, 0.1)


def _a_height(base: Any, th: np.ndarray) -> Any:
    return replace(base, mask_height_error_mm=float(base.mask_height_error_mm) + float(th[0]))


def _a_rotation(base: Any, th: np.ndarray) -> Any:
    return replace(base, mask_rotation_deg=float(base.mask_rotation_deg) + float(th[0]))


ARRAY_EFFECTS: Dict[str, Effect] = {e.name: e for e in (
    Effect('source_angular_size', 'array',
           'the source disc is larger than modelled (lab lamp instead of the sun)',
           (EffectParam('d_diameter_deg', 'deg', 0.0, -0.5, 6.0, 1.5, 3.0, False, 0.5,
                        (1.5, 3.0)),),
           _a_source),
    Effect('stray_light', 'array',
           'a diffuse background (albedo, lab reflections) seen through the slits lifts the '
           'dark pixels, more towards the edge of the FOV',
           (EffectParam('stray_light', 'fraction of full scale with the mask removed', 0.0,
                        0.0, 3.0, 0.3, 0.6, False, 0.15, (0.5,)),),
           _a_stray),
    Effect('extended_albedo', 'array',
           'Earth albedo from a disc tens of degrees wide beside the sun: through the slits '
           'it lights a broad, uneven band of pixels and moves with the sun (stray_light is '
           'its uniform limit)',
           EARTH_ALBEDO_PARAMS, apply_earth_albedo, _a_earth_sample),
    Effect('dead_pixels', 'array', 'pixels that never read lit',
           (), _a_dead, _a_dead_sample, discrete=True),
    Effect('readout_errors', 'array',
           'random readout errors: a read holds, with this probability, a burst of flipped '
           'neighbouring pixels',
           (EffectParam('readout_error_rate', 'per read', 0.0, 0.0, 0.5, 0.03, 0.08, False,
                        0.01, (0.01, 0.05)),),
           _a_readout),
    Effect('threshold_offset', 'array',
           'the comparator threshold differs from its nominal value',
           (EffectParam('threshold_offset', 'fraction of full scale', 0.0, -0.45, 0.45, 0.24,
                        0.3, True, 0.05),),
           _a_threshold),
    Effect('mask_offset', 'array', 'the mask is displaced over the arrays',
           (EffectParam('dx_mm', 'mm', 0.0, -0.3, 0.3, 0.03, 0.1, True, 0.02),
            EffectParam('dy_mm', 'mm', 0.0, -0.3, 0.3, 0.03, 0.1, True, 0.02)),
           _a_offset, _a_offset_sample),
    Effect('mask_height_error', 'array', 'the mask height differs from its design value',
           (EffectParam('dh_mm', 'mm', 0.0, -0.5, 0.5, 0.05, 0.15, True, 0.03),),
           _a_height),
    Effect('mask_rotation', 'array', 'the mask is rotated about the boresight',
           (EffectParam('rotation_deg', 'deg', 0.0, -10.0, 10.0, 1.0, 3.0, True, 0.5),),
           _a_rotation),
)}


class Gap:
    """The array's gap part: :data:`ARRAY_EFFECTS`, the probit likelihood of the codes."""

    validation_fov_deg = 45.0

    def __init__(self, kind: Any) -> None:
        """Diagnose the array kind."""
        self.kind = kind

    def gap_model(self, ms: Any, values: Mapping[str, Any]) -> Any:
        """Return an :class:`~sun_sensor_ros.core.array.gap_model.ArrayGapModel`."""
        from sun_sensor_ros.core.array.gap_model import ArrayGapModel
        return ArrayGapModel(ms, values)

    def effects(self) -> Mapping[str, Effect]:
        """Return :data:`ARRAY_EFFECTS`."""
        return ARRAY_EFFECTS

    def effect_context(self, sun: np.ndarray, params: Any) -> Dict[str, Any]:
        """Return ``lit_pixels_x`` / ``_y``: pixels lit in more than 5 % of sun vectors (n, 3)."""
        from sun_sensor_ros.core.array.sim import array_irradiance
        ix, iy = array_irradiance(sun, params)
        return {'lit_pixels_x': np.flatnonzero(np.mean(ix > 0.5, axis=0) > 0.05),
                'lit_pixels_y': np.flatnonzero(np.mean(iy > 0.5, axis=0) > 0.05)}

    def model_classes(self) -> Tuple[Any, ...]:
        """Return no model classes of the kind's own."""
        return ()
