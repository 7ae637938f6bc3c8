# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The front end of a four-channel sun sensor: photocurrent -> the raw values read.

Each channel ``k`` reads ``raw_k = ref_k + polarity_k * gain_k * light_k``: an offset (the
dark reading, ``signal.dark_offset_v``), a relative gain and a sign. ``polarity`` -1 is
the inverting transimpedance stage common in sun sensors, ``V = V_ref - g I``: its
reference level ``V_ref`` is the dark reading, and the output *falls* as light rises. The
raw values may be in any unit (``signal.unit``: V, mV, counts, nA, ...); the YAML states
the full scale (``signal.full_scale_v``, in that unit), and every level parameter
(offsets, saturation level, noise, thresholds) is checked against it
(:data:`RELATIVE_RANGES`), not against volts. The decoders work on the light signal
``polarity * (raw - ref)`` ("dark-subtracted"), so a saturation level, a noise and a
presence threshold mean the same for either polarity. ``signal.channel_map`` says which raw
column feeds each model channel (a sensor wired or mounted differently: axes swapped or
mirrored, rotated by 90 deg steps); offsets, gains and signs are per model channel.

The parameter names keep their historical ``_v`` suffix (the shipped YAMLs and every tool
use them); the unit is the one ``signal.unit`` names, V by default. This module holds the
rows of those parameters (shared by every four-channel kind), the relative range checks,
the simulator's output stage (:func:`front_end_output`) and its inverse
(:func:`light_signals`). The kernels' copy of the inverse is
:func:`sun_sensor_ros.core.kernels.frontend.light4`.
"""

import math
from typing import Any, Dict, Mapping, Optional, Sequence, Tuple

import numpy as np

from sun_sensor_ros.core.errors import ParameterError

__all__ = [
    'ADC_BITS',
    'CHANNEL_MAP',
    'COUNTS_TO_UNIT',
    'DARK_OFFSET',
    'FourChannelSignal',
    'FULL_SCALE',
    'GAIN',
    'NOISE',
    'POLARITY',
    'RELATIVE_RANGES',
    'SATURATION_LEVEL',
    'SUN_PRESENCE',
    'U_MAX',
    'UNIT',
    'UNITS',
    'check_four_values',
    'check_relative_ranges',
    'fix_polarity',
    'front_end_output',
    'front_end_rows',
    'invert_channels',
    'light_signals',
]

#: Units a four-channel sensor's raw values may be in ('arb': arbitrary units).
UNITS = ('V', 'mV', 'uV', 'counts', 'nA', 'uA', 'mA', 'arb')

# The parameter names, spelled once.
UNIT = 'signal.unit'
FULL_SCALE = 'signal.full_scale_v'
ADC_BITS = 'signal.adc_bits'
POLARITY = 'signal.polarity'
CHANNEL_MAP = 'signal.channel_map'
GAIN = 'signal.channel_gain'
DARK_OFFSET = 'signal.dark_offset_v'
NOISE = 'signal.noise_sigma_v'
COUNTS_TO_UNIT = 'signal.counts_to_v'
# The level parameters in the raw unit that a kind may have (bounded by RELATIVE_RANGES).
SUN_PRESENCE = 'thresholds.sun_presence_v'
SATURATION_LEVEL = 'saturation.u_sat_v'
U_MAX = 'saturation.u_max_v'

#: Level parameters bounded relative to the full scale: name -> (lowest, highest) as
#: multiples of ``signal.full_scale_v``. A dark reading outside the range cannot be read;
#: a saturation level or a sum threshold may exceed one channel's range (sums of four).
RELATIVE_RANGES: Dict[str, Tuple[float, float]] = {
    DARK_OFFSET: (-1.0, 1.0),
    NOISE: (0.0, 1.0),
    SATURATION_LEVEL: (0.0, 2.0),
    U_MAX: (0.0, 4.0),
    SUN_PRESENCE: (0.0, 4.0),
}

# Static bounds of the level parameters: only a sanity limit, the real check is relative.
_LEVEL_MAX = 1e12


def _row(name: str, field: str, **spec: Any) -> Tuple[str, str, Dict[str, Any]]:
    return name, field, spec


def front_end_rows(full_scale: float, adc_bits: int, noise: float
                   ) -> Tuple[Tuple[str, str, Dict[str, Any]], ...]:
    """Return the front-end parameter rows ``(name, dataclass field, ParamSpec keywords)``.

    ``full_scale``, ``adc_bits`` and ``noise`` are the kind's defaults. The rows are the
    same for every four-channel kind; a kind's config dataclass has the fields named here.
    """
    return (
        _row(UNIT, 'signal_unit', default='V', choices=UNITS,
             description='unit of the raw values and of every level parameter (the _v names '
                         'keep their historical suffix)'),
        _row(FULL_SCALE, 'full_scale_v', default=float(full_scale), min=1e-12, max=_LEVEL_MAX,
             description='full scale of the raw values (signal.unit); the level parameters '
                         'are bounded relative to it'),
        _row(ADC_BITS, 'adc_bits', default=int(adc_bits), min=0, max=32,
             description='ADC resolution (bits; 0 = analog input)'),
        _row(COUNTS_TO_UNIT, 'counts_to_v',
             default=float(full_scale) / 4095.0, min=1e-12, max=_LEVEL_MAX,
             description='raw units per count for integer (16UC1/mono16) raw images'),
        _row(POLARITY, 'polarity', default=[1, 1, 1, 1], min=-1, max=1, length=4,
             description='sign of each channel [A, B, C, D]: +1 the reading rises with light, '
                         '-1 an inverting stage (V = V_ref - g I, V_ref the dark offset)'),
        _row(CHANNEL_MAP, 'channel_map', default=[0, 1, 2, 3], min=0, max=3, length=4,
             description='raw column (0..3 = A..D) that feeds each channel [A, B, C, D] of '
                         'the model (a sensor wired, rotated or mirrored differently)'),
        _row(GAIN, 'channel_gain', default=[1.0, 1.0, 1.0, 1.0], min=0.01, max=100.0,
             length=4, description='relative gain of channels [A, B, C, D]'),
        _row(DARK_OFFSET, 'dark_offset_v', default=[0.0, 0.0, 0.0, 0.0], min=-_LEVEL_MAX,
             max=_LEVEL_MAX, length=4,
             description='dark reading (reference level) of channels [A, B, C, D] '
                         '(signal.unit), subtracted first; within +-signal.full_scale_v'),
        _row(NOISE, 'noise_sigma_v', default=float(noise), min=0.0, max=_LEVEL_MAX,
             description='per-channel 1-sigma noise (signal.unit), for sigma estimates and '
                         'validity margins; measured from repeated or neighbouring samples'),
    )


def check_four_values(values: Mapping[str, Sequence[float]]) -> None:
    """Raise ParameterError naming the first per-channel parameter not of 4 finite values."""
    for name, value in values.items():
        if len(value) != 4 or not all(math.isfinite(float(v)) for v in value):
            raise ParameterError(name, f'expected 4 finite values, got {value}')


def check_relative_ranges(values: Mapping[str, Any], full_scale: float) -> None:
    """Raise ParameterError naming the first level parameter outside its relative range.

    ``values`` maps parameter names (those of :data:`RELATIVE_RANGES` present) to scalars
    or sequences; polarity entries must be +-1, the channel map a permutation.
    """
    for name, (lo, hi) in RELATIVE_RANGES.items():
        if name not in values:
            continue
        v = values[name]
        for i, x in enumerate(v if isinstance(v, (list, tuple)) else (v,)):
            if not lo * full_scale <= float(x) <= hi * full_scale:
                label = f'{name}[{i}]' if isinstance(v, (list, tuple)) else name
                raise ParameterError(label, f'{float(x):.6g} is outside [{lo:g}, {hi:g}] x '
                                     f'{FULL_SCALE} ({lo * full_scale:.6g} .. '
                                     f'{hi * full_scale:.6g} {values.get(UNIT, "")})'.rstrip())
    pol = values.get(POLARITY)
    if pol is not None and any(int(p) not in (-1, 1) for p in pol):
        raise ParameterError(POLARITY, f'{list(pol)}: every entry must be +1 or -1')
    cmap = values.get(CHANNEL_MAP)
    if cmap is not None and sorted(int(c) for c in cmap) != [0, 1, 2, 3]:
        raise ParameterError(CHANNEL_MAP, f'{list(cmap)}: not a permutation of 0, 1, 2, 3')


def front_end_output(light: np.ndarray, dark: Sequence[float], polarity: Sequence[float],
                     noise_sigma: float, adc_bits: int, full_scale: float,
                     rng: Optional[np.random.Generator], who: str = 'simulator',
                     channel_map: Sequence[int] = (0, 1, 2, 3)) -> np.ndarray:
    """Return the raw values (N, 4) read for light signals ``light`` (N, 4), model order.

    Raw column ``map[k]`` reads ``dark_k + polarity_k * light_k``, then Gaussian noise
    ``noise_sigma`` is added (needs ``rng``: a ValueError naming ``who`` otherwise, so no
    result is silently unseeded), then the ADC: codes ``round(v / lsb)`` clipped to
    ``[0, 2^bits - 1]``, ``lsb = full_scale / (2^bits - 1)``, returned in the raw unit
    (``adc_bits`` 0: analog, unclipped).
    """
    model = np.asarray(dark, dtype=np.float64)[None, :] + np.asarray(
        polarity, dtype=np.float64)[None, :] * light
    v = np.empty_like(model)
    v[:, list(channel_map)] = model
    if noise_sigma > 0.0:
        if rng is None:
            raise ValueError(f'{who}: noise_sigma_v > 0 needs an rng')
        v = v + rng.normal(0.0, noise_sigma, size=v.shape)
    if adc_bits > 0:
        step = lsb(full_scale, adc_bits)
        v = np.clip(np.round(v / step), 0, 2 ** adc_bits - 1) * step
    return v


def invert_channels(polarity: Sequence[float], dark: Sequence[float], channels: Sequence[int],
                    reference_fs: Sequence[float], full_scale: float
                    ) -> Tuple[Tuple[int, ...], Tuple[float, ...]]:
    """Return ``(polarity (4,), dark (4,))`` with ``channels`` read the other way round.

    Each listed channel's sign flips and its reference level (the reading in the dark,
    ``dark_k``) becomes ``reference_fs[j] * full_scale``: an inverting stage, ``V = V_ref
    - g I``, that the model does not know of (or a non-inverting one it believes
    inverting). ``channels`` (model order) and ``reference_fs`` are of the same length.
    """
    pol = [int(p) for p in polarity]
    ref = [float(d) for d in dark]
    for k, level in zip(channels, reference_fs):
        pol[int(k)] = -pol[int(k)]
        ref[int(k)] = float(level) * float(full_scale)
    return tuple(pol), tuple(ref)


def light_signals(raw: np.ndarray, dark: Sequence[float], polarity: Sequence[float],
                  gain: Optional[Sequence[float]] = None,
                  channel_map: Sequence[int] = (0, 1, 2, 3)) -> np.ndarray:
    """Return the light signals (N, 4) ``polarity * (raw[:, map] - dark) / gain``.

    ``raw`` (N, 4) as read; the result is in model-channel order.
    """
    mapped = np.asarray(raw, dtype=np.float64)[:, list(channel_map)]
    out = (mapped - np.asarray(dark, dtype=np.float64)[None, :]) \
        * np.asarray(polarity, dtype=np.float64)[None, :]
    if gain is not None:
        out = out / np.asarray(gain, dtype=np.float64)[None, :]
    return out


def lsb(full_scale: float, adc_bits: int) -> float:
    """Return the ADC step (raw unit); 0 for an analog input (``adc_bits`` 0)."""
    return full_scale / float(2 ** adc_bits - 1) if adc_bits > 0 else 0.0


def effective_sigma(noise_sigma: float, full_scale: float, adc_bits: int) -> float:
    """Per-channel 1-sigma including ADC quantisation (sqrt(sigma^2 + lsb^2 / 12))."""
    return math.sqrt(noise_sigma ** 2 + lsb(full_scale, adc_bits) ** 2 / 12.0)


class FourChannelSignal:
    """Properties a four-channel config derives from its front-end and pinhole fields.

    A mixin of the kinds' frozen config dataclasses, which hold ``full_scale_v``,
    ``adc_bits``, ``noise_sigma_v`` and ``pinhole_offset_x_mm`` / ``_y_mm``.
    """

    full_scale_v: float
    adc_bits: int
    noise_sigma_v: float
    pinhole_offset_x_mm: float
    pinhole_offset_y_mm: float

    @property
    def pinhole_offset_mm(self) -> Tuple[float, float]:
        """Pinhole offset (x, y) over the detector centre (mm)."""
        return (self.pinhole_offset_x_mm, self.pinhole_offset_y_mm)

    @property
    def lsb_v(self) -> float:
        """ADC step (signal.unit); 0 for an analog input (``adc_bits`` 0)."""
        return lsb(self.full_scale_v, self.adc_bits)

    @property
    def effective_sigma_v(self) -> float:
        """Per-channel 1-sigma including ADC quantisation (sqrt(sigma^2 + lsb^2/12))."""
        return effective_sigma(self.noise_sigma_v, self.full_scale_v, self.adc_bits)


def fix_polarity(raw: np.ndarray, values: Mapping[str, Any]) -> Tuple[Dict[str, Any], str]:
    """Return ``values`` with inverted channels' polarity flipped, and the finding ('' none).

    A channel whose light ``polarity * (raw - dark)`` is negative in at least 90 % of the
    samples reads the wrong way round (an inverting stage declared non-inverting, or the
    reverse, with its reference level as the dark offset): unambiguous, so it is fixed.
    ``raw`` (N, 4) as read.
    """
    light = light_signals(raw, values[DARK_OFFSET], values[POLARITY], None,
                          values.get(CHANNEL_MAP, (0, 1, 2, 3)))
    wrong = [k for k in range(4) if np.mean(light[:, k] < 0.0) >= 0.9]
    out = dict(values)
    if not wrong:
        return out, ''
    pol = [int(p) for p in values[POLARITY]]
    for k in wrong:
        pol[k] = -pol[k]
    out[POLARITY] = pol
    names = ', '.join('ABCD'[k] for k in wrong)
    return out, (f'channel(s) {names} read inverted (light negative in 90 % of the samples): '
                 f'{POLARITY} {list(values[POLARITY])} -> {pol} applied')
