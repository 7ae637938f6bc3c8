# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Parameters and the frozen configuration of the HORYU-IV quadrant sun-sensor decoder.

:data:`QUADRANT_PARAMS` declares every parameter once (name, default, description, range);
the node turns them into ROS ParameterDescriptors and the tools validate YAML files against
them. :class:`QuadrantConfig` is the typed, frozen view the core decoder uses.
"""

from dataclasses import dataclass, fields, replace
from typing import Any, Dict, Mapping, Tuple

from sun_sensor_ros.core.errors import ParameterError
from sun_sensor_ros.core.frontend import (check_four_values, check_relative_ranges,
                                          FourChannelSignal, front_end_rows)
from sun_sensor_ros.core.params import fields_from_table, params_from_fields, ParamSpec
from sun_sensor_ros.core.regression.params import (check_regression, METHOD,
                                                   regression_rows, RegressionFields)

__all__ = [
    'DECODER_METHODS',
    'POLY_RATIOS',
    'QUADRANT_PARAMS',
    'QuadrantConfig',
    'SATURATION_METHODS',
]

DECODER_METHODS = ('polynomial', 'polynomial_gaps', 'forward', METHOD)
SATURATION_METHODS = ('none', 'paper', 'censored')
POLY_RATIOS = ('plain', 'gap_corrected')

_FS_V = 3.3
_LSB_V = _FS_V / 4095.0
# Static limit of the level parameters; the real bounds are relative to the full scale
# (core.frontend.RELATIVE_RANGES).
_LEVEL_MAX = 1e12


def _row(name: str, field: str, **spec: Any) -> Tuple[str, str, Dict[str, Any]]:
    """Return one table row: (parameter name, dataclass field, ParamSpec keywords)."""
    return name, field, spec


_TABLE = (
    _row('frame_id', 'frame_id',
         default='sun_sensor_quadrant', description='frame_id of the published sun_vector'),
    _row('geometry.pinhole_diameter_mm', 'pinhole_diameter_mm',
         default=1.0, min=0.01, max=10.0, read_only=True,
         description='pinhole diameter d (mm); the spot radius is d/2',
         aliases=('pinhole_diameter_mm',)),
    _row('geometry.pinhole_height_mm', 'pinhole_height_mm',
         default=5.0, min=0.1, max=100.0, read_only=True,
         description='pinhole height h above the photodiode plane (mm)',
         aliases=('pinhole_height_mm',)),
    _row('geometry.element_size_mm', 'element_size_mm',
         default=1.45, min=0.01, max=50.0, read_only=True,
         description='side L of one square photodiode element (mm; S4349: 1.45)',
         aliases=('element_size_mm',)),
    _row('geometry.gap_mm', 'gap_mm',
         default=0.1, min=0.0, max=5.0, read_only=True,
         description='gap g between neighbouring elements (mm)', aliases=('gap_mm',)),
    _row('geometry.pinhole_offset_x_mm', 'pinhole_offset_x_mm',
         default=0.0, min=-5.0, max=5.0, read_only=True,
         description='pinhole x position over the detector centre (mm)',
         aliases=('pinhole_offset_x_mm',)),
    _row('geometry.pinhole_offset_y_mm', 'pinhole_offset_y_mm',
         default=0.0, min=-5.0, max=5.0, read_only=True,
         description='pinhole y position over the detector centre (mm)',
         aliases=('pinhole_offset_y_mm',)),
    _row('geometry.source_diameter_deg', 'source_diameter_deg',
         default=0.53, min=0.0, max=10.0, read_only=True,
         description='angular diameter of the light source the decoder models (deg; sun 0.53)',
         aliases=('source_diameter_deg',)),
    *front_end_rows(_FS_V, 12, 0.0066),
    _row('calibration.poly_x', 'poly_x',
         default=[0.5, 0.0, 0.0, 0.0], min=-1e3, max=1e3, length=4,
         description='x polynomial [p1, p3, p5, p7]: ratio -> spot x (mm), eq. 13'),
    _row('calibration.poly_y', 'poly_y',
         default=[0.5, 0.0, 0.0, 0.0], min=-1e3, max=1e3, length=4,
         description='y polynomial [p1, p3, p5, p7]: ratio -> spot y (mm), eq. 14'),
    _row('calibration.poly_ratio', 'poly_ratio',
         default='gap_corrected', choices=POLY_RATIOS,
         description=('ratio the polynomials map: plain (eq. 1-2) or gap_corrected '
                      '(eq. 3-4, 12); must match decoder.method polynomial / polynomial_gaps')),
    _row('calibration.k_g', 'k_g',
         default=1.0, min=0.01, max=1e6, description='gap coefficient k_G of eq. 12'),
    _row('calibration.status', 'calibration_status',
         default='uncalibrated',
         description="origin of the calibration values ('nominal-sim', 'fitted', ...)"),
    _row('saturation.u_sat_v', 'u_sat_v',
         default=_FS_V, min=0.0, max=_LEVEL_MAX,
         description='channel saturation level U_sat (V, after dark-offset subtraction)'),
    _row('saturation.crosstalk_k', 'crosstalk_k',
         default=0.0, min=0.0, max=0.99,
         description='fraction k of a clipped excess leaking into the two neighbours, eq. 18'),
    _row('saturation.u_max_v', 'u_max_v',
         default=2.09, min=0.0, max=_LEVEL_MAX,
         description='U_max of eq. 21 (V): median unsaturated four-channel sum over the '
                     'fine FOV'),
    _row('saturation.method', 'saturation_method',
         default='censored', choices=SATURATION_METHODS,
         description="saturation handling: 'none' (flag), 'paper' (eq. 15-26), 'censored'"),
    _row('decoder.method', 'decoder_method',
         default='forward', choices=DECODER_METHODS,
         description="'polynomial' (eq. 1-2, 13-14), 'polynomial_gaps' (eq. 3-14), 'forward', "
                     "'regression' (geometry-free, the regression.* parameters)"),
    _row('decoder.iterations', 'iterations',
         default=4, min=1, max=50,
         description='Gauss-Newton iterations of the forward decoder (the last two on the '
                     'full source model)'),
    _row('decoder.source_points', 'source_points',
         default=4, min=1, max=64,
         description='source-disc points in the forward model (1 = point; multiples of 4 '
                     'keep the mirror symmetry)'),
    _row('thresholds.sun_presence_v', 'sun_presence_v',
         default=0.2, min=0.0, max=_LEVEL_MAX,
         description='minimum four-channel sum (V) for the sun to count as present'),
    _row('thresholds.lit_fraction', 'lit_fraction',
         default=0.002, min=0.0, max=1.0,
         description='a channel is lit above this fraction of the four-channel sum'),
    _row('thresholds.min_lit_quadrants', 'min_lit_quadrants',
         default=3, min=1, max=4, description='minimum number of lit quadrants'),
    _row('thresholds.dark_side_sigma', 'dark_side_sigma',
         default=5.0, min=0.0, max=100.0,
         description='the dimmer side of each gap, projected on the model pattern at the '
                     'decoded spot, must exceed this many noise sigmas (else OUT_OF_FINE_FOV)'),
    _row('thresholds.max_chi2', 'max_chi2',
         default=30.0, min=0.0, max=1e9,
         description='largest residual chi-square of the signals against the model at the '
                     "decoded spot (noise plus the decoder's systematic allowance)"),
    _row('thresholds.intensity_tolerance', 'intensity_tolerance',
         default=0.3, min=0.0, max=100.0,
         description='largest relative deviation of the fitted intensity from the one '
                     'implied by saturation.u_max_v (else INTENSITY_MISMATCH)'),
    _row('thresholds.max_sigma_deg', 'max_sigma_deg',
         default=0.5, min=0.0, max=180.0,
         description='largest estimated 1-sigma angle error (deg) of a valid output'),
    *regression_rows(),
)

QUADRANT_PARAMS: Tuple[ParamSpec, ...] = tuple(ParamSpec(name=n, **kw) for n, _, kw in _TABLE)


@dataclass(frozen=True)
class QuadrantConfig(RegressionFields, FourChannelSignal):
    """Typed, validated quadrant decoder configuration (see :data:`QUADRANT_PARAMS`).

    Lengths in mm, signals in V (after dark-offset subtraction where stated), angles in deg.
    Channel tuples are ordered [A, B, C, D]; polynomials are [p1, p3, p5, p7].
    """

    frame_id: str = 'sun_sensor_quadrant'
    pinhole_diameter_mm: float = 1.0
    pinhole_height_mm: float = 5.0
    element_size_mm: float = 1.45
    gap_mm: float = 0.1
    pinhole_offset_x_mm: float = 0.0
    pinhole_offset_y_mm: float = 0.0
    source_diameter_deg: float = 0.53
    signal_unit: str = 'V'
    full_scale_v: float = _FS_V
    adc_bits: int = 12
    counts_to_v: float = _LSB_V
    polarity: Tuple[int, ...] = (1, 1, 1, 1)
    channel_map: Tuple[int, ...] = (0, 1, 2, 3)
    channel_gain: Tuple[float, ...] = (1.0, 1.0, 1.0, 1.0)
    dark_offset_v: Tuple[float, ...] = (0.0, 0.0, 0.0, 0.0)
    noise_sigma_v: float = 0.0066
    poly_x: Tuple[float, ...] = (0.5, 0.0, 0.0, 0.0)
    poly_y: Tuple[float, ...] = (0.5, 0.0, 0.0, 0.0)
    poly_ratio: str = 'gap_corrected'
    k_g: float = 1.0
    calibration_status: str = 'uncalibrated'
    u_sat_v: float = _FS_V
    crosstalk_k: float = 0.0
    u_max_v: float = 2.09
    saturation_method: str = 'censored'
    decoder_method: str = 'forward'
    iterations: int = 4
    source_points: int = 4
    sun_presence_v: float = 0.2
    lit_fraction: float = 0.002
    min_lit_quadrants: int = 3
    dark_side_sigma: float = 5.0
    max_chi2: float = 30.0
    intensity_tolerance: float = 0.3
    max_sigma_deg: float = 0.5

    def __post_init__(self) -> None:
        """Check cross-parameter consistency (single values are checked by the specs)."""
        if self.pinhole_diameter_mm <= self.gap_mm:
            raise ParameterError('geometry.pinhole_diameter_mm',
                                 f'{self.pinhole_diameter_mm} must exceed geometry.gap_mm '
                                 f'{self.gap_mm}, or no three elements are ever lit')
        check_relative_ranges({_PARAM_OF[f]: getattr(self, f) for f in _RELATIVE_FIELDS},
                              self.full_scale_v)
        check_four_values({_PARAM_OF[n]: getattr(self, n) for n in (
            'channel_gain', 'dark_offset_v', 'poly_x', 'poly_y', 'polarity')})
        check_regression(self.reg_form, (self.reg_degree_x, self.reg_degree_y),
                         (self.reg_coef_x, self.reg_coef_y),
                         (self.reg_pattern_x, self.reg_pattern_y))
        if self.decoder_method not in DECODER_METHODS:
            raise ParameterError('decoder.method', f"'{self.decoder_method}' is not one of "
                                 + ', '.join(DECODER_METHODS))
        if self.poly_ratio not in POLY_RATIOS:
            raise ParameterError('calibration.poly_ratio', f"'{self.poly_ratio}' is not one "
                                 'of ' + ', '.join(POLY_RATIOS))
        if self.saturation_method not in SATURATION_METHODS:
            raise ParameterError('saturation.method', f"'{self.saturation_method}' is not one "
                                 'of ' + ', '.join(SATURATION_METHODS))

    @property
    def radius_mm(self) -> float:
        """Spot radius r = d / 2 (mm)."""
        return 0.5 * self.pinhole_diameter_mm

    @classmethod
    def from_params(cls, values: Mapping[str, Any]) -> 'QuadrantConfig':
        """Build from full dotted names (missing names take their defaults).

        ``values`` is normally the output of :func:`resolve_params`; it is re-validated
        here, so a hand-made mapping with a bad value raises :class:`ParameterError` naming
        the parameter.
        """
        return cls(**fields_from_table(_TABLE, QUADRANT_PARAMS, values, 'quadrant'))

    def to_params(self) -> Dict[str, Any]:
        """Return the full dotted-name mapping (lists for arrays); from_params round trip."""
        return params_from_fields(_TABLE, self)

    def replace(self, **changes: Any) -> 'QuadrantConfig':
        """Return a copy with some fields changed (validated again)."""
        return replace(self, **changes)


_PARAM_OF = {fname: name for name, fname, _ in _TABLE}
_RELATIVE_FIELDS = ('dark_offset_v', 'noise_sigma_v', 'u_sat_v', 'u_max_v', 'sun_presence_v',
                    'polarity', 'channel_map', 'signal_unit')
assert {f.name for f in fields(QuadrantConfig)} == set(_PARAM_OF), 'table and fields differ'
