# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The CSS kind: parameters, telemetry images, measurement-set columns, the shipped file."""

from pathlib import Path

import numpy as np
import pytest

from sun_sensor_ros.core.css import CssConfig, KIND
from sun_sensor_ros.core.css.nominal import pyramid
from sun_sensor_ros.core.errors import InputError, MeasurementSetError, ParameterError
from sun_sensor_ros.core.parts import CALIBRATION, GAP, MEASUREMENTS, part, SIMULATION
from sun_sensor_ros.io.params import load_params_file

ROOT = Path(__file__).resolve().parents[3]
COLUMNS = part(KIND, MEASUREMENTS)
SIM = part(KIND, SIMULATION)


def test_the_shipped_file_is_the_nominal_values():
    given = load_params_file(str(ROOT / 'config' / KIND.params_file), KIND.node_name, '/')
    values, _ = part(KIND, CALIBRATION).nominal_params()
    assert given == values
    cfg = KIND.config(given)
    assert cfg.n_diodes == 6 and cfg.calibration_status == 'nominal-model'


def test_any_diode_count_takes_its_per_diode_defaults():
    cfg = CssConfig.from_params({'geometry.normals': pyramid(3, 30.0, boresight=False)})
    assert cfg.n_diodes == 3
    assert cfg.channel_map == (0, 1, 2) and cfg.channel_gain == (1.0, 1.0, 1.0)
    assert cfg.to_params()['geometry.normals'] == pytest.approx(pyramid(3, 30.0, False))


@pytest.mark.parametrize('values, name', [
    ({'geometry.normals': [1.0, 0.0, 0.0, 0.0, 1.0]}, 'geometry.normals'),
    ({'geometry.normals': [1.0, 0, 0, 0, 1.0, 0, -1.0, 0, 0]}, 'geometry.normals'),  # plane
    ({'geometry.normals': [1.0, 0, 0, 0, 0, 0, 0, 0, 1.0]}, 'geometry.normals'),     # zero
    ({'signal.channel_gain': [1.0] * 5}, 'signal.channel_gain'),
    ({'signal.channel_map': [0, 1, 2, 3, 4, 4]}, 'signal.channel_map'),
    ({'signal.polarity': [1, 1, 0, 1, 1, 1]}, 'signal.polarity'),
    ({'signal.dark_offset_v': [0.0, 0.0, 0.0, 0.0, 0.0, 9.0]}, 'signal.dark_offset_v[5]'),
])
def test_bad_values_name_the_parameter(values, name):
    with pytest.raises(ParameterError) as err:
        CssConfig.from_params(values)
    assert err.value.name == name


def test_images_round_trip_and_counts():
    cfg = CssConfig()
    raw = np.random.default_rng(0).uniform(0.0, 3.0, (5, 6))
    values, enc = KIND.to_images(raw, cfg)
    assert values.shape == (5, 1, 6) and enc == '32FC1'
    np.testing.assert_array_equal(KIND.from_images(values, enc, cfg), raw)
    counts = np.round(raw / cfg.counts_to_v)
    np.testing.assert_allclose(KIND.from_images(counts[:, None, :], '16UC1', cfg),
                               counts * cfg.counts_to_v)


@pytest.mark.parametrize('shape, encoding, field', [
    ((1, 2, 6), '32FC1', 'height'), ((1, 1, 5), '32FC1', 'width'),
    ((1, 1, 6), 'mono8', 'encoding')])
def test_bad_images_name_the_field(shape, encoding, field):
    with pytest.raises(InputError) as err:
        KIND.from_images(np.zeros(shape), encoding, CssConfig())
    assert err.value.field == field
    bad = np.zeros((2, 1, 6))
    bad[1, 0, 3] = np.nan
    with pytest.raises(InputError, match='image 1, column 3'):
        KIND.from_images(bad, '32FC1', CssConfig())


def test_recorded_images_carry_their_own_width():
    raw = COLUMNS.measurement_from_images(np.ones((3, 1, 5)), '32FC1')
    assert raw.shape == (3, 5)


def test_measurement_set_columns():
    names = ['t', 'sun_x', 'sun_y', 'sun_z', 'd0', 'd1', 'd2', 'd3', 'temperature_c']
    assert COLUMNS.find_raw_columns(names) == ([4, 5, 6, 7], (4,))
    assert COLUMNS.raw_columns((4,)) == ['d0', 'd1', 'd2', 'd3']
    assert COLUMNS.find_raw_columns(['t', 'A', 'B']) is None
    with pytest.raises(MeasurementSetError, match="'d1'"):
        COLUMNS.find_raw_columns(['t', 'd0', 'd2', 'd3'])
    with pytest.raises(MeasurementSetError, match='at least 3'):
        COLUMNS.find_raw_columns(['t', 'd0', 'd1'])


def test_the_descriptor_simulates_decodes_and_scales():
    cfg = KIND.config({'signal.dark_offset_v': [0.1] * 6})
    p = SIM.sim_params(cfg)
    sun = np.array([[0.3, 0.4, 0.866]])
    lit = SIM.simulate(sun, p, np.random.default_rng(0))
    dark = SIM.simulate(sun, SIM.sim_scaled(p, 0.0), np.random.default_rng(0))
    assert KIND.decoder(cfg).decode(lit).valid.all()
    assert not KIND.decoder(cfg).decode(dark).valid.any()
    assert set(part(KIND, GAP).effects()) >= {'extended_albedo', 'assembly_rotation', 'field_stop'}
