# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""A sensor mounted rotated or mirrored is recognised and the channel map fixed."""

import numpy as np
import pytest

from sun_sensor_ros.calibration.common import load_sensor_params
from sun_sensor_ros.calibration.simdata import make_directions, simulate_set
from sun_sensor_ros.core.frontend import fix_polarity, light_signals
from sun_sensor_ros.core.parts import CALIBRATION, part
from sun_sensor_ros.core.quadrant.orientation import find_orientation, SYMMETRIES
from sun_sensor_ros.core.registry import get_kind


@pytest.fixture(scope='module')
def grid():
    base, _ = load_sensor_params(None, 'quadrant', {'geometry.source_diameter_deg': 0.0})
    ang = make_directions('grid', 4.0, 0.25)
    ms = simulate_set('quadrant', ang, base, {'noise_sigma_v': 0.0066}, seed=1)
    return base, ms


@pytest.mark.parametrize('cmap, name', SYMMETRIES)
def test_every_symmetry_of_the_square_is_recognised(grid, cmap, name):
    _, ms = grid
    light = np.empty_like(ms.raw)
    light[:, list(cmap)] = ms.raw          # raw column cmap[k] holds model channel k
    found, text = find_orientation(light, ms.angles_deg())
    assert found == cmap, text
    assert name in text


def test_single_axis_sweep_cannot_tell_y_mirrors_and_keeps_the_wiring(grid):
    base, _ = grid
    ms = simulate_set('quadrant', make_directions('sweep_x', 4.0, 0.05), base,
                      {'noise_sigma_v': 0.0066}, seed=2)
    found, text = find_orientation(ms.raw, ms.angles_deg())
    assert found is None and 'ambiguous' in text


def test_the_physical_fit_applies_the_fix(grid):
    base, ms = grid
    turned = ms.raw[:, [3, 0, 1, 2]]        # the sensor mounted rotated by 90 deg
    ms2 = type(ms)('quadrant', ms.t, ms.sun, turned)
    out = part(get_kind('quadrant'), CALIBRATION).calibrate(ms2, base, model='physical')
    assert 'rotated by 90 deg' in out.notes[0] and 'applied' in out.notes[0]
    cmap = out.values['signal.channel_map']
    light = light_signals(turned, [0.0] * 4, [1] * 4, None, cmap)
    assert np.allclose(light, ms.raw)


def test_an_inverting_stage_declared_plain_is_found_and_fixed(grid):
    base, ms = grid
    ref = 3.0
    raw = ms.raw.copy()
    raw[:, 2] = ref - raw[:, 2]             # channel C behind an inverting stage
    values = dict(base, **{'signal.dark_offset_v': [0.0, 0.0, ref, 0.0]})
    fixed, finding = fix_polarity(raw, values)
    assert fixed['signal.polarity'] == [1, 1, -1, 1] and 'channel(s) C' in finding
    assert fix_polarity(ms.raw, base)[1] == ''
    ms2 = type(ms)('quadrant', ms.t, ms.sun, raw)
    out = part(get_kind('quadrant'), CALIBRATION).calibrate(ms2, values, model='regression')
    assert out.values['signal.polarity'] == [1, 1, -1, 1]
    assert any('read inverted' in n for n in out.notes)
