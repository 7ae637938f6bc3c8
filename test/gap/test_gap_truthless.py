# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Gap diagnosis without truth: simulated spins, observability and bad input."""

import numpy as np
import pytest

from sun_sensor_ros.core.errors import MeasurementSetError, ParameterError
from sun_sensor_ros.core.measurements import MeasurementSet
from sun_sensor_ros.core.params import MOUNTING_RPY_DEG
from sun_sensor_ros.core.parts import GAP, MEASUREMENTS, part, SIMULATION
from sun_sensor_ros.core.rates import mounting_matrix, propagate, rate_attitudes, RATE_COLUMNS
from sun_sensor_ros.core.registry import get_kind
from sun_sensor_ros.gap.diagnose import diagnose
from sun_sensor_ros.gap.fitting import fit_combination
from sun_sensor_ros.gap.truthless import OBSERVABLE_FRACTION, truthless_model
from sun_sensor_ros.gap.truthless_validate import simulate_spin
from sun_sensor_ros.gap.validate import default_values

NAMES = ['dark_offset', 'channel_gain_mismatch', 'albedo']


@pytest.fixture(scope='module')
def values():
    return default_values('quadrant')


def test_varying_spin_with_withheld_effect_identified(values):
    ms, _, _, motion = simulate_spin('quadrant', values, ['dark_offset'], 450,
                                     np.random.default_rng(5), varying=True)
    assert ms.truthless
    rep = diagnose(ms, values, seed=5, localise_gap=False, effect_names=NAMES)
    assert rep['verdict'] == 'gap explained by dark_offset'
    assert rep['truthless']['n_segments'] == 3
    # The fitted nuisances carry the sun: the selected model's vectors match the truth.
    model = rep['_fits']['model']
    sun = model.sun_vectors(rep['_fits']['selected'].nuisance)
    err_deg = np.degrees(np.arccos(np.clip(np.sum(sun * motion['sun'], axis=1), -1, 1)))
    assert float(np.median(err_deg)) < 0.05
    # Every effect's fit started where the baseline left the suns and bias, and where a
    # fit with truth starts the kind's own nuisances.
    k = model.k_inner
    np.testing.assert_array_equal(model.nuisance_start()[k:],
                                  rep['_fits']['baseline'].nuisance[k:])
    np.testing.assert_array_equal(model.nuisance_start()[:k], model.inner.nuisance_start())
    assert not np.array_equal(model.nuisance_start()[-3:], np.zeros(3))
    with pytest.raises(ValueError, match='nuisances'):
        model.start_at(model.nuisance_start()[:-1])


def test_effect_free_constant_spin_has_no_gap(values):
    ms, _, _, _ = simulate_spin('quadrant', values, [], 450, np.random.default_rng(6))
    rep = diagnose(ms, values, seed=6, localise_gap=False, effect_names=NAMES)
    assert rep['verdict'] == 'no significant gap'
    assert 'truthless' in rep['truthless']['mode']


def _boresight_spin(values, n=300):
    """Simulate a spin exactly about +Z (a boresight rotation is then a sun change)."""
    kind = get_kind('quadrant')
    t = np.arange(n) * 0.02
    w = np.tile([0.0, 0.0, 0.5], (n, 1))
    seg = np.zeros(n, dtype=int)
    s0 = np.array([[np.sin(0.04), 0.0, np.cos(0.04)]])
    sun = propagate(rate_attitudes(t, w, seg), seg, s0)
    sim = part(kind, SIMULATION)
    params = sim.sim_params(kind.config(values))
    raw = part(kind, MEASUREMENTS).measurement_raw(
        sim.simulate(sun, params, np.random.default_rng(1)))
    return MeasurementSet('quadrant', t, None, raw,
                          extra={c: w[:, j].copy() for j, c in enumerate(RATE_COLUMNS)})


def test_unobservable_effects_come_from_the_jacobian(values):
    model = truthless_model(_boresight_spin(values), values)
    cat = part(get_kind('quadrant'), GAP).effects()
    effects = [cat[n] for n in ('rotation_about_boresight', 'dark_offset')]
    idx = np.arange(model.n_samples)
    hidden = model.unobservable(effects, fit_combination(model, [], idx), idx)
    assert list(hidden) == ['rotation_about_boresight']
    assert model.observability['rotation_about_boresight']['rotation_deg'] < OBSERVABLE_FRACTION
    # A dark offset on one channel is partly a direction change, but far from all of it.
    assert min(model.observability['dark_offset'].values()) > 4 * OBSERVABLE_FRACTION


def test_segment_without_valid_samples_is_named(values):
    ms = _boresight_spin(values)
    ms.raw[:] = 0.0                    # no light: nothing decodes
    with pytest.raises(MeasurementSetError, match='segment 0 .* validly decoded'):
        truthless_model(ms, values)


def test_truthless_set_without_rates_is_named(values):
    ms = _boresight_spin(values)
    del ms.extra['w_y']
    with pytest.raises(MeasurementSetError, match='w_x, w_y, w_z'):
        truthless_model(ms, values)


def test_body_frame_rates_with_a_mounting_give_the_sensor_frame_diagnosis(values):
    ms, _, _, _ = simulate_spin('quadrant', values, ['dark_offset'], 360,
                                np.random.default_rng(8), varying=True)
    rpy = [25.0, -110.0, 160.0]
    w_body = ms.rates_rad_s() @ mounting_matrix(rpy).T
    body = MeasurementSet('quadrant', ms.t, None, ms.raw,
                          extra={c: w_body[:, j].copy() for j, c in enumerate(RATE_COLUMNS)})
    mounted = dict(values, **{MOUNTING_RPY_DEG: rpy})
    ref = diagnose(ms, values, seed=8, localise_gap=False, effect_names=NAMES[:1])
    got = diagnose(body, mounted, seed=8, localise_gap=False, effect_names=NAMES[:1],
                   rates_frame='body')
    assert got['truthless']['rates_frame'] == 'body'
    assert got['verdict'] == ref['verdict'] == 'gap explained by dark_offset'
    assert got['selected']['effects'] == ref['selected']['effects']
    np.testing.assert_allclose(got['baseline']['raw_rms'], ref['baseline']['raw_rms'],
                               rtol=1e-6)
    g, r = got['selected']['params']['dark_offset'], ref['selected']['params']['dark_offset']
    np.testing.assert_allclose([g[k] for k in sorted(r)], [r[k] for k in sorted(r)],
                               rtol=1e-5, atol=1e-7)
    # Read in the sensor frame, the same body-frame numbers are another spin.
    wrong = diagnose(body, values, seed=8, localise_gap=False, effect_names=NAMES[:1])
    assert wrong['baseline']['raw_rms'] > 2.0 * ref['baseline']['raw_rms']


def test_body_frame_rates_without_a_mounting_name_the_parameter(values):
    ms, _, _, _ = simulate_spin('quadrant', values, [], 120, np.random.default_rng(9))
    with pytest.raises(ParameterError, match=MOUNTING_RPY_DEG.replace('.', r'\.')):
        truthless_model(ms, values, rates_frame='body')


def test_segments_the_decoder_rejects_start_from_the_grid(values):
    ms, _, _, motion = simulate_spin('quadrant', values, [], 300, np.random.default_rng(6))
    # A decoder that trusts no sample (the sun is still seen): no decoded start direction.
    strict = dict(values, **{'thresholds.max_chi2': 1e-6})
    model = truthless_model(ms, strict)
    assert model.grid_segments == [0, 1, 2]
    assert model.summary()['grid_start_segments'] == [0, 1, 2]
    cos = np.clip(np.sum(model.sun_start0 * motion['sun_start'], axis=1), -1.0, 1.0)
    assert np.degrees(np.arccos(cos)).max() < 0.3         # grid steps 0.1 deg per axis
    # With the shipped thresholds every segment starts from its decoded vectors.
    assert truthless_model(ms, values).grid_segments == []


def test_an_earth_turning_with_the_spin_is_told_from_dark_offsets(values):
    # Held still in the sensor frame (as before the spin carried it), the limb light was a
    # constant per channel and read as dark offsets; turning with the spin it is not.
    from sun_sensor_ros.gap.truthless_validate import run_truthless_case
    names = ['dark_offset', 'extended_albedo', 'channel_gain_mismatch']
    rec = run_truthless_case('quadrant', values, ['extended_albedo'], 450, 308001,
                             effect_names=names)
    assert rec['predicted'] == 'extended_albedo', rec['verdict']
