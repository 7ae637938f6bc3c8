# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The CSS simulator, its effects catalogue and its gap model."""

from dataclasses import replace

import numpy as np
import pytest

from sun_sensor_ros.core.css import CssConfig, KIND
from sun_sensor_ros.core.css.sim import CssSimParams, diode_light, simulate_css
from sun_sensor_ros.core.measurements import MeasurementSet
from sun_sensor_ros.core.parts import GAP, part, SIMULATION

SIM = part(KIND, SIMULATION)
GAP_PART = part(KIND, GAP)


def _sphere(n, seed):
    v = np.random.default_rng(seed).normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def test_the_cosine_law_and_the_earth_disc():
    p = CssSimParams()
    sun = np.array([[0.6, 0.0, 0.8]])
    np.testing.assert_allclose(diode_light(sun, p)[0], [0.6, 0.0, 0.0, 0.0, 0.8, 0.0])
    # the Earth straight below -Z, the sun overhead: a full day side under -Z only
    earth = np.array([[0.0, 0.0, -1.0]])
    lit = diode_light(np.array([[0.0, 0.0, 1.0]]), replace(p, earth_albedo=0.3), earth)[0]
    # -Z sees the mean cosine of a 136 deg disc, 2 (cos R + R sin R - 1) / R^2, R = 68 deg
    r = np.radians(68.0)
    assert lit[5] == pytest.approx(0.3 * 2 * (np.cos(r) + r * np.sin(r) - 1) / r ** 2,
                                   rel=2e-3)
    assert lit[4] == pytest.approx(1.0)
    # a side face sees half the disc at sin(rho) cos(phi): 2 (sin R - R cos R) / (pi R^2)
    side = 0.3 * 2 * (np.sin(r) - r * np.cos(r)) / (np.pi * r ** 2)
    np.testing.assert_allclose(lit[:4], side, rtol=5e-3)
    # the night side faces the sensor when the Earth is in front of the sun
    night = diode_light(np.array([[0.0, 0.0, -1.0]]), replace(p, earth_albedo=0.3), earth)
    assert night[0, 5] == pytest.approx(1.0)


@pytest.mark.parametrize('name', sorted(GAP_PART.effects()))
def test_every_effect_is_null_at_its_null_and_visible_when_drawn(name):
    eff = GAP_PART.effects()[name]
    base = SIM.sim_params(CssConfig(), noise_sigma_v=0.0, adc_bits=0)
    sun = _sphere(200, 1)
    ref = SIM.simulate(sun, base)
    np.testing.assert_allclose(SIM.simulate(sun, eff.apply(base, eff.null())), ref)
    ctx = GAP_PART.effect_context(sun, base)
    theta = eff.sample(np.random.default_rng(2), base, ctx)
    moved = SIM.simulate(sun, eff.apply(base, theta))
    assert np.max(np.abs(moved - ref)) > 0.02      # well above 1 % noise somewhere


def test_the_gap_model_finds_the_noise_and_an_unmodelled_earth():
    cfg = CssConfig(dark_offset_v=(0.1,) * 6)
    sun = _sphere(3000, 3)
    p = CssSimParams.from_config(cfg)
    rng = np.random.default_rng(4)
    eff = GAP_PART.effects()['extended_albedo']
    theta = np.array([0.3, 30.0, 90.0, 120.0])
    truth = eff.apply(p, theta)
    ms = MeasurementSet('css', np.arange(3000) * 0.1, sun, simulate_css(sun, truth, rng))
    gm = GAP_PART.gap_model(ms, cfg.to_params())
    assert gm.sigma_v == pytest.approx(0.02, rel=0.1)
    idx = np.arange(3000)
    nominal = np.mean(gm.sample_loss(gm.base, np.zeros(1), idx))
    fitted = np.mean(gm.sample_loss(eff.apply(gm.base, theta), np.zeros(1), idx))
    assert nominal > 3 * gm.expected_loss()
    assert fitted == pytest.approx(gm.expected_loss(), rel=0.15)
    assert gm.channel_names() == ('d0', 'd1', 'd2', 'd3', 'd4', 'd5')
