# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The front end of a sensor of N analog channels (N >= 1): the four-channel one generalised.

Same model, same parameter names as :mod:`sun_sensor_ros.core.frontend` (``signal.unit``,
``signal.polarity``, ``signal.dark_offset_v``, ...): each channel ``k`` reads ``raw_k =
dark_k + polarity_k * gain_k * light_k``, any unit, levels bounded relative to the full
scale. What that module fixes at four channels (the row lengths and texts, the check of
four values, the channel map as a permutation of 0..3, the channel names of the polarity
finding) is given here for N; everything else (:func:`~sun_sensor_ros.core.frontend.
front_end_output`, :func:`~sun_sensor_ros.core.frontend.light_signals`, the relative
ranges, the ADC step) is used from there unchanged, with the channel map passed in.

(Note for the lead: once the four-channel kinds move to their shared package, the
four-channel rows are these with N = 4 and the names A..D.)
"""

import math
from typing import Any, Dict, Mapping, Sequence, Tuple

import numpy as np

from sun_sensor_ros.core.errors import ParameterError
from sun_sensor_ros.core.frontend import (ADC_BITS, CHANNEL_MAP, check_relative_ranges,
                                          DARK_OFFSET, FULL_SCALE, GAIN, light_signals, NOISE,
                                          POLARITY, UNIT, UNITS)

__all__ = ['check_channel_map', 'check_n_values', 'check_relative_ranges_n', 'fix_polarity_n',
           'front_end_rows_n']

# Static bound of the level parameters (the real check is relative to the full scale).
_LEVEL_MAX = 1e12


def _row(name: str, field: str, **spec: Any) -> Tuple[str, str, Dict[str, Any]]:
    return name, field, spec


def front_end_rows_n(full_scale: float, adc_bits: int, noise: float, n_default: int,
                     what: str = 'channel') -> Tuple[Tuple[str, str, Dict[str, Any]], ...]:
    """Return the front-end parameter rows ``(name, dataclass field, ParamSpec keywords)``.

    The per-channel rows take any length of at least one; their defaults have
    ``n_default`` entries. ``what`` names a channel in the descriptions ('diode').
    The config checks that every per-channel row has the kind's channel count
    (:func:`check_n_values`).
    """
    n = int(n_default)
    return (
        _row(UNIT, 'signal_unit', default='V', choices=UNITS,
             description='unit of the raw values and of every level parameter (the _v names '
                         'keep their historical suffix)'),
        _row(FULL_SCALE, 'full_scale_v', default=float(full_scale), min=1e-12, max=_LEVEL_MAX,
             description='full scale of the raw values (signal.unit); the level parameters '
                         'are bounded relative to it'),
        _row(ADC_BITS, 'adc_bits', default=int(adc_bits), min=0, max=32,
             description='ADC resolution (bits; 0 = analog input)'),
        _row('signal.counts_to_v', 'counts_to_v',
             default=float(full_scale) / 4095.0, min=1e-12, max=_LEVEL_MAX,
             description='raw units per count for integer (16UC1/mono16) raw images'),
        _row(POLARITY, 'polarity', default=[1] * n, min=-1, max=1, min_length=1,
             description=f'sign of each {what}: +1 the reading rises with light, -1 an '
                         'inverting stage (V = V_ref - g I, V_ref the dark offset)'),
        _row(CHANNEL_MAP, 'channel_map', default=list(range(n)), min=0, max=1023,
             min_length=1, description=f'raw column that feeds each {what} of the model (a '
                                       'sensor wired differently)'),
        _row(GAIN, 'channel_gain', default=[1.0] * n, min=0.01, max=100.0, min_length=1,
             description=f'relative gain of each {what}'),
        _row(DARK_OFFSET, 'dark_offset_v', default=[0.0] * n, min=-_LEVEL_MAX,
             max=_LEVEL_MAX, min_length=1,
             description=f'dark reading (reference level) of each {what} (signal.unit), '
                         'subtracted first; within +-signal.full_scale_v'),
        _row(NOISE, 'noise_sigma_v', default=float(noise), min=0.0, max=_LEVEL_MAX,
             description='per-channel 1-sigma noise (signal.unit), for sigma estimates and '
                         'validity margins; measured from repeated or neighbouring samples'),
    )


def check_n_values(values: Mapping[str, Sequence[float]], n: int, why: str) -> None:
    """Raise ParameterError naming the first per-channel parameter not of ``n`` finite values.

    ``why`` says where ``n`` comes from, for the message ('6 normals in geometry.normals').
    """
    for name, value in values.items():
        if len(value) != n or not all(math.isfinite(float(v)) for v in value):
            raise ParameterError(name, f'expected {n} finite values ({why}), got {list(value)}')


def check_channel_map(cmap: Sequence[int]) -> None:
    """Raise ParameterError naming ``signal.channel_map`` unless it permutes 0..N-1."""
    if sorted(int(c) for c in cmap) != list(range(len(cmap))):
        raise ParameterError(CHANNEL_MAP, f'{list(cmap)}: not a permutation of 0 .. '
                             f'{len(cmap) - 1}')


def check_relative_ranges_n(values: Mapping[str, Any], full_scale: float) -> None:
    """Check the level parameters against the full scale and the channel map for N channels.

    The levels and signs as :func:`~sun_sensor_ros.core.frontend.check_relative_ranges`
    checks them (that function's channel-map check is for four channels, so the map is
    checked here).
    """
    check_relative_ranges({k: v for k, v in values.items() if k != CHANNEL_MAP}, full_scale)
    if CHANNEL_MAP in values:
        check_channel_map(values[CHANNEL_MAP])


def fix_polarity_n(raw: np.ndarray, values: Mapping[str, Any], names: Sequence[str]
                   ) -> Tuple[Dict[str, Any], str]:
    """Return ``values`` with inverted channels' polarity flipped, and the finding ('' none).

    As :func:`~sun_sensor_ros.core.frontend.fix_polarity` for N channels: a channel whose
    light ``polarity * (raw - dark)`` is negative in at least 90 % of the samples reads the
    wrong way round. ``raw`` (n, N) as read; ``names`` the N channel names for the finding.
    Only channels lit in some samples can tell: a channel dark in every sample keeps its sign.
    """
    nch = raw.shape[1]
    cmap = values.get(CHANNEL_MAP, list(range(nch)))
    light = light_signals(raw, values[DARK_OFFSET], values[POLARITY], None, cmap)
    scale = np.max(np.abs(light)) if light.size else 0.0
    # A channel never lit reads noise about its dark level: both signs, no evidence.
    lit = np.abs(light) > 0.05 * scale
    wrong = [k for k in range(nch) if lit[:, k].any()
             and np.mean(light[lit[:, k], k] < 0.0) >= 0.9]
    out = dict(values)
    if not wrong:
        return out, ''
    pol = [int(p) for p in values[POLARITY]]
    for k in wrong:
        pol[k] = -pol[k]
    out[POLARITY] = pol
    return out, (f"channel(s) {', '.join(names[k] for k in wrong)} read inverted (light "
                 f'negative in 90 % of their lit samples): {POLARITY} '
                 f'{list(values[POLARITY])} -> {pol} applied')
