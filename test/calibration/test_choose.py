# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The default fit chooses among model classes by held-out error; absurd fits are rejected."""

import json
from types import SimpleNamespace

import numpy as np
import pytest

from sun_sensor_ros.calibration.lab_sensors import cosine_diodes_light, grid_deg, lab_set
from sun_sensor_ros.cli import calibrate as cli
from sun_sensor_ros.core.measurements import MeasurementSet
from sun_sensor_ros.io.measurements import write_measurements_csv
from sun_sensor_ros.io.params import write_params_file

# An inverting front end in counts: V = V_ref - g I, V_ref about 900 counts of 1023.
_BASE = {'signal.unit': 'counts', 'signal.full_scale_v': 1023.0, 'signal.adc_bits': 10,
         'signal.polarity': [-1, -1, -1, -1],
         'signal.dark_offset_v': [900.0, 905.0, 898.0, 902.0], 'signal.noise_sigma_v': 1.0,
         'saturation.u_sat_v': 1023.0, 'saturation.u_max_v': 800.0,
         'thresholds.sun_presence_v': 50.0}


def _cosine_set(seed, intensities=(1.0,)):
    return lab_set(grid_deg(20.0, 1.0), lambda s: cosine_diodes_light(
        s, 35.0, (1.0, 1.05, 0.97, 1.02)), 250.0, _BASE['signal.dark_offset_v'],
        _BASE['signal.polarity'], 1.0, 10, 1023.0, seed, intensities)


@pytest.fixture(scope='module')
def cosine(tmp_path_factory):
    """Fit a wide-FOV cosine-diode sweep with the default command (no --model, no --fit)."""
    d = tmp_path_factory.mktemp('choose')
    base = d / 'base.yaml'
    write_params_file(base, 'quadrant_sun_sensor', _BASE)
    data = d / 'sweep.csv'
    write_measurements_csv(data, _cosine_set(1))
    out, rep = d / 'fitted.yaml', d / 'report'
    rc = cli.main(['fit', '--sensor', 'quadrant', '--data', str(data), '--out', str(out),
                   '--base-params', str(base), '--report', str(rep), '--no-progress'])
    return SimpleNamespace(dir=d, base=base, data=data, out=out, rc=rc,
                           report=json.loads((rep / 'report.json').read_text()))


def test_default_fit_chooses_the_class_that_describes_the_sensor(cosine):
    assert cosine.rc == 0
    rep = cosine.report
    rows = {r['model']: r for r in rep['candidates']}
    assert set(rows) == {'quadrant/physical', 'quadrant/regression', 'psd/physical'}
    assert rows['quadrant/regression']['chosen'] and not rows['quadrant/physical']['chosen']
    assert not rows['psd/physical']['chosen']
    assert rows['quadrant/physical']['finding']          # the pinhole model cannot describe it
    assert "model 'quadrant/regression' chosen" in rep['choice']
    assert rep['values']['decoder.method'] == 'regression'
    assert rep['holdout']['rms'] < 0.5 and rep['holdout']['valid_fraction'] > 0.98


def test_yaml_decodes_exactly_as_the_report_evaluated(cosine):
    # The held-out statistics are those of the decoder the node builds from the YAML.
    summary = cli.evaluate(str(cosine.out), str(cosine.data))
    train, hold = cosine.report['train'], cosine.report['holdout']
    n = train['n_valid'] + hold['n_valid']
    total = np.sqrt((train['rms'] ** 2 * train['n_valid'] + hold['rms'] ** 2
                     * hold['n_valid']) / n)
    assert summary['stats']['n_valid'] == n
    assert summary['stats']['rms'] == pytest.approx(total, rel=1e-9)


def test_calibration_holds_at_other_lamp_intensities(cosine):
    ms = _cosine_set(2, intensities=(1.0, 2.0, 3.0))
    n = len(ms) // 3
    rms = []
    for k in range(3):
        part = MeasurementSet('quadrant', ms.t[k * n:(k + 1) * n], ms.sun[k * n:(k + 1) * n],
                              ms.raw[k * n:(k + 1) * n])
        s = cli.evaluate(str(cosine.out), part)['stats']
        assert s['valid_fraction'] > 0.98
        rms.append(s['rms'])
    # ratios do not see the lamp: brighter is at most as noisy
    assert rms[1] <= 1.1 * rms[0] and rms[2] <= 1.1 * rms[0]
    assert rms[0] < 0.5


def test_forced_model_and_unknown_model(cosine, tmp_path, capsys):
    out = tmp_path / 'reg.yaml'
    rc = cli.main(['fit', '--sensor', 'quadrant', '--data', str(cosine.data), '--out',
                   str(out), '--base-params', str(cosine.base), '--model', 'regression',
                   '--no-progress'])
    assert rc == 0 and out.exists()
    assert 'candidate model classes' not in capsys.readouterr().out
    rc = cli.main(['fit', '--sensor', 'quadrant', '--data', str(cosine.data), '--out',
                   str(tmp_path / 'x.yaml'), '--model', 'psf', '--no-progress'])
    assert rc == 2
    assert "model 'psf' is not one of the quadrant models: physical, regression (or " \
        'KIND/MODEL: quadrant/physical, quadrant/regression, psd/physical, psd/regression)' \
        in capsys.readouterr().err


def test_absurd_calibration_exits_non_zero_and_writes_no_yaml(cosine, tmp_path, capsys):
    # Truth vectors shuffled against the readings: no model can explain them.
    ms = _cosine_set(3)
    ms = MeasurementSet('quadrant', ms.t, ms.sun[np.random.default_rng(0).permutation(
        len(ms))], ms.raw)
    data = tmp_path / 'shuffled.csv'
    write_measurements_csv(data, ms)
    out = tmp_path / 'bad.yaml'
    rc = cli.main(['fit', '--sensor', 'quadrant', '--data', str(data), '--out', str(out),
                   '--base-params', str(cosine.base), '--model', 'regression',
                   '--report', str(tmp_path / 'rep'), '--no-progress'])
    assert rc == 3
    assert 'calibration rejected' in capsys.readouterr().err
    assert not out.exists()
    assert json.loads((tmp_path / 'rep' / 'report.json').read_text())['absurd']


def test_node_message_path_decodes_the_regression_yaml_as_the_report(cosine):
    # The written YAML through the node's parameter and message path (Image 32FC1, as on the
    # 'raw' topic): the same held-out errors as the report (integer counts travel exactly).
    pytest.importorskip('rclpy')
    from sun_sensor_ros.calibration.common import error_stats
    from sun_sensor_ros.calibration.run import split_holdout
    from sun_sensor_ros.core.params import resolve_params
    from sun_sensor_ros.core.registry import get_kind
    from sun_sensor_ros.core.result import DecodeResult
    from sun_sensor_ros.io.measurements import read_measurements
    from sun_sensor_ros.io.params import load_params_file
    from pipeline_rows import run_path
    from sun_sensor_ros.pipeline.path import build_state, NODE_PARAMS, StampChecker
    ms = read_measurements(cosine.data)
    hold, _ = split_holdout(ms, 0.25, 'random', 0)
    kind = get_kind('quadrant')
    overrides = load_params_file(cosine.out, kind.node_name, namespace='/lab')
    values, unknown = resolve_params(kind.specs + NODE_PARAMS, overrides)
    assert unknown == [] and values['decoder.method'] == 'regression'
    state = build_state(kind, values)
    msgs = []
    for i, (a, b, c, d) in enumerate(ms.raw[hold]):
        data = np.array([[a, b], [d, c]], dtype='<f4').tobytes()
        msgs.append(SimpleNamespace(height=2, width=2, encoding='32FC1', is_bigendian=0,
                                    step=8, data=data, header=SimpleNamespace(
                                        stamp=SimpleNamespace(sec=1 + i, nanosec=0))))
    out = run_path(msgs, state, StampChecker())
    res = DecodeResult(np.array(out.vectors), np.array(out.flags, dtype=np.uint32),
                       np.zeros(len(msgs)))
    stats = error_stats(ms.subset(hold), res)
    assert stats.n_valid == cosine.report['holdout']['n_valid']
    assert stats.rms == pytest.approx(cosine.report['holdout']['rms'], rel=1e-12)


@pytest.mark.parametrize('lateral, form', [('duo', 'odd'), ('tetra', 'poly2d')])
def test_psd_turntable_grids_are_decoded_by_the_regression(lateral, form):
    # A PSD behind a pinhole, an inverting front end in volts, a +-20 deg turntable grid;
    # the tetra-lateral's pincushion distortion needs the 2-D polynomial's cross terms.
    from sun_sensor_ros.calibration.common import load_sensor_params
    from sun_sensor_ros.calibration.lab_sensors import grid_deg, psd_light
    from sun_sensor_ros.calibration.run import calibrate
    base, _ = load_sensor_params(None, 'quadrant', {
        'signal.polarity': [-1] * 4, 'signal.dark_offset_v': [3.0] * 4, 'signal.adc_bits': 0,
        'signal.noise_sigma_v': 0.0027, 'thresholds.sun_presence_v': 0.2})
    ms = lab_set(grid_deg(20.0, 0.5), lambda s: psd_light(s, lateral, 5.0, 2.5), 2.0,
                 (3.0,) * 4, (-1,) * 4, 0.0027, 0, 3.3, 3)
    res = calibrate(ms, base, holdout_fraction=0.25, seed=1, options={'model': 'regression'})
    assert res.values['regression.form'] == form
    assert res.holdout.rms < 0.2 and res.holdout.valid_fraction > 0.98
    noise = res.param('signal.noise_sigma_v')
    assert noise.value == pytest.approx(0.0027, rel=0.15)
