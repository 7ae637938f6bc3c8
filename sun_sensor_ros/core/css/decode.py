# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Decoder of the coarse sun sensor: N photodiode readings -> a sun vector and flags.

Each diode follows the cosine law of its normal, ``u_k = I max(n_k . s, 0)`` (``u_k`` its
light as a fraction of the sun, ``I`` the sun's intensity, about 1). Per sample
(:mod:`sun_sensor_ros.core.css.kernels`, compiled once):

1. The N-channel front end (dark level, polarity, channel map, gain; the four-channel
   kinds' input checks): BAD_INPUT for an impossible reading. A reading at the ADC's
   saturating code is left out of the fit (SATURATED_COMPENSATED, or
   SATURATED_UNCORRECTABLE when the rest cannot decode).
2. Earth albedo: with an Earth direction (``earth``, in the sensor frame) the light the
   Earth disc sends each diode (:mod:`sun_sensor_ros.core.albedo`: a uniform disc of
   ``albedo.earth_diameter_deg``, ``albedo.earth_albedo`` times its lit fraction) is
   subtracted, its error (``albedo.model_error``) added to the diode's variance; without
   one, ``albedo.unmodelled_sigma`` is added to every diode's variance instead: the fit is
   biased by the albedo and its sigma says by how much.
3. Weighted least squares of ``v = I s`` over the lit diodes and those the fit puts on
   their terminator; ``s = v / |v|``. The brightest diode below
   ``thresholds.sun_presence``: NO_SUN (eclipse); the active diodes not spanning 3-D or a
   sigma above ``thresholds.max_sigma_deg``: TOO_FEW_LIT.
4. ``sigma_deg`` is the total 1-sigma angle (the square root of the trace of the
   covariance of ``s``, as the other kinds report it); the chi-square of every diode
   against the fit above its ``thresholds.chi2_probability`` quantile (a diode that is
   blinded, stuck or lit by something else): OUTLIER_REJECTED.
"""

from functools import lru_cache
import math
import time
from typing import Optional

import numpy as np

from sun_sensor_ros.core.albedo import EARTH_ORDER
from sun_sensor_ros.core.chi2 import chi2_isf
from sun_sensor_ros.core.css import kernels as kn
from sun_sensor_ros.core.css.config import CssConfig
from sun_sensor_ros.core.errors import InputError
from sun_sensor_ros.core.flags import Flag
from sun_sensor_ros.core.kind import StatusExtra
from sun_sensor_ros.core.result import DecodeResult
from sun_sensor_ros.core.source import source_offsets_rad

__all__ = ['CssDecoder', 'EXTRAS', 'decode_css', 'packed', 'warm_up']

#: The CSS decoder's extras, in the order the decode kernel returns them.
EXTRAS = (StatusExtra('lit_diodes', 'int64', -1, 'diodes lit above the noise and fitted'),
          StatusExtra('fit_chi2', 'float64', math.nan,
                      'chi-square of every uncensored diode against the fit'),
          StatusExtra('intensity', 'float64', math.nan,
                      'fitted sun intensity (fraction of signal.full_sun_v)'),
          StatusExtra('earth_corrected', 'int64', 0,
                      '1: the albedo of a given Earth direction was removed'))
_NAMES = tuple(f.name for f in EXTRAS)


@lru_cache(maxsize=16)
def packed(cfg: CssConfig) -> np.ndarray:
    """Return the kernel parameters ``fp`` (read-only float64) of ``cfg`` (layout: kernels)."""
    n = cfg.n_diodes
    off, w = source_offsets_rad(cfg.earth_diameter_deg, *EARTH_ORDER)
    m = len(w)
    blocks = [('chi2', n + 1), ('normals', 3 * n), ('map', n), ('dark', n), ('pol', n),
              ('gain', n), ('quad', 3 * m)]
    start, at = {}, kn.N_F_HEAD
    for name, size in blocks:
        start[name] = at
        at += size
    fp = np.zeros(at, np.float64)
    fp[kn.F_N], fp[kn.F_M] = n, m
    fp[kn.F_FULL_SUN_V] = cfg.full_sun_v
    sig, lsb = cfg.effective_sigma_v, cfg.lsb_v
    fp[kn.F_SIGMA_V] = sig
    # the four-channel kinds' input limits: light below the noise, raw beyond the ADC range
    fp[kn.F_NEG_LIMIT_V] = -(5.0 * sig + 2.0 * lsb + 1e-6)
    fp[kn.F_HIGH_LIMIT_V] = (cfg.full_scale_v + 2.0 * lsb + 1e-6 if cfg.adc_bits > 0
                             else math.inf)
    # half a step from the end codes: a reading there may be clipped (analog: never)
    fp[kn.F_CLIP_HI_V] = cfg.full_scale_v - 0.5 * lsb if cfg.adc_bits > 0 else math.inf
    fp[kn.F_CLIP_LO_V] = 0.5 * lsb if cfg.adc_bits > 0 else -math.inf
    fp[kn.F_LIT_SIGMA] = cfg.lit_sigma
    fp[kn.F_SUN_PRESENCE] = cfg.sun_presence
    fp[kn.F_ALBEDO] = cfg.earth_albedo
    fp[kn.F_MODEL_ERROR] = cfg.albedo_model_error
    fp[kn.F_UNMODELLED] = cfg.albedo_unmodelled_sigma
    fp[kn.F_MAX_SIGMA_DEG] = cfg.max_sigma_deg
    fp[kn.F_ITERATIONS] = cfg.iterations
    fp[kn.F_NOT_CALIBRATED] = float(cfg.calibration_status == 'uncalibrated')
    for name, field in (('chi2', kn.F_OFF_CHI2), ('normals', kn.F_OFF_NORMALS),
                        ('map', kn.F_OFF_MAP), ('dark', kn.F_OFF_DARK), ('pol', kn.F_OFF_POL),
                        ('gain', kn.F_OFF_GAIN), ('quad', kn.F_OFF_QUAD)):
        fp[field] = start[name]
    chi2 = [math.inf] + [chi2_isf(cfg.chi2_probability, d) for d in range(1, n + 1)]
    fp[start['chi2']:start['chi2'] + n + 1] = chi2
    fp[start['normals']:start['normals'] + 3 * n] = cfg.unit_normals.ravel()
    fp[start['map']:start['map'] + n] = cfg.channel_map
    fp[start['dark']:start['dark'] + n] = cfg.dark_offset_v
    fp[start['pol']:start['pol'] + n] = cfg.polarity
    fp[start['gain']:start['gain'] + n] = cfg.channel_gain
    fp[start['quad']:start['quad'] + 3 * m] = np.column_stack([off, w]).ravel()
    fp.flags.writeable = False
    return fp


def _bad_rows(n: int) -> DecodeResult:
    return DecodeResult(np.full((n, 3), np.nan), np.full(n, int(Flag.BAD_INPUT), np.uint32),
                        np.full(n, np.nan), {f.name: f.column(n) for f in EXTRAS})


def decode_css(raw: np.ndarray, cfg: CssConfig, earth: Optional[np.ndarray] = None
               ) -> DecodeResult:
    """Decode diode readings (n, N) into a DecodeResult; ``earth`` (n, 3) or (3,) optional.

    ``earth``: the direction from the spacecraft to the Earth's centre in the sensor frame
    (any length; a NaN row: not known for that sample). A (N,) array is one sample. Rows
    of a 2-D array with a column count other than N are all BAD_INPUT; a non-numeric or
    0-D / 3-D+ input raises InputError naming ``raw`` (or ``earth``). extras:
    :data:`EXTRAS`, each (n,).
    """
    try:
        arr = np.asarray(raw, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError('raw', f'not numeric: {exc}') from None
    if arr.ndim == 1:
        arr = arr.reshape(1, -1)
    if arr.ndim != 2:
        raise InputError('raw', f'expected shape (n, {cfg.n_diodes}) or ({cfg.n_diodes},), '
                         f'got {arr.shape}')
    n = arr.shape[0]
    if arr.shape[1] != cfg.n_diodes:
        return _bad_rows(n)
    e = _earth_rows(earth, n)
    arr = np.ascontiguousarray(arr)     # one compiled signature for every input
    vec, flags, sigma, *extras = kn.decode_batch(arr, e, packed(cfg))
    return DecodeResult(vec, flags, sigma, dict(zip(_NAMES, extras)))


def _earth_rows(earth: Optional[np.ndarray], n: int) -> np.ndarray:
    """Return Earth directions (n, 3) float64 (NaN rows where none is given)."""
    if earth is None:
        return np.full((n, 3), np.nan)
    try:
        e = np.asarray(earth, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError('earth', f'not numeric: {exc}') from None
    if e.shape == (3,):
        e = np.broadcast_to(e, (n, 3))
    if e.shape != (n, 3):
        raise InputError('earth', f'expected shape ({n}, 3) or (3,), got {e.shape}')
    return np.ascontiguousarray(e)


class CssDecoder:
    """The CSS kind's decoder (:class:`~sun_sensor_ros.core.kind.Decoder`): no history.

    The Earth direction is an optional second input: :meth:`decode` takes it per call, or
    it holds the latest one given to :meth:`set_earth` (the node's ``earth_vector`` topic,
    turned into the sensor frame) and corrects the readings stamped within
    ``albedo.earth_max_age_s`` of it.
    """

    def __init__(self, cfg: CssConfig) -> None:
        """Decode with configuration ``cfg``."""
        self.cfg = cfg
        self._earth: Optional[np.ndarray] = None
        self._earth_stamp_ns = 0

    def set_earth(self, stamp_ns: int, earth: Optional[np.ndarray]) -> None:
        """Hold ``earth`` (3,), the Earth direction in the sensor frame at ``stamp_ns``.

        None forgets it. Raises InputError('earth') for a zero or non-finite vector (the
        one held is kept then).
        """
        if earth is None:
            self._earth = None
            return
        e = np.asarray(earth, dtype=np.float64).reshape(-1)
        norm = float(np.linalg.norm(e)) if e.shape == (3,) else math.nan
        if not math.isfinite(norm) or norm <= 0.0:
            raise InputError('earth', f'expected a finite non-zero 3-vector, got {e.tolist()}')
        self._earth = e / norm
        self._earth_stamp_ns = int(stamp_ns)

    def held_earth(self, stamps_ns: Optional[np.ndarray], n: int) -> Optional[np.ndarray]:
        """Return the held Earth direction per sample (n, 3), NaN rows where it is too old.

        None when none is held or the samples have no stamps (their age is unknown).
        """
        if self._earth is None or stamps_ns is None:
            return None
        age_ns = np.abs(np.asarray(stamps_ns, dtype=np.int64) - self._earth_stamp_ns)
        fresh = age_ns <= int(round(self.cfg.earth_max_age_s * 1e9))
        out = np.full((n, 3), np.nan)
        out[fresh[:n]] = self._earth
        return out

    def decode(self, raw: np.ndarray, stamps_ns: Optional[np.ndarray] = None,
               earth: Optional[np.ndarray] = None) -> DecodeResult:
        """Decode readings (n, N) (:func:`decode_css`).

        ``earth`` None: the held one where fresh (:meth:`held_earth`); ``stamps_ns`` is
        used for that only.
        """
        if earth is None:
            n = int(np.shape(raw)[0]) if np.ndim(raw) == 2 else 1
            earth = self.held_earth(stamps_ns, n)
        return decode_css(raw, self.cfg, earth)

    def reset(self) -> None:
        """Forget the held Earth direction (the decoder keeps no other history)."""
        self._earth = None


def warm_up(cfg: Optional[CssConfig] = None) -> float:
    """Compile or load the decode kernel (one signature for every config); return seconds."""
    cfg = CssConfig() if cfg is None else cfg
    t0 = time.perf_counter()
    decode_css(np.zeros((1, cfg.n_diodes)), cfg)
    return time.perf_counter() - t0
