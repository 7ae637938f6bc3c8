# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Body-frame fusion on a simulated tumbling spacecraft: the issue's bars.

Six CSS faces at 1 % noise with 30 % Earth albedo, the quadrant on +X and the array on +Y,
eclipses, a gyro (:mod:`sun_sensor_ros.core.fusion.spacecraft`).
"""

import math

import numpy as np
import pytest

from sun_sensor_ros.core.errors import ParameterError
from sun_sensor_ros.core.frames import angular_error_deg
from sun_sensor_ros.core.fusion import FusionConfig, FusionCore
from sun_sensor_ros.core.fusion.spacecraft import (default_sensors, fuse_run, simulate_sensors,
                                                   Trajectory, tumble, with_fault)

SENSORS = default_sensors(albedo=0.3)
NAMES = [s.name for s in SENSORS]


def _core(names=NAMES, **over):
    values = {'sensors': list(names), **over}
    values.update({f'{s.name}.mounting.rpy_deg': list(s.rpy_deg) for s in SENSORS
                   if s.name in names})
    return FusionCore(FusionConfig.from_params(values))


def _errors(out, traj):
    vec = np.array([o.vector for o in out])
    sig = np.array([o.sigma_deg for o in out])
    valid = np.array([o.valid for o in out])
    err = np.full(len(out), np.nan)
    err[valid] = angular_error_deg(vec[valid], traj.sun[valid])
    return valid, err, sig


@pytest.fixture(scope='module')
def tumbling():
    # a fast orbit (25 min) so a 10 min run holds an eclipse entry and exit
    traj = tumble(6000, orbit_period_s=1500.0, seed=1)
    assert 0.5 < traj.lit.mean() < 0.95
    return traj, simulate_sensors(traj, SENSORS, np.random.default_rng(2))


@pytest.fixture(scope='module')
def passes():
    # the sun crossing the quadrant's +-5 deg field again and again (no eclipse)
    traj = tumble(9000, rate_deg_s=2.0, mean_tilt_deg=0.0, nod_deg=7.0, sun_start=[1, 0, 0],
                  precession_deg_s=2.0, seed=3)
    assert traj.lit.all()
    res = simulate_sensors(traj, SENSORS, np.random.default_rng(4))
    assert res['quadrant'].valid.sum() > 100
    return traj, res


def test_valid_over_every_direction_outside_eclipse():
    rng = np.random.default_rng(5)
    sun = rng.normal(size=(6000, 3))
    sun /= np.linalg.norm(sun, axis=1, keepdims=True)
    earth = rng.normal(size=(6000, 3))
    earth /= np.linalg.norm(earth, axis=1, keepdims=True)
    keep = angular_error_deg(sun, earth) > 72.0        # the sun not behind the Earth disc
    n = int(keep.sum())
    traj = Trajectory(np.arange(n) * 10.0, sun[keep], earth[keep], np.ones(n, bool),
                      np.zeros((n, 3)), np.zeros((n, 3)))
    out = fuse_run(_core(), traj, simulate_sensors(traj, SENSORS, rng), gyro=False)
    valid, err, sig = _errors(out, traj)
    assert valid.all()
    assert np.max(err / sig) < 5.0


def test_tumbling_spacecraft_valid_outside_eclipse_and_honest(tumbling):
    traj, res = tumbling
    out = fuse_run(_core(), traj, res)
    valid, err, sig = _errors(out, traj)
    assert valid[traj.lit].all()
    # in eclipse only the gyro-carried vector, for at most prior_max_age_s (1 s = 10 steps)
    assert all(o.state in ('propagated', 'no_sun') for o, lit in zip(out, traj.lit) if not lit)
    assert sum(o.state == 'propagated' for o in out) <= 10 * 2
    assert np.nanmax(err / sig) < 5.0
    assert {o.state for o in out} <= {'ok', 'propagated', 'no_sun', 'inconsistent'}


def test_css_alone_with_and_without_the_earth_direction(tumbling):
    traj, res = tumbling
    out = fuse_run(_core(['css']), traj, {'css': res['css']})
    valid, err, sig = _errors(out, traj)
    lit = traj.lit & np.array([o.state == 'ok' for o in out])
    rms = math.sqrt(np.mean(err[lit] ** 2))
    assert rms <= 1.0                           # the bar: measured 0.85 deg
    plain = simulate_sensors(traj, SENSORS[:1], np.random.default_rng(2), earth_known=False)
    out2 = fuse_run(_core(['css']), traj, plain)
    valid2, err2, sig2 = _errors(out2, traj)
    ok2 = traj.lit & valid2
    assert ok2.sum() >= 0.99 * traj.lit.sum()
    rms2 = math.sqrt(np.mean(err2[ok2] ** 2))
    sig_rms2 = math.sqrt(np.mean(sig2[ok2] ** 2))
    assert rms2 > 1.5 * rms                     # the albedo is degrees without the Earth
    assert 0.7 < rms2 / sig_rms2 < 1.25         # and its sigma covers it
    assert np.max(err2[ok2] / sig2[ok2]) < 5.0


def test_where_the_quadrant_sees_the_sun_the_fused_error_is_the_quadrants(passes):
    traj, res = passes
    fused = _errors(fuse_run(_core(), traj, res), traj)[1]
    alone = _errors(fuse_run(_core(['quadrant']), traj, {'quadrant': res['quadrant']}), traj)[1]
    q = res['quadrant'].valid
    ratio = math.sqrt(np.mean(fused[q] ** 2)) / math.sqrt(np.mean(alone[q] ** 2))
    assert ratio <= 1.05


def test_handover_between_fine_and_coarse_jumps_at_most_3_fused_sigma(passes):
    traj, res = passes
    out = fuse_run(_core(), traj, res)
    q = res['quadrant'].valid
    edges = [k for k in range(1, len(q)) if q[k] != q[k - 1]]
    assert len(edges) >= 4
    for k in edges:
        a, b = out[k - 1], out[k]
        jump = angular_error_deg(a.vector[None], b.vector[None])[0]
        assert jump <= 3.0 * max(a.sigma_deg, b.sigma_deg), (k, jump, a.sigma_deg, b.sigma_deg)


def _onset(valid, margin=5):
    """Return the first index from 20 on with valid samples ``margin`` before, 3x after."""
    return next(k for k in range(20 + margin, len(valid) - 3 * margin)
                if valid[k - margin:k + 3 * margin].all())


@pytest.mark.parametrize('name, fault', [('quadrant', 'bias'), ('quadrant', 'stuck'),
                                         ('array', 'bias'), ('array', 'stuck'),
                                         ('css', 'bias'), ('css', 'stuck')])
def test_a_biased_or_stuck_sensor_is_excluded_within_one_sample(passes, name, fault):
    traj, res = passes
    start = _onset(res[name].valid & res['css'].valid)
    faulty = dict(res)
    faulty[name] = with_fault(res[name], fault, start, bias_deg=5.0)
    out = fuse_run(_core(), traj, faulty)
    valid, err, sig = _errors(out, traj)
    # no fused output wrong by more than max(0.5 deg, 5 sigma)
    assert np.all(err[valid] <= np.maximum(0.5, 5.0 * sig[valid]))
    mount = next(s for s in SENSORS if s.name == name).matrix
    truth_s = traj.sun @ mount
    own = angular_error_deg(faulty[name].vector, truth_s)
    # from the sample its error is beyond 3 of its own sigma: out within one sample
    beyond = start + int(np.argmax(own[start:] > 3.0 * faulty[name].sigma_deg[start:]))
    assert own[beyond] > 3.0 * faulty[name].sigma_deg[beyond]
    first_out = next(k for k in range(start, len(out)) if name in out[k].excluded)
    assert first_out <= beyond + 1, (start, beyond, first_out)
    assert name not in out[first_out].contributors


def test_an_excluded_sensor_rejoins_when_it_agrees_again(passes):
    traj, res = passes
    start = _onset(res['quadrant'].valid)
    biased = with_fault(res['quadrant'], 'bias', start)
    healed = res['quadrant']
    end = start + 10
    mixed = type(healed)(np.vstack([healed.vector[:start], biased.vector[start:end],
                                    healed.vector[end:]]), healed.flags, healed.sigma_deg,
                         healed.extras)
    core = _core(rejoin_samples=3, track_window_s=0.5)
    out = fuse_run(core, traj, {**res, 'quadrant': mixed})
    assert all('quadrant' in out[k].excluded for k in range(start, end))
    back = next(k for k in range(end, len(out)) if 'quadrant' in out[k].contributors)
    # its own biased samples leave the track window (0.5 s), then 3 agreements
    assert back - end <= 5 + 3 + 1
    assert out[back].sigma_deg < 0.2            # fine again


def test_samples_of_other_stamps_are_carried_by_the_gyro_or_left_out(passes):
    traj, res = passes
    k = _onset(res['quadrant'].valid)
    stamps = traj.stamps_ns
    for gyro, lag, used in ((True, 3, True), (False, 3, False), (False, 0, True)):
        core = _core(time_tolerance_s=0.02)
        for j in range(k - 10, k + 1):
            if gyro:
                core.add_rate(int(stamps[j]), traj.w_gyro[j])
        # the quadrant's sample is 0.3 s old at the fused stamp; the CSS's is current
        core.add_sample('quadrant', int(stamps[k - lag]), res['quadrant'].vector[k - lag],
                        res['quadrant'].sigma_deg[k - lag])
        core.add_sample('css', int(stamps[k]), res['css'].vector[k], res['css'].sigma_deg[k])
        out = core.fuse(int(stamps[k]))
        assert ('quadrant' in out.contributors) == used
        if used:
            assert ('quadrant' in out.propagated) == (lag > 0)
            err = angular_error_deg(out.vector[None], traj.sun[k:k + 1])[0]
            assert err < 5.0 * out.sigma_deg and out.sigma_deg < 0.2


def test_the_configuration_names_bad_values():
    with pytest.raises(ParameterError, match='sensors'):
        FusionConfig.from_params({'sensors': ['css', 'css']})
    with pytest.raises(ParameterError, match='quadrant.mounting.rpy_deg'):
        FusionConfig.from_params({'sensors': ['quadrant'], 'quadrant.mounting.rpy_deg': [1.0]})
    with pytest.raises(KeyError):
        _core(['css']).add_sample('array', 0, np.array([0.0, 0.0, 1.0]), 0.1)
    cfg = FusionConfig.from_params({})
    assert cfg.frame_id == 'base_link' and cfg.names == ('css',)
