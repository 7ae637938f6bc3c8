# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The gap catalogue: names, null values, how each effect modifies the sim params."""

from dataclasses import replace
import math

import numpy as np
import pytest

from sun_sensor_ros.core.array.effects import ARRAY_EFFECTS
from sun_sensor_ros.core.array.sim import ArraySimParams
from sun_sensor_ros.core.effects import apply_effects, pick_effects
from sun_sensor_ros.core.errors import ParameterError
from sun_sensor_ros.core.parts import GAP, part
from sun_sensor_ros.core.quadrant.effects import QUADRANT_EFFECTS
from sun_sensor_ros.core.quadrant.sim import QuadrantSimParams
from sun_sensor_ros.core.registry import get_kind

QUADRANT_NAMES = ['saturation_crosstalk', 'photodiode_gaps', 'channel_gain_mismatch',
                  'dark_offset', 'pinhole_offset', 'pinhole_height_error',
                  'source_angular_size', 'albedo', 'extended_albedo', 'rotation_about_boresight',
                  'mirrored_mounting', 'front_end']
ARRAY_NAMES = ['source_angular_size', 'stray_light', 'extended_albedo', 'dead_pixels',
               'readout_errors', 'threshold_offset', 'mask_offset', 'mask_height_error',
               'mask_rotation']


def _bases():
    return {'quadrant': QuadrantSimParams(saturation_v=3.3),
            'array': ArraySimParams()}


def test_catalogue_names_exactly_as_the_issue():
    assert list(QUADRANT_EFFECTS) == QUADRANT_NAMES
    assert list(ARRAY_EFFECTS) == ARRAY_NAMES
    assert part(get_kind('quadrant'), GAP).effects() is QUADRANT_EFFECTS
    with pytest.raises(ParameterError, match='sensor'):
        get_kind('camera')
    with pytest.raises(ValueError, match="'sunspots'"):
        pick_effects(part(get_kind('array'), GAP).effects(), ['sunspots'], 'array')


@pytest.mark.parametrize('sensor', ['quadrant', 'array'])
def test_null_leaves_the_base_unchanged(sensor):
    base = _bases()[sensor]
    for eff in part(get_kind(sensor), GAP).effects().values():
        assert eff.apply(base, eff.null()) == base, eff.name
        assert eff.is_null(eff.null())


@pytest.mark.parametrize('sensor', ['quadrant', 'array'])
def test_samples_are_within_bounds_and_not_null(sensor):
    base = _bases()[sensor]
    rng = np.random.default_rng(1)
    ctx = {'peak_channel_v': 2.0, 'lit_pixels_x': np.arange(40, 100),
           'lit_pixels_y': np.arange(30, 90)}
    for eff in part(get_kind(sensor), GAP).effects().values():
        for _ in range(20):
            th = eff.sample(rng, base, ctx)
            assert not eff.is_null(th), eff.name
            if not eff.discrete:
                assert np.all(th >= eff.lower()) and np.all(th <= eff.upper()), eff.name
            assert eff.apply(base, th) != base, eff.name


def test_quadrant_effects_modify_the_documented_fields():
    base = QuadrantSimParams(saturation_v=3.3, gap_mm=0.1, pinhole_offset_mm=(0.01, 0.0))
    q = QUADRANT_EFFECTS
    p = q['pinhole_offset'].apply(base, np.array([0.05, -0.02]))
    assert p.pinhole_offset_mm == pytest.approx((0.06, -0.02))
    p = q['photodiode_gaps'].apply(base, np.array([0.05]))
    assert p.gap_mm == pytest.approx(0.15)
    p = q['saturation_crosstalk'].apply(base, np.array([1.2, 0.2]))
    assert (p.saturation_v, p.crosstalk_k) == (1.2, pytest.approx(0.2))
    # The null saturation level keeps the base clipping level, never raises it.
    assert q['saturation_crosstalk'].apply(base, np.array([5.0, 0.0])).saturation_v == 3.3
    p = q['channel_gain_mismatch'].apply(base, np.array([0.1, -0.05, 0.02]))
    g = np.log(p.channel_gain)
    assert g.sum() == pytest.approx(0.0, abs=1e-12)   # overall scale stays a nuisance
    assert g[1:] == pytest.approx([0.1, -0.05, 0.02])
    p = q['dark_offset'].apply(base, np.array([0.01, 0.02, 0.03, 0.04]))
    assert p.dark_offset_v == pytest.approx((0.01, 0.02, 0.03, 0.04))
    assert q['albedo'].apply(base, np.array([0.07])).albedo_v == pytest.approx(0.07)
    # The height is a log ratio: any value is a positive height (no mirror image by sign).
    h0 = base.pinhole_height_mm
    for log_ratio in (-0.3, -1.4, 0.7):
        p = q['pinhole_height_error'].apply(base, np.array([log_ratio]))
        assert h0 + p.height_error_mm == pytest.approx(h0 * math.exp(log_ratio))
        assert h0 + p.height_error_mm > 0
    assert q['rotation_about_boresight'].apply(
        base, np.array([2.0])).rotation_about_boresight_deg == 2.0
    assert q['mirrored_mounting'].apply(base, (30.0,)).mirror_axis_deg == 30.0
    assert q['mirrored_mounting'].apply(base, ()) == base
    assert q['mirrored_mounting'].describe((30.0,)) == {'mirror_axis_deg': 30.0}
    # The front end: channels B and D inverted about reference levels (fractions of the
    # full scale), the others as modelled.
    fe = replace(base, full_scale_v=3.3, dark_offset_v=(0.01, 0.02, 0.03, 0.04))
    p = q['front_end'].apply(fe, ((1, 3), (0.8, 0.5)))
    assert p.polarity == (1, -1, 1, -1)
    assert p.dark_offset_v == pytest.approx((0.01, 0.8 * 3.3, 0.03, 0.5 * 3.3))
    assert q['front_end'].describe(((1, 3), (0.8, 0.5))) == {
        'inverted_channels': ['B', 'D'], 'reference_level_fs': [0.8, 0.5]}
    assert q['front_end'].n_free(((1, 3), (0.8, 0.5))) == 4
    assert q['front_end'].is_null(((), ()))
    src = replace(base, source_diameter_deg=0.53)
    assert q['source_angular_size'].apply(src, np.array([2.0])).source_diameter_deg == \
        pytest.approx(2.53)
    with pytest.raises(ValueError, match='expected 2 parameters'):
        q['pinhole_offset'].apply(base, np.array([0.1]))


def test_array_effects_modify_the_documented_fields():
    base = ArraySimParams(dead_pixels_x=(3,))
    a = ARRAY_EFFECTS
    assert a['mask_offset'].apply(base, np.array([0.02, -0.01])).mask_offset_mm == \
        pytest.approx((0.02, -0.01))
    assert a['mask_height_error'].apply(base, np.array([0.1])).mask_height_error_mm == 0.1
    assert a['mask_rotation'].apply(base, np.array([1.5])).mask_rotation_deg == 1.5
    assert a['threshold_offset'].apply(base, np.array([-0.2])).threshold_offset == -0.2
    assert a['stray_light'].apply(base, np.array([0.2])).stray_light == 0.2
    assert a['readout_errors'].apply(base, np.array([0.01])).readout_error_rate == 0.01
    assert a['source_angular_size'].apply(base, np.array([1.0])).source_diameter_deg == \
        pytest.approx(1.53)
    p = a['dead_pixels'].apply(base, ((10, 3), (7,)))
    assert p.dead_pixels_x == (3, 10) and p.dead_pixels_y == (7,)
    assert a['dead_pixels'].describe(((10,), ())) == {'dead_pixels_x': [10],
                                                      'dead_pixels_y': []}


def test_apply_effects_composes_in_order():
    base = QuadrantSimParams()
    q = QUADRANT_EFFECTS
    p = apply_effects(base, [(q['albedo'], np.array([0.05])),
                             (q['pinhole_offset'], np.array([0.1, 0.0]))])
    assert p.albedo_v == pytest.approx(0.05)
    assert p.pinhole_offset_mm == pytest.approx((0.1, 0.0))
    assert math.isinf(p.saturation_v)


def test_rotation_about_the_boresight_covers_the_whole_circle():
    rot = QUADRANT_EFFECTS['rotation_about_boresight']
    (p,) = rot.params
    assert p.period == 360.0 and not p.at_bound(p.upper)
    for value, wrapped in ((190.0, -170.0), (-181.0, 179.0), (540.0, 180.0), (5.0, 5.0)):
        assert rot.wrap(np.array([value]))[0] == pytest.approx(wrapped)
    assert rot.at_bound(np.array([359.9])) == []


def test_at_bound_names_parameters_at_a_bound_that_is_not_the_null():
    off = QUADRANT_EFFECTS['pinhole_offset']
    assert off.at_bound(np.array([0.6, 0.01])) == ['dx_mm']
    assert off.at_bound(np.array([0.1, -0.6])) == ['dy_mm']
    assert off.at_bound(off.null()) == []
    sat = QUADRANT_EFFECTS['saturation_crosstalk']
    # saturation_v's upper bound is its null (no saturation): never "at a bound".
    assert 'saturation_v' not in sat.at_bound(np.array([sat.params[0].upper, 0.0]))


def test_mirrored_mounting_reflects_the_spot_about_its_axis():
    from sun_sensor_ros.core.quadrant.sim import simulate_quadrant
    base = QuadrantSimParams(saturation_v=3.3)
    sun = np.array([[0.05, 0.02, 1.0], [-0.03, 0.04, 1.0]])
    sun /= np.linalg.norm(sun, axis=1, keepdims=True)
    mirrored_x = replace(base, mirror_axis_deg=0.0)       # reflection about the x axis
    flipped = sun * np.array([1.0, -1.0, 1.0])
    a = simulate_quadrant(sun, mirrored_x, np.random.default_rng(0))
    b = simulate_quadrant(flipped, base, np.random.default_rng(0))
    assert np.allclose(a, b) and not np.allclose(a, simulate_quadrant(sun, base))
