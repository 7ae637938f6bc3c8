# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The no-flag fit on sensors whose front end nobody wrote down (issue 21).

Each variant is a quadrant sensor of another pinhole height seen through a front end the
practice sets do not cover: its own unit and reference levels, only some channels
inverted, channels wired in another order or the sensor mounted mirrored. ``fit --sensor
quadrant --data D --out Y`` alone must read the front end, choose the physical class and
hold at another lamp intensity within a small factor of the true model's error; a sensor
that no class describes ends in a clear non-zero exit with no YAML.
"""

import json

import numpy as np
import pytest

from sun_sensor_ros.calibration.common import decode_set, error_stats
from sun_sensor_ros.cli import calibrate as cli
from sun_sensor_ros.core.frames import angles_to_vector
from sun_sensor_ros.core.measurements import MeasurementSet
from sun_sensor_ros.core.params import resolve_params
from sun_sensor_ros.core.parts import part, SIMULATION
from sun_sensor_ros.core.registry import get_kind
from sun_sensor_ros.io.measurements import write_measurements_csv
from sun_sensor_ros.io.params import load_params_file

_KIND = get_kind('quadrant')
_HALF_DEG = 4.5
_N = 2500

# name: the front end (and geometry) the lab's sensor has; nothing of it reaches the tool.
VARIANTS = {
    'counts_other_refs': {'signal.unit': 'counts', 'signal.full_scale_v': 4095.0,
                          'signal.adc_bits': 12, 'signal.polarity': [-1, -1, -1, -1],
                          'signal.dark_offset_v': [3100.0, 3000.0, 3150.0, 3050.0],
                          'signal.noise_sigma_v': 1.5, 'saturation.u_sat_v': 2990.0,
                          'saturation.u_max_v': 1800.0, 'thresholds.sun_presence_v': 150.0},
    'some_inverted': {'signal.polarity': [1, -1, 1, -1],
                      'signal.dark_offset_v': [0.05, 2.9, 0.08, 2.8]},
    'channels_rotated': {'signal.channel_map': [1, 2, 3, 0]},
    'mirrored': {'signal.channel_map': [1, 0, 3, 2]},
}


def _set(values, seed, n, intensity=1.0):
    rng = np.random.default_rng(seed)
    a = np.radians(rng.uniform(-_HALF_DEG, _HALF_DEG, (n, 2)))
    sun = angles_to_vector(a[:, 0], a[:, 1])
    cfg = _KIND.config(values)
    sim = part(_KIND, SIMULATION)
    nominal = sim.sim_params(cfg)
    params = sim.sim_params(cfg, intensity_v=intensity * nominal.intensity_v)
    raw = sim.simulate(sun, params, rng)
    return MeasurementSet('quadrant', 0.1 * np.arange(n), sun, raw)


def _truth(name):
    values, _ = resolve_params(_KIND.specs, dict(VARIANTS[name], **{
        'geometry.pinhole_height_mm': 1.8}))
    return values


@pytest.fixture(scope='module', params=sorted(VARIANTS))
def variant(request, tmp_path_factory):
    """Fit one variant with the no-flag command; the held-out set is at 0.8x the lamp."""
    d = tmp_path_factory.mktemp(request.param)
    truth = _truth(request.param)
    data, out, rep = d / 'train.csv', d / 'fitted.yaml', d / 'report'
    write_measurements_csv(data, _set(truth, 1, _N))
    rc = cli.main(['fit', '--sensor', 'quadrant', '--data', str(data), '--out', str(out),
                   '--report', str(rep), '--no-progress'])
    test = _set(truth, 2, 1500, 0.8)
    return request.param, truth, rc, out, json.loads((rep / 'report.json').read_text()), test


def test_variant_calibrates_within_a_small_factor_of_the_true_model(variant):
    name, truth, rc, out, report, test = variant
    assert rc == 0, report.get('absurd')
    assert report['sensor'] == 'quadrant'
    assert report['values']['decoder.method'] != 'regression'     # the physical class
    fitted = cli.evaluate(str(out), test)['stats']
    true = error_stats(test, decode_set(test, truth)).as_dict()
    assert fitted['valid_fraction'] >= 0.95
    assert fitted['rms'] <= 1.15 * true['rms'], (name, fitted['rms'], true['rms'])


def test_variant_front_end_goes_into_the_yaml(variant):
    name, truth, rc, out, report, test = variant
    values = load_params_file(out, _KIND.node_name)
    # what decides the decoding: each channel's sign and which raw column it is, read
    # from the data into the YAML (both in model-channel order, as the node applies them)
    assert list(values.get('signal.channel_map', range(4))) == list(truth['signal.channel_map'])
    assert list(values.get('signal.polarity', [1] * 4)) == list(truth['signal.polarity'])
    assert values.get('signal.unit', 'V') == truth['signal.unit']
    assert report['front_end']['inferred']
    if list(truth['signal.channel_map']) != [0, 1, 2, 3]:       # the report says so too
        assert report['front_end']['values']['signal.channel_map'] == list(
            truth['signal.channel_map'])


def test_a_sensor_no_class_describes_is_rejected(tmp_path, capsys):
    # Channels that do not follow the sun (a mis-wired harness: noise about a level).
    rng = np.random.default_rng(5)
    a = np.radians(rng.uniform(-_HALF_DEG, _HALF_DEG, (1500, 2)))
    sun = angles_to_vector(a[:, 0], a[:, 1])
    raw = np.round(2000.0 + 40.0 * rng.standard_normal((1500, 4)))
    data, out = tmp_path / 'junk.csv', tmp_path / 'junk.yaml'
    write_measurements_csv(data, MeasurementSet('quadrant', 0.1 * np.arange(1500), sun, raw))
    rc = cli.main(['fit', '--sensor', 'quadrant', '--data', str(data), '--out', str(out),
                   '--no-progress'])
    assert rc != 0
    assert not out.exists()
    err = capsys.readouterr().err
    assert 'error' in err and len(err.strip()) > 40
