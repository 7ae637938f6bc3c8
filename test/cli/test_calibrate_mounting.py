# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""sun_sensor_calibrate mounting: a bag of two sensors' outputs -> the fusion YAML."""

import numpy as np

from sun_sensor_ros.cli import bag as bag_cli, calibrate as cli
from sun_sensor_ros.core.fusion import FusionConfig
from sun_sensor_ros.core.fusion.config import NODE_NAME
from sun_sensor_ros.core.parts import part, SIMULATION
from sun_sensor_ros.core.rates import mounting_matrix
from sun_sensor_ros.core.registry import get_kind
from sun_sensor_ros.io.bags import BagWriter, IMAGE
from sun_sensor_ros.io.cdr import encode_image
from sun_sensor_ros.io.image import encoding_dtype
from sun_sensor_ros.io.params import load_params_file

TRUE_ARRAY_RPY = (0.3, 90.2, -0.4)      # the array as built; the YAML says (0, 90, 0)


def test_mounting_fit_from_a_bag_within_0_05_deg(tmp_path):
    fusion = tmp_path / 'fusion.yaml'
    fusion.write_text(f'/**/{NODE_NAME}:\n  ros__parameters:\n    sensors: [quadrant, array]\n'
                      '    quadrant:\n      mounting:\n        rpy_deg: [0.0, 90.0, 0.0]\n'
                      '    array:\n      mounting:\n        rpy_deg: [0.0, 90.0, 0.0]\n',
                      encoding='utf-8')
    rng = np.random.default_rng(2)
    n = 1000
    off = np.radians(rng.uniform(-4.0, 4.0, (n, 2)))
    sun = np.column_stack([np.ones(n), np.tan(off[:, 0]), np.tan(off[:, 1])])
    sun /= np.linalg.norm(sun, axis=1, keepdims=True)
    with BagWriter(tmp_path / 'raw') as out:
        for name, rpy in (('quadrant', (0.0, 90.0, 0.0)), ('array', TRUE_ARRAY_RPY)):
            kind = get_kind(name)
            cfg = kind.config({})
            sim = part(kind, SIMULATION)
            raw = sim.simulate(sun @ mounting_matrix(rpy), sim.sim_params(cfg), rng)
            values, enc = kind.to_images(raw, cfg)
            out.add_topic(f'/{name}/raw', IMAGE)
            for k in range(n):
                d = values[k].astype(encoding_dtype(enc))
                out.write(f'/{name}/raw', k * 100_000_000 + 1, encode_image(
                    k // 10, (k % 10) * 100_000_000 + 1, name, d.shape[0], d.shape[1], enc,
                    d.shape[1] * d.itemsize, d.tobytes()))
    assert bag_cli.main(['process', str(tmp_path / 'raw'), str(tmp_path / 'outs'), '--fusion',
                         str(fusion), '--quiet']) == 0
    fitted = tmp_path / 'fitted.yaml'
    assert cli.main(['mounting', '--fusion', str(fusion), '--data', str(tmp_path / 'outs'),
                     '--reference', 'quadrant', '--sensor', 'array', '--out', str(fitted)]) == 0
    cfg = FusionConfig.from_params(load_params_file(fitted, NODE_NAME))
    got = next(s for s in cfg.sensors if s.name == 'array').matrix
    cos = (np.trace(got.T @ mounting_matrix(TRUE_ARRAY_RPY)) - 1.0) / 2.0
    assert np.degrees(np.arccos(min(1.0, cos))) < 0.05
    sigma = load_params_file(fitted, NODE_NAME)['array.mounting.sigma_deg']
    assert len(sigma) == 3 and max(sigma) < 0.05
    assert cli.main(['mounting', '--fusion', str(fusion), '--data', str(tmp_path / 'outs'),
                     '--reference', 'quadrant', '--sensor', 'css', '--out', str(fitted)]) == 2
