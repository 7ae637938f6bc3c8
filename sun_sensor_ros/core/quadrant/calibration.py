# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The quadrant's calibration part: the front end's orientation, then a fit; the shipped file.

The physical fit (:func:`~sun_sensor_ros.core.quadrant.calibrate.fit_quadrant`) starts from
the polarity and channel map the data show where they are unambiguous
(:func:`~sun_sensor_ros.core.frontend.fix_polarity`,
:func:`~sun_sensor_ros.core.quadrant.orientation.find_orientation`); the regression is the
shared four-channel one (:class:`~sun_sensor_ros.core.four_channel.parts.
FourChannelCalibration`).
"""

from typing import Any, Callable, Dict, Mapping, Optional, Sequence, Tuple

from sun_sensor_ros.core.four_channel.parts import FourChannelCalibration
from sun_sensor_ros.core.frontend import CHANNEL_MAP, fix_polarity
from sun_sensor_ros.core.quadrant.calibrate import fit_quadrant
from sun_sensor_ros.core.quadrant.nominal import nominal_params
from sun_sensor_ros.core.quadrant.orientation import find_orientation
from sun_sensor_ros.core.regression.calibrate import light_of

__all__ = ['Calibration']


class Calibration(FourChannelCalibration):
    """The quadrant's calibration part (:mod:`sun_sensor_ros.core.parts`)."""

    def calibrate_physical(self, ms: Any, base: Mapping[str, Any],
                           fit: Optional[Sequence[str]], clip_sigma: float,
                           progress: Optional[Callable[[int], Any]], **options: Any) -> Any:
        """Fit the pinhole model (:func:`fit_quadrant`) after the orientation check."""
        base, finding = _oriented(ms, base)
        out = fit_quadrant(ms, base, fit, clip_sigma, progress, **options)
        out.notes.insert(0, finding)
        return out

    def nominal_params(self, **options: Any) -> Tuple[Dict[str, Any], str]:
        """Return :func:`nominal_params` (the polynomials fitted to the nominal simulator)."""
        return nominal_params(**options)


def _oriented(ms: Any, base: Mapping[str, Any]) -> Tuple[Dict[str, Any], str]:
    """Return ``base`` with the polarity and channel map the data show, where clear."""
    out, polarity = fix_polarity(ms.raw, base)
    cmap, finding = find_orientation(light_of(ms.raw, out), ms.angles_deg())
    if cmap is not None and tuple(cmap) != (0, 1, 2, 3):
        old = list(out[CHANNEL_MAP])
        out[CHANNEL_MAP] = [old[k] for k in cmap]
        finding += f': {CHANNEL_MAP} {old} -> {out[CHANNEL_MAP]} applied'
    return out, (f'{polarity}; ' if polarity else '') + 'orientation: ' + finding
