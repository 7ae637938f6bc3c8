# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Earth albedo as an extended source: geometry, and what each simulator makes of it."""

from dataclasses import replace
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from sun_sensor_ros.core.albedo import (carried_y_axis, earth_centres, earth_directions,
                                        earth_phase)
from sun_sensor_ros.core.frames import angular_error_deg
from sun_sensor_ros.core.quadrant.effects import QUADRANT_EFFECTS
from sun_sensor_ros.core.quadrant.sim import (earth_albedo_signals, QuadrantSimParams,
                                              simulate_quadrant)


def _sun(ax_deg, ay_deg):
    s = np.array([[math.tan(math.radians(ax_deg)), math.tan(math.radians(ay_deg)), 1.0]])
    return s / np.linalg.norm(s)


def test_the_disc_keeps_its_offset_from_the_sun():
    sun = np.vstack([_sun(0, 0), _sun(4, -3), _sun(-5, 5)])
    c = earth_centres(sun, (90.0, 40.0))
    assert angular_error_deg(c, sun) == pytest.approx([40.0, 40.0, 40.0])
    dirs, w = earth_directions(sun, (90.0, 40.0), 60.0)
    assert dirs.shape == (3, 24, 3) and w.sum() == pytest.approx(1.0)
    # Every quadrature direction lies within the disc's radius of its centre.
    d = angular_error_deg(dirs.reshape(-1, 3), np.repeat(c, 24, axis=0))
    assert np.max(d) < 30.0 and np.min(d) < 12.0
    assert earth_phase((0.0, 90.0)) == pytest.approx(0.5)
    assert earth_phase((0.0, 180.0)) == pytest.approx(1.0)


def test_the_albedo_lights_the_quadrants_unevenly_and_moves_with_the_sun():
    base = QuadrantSimParams()
    p = replace(base, earth_albedo=10.0, earth_direction_deg=(0.0, 38.0),
                earth_diameter_deg=60.0)       # limb 8 deg from the sun, towards +X
    at0 = earth_albedo_signals(_sun(0, 0), p)[0]
    assert at0.max() > 0.0
    assert at0.max() > 3.0 * at0.min()          # uneven: not a uniform offset
    # Towards the disc (+X) the spot of its limb moves onto the detector: more light.
    towards = earth_albedo_signals(_sun(0, 0), replace(p, earth_direction_deg=(0.0, 34.0)))
    assert towards[0].sum() > at0.sum()
    # The disc far from the field gives nothing; none at all without albedo.
    far = earth_albedo_signals(_sun(0, 0), replace(p, earth_direction_deg=(0.0, 90.0)))
    assert np.all(far == 0.0)
    sun = np.vstack([_sun(0, 0), _sun(3, 2)])
    assert np.allclose(simulate_quadrant(sun, p) - simulate_quadrant(sun, base),
                       earth_albedo_signals(sun, p))
    # Turning the disc's azimuth by 180 deg mirrors its light (A <-> C, B <-> D here).
    mirrored = earth_albedo_signals(_sun(0, 0), replace(p, earth_direction_deg=(180.0, 38.0)))
    assert mirrored[0] == pytest.approx(at0[[2, 3, 0, 1]], rel=1e-6, abs=1e-12)


def test_the_catalogue_effect_sets_the_disc():
    eff = QUADRANT_EFFECTS['extended_albedo']
    base = QuadrantSimParams()
    assert eff.apply(base, eff.null()) == base
    p = eff.apply(base, np.array([2.0, 45.0, 50.0, 70.0]))
    assert (p.earth_albedo, p.earth_direction_deg, p.earth_diameter_deg) == (
        2.0, (45.0, 50.0), 70.0)
    th = eff.sample(np.random.default_rng(3), base, {'peak_channel_v': 1.0})
    sig = earth_albedo_signals(_sun(0, 0), eff.apply(base, th))
    assert 0.04 <= sig.max() <= 0.10 + 1e-9
    assert 6.0 <= th[2] - 0.5 * th[3] <= 12.0   # the limb 6-12 deg from the sun


def test_the_array_sees_a_broad_band_of_pixels_under_each_slit():
    from sun_sensor_ros.core.array.sim import (array_irradiance, ArraySimParams,
                                               earth_albedo_irradiance)
    base = ArraySimParams()
    p = replace(base, earth_albedo=5.0, earth_direction_deg=(0.0, 45.0),
                earth_diameter_deg=60.0)     # limb 15 deg from the sun, towards +X
    sun = _sun(0, 0)
    ix, iy = earth_albedo_irradiance(sun, p)
    sx, _ = array_irradiance(sun, base)
    sun_lit = int(np.sum(sx[0] > 0.5))
    # Broad: a wide disc lights many more pixels than the sun's slit images, unevenly.
    assert np.sum(ix[0] > 0.05 * ix.max()) > sun_lit + 20
    assert ix.max() > 3.0 * ix[0].min() > 0.0           # uneven: not a uniform background
    # Without the disc's light (far behind the face) nothing is added.
    gone = earth_albedo_irradiance(sun, replace(p, earth_direction_deg=(0.0, 150.0)))
    assert np.all(gone[0] == 0.0) and np.all(gone[1] == 0.0)
    both = array_irradiance(sun, p)
    assert np.allclose(both[0] - sx, ix) and np.allclose(both[1] - array_irradiance(
        sun, base)[1], iy)


def test_the_array_catalogue_effect_shares_the_parameters_and_draws_visible_discs():
    from sun_sensor_ros.core.array.effects import ARRAY_EFFECTS, EARTH_SAMPLE_LEVEL
    from sun_sensor_ros.core.array.sim import ArraySimParams, earth_albedo_irradiance
    eff = ARRAY_EFFECTS['extended_albedo']
    assert eff.params == QUADRANT_EFFECTS['extended_albedo'].params
    base = replace(ArraySimParams(), intensity=0.9)
    assert eff.apply(base, eff.null()) == base
    rng = np.random.default_rng(4)
    for _ in range(3):
        th = eff.sample(rng, base, {})
        ix, iy = earth_albedo_irradiance(_sun(0, 0), eff.apply(base, th))
        peak = max(ix.max(), iy.max())
        lo, hi = EARTH_SAMPLE_LEVEL
        assert lo * 0.9 - 1e-9 <= peak <= hi * 0.9 + 1e-9
        assert 6.0 <= th[2] - 0.5 * th[3] <= 12.0
        assert 40.0 <= th[3] <= 80.0


def test_the_earth_turns_with_the_attitude_given_its_frame():
    # With the carried Y axis as its frame, the Earth is carried by any attitude exactly
    # as the sun is: a spin turns it round the spin axis instead of holding it still.
    att = Rotation.random(20, random_state=5).as_matrix()
    s0 = np.array([0.03, -0.02, 1.0]) / np.linalg.norm([0.03, -0.02, 1.0])
    e0 = earth_centres(s0[None, :], (70.0, 40.0))[0]
    sun = att @ s0
    got = earth_centres(sun, (70.0, 40.0), carried_y_axis(att))
    assert np.allclose(got, att @ e0, atol=1e-12)
