# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Splits, the paired t statistic and the fitting machinery of the gap diagnosis."""

from dataclasses import dataclass, replace

import numpy as np
import pytest

from sun_sensor_ros.core.effects import Effect, EffectParam
from sun_sensor_ros.core.errors import CalibrationError
from sun_sensor_ros.core.frames import angles_to_vector
from sun_sensor_ros.core.measurements import MeasurementSet
from sun_sensor_ros.core.noise import nn_noise_sigma, nn_pairs
from sun_sensor_ros.core.quadrant.effects import QUADRANT_EFFECTS
from sun_sensor_ros.core.quadrant.gap_model import QuadrantGapModel
from sun_sensor_ros.core.quadrant.sim import simulate_quadrant
from sun_sensor_ros.gap.fitting import fit_combination, make_split


def _angles(n, seed=0):
    rng = np.random.default_rng(seed)
    return rng.uniform(-5, 5, (n, 2))


@pytest.mark.parametrize('kind', ['random', 'fov', 'time'])
def test_split_is_a_partition(kind):
    a = _angles(500)
    t = np.arange(500) * 0.1
    train, test = make_split(kind, t, a, seed=3)
    assert len(np.intersect1d(train, test)) == 0
    assert len(train) + len(test) == 500
    assert 0.2 * 500 <= len(test) <= 0.45 * 500


def test_time_split_holds_out_the_end():
    t = np.arange(100.0)[::-1]          # time runs backwards against the index
    train, test = make_split('time', t, _angles(100), seed=0)
    assert t[test].min() > t[train].max()


def test_fov_split_holds_out_whole_tiles():
    a = _angles(2000)
    train, test = make_split('fov', np.arange(2000.0), a, seed=1)

    def tile(x):
        return np.clip(((x - x.min()) / (np.ptp(x) / 5)).astype(int), 0, 4)
    key = tile(a[:, 0]) * 5 + tile(a[:, 1])
    assert not set(key[train]) & set(key[test])


def test_split_errors_name_the_problem():
    with pytest.raises(CalibrationError, match="'sideways'"):
        make_split('sideways', np.arange(100.0), _angles(100), 0)
    with pytest.raises(CalibrationError, match='at least 10'):
        make_split('random', np.arange(20.0), _angles(20), 0)


def test_nn_noise_estimate_recovers_sigma():
    rng = np.random.default_rng(2)
    sun = angles_to_vector(*np.radians(rng.uniform(-5, 5, (3000, 2))).T)
    smooth = np.stack([np.sin(3 * sun[:, 0]), np.cos(2 * sun[:, 1]), sun[:, 2],
                       sun[:, 0] * sun[:, 1]], axis=1)
    raw = smooth + 0.3 * sun[:, :1] + rng.normal(0, 0.01, smooth.shape)  # smooth gap + noise
    ang = np.degrees(np.stack([np.arctan2(sun[:, 0], sun[:, 2]),
                               np.arctan2(sun[:, 1], sun[:, 2])], axis=1))
    s = nn_noise_sigma(raw, smooth, ang)
    assert s == pytest.approx(0.01, rel=0.06)
    assert nn_pairs(ang, 4).shape == (3000, 4)


def _quadrant_set(params, n=600, seed=0):
    rng = np.random.default_rng(seed)
    sun = angles_to_vector(*np.radians(rng.uniform(-5, 5, (n, 2))).T)
    raw = simulate_quadrant(sun, params, rng)
    return MeasurementSet('quadrant', np.arange(n) * 0.01, sun, raw=raw)


def test_fit_recovers_a_pinhole_offset_and_the_intensity():
    from sun_sensor_ros.calibration.common import load_sensor_params
    values, _ = load_sensor_params(None, 'quadrant')
    model0 = QuadrantGapModel(_quadrant_set(replace(
        QuadrantGapModelBase.base(values), noise_sigma_v=0.0066)), values)
    true = replace(model0.base, intensity_v=model0.base.intensity_v * 1.1,
                   pinhole_offset_mm=(0.08, -0.05), noise_sigma_v=0.0066)
    ms = _quadrant_set(true, seed=4)
    model = QuadrantGapModel(ms, values)
    assert model.sigma_v == pytest.approx(0.0066, rel=0.1)      # noise from the data itself
    idx = np.arange(len(ms))
    fit = fit_combination(model, [QUADRANT_EFFECTS['pinhole_offset']], idx)
    assert fit.thetas[0] == pytest.approx([0.08, -0.05], abs=0.003)
    assert np.exp(fit.nuisance[0]) == pytest.approx(1.1, rel=0.005)
    base = fit_combination(model, [], idx)
    assert base.train_cost > 10 * fit.train_cost


class QuadrantGapModelBase:
    """Nominal sim params from resolved values (helper)."""

    @staticmethod
    def base(values):
        from sun_sensor_ros.core.quadrant import QuadrantConfig
        from sun_sensor_ros.core.quadrant.sim import QuadrantSimParams
        return replace(QuadrantSimParams.from_config(QuadrantConfig.from_params(values)),
                       adc_bits=0)


@dataclass(frozen=True)
class _Geometry:
    turn_deg: float = 0.0


class _CoupledModel:
    """A gap model whose nuisance must follow its expensive geometry parameter.

    The data hold a turn of 1.5 deg; the nuisance ``u`` is the direction the turn moves
    (tightly constrained: ``u = 2 turn``), as a truthless sun follows a mask rotation.
    """

    sensor = 'test'
    base = _Geometry()
    nuisance_names = ('u',)

    def __init__(self, coupled):
        self.coupled_nuisances = coupled

    def nuisance_start(self):
        return np.zeros(1)

    def nuisance_bounds(self):
        return np.array([-10.0]), np.array([10.0])

    def nuisance_scale(self):
        return np.array([0.1])

    def with_nuisance(self, params, nu):
        return params

    def residuals(self, params, nu, idx):
        return np.array([100.0 * (nu[0] - 2.0 * params.turn_deg), params.turn_deg - 1.5])

    def is_expensive(self, effect):
        return True


_TURN = Effect('turn', 'test', 'a turn', (
    EffectParam('turn_deg', 'deg', 0.0, -5.0, 5.0, 1.0, 2.5, True, 0.5),),
    lambda base, th: replace(base, turn_deg=float(th[0])))


@pytest.mark.parametrize('coupled', [False, True])
def test_profile_search_follows_coupled_nuisances_along_their_valley(coupled):
    fit = fit_combination(_CoupledModel(coupled), [_TURN], np.arange(2))
    turn = float(fit.thetas[0][0])
    if coupled:
        assert turn == pytest.approx(1.5, abs=0.02)
        assert float(fit.nuisance[0]) == pytest.approx(3.0, abs=0.05)
    else:
        # Each step of the turn with the nuisance held costs far more than it gains.
        assert abs(turn) < 0.1
