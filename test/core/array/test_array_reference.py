# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The reference error integrated out of 1-bit frames (two 1-D factors, correlated prior)."""

import numpy as np
import pytest
from scipy.special import log_ndtr

from sun_sensor_ros.core.array.reference import marginal_reference

FLOOR = -20.0
SIGMA = 0.01
S_REF = np.radians(0.1)


def _frame(rng, n, p=6, corr=0.4):
    """Frames of two arrays of p pixels; X rows along u_x, Y rows along u_y (u_x.u_y=corr).

    Slopes are those of DESCENT edge pixels (a lit fraction per 47 um at 2.07 mm: about
    44 per rad); the signals spread around the threshold.
    """
    ux = np.array([1.0, 0.0])
    uy = np.array([corr, np.sqrt(1.0 - corr * corr)])
    g = rng.choice([-44.0, 44.0], size=(n, 2 * p)) * rng.uniform(0.5, 1.0, (n, 2 * p))
    jac = np.concatenate([g[:, :p, None] * ux, g[:, p:, None] * uy], axis=1)
    a = rng.uniform(0.3, 0.7, (n, 2 * p))
    return a, jac


def _read(rng, a, jac, shift):
    true = a + np.einsum('nck,nk->nc', jac, shift)
    return true + rng.normal(0.0, SIGMA, true.shape) >= 0.5


def _brute(a, jac, lit, on):
    """Marginal deviance and posterior mean by a fine 2-D grid in delta (one frame)."""
    g = np.linspace(-5 * S_REF, 5 * S_REF, 301)
    dx, dy = np.meshgrid(g, g, indexing='ij')
    d = np.stack([dx.ravel(), dy.ravel()], axis=1)
    sgn = np.where(lit, 1.0, -1.0)
    z = sgn[on] * (a[on][None, :] + d @ jac[on].T - 0.5) / SIGMA
    ll = np.sum(np.maximum(log_ndtr(z), FLOOR), axis=1)
    lw = ll - 0.5 * np.sum(d * d, axis=1) / S_REF ** 2
    m = lw.max()
    w = np.exp(lw - m)
    step = g[1] - g[0]
    dev = -2.0 * (m + np.log(np.sum(w) * step * step / (2 * np.pi * S_REF ** 2)))
    return dev, (w @ d) / np.sum(w)


def test_the_marginal_matches_a_brute_force_integral():
    rng = np.random.default_rng(0)
    a, jac = _frame(rng, 6)
    lit = _read(rng, a, jac, rng.normal(0.0, S_REF, (6, 2)))
    m = marginal_reference(a, jac, lit, 0.5, SIGMA, np.full(6, S_REF), FLOOR)
    assert m.active.all()
    for i in range(6):
        dev, mean = _brute(a[i], jac[i], lit[i], m.active[i])
        assert m.deviance[i] == pytest.approx(dev, abs=0.05)
        assert m.shift[i] == pytest.approx(mean, abs=0.03 * S_REF)


def test_pixels_left_out_read_the_same_over_the_prior():
    rng = np.random.default_rng(1)
    a, jac = _frame(rng, 20)
    a[:, [0, 7]] = [0.02, 0.97]            # far from the threshold
    jac[:, 3] *= 1e-5                        # hardly moves
    lit = a > 0.5
    m = marginal_reference(a, jac, lit, 0.5, SIGMA, np.full(20, S_REF), FLOOR)
    assert not m.active[:, [0, 3, 7]].any() and m.active[:, [1, 2, 8]].all()
    # Their log P(code) changes by less than 0.01 anywhere within 4.5 prior sigmas.
    sgn = np.where(lit, 1.0, -1.0)
    for c in (0, 3, 7):
        reach = 4.5 * S_REF * np.linalg.norm(jac[:, c], axis=1)
        for d in (-reach, 0.0, reach):
            lp = np.maximum(log_ndtr(sgn[:, c] * (a[:, c] + d - 0.5) / SIGMA), FLOOR)
            lp0 = np.maximum(log_ndtr(sgn[:, c] * (a[:, c] - 0.5) / SIGMA), FLOOR)
            assert np.max(np.abs(lp - lp0)) < 0.01


def test_a_frame_the_sun_does_not_touch_keeps_the_reference():
    a = np.random.default_rng(2).uniform(0.0, 0.2, (4, 12))
    m = marginal_reference(a, np.zeros((4, 12, 2)), a > 0.5, 0.5, SIGMA, np.full(4, S_REF),
                           FLOOR)
    assert not m.active.any()
    assert m.deviance == pytest.approx(np.zeros(4), abs=1e-12)
    assert m.shift == pytest.approx(np.zeros((4, 2)), abs=1e-15)
    assert m.expected == pytest.approx(np.zeros(4), abs=1e-12)


def test_the_expected_deviance_is_what_codes_from_the_model_give():
    # Monte Carlo: shifts from the prior, codes from the probit; the mean deviance over the
    # draws matches the mean of the stated expectation.
    rng = np.random.default_rng(3)
    n = 4000
    a, jac = _frame(rng, 1)
    a, jac = np.repeat(a, n, axis=0), np.repeat(jac, n, axis=0)
    lit = _read(rng, a, jac, rng.normal(0.0, S_REF, (n, 2)))
    m = marginal_reference(a, jac, lit, 0.5, SIGMA, np.full(n, S_REF), FLOOR)
    sem = np.std(m.deviance) / np.sqrt(n)
    assert np.mean(m.deviance) == pytest.approx(np.mean(m.expected), abs=4 * sem + 0.05)


def test_dead_and_hot_pixels_stay_out_of_the_integral():
    from sun_sensor_ros.core.array.reference import weigh_frames
    from sun_sensor_ros.core.array.sim import ArraySimParams
    rng = np.random.default_rng(5)
    a, jac = _frame(rng, 10)
    lit = _read(rng, a, jac, rng.normal(0.0, S_REF, (10, 2)))
    params = ArraySimParams(pixel_count=6, dead_pixels_x=(1,), hot_pixels_y=(2,),
                            noise_sigma=SIGMA)
    shifted, m = weigh_frames(a, jac, (lit[:, :6], lit[:, 6:]), params, np.full(10, S_REF),
                              FLOOR, entropy=False)
    assert not m.active[:, [1, 8]].any() and m.active[:, [0, 2, 6, 7]].all()
    assert m.expected is None
    # The shifted signals move the live pixels by J delta and leave the dead and hot ones.
    assert shifted[:, [1, 8]] == pytest.approx(a[:, [1, 8]])
    assert shifted[:, 0] == pytest.approx(a[:, 0] + np.sum(jac[:, 0] * m.shift, axis=1))
