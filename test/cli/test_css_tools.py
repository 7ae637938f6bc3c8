# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The tools take the css kind as every kind: calibration fit, simulation, bag processing."""

from pathlib import Path

import numpy as np

from sun_sensor_ros.cli import bag as bag_cli, calibrate as cli, simulate as sim_cli
from sun_sensor_ros.core.frames import angular_error_deg
from sun_sensor_ros.core.measurements import MeasurementSet
from sun_sensor_ros.core.parts import part, SIMULATION
from sun_sensor_ros.core.rates import mounting_matrix
from sun_sensor_ros.core.registry import get_kind
from sun_sensor_ros.io.bags import BagReader, deserialize, stamp_ns
from sun_sensor_ros.io.measurements import write_measurements_csv
from sun_sensor_ros.io.params import load_params_file

ROOT = Path(__file__).resolve().parents[2]
KIND = get_kind('css')
SIM = part(KIND, SIMULATION)
YAML = ROOT / 'config' / KIND.params_file


def test_calibrate_fit_sensor_css_recovers_a_turned_assembly(tmp_path):
    cfg = KIND.config({})
    rng = np.random.default_rng(1)
    sun = rng.normal(size=(1500, 3))
    sun /= np.linalg.norm(sun, axis=1, keepdims=True)       # the whole sphere: every face
    rpy_deg = (1.0, 0.5, -0.5)
    gains = (1.05, 0.95, 1.0, 1.0, 1.1, 0.9)
    p = SIM.sim_params(cfg, rotation_rpy_deg=rpy_deg, channel_gain=gains)
    data = tmp_path / 'css.csv'
    write_measurements_csv(data, MeasurementSet('css', np.arange(1500) * 0.1, sun,
                                                SIM.simulate(sun, p, rng)))
    out = tmp_path / 'fit.yaml'
    assert cli.main(['fit', '--sensor', 'css', '--data', str(data), '--out', str(out),
                     '--no-progress']) == 0
    got = load_params_file(out, KIND.node_name, '/')
    assert got['calibration.status'] == 'fitted'
    normals = np.array(got['geometry.normals']).reshape(-1, 3)
    truth = cfg.unit_normals @ mounting_matrix(rpy_deg).T
    assert np.max(angular_error_deg(normals, truth)) < 0.3        # 1.2 deg turned
    np.testing.assert_allclose(got['signal.channel_gain'], gains, atol=0.01)


def test_simulated_css_bag_is_processed_as_the_node_does(tmp_path):
    bag, out = tmp_path / 'sim', tmp_path / 'out'
    assert sim_cli.main(['--sensor', 'css', '--out', str(bag), '--format', 'bag', '--mode',
                         'random', '--samples', '40', '--params', str(YAML)]) == 0
    assert bag_cli.main(['process', str(bag), str(out), '--params', str(YAML),
                         '--no-progress', '--quiet']) == 0
    with BagReader(bag) as r:
        truth = {stamp_ns(t.header.stamp): t for t in (deserialize(m.data, m.msgtype)
                                                       for m in r.messages(['/truth']))}
    with BagReader(out) as r:
        vectors = [(stamp_ns(v.header.stamp), v) for v in (deserialize(m.data, m.msgtype)
                                                           for m in r.messages(['/sun_vector']))]
    assert len(vectors) == 40
    err = [angular_error_deg(np.array([[v.vector.x, v.vector.y, v.vector.z]]),
                             np.array([[t.vector.x, t.vector.y, t.vector.z]]))[0]
           for st, v in vectors for t in [truth[st]]]
    assert np.max(err) < 3.0      # the 1 % noise of the shipped file, front faces lit
