# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Parameters and the frozen configuration of the PSD sun-sensor decoder.

:data:`PSD_PARAMS` declares every parameter once (the geometry read-only, the front end of
:mod:`sun_sensor_ros.core.frontend` with its levels bounded relative to the full scale,
the regression block of :mod:`sun_sensor_ros.core.regression`); :class:`PsdConfig` is the
typed, frozen view the decoder uses. Channels are ``[X1, X2, Y1, Y2]``.
"""

from dataclasses import dataclass, fields, replace
from typing import Any, Dict, Mapping, Tuple

from sun_sensor_ros.core.errors import ParameterError
from sun_sensor_ros.core.frontend import (check_four_values, check_relative_ranges,
                                          FourChannelSignal, front_end_rows)
from sun_sensor_ros.core.params import fields_from_table, params_from_fields, ParamSpec
from sun_sensor_ros.core.psd.physics import LATERAL_TYPES
from sun_sensor_ros.core.regression.params import (check_regression, METHOD,
                                                   regression_rows, RegressionFields)

__all__ = ['DECODER_METHODS', 'PSD_PARAMS', 'PsdConfig']

#: 'ratio': the position formula (tetra-lateral: its distortion inverted); 'regression'.
DECODER_METHODS = ('ratio', METHOD)

_FS_V = 3.3


def _row(name: str, field: str, **spec: Any) -> Tuple[str, str, Dict[str, Any]]:
    """Return one table row: (parameter name, dataclass field, ParamSpec keywords)."""
    return name, field, spec


_TABLE = (
    _row('frame_id', 'frame_id', default='sun_sensor_psd',
         description='frame_id of the published sun_vector'),
    _row('geometry.lateral', 'lateral', default='tetra', choices=LATERAL_TYPES, read_only=True,
         description="PSD type: 'duo' (two resistive layers) or 'tetra' (four electrodes on "
                     'one layer, pincushion-distorted)'),
    _row('geometry.pinhole_height_mm', 'pinhole_height_mm', default=5.0, min=0.1, max=100.0,
         read_only=True, description='pinhole height h above the PSD plane (mm)'),
    _row('geometry.active_length_mm', 'active_length_mm', default=5.0, min=0.1, max=100.0,
         read_only=True, description='side L of the square active area (mm)'),
    _row('geometry.pinhole_offset_x_mm', 'pinhole_offset_x_mm', default=0.0, min=-5.0,
         max=5.0, read_only=True, description='pinhole x position over the PSD centre (mm)'),
    _row('geometry.pinhole_offset_y_mm', 'pinhole_offset_y_mm', default=0.0, min=-5.0,
         max=5.0, read_only=True, description='pinhole y position over the PSD centre (mm)'),
    _row('geometry.pincushion_k', 'pincushion_k', default=0.3, min=0.0, max=0.32,
         read_only=True,
         description="tetra-lateral distortion k: ratio xi' = xi (1 - k eta^2) (duo: unused; "
                     'below 1/3 the map is one-to-one)'),
    *front_end_rows(_FS_V, 12, 0.0066),
    _row('calibration.status', 'calibration_status', default='uncalibrated',
         description="origin of the calibration values ('nominal-model', 'fitted', ...)"),
    _row('decoder.method', 'decoder_method', default='ratio', choices=DECODER_METHODS,
         description="'ratio' (position formula, tetra distortion inverted) or "
                     "'regression' (geometry-free, the regression.* parameters)"),
    _row('decoder.iterations', 'iterations', default=8, min=1, max=50,
         description='Newton steps inverting the tetra-lateral distortion'),
    _row('thresholds.sun_presence_v', 'sun_presence_v', default=0.2, min=0.0, max=1e12,
         description='minimum four-channel sum for the sun to count as present'),
    _row('thresholds.max_position', 'max_position', default=0.95, min=0.05, max=1.0,
         description='largest |centroid| / (L/2) of a valid output; beyond, the spot is '
                     'leaving the active area (OUT_OF_FOV)'),
    _row('thresholds.max_sigma_deg', 'max_sigma_deg', default=1.0, min=0.0, max=180.0,
         description='largest estimated 1-sigma angle error (deg) of a valid output'),
    *regression_rows(),
)

PSD_PARAMS: Tuple[ParamSpec, ...] = tuple(ParamSpec(name=n, **kw) for n, _, kw in _TABLE)


@dataclass(frozen=True)
class PsdConfig(RegressionFields, FourChannelSignal):
    """Typed, validated PSD decoder configuration (see :data:`PSD_PARAMS`).

    Lengths in mm, signals in the raw unit, angles in deg; channel tuples [X1, X2, Y1, Y2].
    """

    frame_id: str = 'sun_sensor_psd'
    lateral: str = 'tetra'
    pinhole_height_mm: float = 5.0
    active_length_mm: float = 5.0
    pinhole_offset_x_mm: float = 0.0
    pinhole_offset_y_mm: float = 0.0
    pincushion_k: float = 0.3
    signal_unit: str = 'V'
    full_scale_v: float = _FS_V
    adc_bits: int = 12
    counts_to_v: float = _FS_V / 4095.0
    polarity: Tuple[int, ...] = (1, 1, 1, 1)
    channel_map: Tuple[int, ...] = (0, 1, 2, 3)
    channel_gain: Tuple[float, ...] = (1.0, 1.0, 1.0, 1.0)
    dark_offset_v: Tuple[float, ...] = (0.0, 0.0, 0.0, 0.0)
    noise_sigma_v: float = 0.0066
    calibration_status: str = 'uncalibrated'
    decoder_method: str = 'ratio'
    iterations: int = 8
    sun_presence_v: float = 0.2
    max_position: float = 0.95
    max_sigma_deg: float = 1.0

    def __post_init__(self) -> None:
        """Check cross-parameter consistency (single values are checked by the specs)."""
        check_relative_ranges({_PARAM_OF[f]: getattr(self, f) for f in _RELATIVE_FIELDS},
                              self.full_scale_v)
        check_four_values({_PARAM_OF[n]: getattr(self, n)
                           for n in ('channel_gain', 'dark_offset_v', 'polarity')})
        check_regression(self.reg_form, (self.reg_degree_x, self.reg_degree_y),
                         (self.reg_coef_x, self.reg_coef_y),
                         (self.reg_pattern_x, self.reg_pattern_y))
        for name, choices in (('decoder_method', DECODER_METHODS), ('lateral', LATERAL_TYPES)):
            if getattr(self, name) not in choices:
                raise ParameterError(_PARAM_OF[name], f"'{getattr(self, name)}' is not one of "
                                     + ', '.join(choices))

    @property
    def half_mm(self) -> float:
        """Half the active length L / 2 (mm): the centroid's normalisation."""
        return 0.5 * self.active_length_mm

    @classmethod
    def from_params(cls, values: Mapping[str, Any]) -> 'PsdConfig':
        """Build from full dotted names (missing names take their defaults; re-validated)."""
        return cls(**fields_from_table(_TABLE, PSD_PARAMS, values, 'psd'))

    def to_params(self) -> Dict[str, Any]:
        """Return the full dotted-name mapping (lists for arrays); from_params round trip."""
        return params_from_fields(_TABLE, self)

    def replace(self, **changes: Any) -> 'PsdConfig':
        """Return a copy with some fields changed (validated again)."""
        return replace(self, **changes)


_PARAM_OF = {fname: name for name, fname, _ in _TABLE}
_RELATIVE_FIELDS = ('dark_offset_v', 'noise_sigma_v', 'sun_presence_v', 'polarity',
                    'channel_map', 'signal_unit')
assert {f.name for f in fields(PsdConfig)} == set(_PARAM_OF), 'table and fields differ'
