# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The front end of a multi-channel sun sensor, read from a measurement set.

A lab file rarely says its unit, its full scale, which channels fall as light rises or
where their dark (reference) level lies. Each channel reads ``raw_k = ref_k + p_k g_k L_k``
with light ``L_k >= 0`` (:mod:`sun_sensor_ros.core.frontend`); what of that the data settle,
and how, is the subject of this module (ROS-free, any number of channels):

* **unit and full scale** (:func:`infer_scale`): integer values spanning more than a few
  codes are ADC counts, the full scale the smallest standard ADC width that holds them (a
  pile-up at ``2^b - 1`` is that ADC's ceiling); other values are an analog input, the
  full scale the smallest usual reference level above them (volts up to 24, else 'arb').
  Too large a full scale only widens the range checks; too small a one would call light
  saturated, so each is the smallest standard value that holds every reading.
* **relative polarity** (:func:`relative_polarity`): the light of all channels sums to an
  even function of both sun angles (the cosine law, the fraction of the spot on the
  active area), while each channel alone moves oddly with the angle of its side; the sign
  pattern whose sum has the most even and the least odd variation is the one of the
  channels' real signs, up to one global sign.
* **reference level and global sign**, from the first that applies:
  several lamp intensities (:func:`intensity_reference`: ``raw = ref + I_n P_k(s)`` with
  a per-sample intensity ``I_n`` fitted by alternating least squares; once the intensity
  varies independently of the direction, the level that stays put is the reference and
  light is what moves away from it, so the sign follows), then the cosine law of the sum
  over a wide field (:func:`cosine_reference`: ``sum = R + J cos(theta)``, ``J > 0``, at
  the noise level, with a reference inside the readable range). Otherwise the reference
  is *not identified*: the darkest reading of each channel stands for it (a bound, and the
  finding says so), and the global sign is the one the readings' position in their range
  suggests (an inverting stage sits near the top of its range) until a physical model
  class settles it (:mod:`sun_sensor_ros.calibration.frontend`).

Everything inferred is returned with the words of how (:class:`FrontEndEstimate`), so a
report can say what was read from the data and what was not.
"""

from dataclasses import dataclass, field
import itertools
import math
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

__all__ = ['FrontEndEstimate', 'Scale', 'cosine_reference', 'darkest_reading',
           'estimate_front_end', 'infer_scale', 'intensity_reference', 'relative_polarity']

#: ADC widths (bits) a counts front end is matched against.
ADC_WIDTHS = (8, 10, 12, 14, 16, 18, 20, 24)
#: Usual full-scale levels of an analog input (V); larger data are in arbitrary units.
ANALOG_LEVELS_V = (1.0, 1.2, 1.5, 1.8, 2.0, 2.048, 2.5, 3.0, 3.3, 4.096, 5.0, 10.0, 12.0,
                   15.0, 24.0)
#: Integer data spanning at least this many codes are ADC counts.
MIN_COUNT_SPAN = 16
#: The cosine law of the sum needs this much off-axis angle (deg) to be told from any
#: other even shape (1 - cos 10 deg = 1.5 %).
MIN_COSINE_FIELD_DEG = 10.0
#: The sum fits the cosine law when its residual is within this factor of its noise.
COSINE_GOF = 1.5
#: A relative polarity is settled when its score beats the next by this margin
#: (fractions of the channels' total variance).
POLARITY_MARGIN = 0.05
#: An intensity variation counts when its direction-independent part has at least this
#: many times the variance its per-sample estimation noise explains.
INTENSITY_F = 4.0
#: Levels count as identified when the darkest readings as levels fit worse by this many
#: noise variances per channel.
REFERENCE_MARGIN = 10.0
_BASIS_DEGREE = 4
_ALS_ITERATIONS = 60


@dataclass(frozen=True)
class Scale:
    """Unit and range of the raw values (see :func:`infer_scale`)."""

    unit: str
    full_scale: float
    adc_bits: int
    counts_to_unit: float
    text: str


@dataclass
class FrontEndEstimate:
    """What a measurement set says of its front end (module docstring).

    ``reference`` and ``polarity`` are per channel; ``settled`` maps each quantity
    ('scale', 'relative_polarity', 'global_sign', 'reference') to how the data settled it,
    or '' where they did not (then the value is the stated fallback).
    """

    scale: Scale
    polarity: Tuple[int, ...]
    reference: Tuple[float, ...]
    reference_se: Tuple[float, ...]
    noise: Optional[float]
    settled: Dict[str, str] = field(default_factory=dict)
    findings: List[str] = field(default_factory=list)

    @property
    def sign_settled(self) -> bool:
        """Return True when the data settled the global sign."""
        return bool(self.settled.get('global_sign'))

    @property
    def reference_settled(self) -> bool:
        """Return True when the data settled the reference levels."""
        return bool(self.settled.get('reference'))

    def flipped(self, raw: np.ndarray) -> 'FrontEndEstimate':
        """Return the other global-sign hypothesis (its darkest readings as references)."""
        pol = tuple(-p for p in self.polarity)
        ref = darkest_reading(raw, pol, self.noise)
        return FrontEndEstimate(self.scale, pol, ref, tuple(math.nan for _ in ref),
                                self.noise, dict(self.settled, global_sign='',
                                                 reference=''), list(self.findings))


# -- unit and full scale ------------------------------------------------------------------


def infer_scale(raw: np.ndarray) -> Scale:
    """Return the unit and full scale of raw values (N, C) (module docstring)."""
    v = np.asarray(raw, dtype=np.float64)
    v = v[np.isfinite(v)]
    if v.size == 0:
        raise ValueError('no finite raw values')
    lo, hi = float(v.min()), float(v.max())
    top = max(abs(lo), abs(hi))
    integer = bool(np.all(v == np.round(v)))
    if integer and hi - lo >= MIN_COUNT_SPAN and lo >= 0.0:
        bits = next((b for b in ADC_WIDTHS if 2 ** b - 1 >= hi), None)
        if bits is None:
            bits = int(math.ceil(math.log2(hi + 1.0)))
        fs = float(2 ** bits - 1)
        at_top = int(np.sum(v == fs))
        why = (f'integer values {lo:.0f} .. {hi:.0f}: ADC counts of a {bits}-bit converter '
               f'(full scale {fs:.0f}, the smallest standard width holding them'
               + (f'; {at_top} readings at its ceiling' if at_top >= 3 else '') + ')')
        return Scale('counts', fs, bits, 1.0, why)
    quantised = _converter(v, top)
    if quantised is not None:
        level, bits = quantised
        return Scale('V', level, bits, level / (2 ** bits - 1),
                     f'values {lo:.4g} .. {hi:.4g} on the steps of a {bits}-bit converter of '
                     f'full scale {level:g} V (every value a multiple of {level:g} / '
                     f'{2 ** bits - 1})')
    level = next((x for x in ANALOG_LEVELS_V if x >= top), None)
    if level is not None:
        return Scale('V', float(level), 0, float(level) / 4095.0,
                     f'non-integer values {lo:.4g} .. {hi:.4g}: an analog input in volts, '
                     f'full scale {level:g} V (the smallest usual level above them)')
    fs = float(10.0 ** math.ceil(math.log10(top)))
    return Scale('arb', fs, 0, fs / 4095.0,
                 f'values {lo:.4g} .. {hi:.4g} beyond the usual voltage levels: arbitrary '
                 f'units, full scale {fs:g}')


def _converter(v: np.ndarray, top: float) -> Optional[Tuple[float, int]]:
    """Return (full scale V, bits) of the converter whose steps every value sits on, or None.

    The fewest bits first, then the lowest usual level holding the values; a value's step
    count may be off an integer by the CSV's printing precision only.
    """
    u = np.unique(v)
    if u.size < 16:
        return None
    for bits in ADC_WIDTHS:
        for level in ANALOG_LEVELS_V:
            if level < top:
                continue
            k = u * ((2 ** bits - 1) / level)
            tol = np.maximum(1e-4, 1e-8 * np.abs(k))
            if np.all(np.abs(k - np.round(k)) <= tol):
                return float(level), bits
    return None


# -- shapes over the sun directions -------------------------------------------------------


def _directions(sun: np.ndarray) -> Tuple[np.ndarray, List[Tuple[int, int]]]:
    """Return the 2-D polynomial basis (N, M) of the sun's tangent angles and exponents.

    An axis the set does not move (a single-axis sweep) gets no powers of its own.
    """
    s = np.asarray(sun, dtype=np.float64)
    uv = s[:, :2] / s[:, 2:3]
    span = uv.max(axis=0) - uv.min(axis=0)
    moves = span > math.tan(math.radians(0.5))
    scale = np.maximum(np.abs(uv).max(axis=0), 1e-9)
    u, v = uv[:, 0] / scale[0], uv[:, 1] / scale[1]
    cols, ex = [], []
    for d in range(_BASIS_DEGREE + 1):
        for j in range(d + 1):
            i = d - j
            if (i and not moves[0]) or (j and not moves[1]):
                continue
            cols.append(u ** i * v ** j)
            ex.append((i, j))
    return np.stack(cols, axis=1), ex


def relative_polarity(raw: np.ndarray, sun: np.ndarray) -> Tuple[Tuple[int, ...], str]:
    """Return the channels' signs relative to the first (module docstring) and how.

    ``raw`` (N, C), ``sun`` (N, 3) truth. The signs are ``()`` when no pattern wins by
    :data:`POLARITY_MARGIN` (every sum equally even: a set too narrow or too flat).
    """
    x = np.asarray(raw, dtype=np.float64)
    basis, ex = _directions(sun)
    even = np.array([i % 2 == 0 and j % 2 == 0 and i + j > 0 for i, j in ex])
    odd = np.array([not (i % 2 == 0 and j % 2 == 0) for i, j in ex])
    total = float(np.sum(np.var(x, axis=0)))
    if total <= 0.0:
        return (), 'the channels do not vary'
    coef = np.linalg.lstsq(basis, x, rcond=None)[0]      # (M, C): each channel's shape
    scored = []
    for rest in itertools.product((1, -1), repeat=x.shape[1] - 1):
        p = np.array((1,) + rest, dtype=np.float64)
        c = coef @ p
        v_even = float(np.var(basis[:, even] @ c[even])) if even.any() else 0.0
        v_odd = float(np.var(basis[:, odd] @ c[odd])) if odd.any() else 0.0
        scored.append(((v_odd - v_even) / total, tuple(int(k) for k in p)))
    scored.sort()
    best, nxt = scored[0], scored[1]
    if nxt[0] - best[0] < POLARITY_MARGIN or best[0] >= 0.0:
        return (), (f'no sign pattern makes the channel sum clearly even in the sun angles '
                    f'(best {best[1]} score {best[0]:.3f}, next {nxt[1]} {nxt[0]:.3f})')
    return best[1], (f'the sum with signs {list(best[1])} is an even function of the sun '
                     f'angles (score {best[0]:.3f}, next {nxt[0]:.3f})')


def darkest_reading(raw: np.ndarray, polarity: Sequence[int], noise: Optional[float] = None
                    ) -> Tuple[float, ...]:
    """Return each channel's reading at its least light: the bound of its reference level.

    The mean of the readings within two noise sigmas of the extreme on the dark side (the
    lowest for a channel that rises with light, the highest for an inverting one); the
    extreme itself without a noise estimate.
    """
    x = np.asarray(raw, dtype=np.float64)
    out = []
    for k, p in enumerate(polarity):
        col = x[:, k] * (1.0 if p > 0 else -1.0)
        ext = float(np.min(col))
        if noise is not None and noise > 0.0:
            ext = float(np.mean(col[col <= ext + 2.0 * noise]))
        out.append(ext * (1.0 if p > 0 else -1.0))
    return tuple(out)


# -- the reference level ------------------------------------------------------------------


@dataclass(frozen=True)
class _Settled:
    reference: Tuple[float, ...]
    reference_se: Tuple[float, ...]
    polarity: Tuple[int, ...]
    text: str


def _cost_at(x: np.ndarray, basis: np.ndarray, ref: np.ndarray) -> float:
    """Return the least residual sum of squares of ``x = ref + I_n P(s_n)`` at fixed ``ref``."""
    y = x - ref[None, :]
    inten = np.ones(x.shape[0])
    for _ in range(_ALS_ITERATIONS // 3):
        coef = np.linalg.lstsq(inten[:, None] * basis, y, rcond=None)[0]
        shape = basis @ coef
        norm = np.sum(shape * shape, axis=1)
        safe = np.where(norm > 0.0, norm, 1.0)
        inten = np.where(norm > 0.0, np.sum(shape * y, axis=1) / safe, 1.0)
    r = y - inten[:, None] * (basis @ coef)
    return float(np.sum(r * r))


def intensity_reference(raw: np.ndarray, sun: np.ndarray, noise: Optional[float] = None
                        ) -> Tuple[Optional[_Settled], np.ndarray, str]:
    """Fit ``raw_nk = ref_k + I_n P_k(s_n)``; the references when the intensity varies.

    Returns ``(settled or None, prediction (N, C), how)``: the prediction serves a noise
    estimate, so it is the per-sample-intensity model where the intensity varies (its noise
    along each sample's own shape absorbed: :func:`estimate_front_end` corrects for that)
    and the smooth model of one intensity otherwise. The intensity counts as varying when
    its part that no smooth function of the direction explains has :data:`INTENSITY_F`
    times the variance of its estimation noise.
    """
    x = np.asarray(raw, dtype=np.float64)
    n, c = x.shape
    basis, _ = _directions(sun)
    inten = np.ones(n)
    ref = np.zeros(c)
    shape = np.zeros_like(x)
    design = None
    for _ in range(_ALS_ITERATIONS):
        design = np.concatenate([np.ones((n, 1)), inten[:, None] * basis], axis=1)
        coef = np.linalg.lstsq(design, x, rcond=None)[0]
        ref, shape = coef[0], basis @ coef[1:]
        norm = np.sum(shape * shape, axis=1)
        new = np.where(norm > 0.0, np.sum(shape * (x - ref), axis=1) / np.where(
            norm > 0.0, norm, 1.0), 1.0)
        new = new / np.mean(new)
        done = float(np.max(np.abs(new - inten))) < 1e-9
        inten = new
        if done:
            break
    pred = ref + inten[:, None] * shape
    resid = x - pred
    cost = float(np.sum(resid * resid))
    dof = max(n * c - c * (basis.shape[1] + 1) - n, 1)
    sigma = float(np.sqrt(np.sum(resid * resid) / dof)) if noise is None else float(noise)
    smooth = basis @ np.linalg.lstsq(basis, inten, rcond=None)[0]
    free = inten - smooth
    norm2 = np.maximum(np.sum(shape * shape, axis=1), 1e-300)
    est_var = float(np.mean(sigma * sigma / norm2))
    ratio = float(np.var(free)) / max(est_var, 1e-300)
    spread = float(np.percentile(inten, 95) - np.percentile(inten, 5))
    how = (f'lamp intensity over the samples spans {spread:.3f} (5-95 %), its direction-'
           f'free part {ratio:.1f}x its estimation noise')
    if ratio < INTENSITY_F or spread < 0.02:
        smooth_pred = basis @ np.linalg.lstsq(basis, x, rcond=None)[0]
        return None, smooth_pred, how + ': one intensity, the reference is not identified by it'
    # (the levels trade against the intensities where the light hardly varies with the
    # direction: a reading at the end of each channel's range, either sign, must fit
    # clearly worse, else the levels are not identified, or the fit did not converge)
    for pol in (1, -1):
        alt = np.array(darkest_reading(x, [pol] * c))
        if _cost_at(x, basis, alt) <= cost + REFERENCE_MARGIN * c * sigma * sigma:
            return None, pred, how + (': the levels are not identified by it (the darkest '
                                      'readings as levels fit as well)')
    cov = np.linalg.pinv(design.T @ design) * sigma * sigma
    se = tuple(float(math.sqrt(max(cov[0, 0], 0.0))) for _ in range(c))
    light = (x - ref) * np.sign(np.mean(shape, axis=0))[None, :]
    pol = tuple(int(k) for k in np.sign(np.mean(shape, axis=0)))
    if any(p == 0 for p in pol) or np.mean(light < -4.0 * sigma) > 0.01:
        return None, pred, how + ': the fitted levels leave negative light, not a reference'
    return _Settled(tuple(float(r) for r in ref), se, pol,
                    f'{how}: the level that stays put is the reference, light moves away '
                    'from it'), pred, how


def cosine_reference(raw: np.ndarray, sun: np.ndarray, relative: Sequence[int],
                     noise: Optional[float], scale: Scale
                     ) -> Tuple[Optional[_Settled], str]:
    """Settle sign and references by the cosine law of the light sum, where it holds.

    ``sum_k g p_k raw_k = R + J cos(theta)`` with ``J > 0`` for exactly one global sign
    ``g``, the residual within :data:`COSINE_GOF` of the sum's noise, a field of at least
    :data:`MIN_COSINE_FIELD_DEG` and references inside the readable range. The law fixes
    only the references' sum ``R``: channels of one polarity share one level (an
    inverting stage's ``V_ref`` usually is one), mixed ones keep their darkest readings
    moved by one common amount; returns ``(settled or None, why)``.
    """
    x = np.asarray(raw, dtype=np.float64)
    s = np.asarray(sun, dtype=np.float64)
    cz = s[:, 2] / np.linalg.norm(s, axis=1)
    field_deg = float(np.degrees(np.arccos(np.clip(cz.min(), -1.0, 1.0))))
    if field_deg < MIN_COSINE_FIELD_DEG:
        return None, (f'field {field_deg:.1f} deg off axis: too narrow to tell the cosine '
                      f'law from another even shape (needs {MIN_COSINE_FIELD_DEG:g} deg)')
    if noise is None or not noise > 0.0:
        return None, 'no noise estimate to test the cosine law against'
    p = np.asarray(relative, dtype=np.float64)
    design = np.stack([np.ones_like(cz), cz], axis=1)
    lo = -scale.full_scale if scale.unit != 'counts' else 0.0
    found = []
    for g in (1.0, -1.0):
        total = x @ (g * p)
        coef = np.linalg.lstsq(design, total, rcond=None)[0]
        rms = float(np.sqrt(np.mean((total - design @ coef) ** 2)))
        if coef[1] <= 0.0 or rms > COSINE_GOF * noise * math.sqrt(len(p)):
            continue
        pol = tuple(int(g * k) for k in p)
        if abs(sum(pol)) == len(pol):
            # the law fixes only the references' sum: one level shared by every channel
            ref = np.full(len(pol), coef[0] / float(sum(pol)))
        else:
            # mixed stages: each darkest reading moved by one common amount
            dark = np.array(darkest_reading(x, pol, noise))
            ref = dark + np.asarray(pol) * (coef[0] - float(np.dot(pol, dark))) / len(p)
        if (ref < lo).any() or (ref > scale.full_scale).any():
            continue
        found.append((pol, tuple(float(r) for r in ref), rms))
    if len(found) != 1:
        return None, ('the light sum does not follow the cosine law at the noise level for '
                      'one sign alone' if not found else 'both signs fit the cosine law')
    pol, ref, rms = found[0]
    se = tuple(float(noise) for _ in ref)
    return _Settled(ref, se, pol, f'the light sum follows the cosine law over '
                    f'{field_deg:.0f} deg (residual {rms:.3g} against a sum noise of '
                    f'{noise * math.sqrt(len(p)):.3g}): the references sum to its offset (taken '
                    'as one level per polarity: the law fixes only their sum), light rises '
                    'toward the boresight'), ''


def _range_prior(raw: np.ndarray, relative: Sequence[int], scale: Scale) -> Tuple[int, str]:
    """Return the global sign the readings' place in their range suggests, and why.

    An inverting stage is biased near the top of its range and falls from there; a
    non-inverting one rises from near zero: the sign whose dark side (the darkest readings)
    lies nearer its own end of the range. Only a fallback: the data do not settle it.
    """
    x = np.asarray(raw, dtype=np.float64)
    p = np.asarray(relative, dtype=np.float64)
    lo = 0.0 if scale.unit == 'counts' or float(x.min()) >= 0.0 else -scale.full_scale
    span = scale.full_scale - lo
    rising = np.where(p > 0, x.min(axis=0) - lo, scale.full_scale - x.max(axis=0))
    falling = np.where(p > 0, scale.full_scale - x.max(axis=0), x.min(axis=0) - lo)
    g = 1 if float(np.mean(rising)) <= float(np.mean(falling)) else -1
    return g, (f'assumed from where the readings sit in the {lo:g} .. {scale.full_scale:g} '
               f'range (dark side {float(np.mean(rising if g > 0 else falling)) / span:.0%} '
               'from its end)')


def estimate_front_end(raw: np.ndarray, sun: Optional[np.ndarray], t: np.ndarray,
                       noise_of=None) -> FrontEndEstimate:
    """Return what raw samples (N, C) with truth ``sun`` (N, 3) say of their front end.

    ``noise_of(raw, pred, lsb) -> (sigma or None, how)`` estimates the channel noise (the
    calibration passes one from neighbours in time or angle); without truth only the scale
    is read. See the module docstring for each step.
    """
    x = np.asarray(raw, dtype=np.float64)
    scale = infer_scale(x)
    lsb = scale.full_scale / (2 ** scale.adc_bits - 1) if scale.adc_bits else 0.0
    findings = [f'unit and full scale: {scale.text}']
    settled = {'scale': scale.text}
    c = x.shape[1]
    if sun is None:
        pol = (1,) * c
        ref = darkest_reading(x, pol)
        findings.append('no truth directions: polarity and reference levels not read from '
                        'the data')
        return FrontEndEstimate(scale, pol, ref, (math.nan,) * c, None,
                                dict(settled, relative_polarity='', global_sign='',
                                     reference=''), findings)
    rel, rel_how = relative_polarity(x, sun)
    settled['relative_polarity'] = rel_how if rel else ''
    findings.append(f'relative polarity: {rel_how}')
    if not rel:
        rel = (1,) * c
    found, pred, int_how = intensity_reference(x, sun)
    noise, noise_how = (None, 'no noise estimator') if noise_of is None else \
        noise_of(x, pred, lsb)
    if found is not None and noise is not None:
        # a per-sample intensity took one of the C channels' noise dimensions
        noise *= math.sqrt(c / (c - 1.0))
    findings.append(f'channel noise: {noise_how}' if noise is None else
                    f'channel noise {noise:.4g} {scale.unit}: {noise_how}')
    if found is not None:
        # (the intensity fit's signs are per channel: they also check the relative ones)
        pol, ref, se, how = found.polarity, found.reference, found.reference_se, found.text
        settled.update(global_sign=how, reference=how, relative_polarity=how)
        findings.append(f'reference levels and polarity: {how}')
        return FrontEndEstimate(scale, pol, ref, se, noise, settled, findings)
    findings.append(f'lamp intensity: {int_how}')
    cos, cos_why = cosine_reference(x, sun, rel, noise, scale)
    if cos is not None:
        settled.update(global_sign=cos.text, reference=cos.text)
        findings.append(f'reference levels and polarity: {cos.text}')
        return FrontEndEstimate(scale, cos.polarity, cos.reference, cos.reference_se, noise,
                                settled, findings)
    g, prior = _range_prior(x, rel, scale)
    pol = tuple(int(g * k) for k in rel)
    ref = darkest_reading(x, pol, noise)
    settled.update(global_sign='', reference='')
    findings.append(f'cosine law: {cos_why}')
    findings.append(f'global polarity not settled by the data: {prior}, polarity {list(pol)}')
    findings.append('reference levels not identified (one lamp intensity, no cosine law): '
                    "each channel's darkest reading stands for it, a bound; a set at a second "
                    'lamp intensity or a dark frame would settle it')
    return FrontEndEstimate(scale, pol, ref, (math.nan,) * c, noise, settled, findings)
