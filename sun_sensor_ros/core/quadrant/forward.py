# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Forward model of the quadrant signals and its batched Gauss-Newton inversion.

Model (the same physics as :mod:`sun_sensor_ros.sim.quadrant`, in spot coordinates):
the spot centre ``p`` (mm, detector frame) and the intensity ``I`` (V, signal of the whole
unobstructed spot at normal incidence) give

``raw_i = g_i * I * cos(theta) * mean_k area_i(p + q_k) / (pi r^2)``

with exact disc/square overlap areas (gaps included), ``cos(theta) = h / sqrt(h^2 +
|p - o|^2)`` (``o`` the pinhole offset), ``q_k`` the source-disc quadrature offsets
projected on the detector (``h * offset``, :mod:`sun_sensor_ros.sim.source`), and then the
saturation/crosstalk chain of eq. 18 (clip at U_sat, ``k / 2`` of each excess into both
neighbours, neighbours clip). Least squares on this clipped model is the maximum-likelihood
fit for Gaussian noise added after the clipping, and it is the "censored" saturation
method: a clipped channel's model has zero derivative, so it only says "at least U_sat",
while its leak into the neighbours still carries information.

The solver runs a fixed number of Gauss-Newton steps on ``(p_x, p_y, I)`` for the whole
batch at once, solving the 3 x 3 normal equations in closed form (no per-sample loop).
Samples flagged in ``fix_intensity`` solve for the spot only, with ``I`` held.
"""

from functools import lru_cache
import math
from typing import NamedTuple, Optional, Tuple

import numpy as np

from sun_sensor_ros.core.quadrant.config import QuadrantConfig
from sun_sensor_ros.core.quadrant.geometry import quadrant_areas_jac
from sun_sensor_ros.core.quadrant.scalar import fit_row

__all__ = [
    'FULL_MODEL_ITERATIONS',
    'MAX_STEP_MM',
    'ForwardFit',
    'SCALAR_MAX_ROWS',
    'U_MAX_FOV_DEG',
    'fit_forward',
    'intensity_from_u_max',
    'model_signals',
    'source_offsets_mm',
]

MAX_STEP_MM = 0.1
# Neighbours of channel i (A, B, C, D order): i - 1 and i + 1 modulo 4.
_PREV = [3, 0, 1, 2]
_NEXT = [1, 2, 3, 0]
FULL_MODEL_ITERATIONS = 2
# Batches up to this size go through the scalar twin (sun_sensor_ros.core.quadrant.scalar):
# for one sample it is ~10x faster than the array code, whose cost is per numpy call.
SCALAR_MAX_ROWS = 4
U_MAX_FOV_DEG = 5.0   # U_max is the median unsaturated sum over +-5 deg per axis


class ForwardFit(NamedTuple):
    """Result of :func:`fit_forward` for N samples.

    ``spot_mm`` (N, 2); ``intensity_v`` (N,); ``cov`` (N, 3, 3) covariance of
    (p_x mm, p_y mm, I V) for unit noise variance (multiply by sigma^2); ``rms_v`` (N,)
    residual RMS over the four channels.
    """

    spot_mm: np.ndarray
    intensity_v: np.ndarray
    cov: np.ndarray
    rms_v: np.ndarray


def source_offsets_mm(cfg: QuadrantConfig) -> Tuple[np.ndarray, np.ndarray]:
    """Return spot-plane offsets (M, 2) mm and weights (M,) of the modelled source disc.

    See :func:`_source_offsets` (cached per configuration; treat the arrays as read-only).
    """
    return _source_offsets(int(cfg.source_points), cfg.pinhole_height_mm,
                           cfg.source_diameter_deg)


@lru_cache(maxsize=64)
def _source_offsets(m: int, height_mm: float, diameter_deg: float
                    ) -> Tuple[np.ndarray, np.ndarray]:
    """Spot-plane offsets (M, 2) mm and weights (M,) of a source disc.

    A uniform disc of angular radius ``R`` projects to a disc of radius ``h tan R`` on the
    detector (to first order, ignoring the 1/cos^2 stretch off-axis, < 1 % inside the fine
    FOV). ``decoder.source_points`` points: 1 is the centre, else one ring of that many
    points at ``rho = R / sqrt(2)``, which reproduces the disc's second moments exactly
    (for 3 or more points); the ring starts at half a step, so 4 points sit on the
    diagonals and the model keeps the detector's mirror symmetries.
    """
    rad = height_mm * math.tan(0.5 * math.radians(diameter_deg))
    if m <= 1 or rad <= 0.0:
        return np.zeros((1, 2)), np.ones(1)
    phi = 2.0 * np.pi * (np.arange(m) + 0.5) / m
    rho = rad / math.sqrt(2.0)
    return np.stack([rho * np.cos(phi), rho * np.sin(phi)], -1), np.full(m, 1.0 / m)


def model_signals(spot_mm: np.ndarray, intensity_v: np.ndarray, cfg: QuadrantConfig,
                  u_sat_v: Optional[float] = None, with_jac: bool = True,
                  source: Optional[Tuple[np.ndarray, np.ndarray]] = None
                  ) -> Tuple[np.ndarray, Optional[np.ndarray]]:
    """Predicted channel signals (N, 4) in V (dark offset removed) and Jacobian (N, 4, 3).

    Jacobian columns: d/d p_x (V/mm), d/d p_y (V/mm), d/d I (V/V). ``u_sat_v`` defaults to
    ``cfg.u_sat_v``; pass ``math.inf`` for the unsaturated model.
    """
    spot = np.asarray(spot_mm, dtype=np.float64)
    inten = np.asarray(intensity_v, dtype=np.float64)
    n = spot.shape[0]
    r = cfg.radius_mm
    q, w = source_offsets_mm(cfg) if source is None else source
    m = q.shape[0]
    pts = (spot[:, None, :] + q[None, :, :]).reshape(n * m, 2)
    a, ax, ay = quadrant_areas_jac(pts, r, cfg.element_size_mm, cfg.gap_mm)
    if m > 1:
        # Weighted sums over the source points in a fixed order (not einsum): the result
        # of a sample must not depend on the batch it is in (scalar twin: same order).
        a, ax, ay = (_weighted(v.reshape(n, m, 4), w) for v in (a, ax, ay))
    h = cfg.pinhole_height_mm
    px = spot[:, 0] - cfg.pinhole_offset_x_mm
    py = spot[:, 1] - cfg.pinhole_offset_y_mm
    rho2 = h * h + px * px + py * py
    cos = h / np.sqrt(rho2)
    dcos_x = -cos * px / rho2
    dcos_y = -cos * py / rho2
    gain = np.asarray(cfg.channel_gain, dtype=np.float64)[None, :] * (1.0 / (math.pi * r * r))
    base = gain * a                                     # (N, 4) per unit intensity and cos
    raw = base * (inten * cos)[:, None]
    jac = None
    if with_jac:
        jac = np.empty((n, 4, 3))
        ic = (inten * cos)[:, None]
        jac[:, :, 0] = gain * ax * ic + base * (inten * dcos_x)[:, None]
        jac[:, :, 1] = gain * ay * ic + base * (inten * dcos_y)[:, None]
        jac[:, :, 2] = base * cos[:, None]
    u_sat = cfg.u_sat_v if u_sat_v is None else u_sat_v
    if not math.isfinite(u_sat):
        return raw, jac
    over = raw > u_sat
    if not over.any():          # nothing clipped anywhere in the batch: the linear model
        return raw, jac
    k = cfg.crosstalk_k
    excess = np.where(over, raw - u_sat, 0.0)
    leak = 0.5 * k * (excess[:, _PREV] + excess[:, _NEXT])
    pre = np.where(over, u_sat, raw) + leak
    out = np.minimum(pre, u_sat)
    if with_jac:
        dex = jac * over[:, :, None]
        dleak = 0.5 * k * (dex[:, _PREV] + dex[:, _NEXT])
        jac = (jac * (~over)[:, :, None] + dleak) * (pre < u_sat)[:, :, None]
    return out, jac


@lru_cache(maxsize=64)
def _unit_sum_median(cfg: QuadrantConfig, n_grid: int) -> float:
    half = math.radians(U_MAX_FOV_DEG)
    t = np.tan(np.linspace(-half, half, n_grid))
    tx, ty = np.meshgrid(t, t)
    spot = np.stack([-cfg.pinhole_height_mm * tx.ravel(), -cfg.pinhole_height_mm * ty.ravel()],
                    -1) + np.asarray(cfg.pinhole_offset_mm)[None, :]
    unit, _ = model_signals(spot, np.ones(spot.shape[0]), cfg, math.inf, False)
    return float(np.median(unit.sum(axis=1)))


def intensity_from_u_max(cfg: QuadrantConfig, n_grid: int = 81) -> float:
    """Model intensity (V) whose median unsaturated four-channel sum is ``cfg.u_max_v``.

    ``saturation.u_max_v`` is the paper's U_max (eq. 21), the unsaturated sum taken as
    constant over the fine FOV; in the model the sum varies by a few per cent (cosine
    factor, gap coverage), so the median over a grid uniform in the per-axis angles over
    +-:data:`U_MAX_FOV_DEG` (the paper's +-5 deg fine FOV) is matched. Cached per
    configuration.
    """
    med = _unit_sum_median(cfg, int(n_grid))
    return cfg.u_max_v / med if med > 0 else math.nan


def _weighted(v: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Return ``sum_m w[m] v[:, m, :]`` (N, 4), accumulated from zero in the order of m."""
    acc = np.zeros((v.shape[0], v.shape[2]))
    for j in range(v.shape[1]):
        acc = acc + float(w[j]) * v[:, j, :]
    return acc


def _dot4(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row dot products (N,) of (N, 4) arrays, summed ((t0 + t1) + t2) + t3.

    einsum / sum would pick a summation order by batch size and alignment; a fixed order
    keeps every sample's result independent of its batch (the scalar twin does the same).
    """
    return ((a[:, 0] * b[:, 0] + a[:, 1] * b[:, 1]) + a[:, 2] * b[:, 2]) + a[:, 3] * b[:, 3]


def _jtj(jac: np.ndarray) -> np.ndarray:
    """Batched J^T J (N, 3, 3) of J (N, 4, 3), from its six distinct entries."""
    j0, j1, j2 = jac[:, :, 0], jac[:, :, 1], jac[:, :, 2]
    out = np.empty((jac.shape[0], 3, 3))
    out[:, 0, 0] = _dot4(j0, j0)
    out[:, 1, 1] = _dot4(j1, j1)
    out[:, 2, 2] = _dot4(j2, j2)
    out[:, 0, 1] = out[:, 1, 0] = _dot4(j0, j1)
    out[:, 0, 2] = out[:, 2, 0] = _dot4(j0, j2)
    out[:, 1, 2] = out[:, 2, 1] = _dot4(j1, j2)
    return out


def _solve3(a: np.ndarray, b: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Solve batched symmetric 3 x 3 systems ``a x = b`` by the adjugate; also return inv."""
    a00, a01, a02 = a[:, 0, 0], a[:, 0, 1], a[:, 0, 2]
    a11, a12, a22 = a[:, 1, 1], a[:, 1, 2], a[:, 2, 2]
    c00 = a11 * a22 - a12 * a12
    c01 = a02 * a12 - a01 * a22
    c02 = a01 * a12 - a02 * a11
    c11 = a00 * a22 - a02 * a02
    c12 = a01 * a02 - a00 * a12
    c22 = a00 * a11 - a01 * a01
    det = a00 * c00 + a01 * c01 + a02 * c02
    inv_det = np.divide(1.0, det, out=np.full_like(det, np.nan), where=det != 0.0)
    inv = np.empty_like(a)
    inv[:, 0, 0] = c00
    inv[:, 0, 1] = inv[:, 1, 0] = c01
    inv[:, 0, 2] = inv[:, 2, 0] = c02
    inv[:, 1, 1] = c11
    inv[:, 1, 2] = inv[:, 2, 1] = c12
    inv[:, 2, 2] = c22
    inv *= inv_det[:, None, None]
    x = np.empty_like(b)
    for i in range(3):
        x[:, i] = (inv[:, i, 0] * b[:, 0] + inv[:, i, 1] * b[:, 1]) + inv[:, i, 2] * b[:, 2]
    return x, inv


def fit_forward(signals_v: np.ndarray, spot0_mm: np.ndarray, intensity0_v: np.ndarray,
                cfg: QuadrantConfig, fix_intensity: Optional[np.ndarray] = None,
                iterations: Optional[int] = None, u_sat_v: Optional[float] = None
                ) -> ForwardFit:
    """Fit spot and intensity to signals (N, 4) V (dark-subtracted, gains in the model).

    ``spot0_mm`` (N, 2) and ``intensity0_v`` (N,) start the iteration (the polynomial
    decoder's result). ``fix_intensity`` (N,) bool holds ``I`` at its start value.
    Each Gauss-Newton step is limited to 0.1 mm so that a poor start cannot jump across
    the detector. ``iterations`` (>= 1) defaults to ``cfg.iterations``; all but the last
    :data:`FULL_MODEL_ITERATIONS` of them use a point source (cheaper, see the code).
    """
    u = np.asarray(signals_v, dtype=np.float64)
    spot = np.array(spot0_mm, dtype=np.float64)
    inten = np.array(intensity0_v, dtype=np.float64)
    n = u.shape[0]
    fix = np.zeros(n, bool) if fix_intensity is None else np.asarray(fix_intensity, bool)
    keep = (~fix).astype(np.float64)
    source = source_offsets_mm(cfg)
    point = (np.zeros((1, 2)), np.ones(1))
    n_iter = max(1, cfg.iterations if iterations is None else int(iterations))
    # All but the last FULL_MODEL_ITERATIONS steps use the point-source model: it is 4x
    # cheaper and within ~1e-3 mm of the solution; the last steps then converge on the
    # full model (quadratically, from that close).
    n_point = max(0, n_iter - FULL_MODEL_ITERATIONS) if source[0].shape[0] > 1 else 0
    u_sat = cfg.u_sat_v if u_sat_v is None else u_sat_v
    if n <= SCALAR_MAX_ROWS:
        small = _fit_small(u, spot, inten, cfg, fix, n_iter, n_point, source, u_sat)
        if small is not None:
            return small
    eye = np.zeros((1, 3, 3))
    eye[0, 2, 2] = 1.0
    for it in range(n_iter):
        pred, jac = model_signals(spot, inten, cfg, u_sat, True,
                                  point if it < n_point else source)
        jac[:, :, 2] *= keep[:, None]
        res = u - pred
        jtj = _jtj(jac) + eye * fix[:, None, None]
        # A tiny ridge keeps rank-deficient samples (spot off an element edge) finite.
        jtj += 1e-12 * np.eye(3)[None]
        rhs = np.stack([_dot4(jac[:, :, i], res) for i in range(3)], axis=1)
        step, inv = _solve3(jtj, rhs)
        ds = step[:, :2]
        norm = np.sqrt(ds[:, 0] * ds[:, 0] + ds[:, 1] * ds[:, 1])
        shrink = np.minimum(1.0, MAX_STEP_MM / np.maximum(norm, 1e-300))
        spot = spot + ds * shrink[:, None]
        inten = inten + step[:, 2] * shrink
    # The covariance and residual are those of the last linearisation, one (converged)
    # step before the returned estimate: re-evaluating the model would cost 25 % more.
    inv[:, 2, :] *= keep[:, None]
    inv[:, :, 2] *= keep[:, None]
    rms = np.sqrt(_dot4(res, res) / 4.0)
    return ForwardFit(spot, inten, inv, rms)


def _fit_small(u: np.ndarray, spot: np.ndarray, inten: np.ndarray, cfg: QuadrantConfig,
               fix: np.ndarray, n_iter: int, n_point: int,
               source: Tuple[np.ndarray, np.ndarray], u_sat: float) -> Optional[ForwardFit]:
    """Fit a few rows with the scalar twin (no numpy overhead), or None to go batched."""
    n = u.shape[0]
    out_spot = np.empty((n, 2))
    out_i = np.empty(n)
    out_cov = np.empty((n, 3, 3))
    out_rms = np.empty(n)
    for i in range(n):
        row = fit_row(u[i], float(spot[i, 0]), float(spot[i, 1]), float(inten[i]), cfg,
                      bool(fix[i]), n_iter, n_point, source, u_sat, MAX_STEP_MM)
        if row is None:
            return None
        out_spot[i] = row[0], row[1]
        out_i[i] = row[2]
        out_cov[i] = row[3]
        out_rms[i] = row[4]
    return ForwardFit(out_spot, out_i, out_cov, out_rms)
