# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The issue's bars on simulated paths (issue 24), smaller than the bench's runs.

0.5 deg/s sweeps at 100 Hz, 0.2 % FS noise, gyro noise 0.005 deg/s/sqrt(Hz) and bias
0.05 deg/s (:mod:`sun_sensor_ros.core.tracking.scenarios`). Each bar is asserted with the
issue's number; the NEES test also shows that the measure fails a mistuned filter.
"""

import numpy as np
import pytest

from sun_sensor_ros.core.flags import Flag
from sun_sensor_ros.core.parts import part, SIMULATION
from sun_sensor_ros.core.quadrant.sim import quadrant_crb_deg
from sun_sensor_ros.core.tracking import scenarios as sc
from sun_sensor_ros.core.tracking.paths import raster
from sun_sensor_ros.core.tracking.scoring import axis_errors_deg

TRACKED = int(Flag.TRACKED)


@pytest.fixture(scope='module')
def quadrant_sweeps(quadrant):
    kind, cfg = quadrant
    return sc.run_case(kind, cfg, raster(5.0, 1.0), seed=11)


def test_quadrant_edge_resolved_against_the_prediction(quadrant_sweeps):
    r = quadrant_sweeps
    square = (np.abs(r.path.angles_deg) <= 5.0).all(axis=1)
    memoryless = r.memoryless.valid[square].mean()
    valid = r.measurement.valid[square].mean()
    assert memoryless < 0.9                  # the edge the memoryless decoder rejects
    assert valid >= 0.99, f'sun_vector valid {valid:.4f} over the +-5 deg square'
    tracked = (r.measurement.flags & TRACKED) != 0
    assert tracked.sum() > 0.08 * square.sum()
    # TRACKED samples were rejected alone, carry their own sigma, and are valid
    assert not r.memoryless.valid[tracked].any()
    assert r.measurement.valid[tracked].all()
    assert np.isfinite(r.measurement.sigma_deg[tracked]).all()
    assert (r.measurement.sigma_deg[tracked] > 0.0).all()
    # samples the decoder accepted are passed through bit for bit
    keep = r.memoryless.valid
    np.testing.assert_array_equal(r.measurement.vector[keep], r.memoryless.vector[keep])
    np.testing.assert_array_equal(r.measurement.flags[keep], r.memoryless.flags[keep])
    assert r.wrong_counts() == (0, 0)


def test_quadrant_filtered_below_half_the_single_sample_bound(quadrant, quadrant_sweeps):
    kind, cfg = quadrant
    r = quadrant_sweeps
    inner = (np.abs(r.path.angles_deg) <= 4.5).all(axis=1)
    rows = np.flatnonzero(inner)[::40]
    crb = quadrant_crb_deg(r.path.sun[rows], part(kind, SIMULATION).sim_params(cfg))
    bound = float(np.sqrt(np.mean(crb ** 2)))
    filt = r.rms_deg('filtered', inner)
    assert 0.04 < bound < 0.06
    assert filt <= 0.5 * bound, f'filtered {filt:.4f} deg vs bound {bound:.4f} deg'
    assert r.rms_deg('memoryless', inner) > 0.8 * bound     # the memoryless is at the bound


def test_quadrant_nees_consistent_and_a_mistuned_filter_fails(quadrant, quadrant_sweeps):
    kind, cfg = quadrant
    ratio = quadrant_sweeps.nees_ratio()
    assert 0.7 <= ratio <= 1.4, f'NEES / 2 = {ratio:.3f}'
    # a filter told the gyro is 20x quieter than it is is overconfident: the test sees it
    bad = sc.run_case(kind, cfg, raster(5.0, 2.0), seed=12,
                      tracking={'tracking.gyro_noise_deg_s_rt_hz': 0.00025})
    assert bad.nees_ratio() > 1.4


def test_array_one_bit_filtered_per_axis(array):
    kind, cfg = array
    r = sc.run_case(kind, cfg, sc.diagonal_sweeps(10.0, 5.0), seed=13)
    f = r.filtered
    err = axis_errors_deg(f.vector[f.valid], r.path.sun[f.valid])
    rms = np.sqrt(np.mean(err ** 2, axis=0))
    mem = r.memoryless
    rms0 = np.sqrt(np.mean(axis_errors_deg(mem.vector[mem.valid],
                                           r.path.sun[mem.valid]) ** 2, axis=0))
    assert (rms0 > 0.04).all()                                  # one 1-bit sample
    assert (rms <= 0.02).all(), f'filtered per axis {rms} deg'
    assert f.valid.mean() > 0.99
    assert 0.7 <= r.nees_ratio() <= 1.4
    assert r.wrong_counts() == (0, 0)


@pytest.mark.parametrize('gyro', [True, False])
def test_reacquisition_after_a_60_s_eclipse(quadrant, gyro):
    kind, cfg = quadrant
    path, back_s = sc.eclipse_path(60.0)
    r = sc.run_case(kind, cfg, path, seed=14, gyro=gyro)
    assert r.reacquired_after(back_s) <= 10
    dark = ~path.visible
    # without a gyro nothing vouches for a prediction in the dark
    if not gyro:
        assert not r.filtered.valid[dark].any()
    assert r.wrong_counts() == (0, 0)


@pytest.mark.parametrize('case', ['excursion gyro', 'excursion no gyro', 'slew gyro',
                                  'slew no gyro', 'slew gyro blind'])
def test_no_valid_output_wrong(quadrant, case):
    kind, cfg = quadrant
    if case.startswith('excursion'):
        path, window = sc.excursion_path(), None
    else:
        path, window = sc.slew_path()
    gyro = 'no gyro' not in case
    r = sc.run_case(kind, cfg, path, seed=15, gyro=gyro,
                    blind_s=window if 'blind' in case else None)
    assert r.wrong_counts() == (0, 0)
    # the path leaves the field: the outputs are not all valid, and they come back
    out = (np.abs(path.angles_deg) > 6.0).any(axis=1)
    assert out.any() and not r.measurement.valid[out].any()
    assert r.filtered.valid[-100:].all()
    if 'blind' in case or case == 'slew no gyro':
        assert r.tracker.resets >= 1        # the innovation test saw the slew
