# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The tracker's compiled loop over samples: propagate, test, update, reset, report.

An error-state Kalman filter on the unit sphere (docs/tracking.md argues the choice). The
nominal state is the sun direction ``s`` (unit vector, sensor frame) and a 3-vector ``x``:
the gyro bias (rad/s, sensor frame) when a gyro is given, else the sun direction's rate
(rad/s; the constant-rate model). The error state (5) is the tangent error of ``s`` in
the basis of :mod:`~sun_sensor_ros.core.tracking.sphere` and the error of ``x``.

Per sample, in stamp order (:func:`run`):

1. the gyro samples up to the sample's stamp, each for the interval that ends at its
   stamp, then the last rate held up to the stamp (no later rate is used, so a sample's
   result does not depend on what arrives after it); without a gyro the estimated rate;
   ``s`` turns by ``-w dt`` (``ds/dt = -w x s``), the covariance by the Jacobians;
2. staleness: a prediction older than ``max_prediction_age_s`` since its last accepted
   measurement, wider than ``max_prediction_sigma_deg``, or (with a gyro) needing rates
   older than ``gyro_max_gap_s``, is dropped (no valid output); the next measurement
   starts the filter again;
3. a sample the memoryless decoder rejected but the kind may resolve: when the filter is
   locked (``lock_after`` consecutive accepted measurements) and its prediction tight,
   :func:`run` returns the prediction to the caller, which asks the kind and resumes;
4. the innovation test (NIS against the gate); an accepted measurement updates the state;
   ``reset_after`` consecutive rejections restart the filter from the last (memoryless)
   measurement; with no estimate a memoryless measurement starts it (re-acquisition);
5. a sample without a measurement coasts on the prediction; its filtered output is valid
   only when the filter is locked and, without a gyro, for ``max_coast_s`` at most (the
   constant-rate model cannot see a slew it does not expect).

The per-sample arithmetic depends only on the state and the sample, so a sequence gives the
same bits in one call or one sample at a time.
"""

import math
import os

import numpy as np

from sun_sensor_ros.core.jit import entry_decorator, kernel, source_stamp
from sun_sensor_ros.core.tracking.sphere import (angles, angles_jacobian, basis, cross3,
                                                 from_angles, rotate, transport)
from sun_sensor_ros.core.tracking.update import (gaussian_update, interval_nis,
                                                 interval_update, tracked_update)

__all__ = ['M_NONE', 'M_RESOLVABLE', 'M_TRACKED', 'M_UNRESOLVED', 'M_VALID', 'STATE_NAMES',
           'VALID_STATES', 'new_state', 'run']

_HERE = os.path.dirname(os.path.abspath(__file__))
_entry = entry_decorator(source_stamp([os.path.join(_HERE, f) for f in (
    'filter.py', 'sphere.py', 'update.py')]), 'tracking')

# ---- per-sample measurement codes (input) ------------------------------------------------
#: Measurements enter as per-axis angles ``atan2(s_x, s_z)``, ``atan2(s_y, s_z)``:
#: one-to-one on the front hemisphere only (a sun behind the sensor's plane maps to its
#: mirror in front). A measured sun this close to that plane or beyond (cos 80 deg) is no
#: measurement: a coarse sensor that sees the whole sphere updates the filter only in
#: front of its boresight (the state, a vector, is propagated anywhere).
MIN_BORESIGHT_Z = math.cos(math.radians(80.0))
M_NONE = 0          # no sun direction in this sample (no sun, out of the field, bad input)
M_VALID = 1         # the memoryless decoder's valid output
M_RESOLVABLE = 2    # rejected by the memoryless decoder for a reason a prediction may resolve
M_TRACKED = 3       # resolved against the prediction (set by the caller on resuming)
M_UNRESOLVED = 4    # the kind could not resolve it (set by the caller on resuming)

# ---- filter states (output, one per sample) ----------------------------------------------
S_NONE, S_ACQUIRED, S_TRACKING, S_COASTING, S_REJECTED, S_RESET, S_STALE, S_OUT_OF_ORDER, \
    S_UNVERIFIED = range(9)
#: Names of the states, by code (what the filtered status reports). 'unverified': the
#: prediction runs on without a measurement, but nothing vouches for it (the filter is not
#: locked, or without a gyro the constant-rate model coasted longer than it may).
STATE_NAMES = ('no_estimate', 'acquired', 'tracking', 'coasting', 'rejected', 'reset',
               'stale', 'out_of_order', 'unverified')
#: States whose filtered output is valid.
VALID_STATES = (S_ACQUIRED, S_TRACKING, S_COASTING, S_RESET)

# ---- state arrays ---------------------------------------------------------------------------
SF_S, SF_X, SF_W, SF_LAST_Z, SF_LAST_H = 0, 3, 6, 9, 11
N_SF = 13
SI_HAS, SI_T_NS, SI_T_UPDATE_NS, SI_N_OK, SI_N_BAD, SI_RESETS, SI_HAS_W, SI_T_GYRO_NS, \
    SI_HAS_LAST, SI_T_SENSOR_NS, SI_HAS_T, SI_LATE_GYRO = range(12)
N_SI = 12

# ---- configuration arrays (filled by TrackingConfig's packing, tracker.py) ----------------
CF_GYRO_Q, CF_BIAS_Q, CF_BIAS_P0, CF_ACCEL_Q, CF_RATE_P0, CF_MAX_AGE_S, CF_MAX_VAR, \
    CF_GATE, CF_GYRO_GAP_S, CF_RESOLVE_VAR, CF_INFLATION2, CF_MAX_COAST_S = range(12)
N_CF = 12
CI_GYRO, CI_RESET_AFTER, CI_LOCK_AFTER = range(3)
N_CI = 3

_NS = 1e-9


def new_state(bias_p0: float) -> tuple:
    """Return fresh state arrays ``(sf (N_SF,), si (N_SI,), P (5, 5))``: no estimate.

    The rate-like block of ``P`` starts at ``bias_p0`` (rad^2/s^2 per axis).
    """
    sf = np.zeros(N_SF)
    si = np.zeros(N_SI, np.int64)
    p = np.zeros((5, 5))
    for i in range(2, 5):
        p[i, i] = bias_p0
    return sf, si, p


@kernel
def _s(sf):
    return sf[SF_S], sf[SF_S + 1], sf[SF_S + 2]


@kernel
def _set3(a, k, v):
    a[k], a[k + 1], a[k + 2] = v[0], v[1], v[2]


@kernel
def _propagate(sf, P, F, tmp, w, dt, gyro, cf):
    """Turn the state over ``dt`` s with rate ``w`` (gyro reading, rad/s); propagate ``P``."""
    s = _s(sf)
    x = (sf[SF_X], sf[SF_X + 1], sf[SF_X + 2])
    om = (w[0] - x[0], w[1] - x[1], w[2] - x[2]) if gyro else x
    phi = (-om[0] * dt, -om[1] * dt, -om[2] * dt)
    s2 = rotate(s, phi)
    e1, e2 = basis(s)
    f1, f2 = basis(s2)
    t11, t12, t21, t22 = transport(e1, e2, phi, f1, f2)
    sign = dt if gyro else -dt
    for i in range(5):
        for j in range(5):
            F[i, j] = 1.0 if i == j else 0.0
    F[0, 0], F[0, 1], F[1, 0], F[1, 1] = t11, t12, t21, t22
    for j in range(3):
        F[0, 2 + j] = sign * f2[j]
        F[1, 2 + j] = -sign * f1[j]
    for i in range(5):
        for j in range(5):
            acc = 0.0
            for k in range(5):
                acc += F[i, k] * P[k, j]
            tmp[i, j] = acc
    for i in range(5):
        for j in range(5):
            acc = 0.0
            for k in range(5):
                acc += tmp[i, k] * F[j, k]
            P[i, j] = acc
    if gyro:
        q = cf[CF_GYRO_Q] * dt
        P[0, 0] += q
        P[1, 1] += q
        qb = cf[CF_BIAS_Q] * dt
        for i in range(2, 5):
            P[i, i] += qb
    else:
        # white angular acceleration: the rate walks, the direction integrates it
        qa = cf[CF_ACCEL_Q]
        P[0, 0] += qa * dt * dt * dt / 3.0
        P[1, 1] += qa * dt * dt * dt / 3.0
        for j in range(3):
            c1 = -qa * dt * dt / 2.0 * f2[j]
            c2 = qa * dt * dt / 2.0 * f1[j]
            P[0, 2 + j] += c1
            P[2 + j, 0] += c1
            P[1, 2 + j] += c2
            P[2 + j, 1] += c2
            P[2 + j, 2 + j] += qa * dt
    _set3(sf, SF_S, s2)


@kernel
def _no_axial_rate(sf, P, ca):
    """Without a gyro: condition on ``w . s = 0`` (the rate about the sun line is no motion)."""
    s = _s(sf)
    hph = 0.0
    for i in range(5):
        acc = 0.0
        for j in range(3):
            acc += P[i, 2 + j] * s[j]
        ca[i] = acc
    for j in range(3):
        hph += s[j] * ca[2 + j]
    res = -(sf[SF_X] * s[0] + sf[SF_X + 1] * s[1] + sf[SF_X + 2] * s[2])
    if not hph > 0.0:
        return
    for j in range(3):
        sf[SF_X + j] += ca[2 + j] * res / hph
    for i in range(5):
        for j in range(5):
            P[i, j] -= ca[i] * ca[j] / hph
    for i in range(5):
        P[i, i] = max(P[i, i], 0.0)


@kernel
def _inject(sf, P, d, F, tmp):
    """Add the error-state step ``d`` to the nominal state; carry ``P`` to the new basis."""
    s = _s(sf)
    e1, e2 = basis(s)
    v = (e1[0] * d[0] + e2[0] * d[1], e1[1] * d[0] + e2[1] * d[1],
         e1[2] * d[0] + e2[2] * d[1])
    phi = cross3(s, v)
    s2 = rotate(s, phi)
    f1, f2 = basis(s2)
    t11, t12, t21, t22 = transport(e1, e2, phi, f1, f2)
    _set3(sf, SF_S, s2)
    for j in range(3):
        sf[SF_X + j] += d[2 + j]
    # P <- T P T^T with T = diag(T2, I3)
    for j in range(5):
        a, b = P[0, j], P[1, j]
        P[0, j] = t11 * a + t12 * b
        P[1, j] = t21 * a + t22 * b
    for i in range(5):
        a, b = P[i, 0], P[i, 1]
        P[i, 0] = t11 * a + t12 * b
        P[i, 1] = t21 * a + t22 * b


@kernel
def _start(sf, si, P, z1, z2, r11, r12, r22, h1, h2, t_ns, gyro, cf, ca):
    """Start the filter at the measured angles ``z`` (memoryless, covariance ``R`` + cells)."""
    s = from_angles(z1, z2)
    _set3(sf, SF_S, s)
    e1, e2 = basis(s)
    h11, h12, h21, h22 = angles_jacobian(s, e1, e2)
    # a cell of half-width h is a uniform error of variance h^2 / 3
    q11, q12, q22 = r11 + h1 * h1 / 3.0, r12, r22 + h2 * h2 / 3.0
    g11, g12, g21, g22 = h22, -h12, -h21, h11
    det = h11 * h22 - h12 * h21
    g11, g12, g21, g22 = g11 / det, g12 / det, g21 / det, g22 / det
    # Ptt = G Q G^T, G = Ht^-1
    a11 = g11 * q11 + g12 * q12
    a12 = g11 * q12 + g12 * q22
    a21 = g21 * q11 + g22 * q12
    a22 = g21 * q12 + g22 * q22
    for i in range(2):
        for j in range(5):
            P[i, j] = 0.0
            P[j, i] = 0.0
    P[0, 0] = a11 * g11 + a12 * g12
    P[0, 1] = a11 * g21 + a12 * g22
    P[1, 0] = P[0, 1]
    P[1, 1] = a21 * g21 + a22 * g22
    if not gyro:
        for i in range(2, 5):
            sf[SF_X + i - 2] = 0.0
            for j in range(2, 5):
                P[i, j] = cf[CF_RATE_P0] if i == j else 0.0
        _no_axial_rate(sf, P, ca)
    si[SI_HAS] = 1
    si[SI_T_UPDATE_NS] = t_ns
    si[SI_N_OK] = 1
    si[SI_N_BAD] = 0


@kernel
def _wrap(a):
    """Return the angle ``a`` (rad) wrapped into [-pi, pi)."""
    return a - 2.0 * math.pi * math.floor((a + math.pi) / (2.0 * math.pi))


@kernel
def _predicted(sf, P):
    """Return the predicted angles, ``Ht`` and ``S0 = Ht Ptt Ht^T`` (s11, s12, s22)."""
    s = _s(sf)
    e1, e2 = basis(s)
    ht = angles_jacobian(s, e1, e2)
    a1, a2 = angles(s)
    h11, h12, h21, h22 = ht
    p11, p12, p22 = P[0, 0], 0.5 * (P[0, 1] + P[1, 0]), P[1, 1]
    s11 = h11 * (h11 * p11 + h12 * p12) + h12 * (h11 * p12 + h12 * p22)
    s12 = h21 * (h11 * p11 + h12 * p12) + h22 * (h11 * p12 + h12 * p22)
    s22 = h21 * (h21 * p11 + h22 * p12) + h22 * (h21 * p12 + h22 * p22)
    return a1, a2, ht, s11, s12, s22


@kernel
def _update(code, z1, z2, r11, r12, r22, h1, h2, sf, si, P, d, F, tmp, keep, ca, cb, cf):
    """Test and apply one measurement; return (NIS, accepted, innovation (2) rad)."""
    a1, a2, ht, _, _, _ = _predicted(sf, P)
    nu1 = _wrap(z1 - a1)
    nu2 = _wrap(z2 - a2)
    for i in range(5):
        d[i] = 0.0
    for i in range(5):
        for j in range(5):
            keep[i, j] = P[i, j]
    if code == M_TRACKED:
        nis = tracked_update(P, d, ht, nu1, nu2, r11, r12, r22, cf[CF_INFLATION2], ca, cb)
    elif h1 > 0.0 or h2 > 0.0:
        nis = interval_nis(P, ht, 0, z1, h1, r11, a1) + interval_nis(P, ht, 1, z2, h2, r22, a2)
        repeat = (si[SI_HAS_LAST] == 1 and sf[SF_LAST_Z] == z1 and sf[SF_LAST_H] == h1)
        interval_update(P, d, ht, 0, z1, h1, r11, a1, repeat, ca)
        # the second axis sees the first's step (a sequential update)
        shift = a2 + ht[2] * d[0] + ht[3] * d[1]
        repeat = (si[SI_HAS_LAST] == 1 and sf[SF_LAST_Z + 1] == z2 and sf[SF_LAST_H + 1] == h2)
        interval_update(P, d, ht, 1, z2, h2, r22, shift, repeat, ca)
    else:
        nis = gaussian_update(P, d, ht, nu1, nu2, r11, r12, r22, ca, cb)
    if not nis <= cf[CF_GATE]:
        for i in range(5):
            for j in range(5):
                P[i, j] = keep[i, j]
        return nis, False, nu1, nu2
    _inject(sf, P, d, F, tmp)
    return nis, True, nu1, nu2


@kernel
def _stale(si, P, t_ns, gyro, cf):
    """Return True when the prediction at ``t_ns`` may not be used (module docstring)."""
    if (t_ns - si[SI_T_UPDATE_NS]) * _NS > cf[CF_MAX_AGE_S]:
        return True
    if not P[0, 0] + P[1, 1] <= cf[CF_MAX_VAR]:
        return True
    return gyro and (si[SI_HAS_W] == 0 or (t_ns - si[SI_T_GYRO_NS]) * _NS > cf[CF_GYRO_GAP_S])


@kernel
def _advance(sf, si, P, F, tmp, ca, t_ns, g_t, g_w, gi, gyro, cf):
    """Consume the gyro samples up to ``t_ns`` and propagate the state to it; return gi."""
    n_g = g_t.shape[0]
    while gi < n_g and g_t[gi] <= t_ns:
        tg = g_t[gi]
        if si[SI_HAS_T] == 1 and tg <= si[SI_T_NS]:
            si[SI_LATE_GYRO] += 1                # older than the state: cannot be used
            gi += 1
            continue
        w = (g_w[gi, 0], g_w[gi, 1], g_w[gi, 2])
        if si[SI_HAS] == 1:
            _propagate(sf, P, F, tmp, w, (tg - si[SI_T_NS]) * _NS, True, cf)
        elif si[SI_HAS_T] == 1:
            for i in range(2, 5):
                P[i, i] += cf[CF_BIAS_Q] * (tg - si[SI_T_NS]) * _NS
        _set3(sf, SF_W, w)
        si[SI_HAS_W] = 1
        si[SI_T_GYRO_NS] = tg
        si[SI_T_NS] = tg
        si[SI_HAS_T] = 1
        gi += 1
    if si[SI_HAS_T] == 1 and t_ns > si[SI_T_NS]:
        dt = (t_ns - si[SI_T_NS]) * _NS
        if si[SI_HAS] == 1:
            if gyro:
                if si[SI_HAS_W] == 1:
                    _propagate(sf, P, F, tmp, (sf[SF_W], sf[SF_W + 1], sf[SF_W + 2]), dt,
                               True, cf)
            else:
                _propagate(sf, P, F, tmp, (0.0, 0.0, 0.0), dt, False, cf)
                _no_axial_rate(sf, P, ca)
        elif gyro:
            for i in range(2, 5):
                P[i, i] += cf[CF_BIAS_Q] * dt
    si[SI_T_NS] = max(t_ns, si[SI_T_NS]) if si[SI_HAS_T] == 1 else t_ns
    si[SI_HAS_T] = 1
    return gi


@kernel
def _report(i, state, nis, sf, si, P, t_ns, o_vec, o_sigma, o_state, o_nis, o_cov, o_age,
            o_x):
    o_state[i] = state
    o_nis[i] = nis
    valid = (state == S_ACQUIRED or state == S_TRACKING or state == S_COASTING
             or state == S_RESET)
    if valid:
        o_vec[i, 0], o_vec[i, 1], o_vec[i, 2] = sf[SF_S], sf[SF_S + 1], sf[SF_S + 2]
        o_sigma[i] = math.degrees(math.sqrt(max(P[0, 0] + P[1, 1], 0.0)))
        o_cov[i, 0], o_cov[i, 1], o_cov[i, 2] = P[0, 0], 0.5 * (P[0, 1] + P[1, 0]), P[1, 1]
        o_x[i, 0], o_x[i, 1], o_x[i, 2] = sf[SF_X], sf[SF_X + 1], sf[SF_X + 2]
    else:
        o_vec[i, :] = math.nan
        o_sigma[i] = math.nan
        o_cov[i, :] = math.nan
        o_x[i, :] = math.nan
    o_age[i] = (t_ns - si[SI_T_UPDATE_NS]) * _NS if si[SI_HAS] == 1 else math.nan


@_entry
def run(i0, resumed, stamps, m_code, m_vec, m_sig, m_half, m_cov, g_t, g_w, gi, sf, si, P,
        cf, ci, o_vec, o_sigma, o_state, o_nis, o_cov, o_age, o_inn, o_x, req):
    """Track samples ``i0 ..`` in order; return ``(i, gi)``.

    ``i`` is the sample count when done, else the sample whose prediction the caller must
    resolve: ``req`` then holds the predicted angles (2, rad) and ``S0`` (s11, s12, s22,
    rad^2); the caller sets ``m_code[i]`` to M_TRACKED (with ``m_vec[i]``, ``m_cov[i]`` =
    the posterior's vector and angle covariance) or M_UNRESOLVED and calls again with
    ``i0 = i`` and ``resumed`` True. ``gi``: the first gyro sample not consumed yet.
    Inputs per sample: ``m_code`` (M_*), ``m_vec`` (3) the measured vector, ``m_sig`` (2)
    per-axis Gaussian 1-sigma (rad), ``m_half`` (2) per-axis cell half-widths (rad, 0:
    Gaussian), ``m_cov`` (3) a TRACKED sample's angle covariance. ``o_inn`` (2) gets the
    innovation (measured minus predicted per-axis angles, rad; NaN: none tested), ``o_x``
    (3) the rate-like state (the gyro bias, or the sun direction's rate; rad/s).
    """
    n = stamps.shape[0]
    gyro = ci[CI_GYRO] == 1
    F = np.empty((5, 5))
    tmp = np.empty((5, 5))
    keep = np.empty((5, 5))
    d = np.empty(5)
    ca = np.empty(5)
    cb = np.empty(5)
    for i in range(i0, n):
        t_ns = stamps[i]
        code = m_code[i]
        stale_now = False
        if not (resumed and i == i0):
            if si[SI_HAS_T] == 1 and si[SI_T_SENSOR_NS] >= t_ns:
                o_inn[i, 0] = o_inn[i, 1] = math.nan
                _report(i, S_OUT_OF_ORDER, math.nan, sf, si, P, t_ns, o_vec, o_sigma,
                        o_state, o_nis, o_cov, o_age, o_x)
                continue
            gi = _advance(sf, si, P, F, tmp, ca, t_ns, g_t, g_w, gi, gyro, cf)
            si[SI_T_SENSOR_NS] = t_ns
            if si[SI_HAS] == 1 and _stale(si, P, t_ns, gyro, cf):
                si[SI_HAS] = 0
                stale_now = True
            if code == M_RESOLVABLE:
                if (si[SI_HAS] == 1 and si[SI_N_OK] >= ci[CI_LOCK_AFTER]
                        and P[0, 0] + P[1, 1] <= cf[CF_RESOLVE_VAR]):
                    a1, a2, _, s11, s12, s22 = _predicted(sf, P)
                    req[0], req[1], req[2], req[3], req[4] = a1, a2, s11, s12, s22
                    return i, gi
                code = M_UNRESOLVED
        if (code == M_VALID or code == M_TRACKED) and not m_vec[i, 2] > MIN_BORESIGHT_Z:
            code = M_NONE           # beyond the hemisphere the angles describe (below)
        z1 = z2 = math.nan
        if code == M_VALID or code == M_TRACKED:
            z1, z2 = angles((m_vec[i, 0], m_vec[i, 1], m_vec[i, 2]))
        if code == M_TRACKED:
            r11, r12, r22 = m_cov[i, 0], m_cov[i, 1], m_cov[i, 2]
            h1 = h2 = 0.0
        else:
            r11, r12, r22 = m_sig[i, 0] * m_sig[i, 0], 0.0, m_sig[i, 1] * m_sig[i, 1]
            h1, h2 = m_half[i, 0], m_half[i, 1]
        nis = math.nan
        o_inn[i, 0] = o_inn[i, 1] = math.nan
        if code == M_VALID and si[SI_HAS] == 0:
            _start(sf, si, P, z1, z2, r11, r12, r22, h1, h2, t_ns, gyro, cf, ca)
            state = S_ACQUIRED
        elif (code == M_VALID or code == M_TRACKED) and si[SI_HAS] == 1:
            nis, ok, o_inn[i, 0], o_inn[i, 1] = _update(code, z1, z2, r11, r12, r22, h1, h2,
                                                        sf, si, P, d, F, tmp, keep, ca, cb,
                                                        cf)
            if ok:
                si[SI_N_OK] += 1
                si[SI_N_BAD] = 0
                si[SI_T_UPDATE_NS] = t_ns
                state = S_TRACKING
            else:
                si[SI_N_OK] = 0
                si[SI_N_BAD] += 1
                state = S_REJECTED
                if si[SI_N_BAD] >= ci[CI_RESET_AFTER] and code == M_VALID:
                    _start(sf, si, P, z1, z2, r11, r12, r22, h1, h2, t_ns, gyro, cf, ca)
                    si[SI_RESETS] += 1
                    state = S_RESET
        elif si[SI_HAS] == 1:
            state = S_COASTING
            # coasting is trusted only from a locked filter, and without a gyro briefly
            if si[SI_N_OK] < ci[CI_LOCK_AFTER] or (
                    not gyro and (t_ns - si[SI_T_UPDATE_NS]) * _NS > cf[CF_MAX_COAST_S]):
                state = S_UNVERIFIED
        else:
            state = S_STALE if stale_now else S_NONE
        if code == M_VALID:
            sf[SF_LAST_Z], sf[SF_LAST_Z + 1] = z1, z2
            sf[SF_LAST_H], sf[SF_LAST_H + 1] = h1, h2
            si[SI_HAS_LAST] = 1
        else:
            si[SI_HAS_LAST] = 0
        _report(i, state, nis, sf, si, P, t_ns, o_vec, o_sigma, o_state, o_nis, o_cov, o_age, o_x)
    return n, gi
