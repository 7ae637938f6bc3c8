# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""A relative mounting fit written into the fusion YAML, with its uncertainty."""

import numpy as np
import pytest

from sun_sensor_ros.calibration.relative_mounting import write_relative_mounting
from sun_sensor_ros.core.errors import ParameterError
from sun_sensor_ros.core.fusion import FusionConfig
from sun_sensor_ros.core.fusion.config import NODE_NAME
from sun_sensor_ros.core.fusion.mounting import relative_mounting
from sun_sensor_ros.core.rates import mounting_matrix
from sun_sensor_ros.io.params import load_params_file


def test_the_fit_is_written_and_read_back_with_its_sigma(tmp_path):
    src = tmp_path / 'fusion.yaml'
    src.write_text(f'/**/{NODE_NAME}:\n  ros__parameters:\n    sensors: [css, array]\n'
                   '    frame_id: bus\n    array:\n      mounting:\n'
                   '        rpy_deg: [-90.0, 0.0, 0.0]\n', encoding='utf-8')
    rng = np.random.default_rng(3)
    b = rng.normal(size=(500, 3))
    b /= np.linalg.norm(b, axis=1, keepdims=True)
    true_r = mounting_matrix((-90.4, 0.3, 0.2))      # array into css (= body) axes
    a = b @ true_r.T + rng.normal(0.0, 1e-3, (500, 3))
    fit = relative_mounting(a, np.full(500, 0.1), b, np.full(500, 0.1))
    out = tmp_path / 'fitted.yaml'
    write_relative_mounting(src, out, 'css', 'array', fit)
    cfg = FusionConfig.from_params(load_params_file(out, NODE_NAME))
    assert cfg.frame_id == 'bus' and cfg.names == ('css', 'array')   # the rest kept
    arr = next(s for s in cfg.sensors if s.name == 'array')
    cos = (np.trace(arr.matrix.T @ true_r) - 1.0) / 2.0
    assert np.degrees(np.arccos(min(1.0, cos))) < 0.05
    got = load_params_file(out, NODE_NAME)
    assert len(got['array.mounting.sigma_deg']) == 3
    assert 0.0 < max(got['array.mounting.sigma_deg']) < 0.05
    assert arr.sigma_floor_deg == pytest.approx(np.hypot.reduce(got['array.mounting.sigma_deg']))
    with pytest.raises(ParameterError, match='sensors'):
        write_relative_mounting(src, out, 'css', 'quadrant', fit)
