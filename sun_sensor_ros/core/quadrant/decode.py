# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Decoder of the quadrant sun sensor: raw channel volts -> sun vectors and flags.

Pipeline per sample:

1. Input checks: shape (N, 4) (a single (4,) sample is accepted), finite values, no value
   more negative than the noise allows, none above the ADC full scale -> else BAD_INPUT.
2. Dark offset subtracted. Four-channel sum below ``thresholds.sun_presence_v`` -> NO_SUN.
   Fewer than ``thresholds.min_lit_quadrants`` channels above ``lit_fraction`` of the sum
   -> TOO_FEW_LIT.
3. Saturation: a channel within ``5 sigma + 1 LSB`` of ``saturation.u_sat_v`` is clipped.
   ``none``: flagged SATURATED_UNCORRECTABLE. ``paper``: one clipped channel is
   compensated by eq. 23-26 (SATURATED_COMPENSATED), more -> uncorrectable. ``censored``:
   one or two clipped channels are decoded by the forward-model fit with the clipping and
   crosstalk in the model and the intensity held at the value implied by ``u_max_v``
   (:func:`~sun_sensor_ros.core.quadrant.forward.intensity_from_u_max`)
   (SATURATED_COMPENSATED); three or four -> uncorrectable.
4. Spot centre by the configured decoder: ``polynomial`` (eq. 1-2, 13-14),
   ``polynomial_gaps`` (eq. 3-14), ``forward`` (Gauss-Newton on the exact model,
   initialised by the polynomial). Then the trust checks of
   :mod:`sun_sensor_ros.core.quadrant.validity` (spot inside ``|x|, |y| <= r - g/2``, the
   dimmer side of each gap lit well above the noise, residual chi-square, intensity vs
   U_max, sigma) -> else OUT_OF_FINE_FOV: outside the fine region one side is dark and
   every decoder's answer there is arbitrary; a spot that fails the intensity check alone
   (four equal channels far from the light U_max implies: the spot at the centre, the
   light implausible) is INTENSITY_MISMATCH.
5. Sun vector from the spot with the pinhole offset removed and the height h
   (as :func:`sun_sensor_ros.core.frames.spot_to_vector`); NaN for invalid samples.
   ``sigma_deg``: forward fits from the fit covariance; ``polynomial`` from the ratio
   noise propagated through the polynomial slope, ``polynomial_gaps`` through the
   derivative of its gap-corrected spot with respect to each reading (all with the
   configured noise and the ADC rounding). The polynomial methods add NOT_CALIBRATED while
   ``calibration.status`` is 'uncalibrated' or ``calibration.poly_ratio`` does not match
   the method ('plain' for polynomial, 'gap_corrected' for polynomial_gaps).

Every sample runs through the same compiled per-sample code
(:func:`sun_sensor_ros.core.quadrant.kernels.decode.decode_row`), one message or a million
rows alike, so a sample decodes to the same bits alone and in any batch (live ==
offline). :func:`warm_up` compiles or loads it before the first message.
"""

import math
import time
from typing import Optional, Tuple

import numpy as np

from sun_sensor_ros.core.errors import InputError
from sun_sensor_ros.core.flags import Flag
from sun_sensor_ros.core.kind import StatusExtra
from sun_sensor_ros.core.quadrant.config import QuadrantConfig
from sun_sensor_ros.core.quadrant.kernels.decode import decode_batch
from sun_sensor_ros.core.quadrant.packed import packed, saturation_margin_v
from sun_sensor_ros.core.result import DecodeResult

__all__ = ['EXTRAS', 'QuadrantDecoder', 'decode_quadrant', 'saturation_margin_v', 'warm_up']


#: The quadrant decoder's extras, in the order the decode kernel returns them:
#: ``lit_quadrants`` (channels above the lit threshold), ``saturated_channel`` (-1 none,
#: 0..3 = A..D, 4 several), ``spot_x_mm`` / ``spot_y_mm`` (the decoded spot centre, NaN
#: where not decoded).
EXTRAS = (StatusExtra('lit_quadrants', 'int64', 0, 'channels above the lit threshold'),
          StatusExtra('saturated_channel', 'int64', -1,
                      'clipped channel: -1 none, 0..3 = A..D, 4 several'),
          StatusExtra('spot_x_mm', 'float64', math.nan, 'decoded spot centre x'),
          StatusExtra('spot_y_mm', 'float64', math.nan, 'decoded spot centre y'))
_NAMES = tuple(f.name for f in EXTRAS)


def _as_batch(signals_v: np.ndarray) -> Tuple[np.ndarray, bool]:
    """Return (C-contiguous writable float64 array (N, m), shape_ok)."""
    try:
        arr = np.asarray(signals_v, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError('signals_v', f'not numeric: {exc}') from None
    if arr.ndim == 1:
        arr = arr.reshape(1, -1)
    if arr.ndim != 2:
        raise InputError('signals_v', f'expected shape (N, 4) or (4,), got {arr.shape}')
    if not (arr.flags.c_contiguous and arr.flags.writeable):
        arr = np.array(arr, order='C')       # one compiled signature for every input
    return arr, arr.shape[1] == 4


def _rejected(n: int, flags: int) -> DecodeResult:
    """Return the result of ``n`` rows rejected before decoding (``flags``, extras invalid)."""
    return DecodeResult(np.full((n, 3), np.nan), np.full(n, flags, np.uint32),
                        np.full(n, np.nan),
                        {f.name: f.column(n) for f in EXTRAS})


def decode_quadrant(signals_v: np.ndarray, cfg: QuadrantConfig) -> DecodeResult:
    """Decode raw channel voltages (N, 4) [A, B, C, D] into a :class:`DecodeResult`.

    ``signals_v`` are the raw volts as read (dark offset included). A (4,) array is one
    sample. Rows of a 2-D array with a column count other than 4 are all flagged
    BAD_INPUT; a non-numeric or 0-D / 3-D+ input raises InputError naming ``signals_v``.
    extras: :data:`EXTRAS`, each (N,).
    """
    raw, shape_ok = _as_batch(signals_v)
    if not shape_ok:
        return _rejected(raw.shape[0], int(Flag.BAD_INPUT))
    p = packed(cfg)
    vec, flags, sigma, *extras = decode_batch(raw, p.fp, p.ip, p.src)
    return DecodeResult(vec, flags, sigma, dict(zip(_NAMES, extras)))


class QuadrantDecoder:
    """The quadrant kind's decoder (:class:`~sun_sensor_ros.core.kind.Decoder`): no history."""

    def __init__(self, cfg: QuadrantConfig) -> None:
        """Decode with configuration ``cfg``."""
        self.cfg = cfg

    def decode(self, raw: np.ndarray, stamps_ns: Optional[np.ndarray] = None
               ) -> DecodeResult:
        """Decode raw samples (N, 4) volts [A, B, C, D] (:func:`decode_quadrant`).

        ``stamps_ns`` is accepted for the contract and unused: every sample decodes on its own.
        """
        return decode_quadrant(raw, self.cfg)

    def reset(self) -> None:
        """Do nothing: the decoder keeps no history."""


def warm_up(cfg: Optional[QuadrantConfig] = None) -> float:
    """Compile or load from the cache what decoding ``cfg`` runs; return the seconds taken.

    Packs ``cfg`` (default :class:`QuadrantConfig`) and decodes one sample, so a node's
    first message costs no compile time. Every configuration uses the same kernel
    signatures.
    """
    t0 = time.perf_counter()
    decode_quadrant(np.zeros((1, 4)), QuadrantConfig() if cfg is None else cfg)
    return time.perf_counter() - t0
