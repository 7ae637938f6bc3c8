# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Parameters and the frozen configuration of the coarse-sun-sensor (CSS) decoder.

:data:`CSS_PARAMS` declares every parameter once: the diode normals (read-only: they fix
the channel count), the N-channel front end of :mod:`sun_sensor_ros.core.frontend_n`, the
full-sun reading, the Earth albedo model and the decoder's thresholds. :class:`CssConfig`
is the typed, frozen view the decoder uses. Signals are normalised by the full-sun reading
of a unit-gain diode, so every threshold but the front end's is a fraction of the sun.
"""

from dataclasses import dataclass, fields, replace
from typing import Any, Dict, Mapping, Tuple

import numpy as np

from sun_sensor_ros.core.errors import ParameterError
from sun_sensor_ros.core.frontend import (CHANNEL_MAP, DARK_OFFSET, effective_sigma, GAIN, lsb,
                                          NOISE, POLARITY, UNIT)
from sun_sensor_ros.core.frontend_n import (check_n_values, check_relative_ranges_n,
                                            front_end_rows_n)
from sun_sensor_ros.core.params import fields_from_table, params_from_fields, ParamSpec

__all__ = ['CSS_PARAMS', 'CssConfig', 'DECODER_METHODS', 'NORMALS', 'SIX_FACES',
           'normals_param']

#: The parameter holding the diode normals, x, y, z per diode.
NORMALS = 'geometry.normals'
#: One diode on each face of a cube: +X, -X, +Y, -Y, +Z, -Z.
SIX_FACES = (1.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0,
             0.0, 0.0, -1.0)
#: Weighted least squares over the lit diodes (the only method).
DECODER_METHODS = ('wls',)

_FS_V = 3.3
_N6 = 6
# Earth seen from 500 km: 2 asin(6371 / 6871) deg.
_EARTH_DIAMETER_DEG = 136.0


def _row(name: str, field: str, **spec: Any) -> Tuple[str, str, Dict[str, Any]]:
    """Return one table row: (parameter name, dataclass field, ParamSpec keywords)."""
    return name, field, spec


_TABLE = (
    _row('frame_id', 'frame_id', default='css',
         description='frame_id of the published sun_vector (the CSS assembly frame)'),
    _row(NORMALS, 'normals', default=list(SIX_FACES), min=-1.0, max=1.0, min_length=9,
         read_only=True,
         description='outward normal of each photodiode in the sensor frame, x, y, z per '
                     'diode (normalised; 3 N values for N >= 3 diodes: one per face, a '
                     'pyramid, any list); the channel count of every per-diode parameter'),
    *front_end_rows_n(_FS_V, 12, 0.02, _N6, 'diode'),
    _row('signal.full_sun_v', 'full_sun_v', default=2.0, min=1e-12, max=1e12,
         description='reading (signal.unit, dark subtracted) of a unit-gain diode facing '
                     'the sun at 1 AU; every other threshold is a fraction of it'),
    _row('albedo.earth_albedo', 'earth_albedo', default=0.3, min=0.0, max=1.0,
         description='flux of the fully lit Earth disc as a fraction of the sun (Bond '
                     'albedo times the view factor), for the correction with an Earth '
                     'direction'),
    _row('albedo.earth_diameter_deg', 'earth_diameter_deg', default=_EARTH_DIAMETER_DEG,
         min=0.0, max=179.0,
         description='angular diameter of the Earth seen from the orbit (deg; 136 at 500 km)'),
    _row('albedo.model_error', 'albedo_model_error', default=0.1, min=0.0, max=10.0,
         description='1-sigma error of the albedo correction as a fraction of the '
                     'corrected signal (the disc model is not the real Earth)'),
    _row('albedo.unmodelled_sigma', 'albedo_unmodelled_sigma', default=0.05, min=0.0,
         max=1.0,
         description='per-diode 1-sigma of the albedo as a fraction of the sun when no Earth '
                     'direction is given (added to the noise: it weighs the fit and sigma)'),
    _row('albedo.earth_max_age_s', 'earth_max_age_s', default=0.2, min=0.0, max=3600.0,
         description='largest stamp difference (s) between a reading and the Earth '
                     'direction it is corrected with (the earth_vector input); an older '
                     'one is not used (the reading then decodes as without one)'),
    _row('calibration.status', 'calibration_status', default='uncalibrated',
         description="origin of the calibration values ('nominal-model', 'fitted', ...)"),
    _row('decoder.method', 'decoder_method', default='wls', choices=DECODER_METHODS,
         description="'wls': weighted least squares of the cosine law over the lit diodes"),
    _row('decoder.iterations', 'iterations', default=8, min=2, max=50,
         description='active-set (and albedo) iterations of the fit'),
    _row('thresholds.lit_sigma', 'lit_sigma', default=3.0, min=0.0, max=100.0,
         description='a diode counts as lit when its light is above this many 1-sigma'),
    _row('thresholds.sun_presence', 'sun_presence', default=0.2, min=0.0, max=10.0,
         description='minimum light of the brightest diode (fraction of the sun) for the '
                     'sun to count as present (below: NO_SUN, an eclipse)'),
    _row('thresholds.max_sigma_deg', 'max_sigma_deg', default=20.0, min=0.0, max=180.0,
         description='largest estimated 1-sigma angle error (deg) of a valid output; beyond, '
                     'or when the lit diodes do not span 3-D: TOO_FEW_LIT'),
    _row('thresholds.chi2_probability', 'chi2_probability', default=1e-6, min=1e-15,
         max=0.5,
         description='false-alarm probability of the fit consistency test (chi-square of '
                     'every diode against the fit; above: OUTLIER_REJECTED)'),
)

CSS_PARAMS: Tuple[ParamSpec, ...] = tuple(ParamSpec(name=n, **kw) for n, _, kw in _TABLE)


@dataclass(frozen=True)
class CssConfig:
    """Typed, validated CSS decoder configuration (see :data:`CSS_PARAMS`).

    ``normals`` flat (3 N,); per-diode tuples (N,) in model (normal) order.
    """

    frame_id: str = 'css'
    normals: Tuple[float, ...] = SIX_FACES
    signal_unit: str = 'V'
    full_scale_v: float = _FS_V
    adc_bits: int = 12
    counts_to_v: float = _FS_V / 4095.0
    polarity: Tuple[int, ...] = (1,) * _N6
    channel_map: Tuple[int, ...] = tuple(range(_N6))
    channel_gain: Tuple[float, ...] = (1.0,) * _N6
    dark_offset_v: Tuple[float, ...] = (0.0,) * _N6
    noise_sigma_v: float = 0.02
    full_sun_v: float = 2.0
    earth_albedo: float = 0.3
    earth_diameter_deg: float = _EARTH_DIAMETER_DEG
    albedo_model_error: float = 0.1
    albedo_unmodelled_sigma: float = 0.05
    earth_max_age_s: float = 0.2
    calibration_status: str = 'uncalibrated'
    decoder_method: str = 'wls'
    iterations: int = 8
    lit_sigma: float = 3.0
    sun_presence: float = 0.2
    max_sigma_deg: float = 20.0
    chi2_probability: float = 1e-6

    def __post_init__(self) -> None:
        """Check cross-parameter consistency (single values are checked by the specs)."""
        if len(self.normals) % 3 or len(self.normals) < 9:
            raise ParameterError(NORMALS, f'expected 3 N values for N >= 3 diodes, got '
                                 f'{len(self.normals)}')
        nrm = np.asarray(self.normals, dtype=np.float64).reshape(-1, 3)
        length = np.linalg.norm(nrm, axis=1)
        if not np.all(np.isfinite(length)) or np.any(length < 1e-6):
            k = int(np.argmin(np.where(np.isfinite(length), length, -1.0)))
            raise ParameterError(NORMALS, f'normal of diode {k} is zero or not finite')
        if np.linalg.matrix_rank(nrm / length[:, None], tol=1e-6) < 3:
            raise ParameterError(NORMALS, 'the normals do not span 3-D (all in one plane): '
                                 'no direction can be decoded')
        n = self.n_diodes
        check_n_values({_PARAM_OF[f]: getattr(self, f) for f in
                        ('polarity', 'channel_map', 'channel_gain', 'dark_offset_v')}, n,
                       f'{n} normals in {NORMALS}')
        check_relative_ranges_n({_PARAM_OF[f]: getattr(self, f) for f in _RELATIVE_FIELDS},
                                self.full_scale_v)
        if self.decoder_method not in DECODER_METHODS:
            raise ParameterError(_PARAM_OF['decoder_method'], f"'{self.decoder_method}' is "
                                 'not one of ' + ', '.join(DECODER_METHODS))

    @property
    def n_diodes(self) -> int:
        """Return the number of diodes N."""
        return len(self.normals) // 3

    @property
    def unit_normals(self) -> np.ndarray:
        """Return the normals (N, 3), normalised."""
        nrm = np.asarray(self.normals, dtype=np.float64).reshape(-1, 3)
        return nrm / np.linalg.norm(nrm, axis=1, keepdims=True)

    @property
    def lsb_v(self) -> float:
        """ADC step (signal.unit); 0 for an analog input."""
        return lsb(self.full_scale_v, self.adc_bits)

    @property
    def effective_sigma_v(self) -> float:
        """Per-channel 1-sigma including ADC quantisation (signal.unit)."""
        return effective_sigma(self.noise_sigma_v, self.full_scale_v, self.adc_bits)

    @property
    def noise_fraction(self) -> float:
        """Per-channel 1-sigma as a fraction of the full-sun reading."""
        return self.effective_sigma_v / self.full_sun_v

    @classmethod
    def from_params(cls, values: Mapping[str, Any]) -> 'CssConfig':
        """Build from full dotted names (missing names take their defaults; re-validated).

        The per-diode defaults follow the normals given: values for N diodes need only the
        normals (every diode then unit gain, zero dark level, +1 polarity, raw column k).
        """
        given = dict(values)
        n = len(given.get(NORMALS, SIX_FACES)) // 3
        for name, default in ((POLARITY, [1] * n), (CHANNEL_MAP, list(range(n))),
                              (GAIN, [1.0] * n), (DARK_OFFSET, [0.0] * n)):
            given.setdefault(name, default)
        return cls(**fields_from_table(_TABLE, CSS_PARAMS, given, 'css'))

    def to_params(self) -> Dict[str, Any]:
        """Return the full dotted-name mapping (lists for arrays); from_params round trip."""
        return params_from_fields(_TABLE, self)

    def replace(self, **changes: Any) -> 'CssConfig':
        """Return a copy with some fields changed (validated again)."""
        return replace(self, **changes)


def normals_param(normals: np.ndarray) -> list:
    """Return normals (N, 3) as the flat list of :data:`NORMALS` (unit length, rounded)."""
    nrm = np.asarray(normals, dtype=np.float64).reshape(-1, 3)
    nrm = nrm / np.linalg.norm(nrm, axis=1, keepdims=True)
    return [float(round(v, 12)) + 0.0 for v in nrm.ravel()]


_PARAM_OF = {fname: name for name, fname, _ in _TABLE}
_RELATIVE_FIELDS = ('dark_offset_v', 'noise_sigma_v', 'polarity', 'channel_map',
                    'signal_unit')
assert {f.name for f in fields(CssConfig)} == set(_PARAM_OF), 'table and fields differ'
assert _PARAM_OF['noise_sigma_v'] == NOISE and _PARAM_OF['signal_unit'] == UNIT
