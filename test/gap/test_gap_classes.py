# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Can the nominal model class describe the data? Other classes, wrong signs, effect sizes."""

import numpy as np
import pytest

from sun_sensor_ros.core.measurements import MeasurementSet
from sun_sensor_ros.core.model_class import ModelClass
from sun_sensor_ros.core.registry import model_classes
from sun_sensor_ros.gap.diagnose import diagnose
from sun_sensor_ros.gap.validate import (default_values, other_classes, run_class_case,
                                         simulate_case, summarise)

SUBSET = ['dark_offset', 'pinhole_offset', 'pinhole_height_error', 'rotation_about_boresight']


@pytest.fixture(scope='module')
def qvalues():
    return default_values('quadrant')


class _TiltedPlane(ModelClass):
    """Test-only four-channel class: each channel a plane in the sun vector's x and y."""

    name = 'test_tilted_plane'
    title = 'four planes in (sun_x, sun_y)'
    sample_shape = (4,)

    @property
    def params(self):
        from sun_sensor_ros.core.effects import EffectParam
        return tuple(EffectParam(f'{k}_{c}', '', 0.0, -1e6, 1e6, 0.0, 0.0, False, 1.0)
                     for c in 'abcd' for k in ('c0', 'cx', 'cy'))

    def predict(self, theta, sun):
        th = np.asarray(theta).reshape(4, 3)
        return th[None, :, 0] + sun[:, 0:1] * th[None, :, 1] + sun[:, 1:2] * th[None, :, 2]

    def starts(self, sun, raw):
        design = np.stack([np.ones(len(sun)), sun[:, 0], sun[:, 1]], axis=1)
        coef, *_ = np.linalg.lstsq(design, raw, rcond=None)
        return [coef.T.ravel()]

    def sample(self, rng, sun, peak):
        th = np.tile([0.5 * peak, 0.0, 0.0], 4)
        th[1::3] = rng.uniform(-3.0, 3.0, 4) * peak
        th[2::3] = rng.uniform(-3.0, 3.0, 4) * peak
        return th


def test_alternatives_are_the_registered_classes_of_the_sample_shape(qvalues):
    four = model_classes((4,))
    assert 'cosine_diodes' in [c.name for c in four]
    assert all(c.sample_shape == (4,) for c in four)
    assert not [c for c in model_classes((2, 102)) if c.name == 'cosine_diodes']
    assert [c.name for c in other_classes('quadrant', qvalues)] == [c.name for c in four
                                                                    if c.kind != 'quadrant']
    assert not [c for c in other_classes('array', default_values('array'))
                if c.sample_shape == (4,)]


def test_data_from_another_class_is_flagged_and_the_class_named(qvalues):
    cls = next(c for c in model_classes((4,)) if c.name == 'cosine_diodes')
    r = run_class_case('quadrant', qvalues, cls, 500, seed=31, effect_names=SUBSET)
    assert r['flagged'], r['reason']
    assert r['best_class'] == 'cosine_diodes'
    assert 'does not describe' in r['verdict'] and 'cosine_diodes' in r['verdict']
    s = summarise('quadrant', SUBSET, [], [r])
    assert s['other_class_flagged_rate'] == 1.0 and s['bars_met']['other_class_flagged']


def test_a_test_only_class_is_fitted_as_an_alternative(qvalues, monkeypatch):
    import sun_sensor_ros.gap.classes as classes
    plane = _TiltedPlane()
    monkeypatch.setattr(classes, 'model_classes', lambda shape: (plane,))
    from sun_sensor_ros.gap.validate import simulate_class_case
    ms = simulate_class_case('quadrant', qvalues, plane, 500, np.random.default_rng(32))
    rep = diagnose(ms, qvalues, seed=32, localise_gap=False, effect_names=SUBSET)
    assert not rep['model_class_ok']
    assert rep['model_class_best'] == 'test_tilted_plane'
    names = [c['name'] for c in rep['model_classes']]
    assert names == ['quadrant', 'test_tilted_plane']
    plane_entry = rep['model_classes'][1]
    # The true class fits to the noise: its held-out loss is near the 4-channel expectation.
    assert plane_entry['heldout']['loss_mean'] < 6.0
    assert rep['model_classes'][0]['heldout']['loss_mean'] > 10 * 6.0


def test_wrongly_signed_data_is_not_more_confident_than_correct_data(qvalues):
    # An inverting front end (V = V_ref - g I) read as if it were not inverting.
    ms, _, _ = simulate_case('quadrant', qvalues, ['dark_offset'], 500,
                             np.random.default_rng(33))
    inverted = MeasurementSet('quadrant', ms.t, ms.sun, 2.5 - ms.raw)
    good = diagnose(ms, qvalues, seed=33, localise_gap=False, effect_names=SUBSET)
    bad = diagnose(inverted, qvalues, seed=33, localise_gap=False, effect_names=SUBSET)
    assert good['model_class_ok'] and good['verdict'] == 'gap explained by dark_offset'
    assert not bad['model_class_ok']
    assert 'does not describe' in bad['verdict'] and 'explained by' not in bad['verdict']
    assert bad['model_class_reason'].startswith('the nominal quadrant class does not')
    # Whatever it selected on the wrong data explains less of the gap than on the right.
    assert bad['unexplained_fraction'] > good['unexplained_fraction']
    for e in bad['effects']:
        assert isinstance(e['at_bound'], list)


def test_psd_class_data_is_flagged_and_calibration_as_that_kind_advised(qvalues):
    cls = next(c for c in model_classes((4,)) if c.name == 'psd_pinhole')
    assert cls.kind == 'psd'
    r = run_class_case('quadrant', qvalues, cls, 500, seed=34, effect_names=SUBSET)
    assert r['flagged'], r['reason']
    assert r['best_class'] == 'psd_pinhole'


def test_an_inverting_psd_is_not_explained_by_the_front_end_effect(qvalues):
    # The case: a PSD behind a pinhole through an inverting stage, diagnosed with the
    # quadrant YAML. The front-end effect explains most of the gap, yet the residual after
    # it stays far above the data's noise: the class is wrong, and the PSD is named.
    from sun_sensor_ros.calibration.lab_sensors import grid_deg, lab_set, psd_light
    from sun_sensor_ros.gap.classes import MAX_LOSS_RATIO
    ms = lab_set(grid_deg(15.0, 1.0), lambda s: psd_light(s, 'tetra', 5.0, 2.5, 0.3), 0.6,
                 [1.8, 1.75, 1.85, 1.8], [-1, -1, -1, -1], 0.002, 12, 3.3, 35)
    rep = diagnose(ms, qvalues, seed=35, localise_gap=False, effect_names=SUBSET + [
        'front_end'])
    assert not rep['model_class_ok']
    assert rep['selected']['loss_ratio'] > MAX_LOSS_RATIO
    assert 'x the loss of the noise alone' in rep['model_class_reason']
    assert rep['model_class_best'] == 'psd_pinhole'
    assert 'sun_sensor_calibrate fit --sensor psd' in rep['model_class_reason']
    assert 'psd_pinhole' in rep['verdict']
