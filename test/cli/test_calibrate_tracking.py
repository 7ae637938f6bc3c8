# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""``sun_sensor_calibrate evaluate`` with tracking: the filtered columns, as the node."""

import csv
from pathlib import Path

import numpy as np
import pytest

from sun_sensor_ros.cli.calibrate import main
from sun_sensor_ros.core.measurements import MeasurementSet
from sun_sensor_ros.core.tracking import scenarios as sc
from sun_sensor_ros.core.tracking.paths import gyro_samples, make_path, sensor_samples
from sun_sensor_ros.io.cdr import encode_image
from sun_sensor_ros.io.measurements import read_measurements, write_measurements_csv
from sun_sensor_ros.pipeline.serialized import build_pipeline

ROOT = Path(__file__).resolve().parents[2]
YAML = ROOT / 'config' / 'horyu4_quadrant.yaml'
FILT = ['filt_x', 'filt_y', 'filt_z', 'filt_sigma_deg']


@pytest.fixture(scope='module')
def tracked_set(tmp_path_factory):
    """Return a CSV with gyro columns along a path to the fine-field edge, a tracking YAML."""
    tmp = tmp_path_factory.mktemp('track')
    pipe = build_pipeline('quadrant', str(YAML))
    path = make_path((0.0, 0.0), [((4.95, -0.5), 1.0), ((2.0, 0.0), 1.0)], hold_s=0.5)
    rng = np.random.default_rng(5)
    raw, _ = sensor_samples(pipe.kind, pipe.cfg, path, rng)
    _, w = gyro_samples(path, sc.GYRO_NOISE_DEG_S_RT_HZ, sc.GYRO_BIAS_DEG_S, rng)
    ms = MeasurementSet('quadrant', path.t_s, path.sun, raw,
                        {'w_x': w[:, 0], 'w_y': w[:, 1], 'w_z': w[:, 2]})
    data = tmp / 'set.csv'
    write_measurements_csv(data, ms)
    yaml = tmp / 'tracking.yaml'
    yaml.write_text(YAML.read_text(encoding='utf-8') + '    tracking:\n      enabled: true\n',
                    encoding='utf-8')
    return data, yaml


def _rows(path):
    with open(path, newline='', encoding='utf-8') as fh:
        return list(csv.DictReader(fh))


def test_evaluate_writes_the_filtered_columns_as_the_node(tracked_set, tmp_path, capsys):
    data, yaml = tracked_set
    out = tmp_path / 'out.csv'
    assert main(['evaluate', '--params', str(yaml), '--data', str(data),
                 '--out-csv', str(out)]) == 0
    assert 'filtered (tracking): valid' in capsys.readouterr().out
    rows = _rows(out)
    filt = np.array([[float(r[k]) if r[k] else np.nan for k in FILT] for r in rows])
    vec = np.array([[float(r[k]) if r[k] else np.nan for k in ('vec_x', 'vec_y', 'vec_z')]
                    for r in rows])
    assert sum('TRACKED' in r['flag_names'] for r in rows) > 5
    assert np.isfinite(filt).all(axis=1).mean() > 0.95
    # the node's message path on the same samples, the rates arriving before each sample
    ms = read_measurements(data)
    pipe = build_pipeline('quadrant', str(yaml))
    stamps = np.round(ms.t * 1e9).astype(np.int64)
    want_v, want_f = [], []
    for i, t in enumerate(stamps.tolist()):
        pipe.add_gyro(np.array([t]), ms.rates_rad_s()[i:i + 1])
        a, b, c, d = ms.raw[i]
        img = np.array([[a, b], [d, c]], dtype='<f8')
        chunk = pipe.run([encode_image(t // 10**9, t % 10**9, 'f', 2, 2, '64FC1', 16,
                                       img.tobytes())])
        want_v.append(chunk.outputs.vectors[0])
        # filtered/sun_vector CDR: the three doubles end the message
        want_f.append(np.frombuffer(chunk.filtered[0][0][-24:], '<f8'))
    np.testing.assert_allclose(filt[:, :3], np.array(want_f), rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose(vec, np.array(want_v), rtol=1e-8, atol=1e-12)


def test_evaluate_with_a_gyro_needs_the_rate_columns(tracked_set, tmp_path, capsys):
    data, yaml = tracked_set
    ms = read_measurements(data)
    bare = MeasurementSet('quadrant', ms.t, ms.sun, ms.raw)
    path = tmp_path / 'bare.csv'
    write_measurements_csv(path, bare)
    assert main(['evaluate', '--params', str(yaml), '--data', str(path)]) != 0
    assert 'w_x, w_y, w_z' in capsys.readouterr().err
