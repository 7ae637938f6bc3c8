# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""sun_sensor_calibrate end to end: simulate -> fit -> YAML the node loads -> evaluate."""

import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from sun_sensor_ros.calibration.common import error_stats
from sun_sensor_ros.calibration.run import split_holdout
from sun_sensor_ros.cli import calibrate as cli, simulate as sim_cli
from sun_sensor_ros.core.params import resolve_params
from sun_sensor_ros.core.quadrant import decode_quadrant, QUADRANT_PARAMS, QuadrantConfig
from sun_sensor_ros.core.registry import get_kind
from sun_sensor_ros.core.result import DecodeResult
from sun_sensor_ros.io.measurements import read_measurements
from sun_sensor_ros.io.params import load_params_file, write_params_file


@pytest.fixture(scope='module')
def work(tmp_path_factory):
    d = tmp_path_factory.mktemp('calib')
    base = d / 'base.yaml'
    # A point source keeps the simulator and the forward decoder fast in the suite.
    write_params_file(base, 'quadrant_sun_sensor', {'geometry.source_diameter_deg': 0.0})
    data = d / 'grid.csv'
    rc = sim_cli.main(['--sensor', 'quadrant', '--out', str(data), '--params', str(base),
                       '--mode', 'grid', '--range-deg', '4.5', '--step-deg', '0.4',
                       '--jitter', '--seed', '5', '--effect', 'noise_sigma_v=0.0066',
                       '--effect', 'adc_bits=12', '--effect', 'channel_gain=1,1.03,0.98,1',
                       '--effect', 'pinhole_offset_mm=0.02,-0.01'])
    assert rc == 0
    out = d / 'fitted.yaml'
    rep = d / 'report'
    rc = cli.main(['fit', '--sensor', 'quadrant', '--data', str(data), '--out', str(out),
                   '--base-params', str(base), '--holdout', '0.3', '--seed', '2',
                   '--report', str(rep), '--no-progress'])
    assert rc == 0
    return SimpleNamespace(dir=d, base=base, data=data, out=out, report=rep)


def test_yaml_loads_through_node_parameter_path(work):
    text = work.out.read_text()
    assert '/**/quadrant_sun_sensor:' in text and 'ros__parameters:' in text
    overrides = load_params_file(work.out, 'quadrant_sun_sensor', namespace='/any/ns')
    values, unknown = resolve_params(get_kind('quadrant').specs, overrides)  # as the node does
    assert unknown == []
    cfg = QuadrantConfig.from_params(values)
    assert cfg.calibration_status == 'fitted'
    assert abs(cfg.channel_gain[1] - 1.03) < 0.01
    assert abs(cfg.pinhole_offset_x_mm - 0.02) < 0.005


def test_node_reproduces_held_out_accuracy(work):
    """Decode the held-out samples through the node's message path with the written YAML."""
    report = json.loads((work.report / 'report.json').read_text())
    ms = read_measurements(work.data)
    hold, _ = split_holdout(ms, 0.3, 'random', 2)
    overrides = load_params_file(work.out, 'quadrant_sun_sensor')
    values, _ = resolve_params(QUADRANT_PARAMS, overrides)
    # Core path (what the node's decoder runs) ...
    core = decode_quadrant(ms.raw, QuadrantConfig.from_params(values))
    stats = error_stats(ms, core, hold)
    assert stats.rms == pytest.approx(report['holdout']['rms'], rel=1e-9)
    assert stats.n_valid == report['holdout']['n_valid']
    # ... and the node's own message path (Image in 32FC1, as on the 'raw' topic).
    pytest.importorskip('rclpy')
    from sun_sensor_ros.core.registry import get_kind
    from pipeline_rows import run_path
    from sun_sensor_ros.pipeline.path import build_state, NODE_PARAMS, StampChecker
    kind = get_kind('quadrant')
    node_values, _ = resolve_params(kind.specs + NODE_PARAMS, overrides)
    state = build_state(kind, node_values)
    msgs = []
    for i, (a, b, c, d) in enumerate(ms.raw[hold]):
        data = np.array([[a, b], [d, c]], dtype='<f4').tobytes()
        msgs.append(SimpleNamespace(height=2, width=2, encoding='32FC1', is_bigendian=0,
                                    step=8, data=data, header=SimpleNamespace(
                                        stamp=SimpleNamespace(sec=1 + i, nanosec=0))))
    out = run_path(msgs, state, StampChecker())
    vec = np.array(out.vectors)
    flags = np.array(out.flags, dtype=np.uint32)
    node_res = DecodeResult(vec, flags, np.zeros(len(vec)))
    node_stats = error_stats(ms.subset(hold), node_res)
    # float32 transport: agreement to far below the error itself.
    assert node_stats.rms == pytest.approx(report['holdout']['rms'], abs=2e-4)
    assert node_stats.n_valid == report['holdout']['n_valid']


def test_report_outputs(work):
    report = json.loads((work.report / 'report.json').read_text())
    assert report['coverage_factor'] == 2.0
    names = {p['name'] for p in report['parameters']}
    assert {'calibration.poly_x[0]', 'signal.channel_gain[1]', 'saturation.u_max_v'} <= names
    assert report['split'].startswith('random 30% held out')
    assert report['holdout']['rms'] < 0.1
    png = work.report / 'residuals_vs_angle.png'
    assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    assert '+-2 sigma' in (work.report / 'report.md').read_text()


def test_evaluate_outputs(work, capsys):
    csv_out = work.dir / 'per_sample.csv'
    js = work.dir / 'summary.json'
    rc = cli.main(['evaluate', '--params', str(work.out), '--data', str(work.data),
                   '--out-csv', str(csv_out), '--out-json', str(js)])
    assert rc == 0
    out = capsys.readouterr().out
    assert 'valid fraction' in out and 'total' in out
    summary = json.loads(js.read_text())
    lines = csv_out.read_text().splitlines()
    assert lines[0].startswith('t,sun_x,sun_y,sun_z,vec_x,vec_y,vec_z,valid,flags,flag_names')
    assert len(lines) == summary['n'] + 1
    s = summary['stats']
    assert 0.9 < s['valid_fraction'] <= 1.0 and s['rms'] < 0.1
    errs = np.array([float(r.split(',')[13]) for r in lines[1:] if r.split(',')[13]])
    assert np.sqrt(np.mean(errs ** 2)) == pytest.approx(s['rms'], rel=1e-6)


def _fit(work, data, out, *extra):
    return cli.main(['fit', '--sensor', 'quadrant', '--data', str(data), '--out', str(out),
                     '--base-params', str(work.base), '--no-progress', *extra])


def test_bad_csv_names_column_and_writes_nothing(work, tmp_path, capsys):
    bad = tmp_path / 'bad.csv'
    text = work.data.read_text().replace(',C,', ',c,', 1)
    bad.write_text(text)
    out = tmp_path / 'never.yaml'
    assert _fit(work, bad, out) == 2
    err = capsys.readouterr().err
    assert "missing column(s) 'C'" in err and "found 'c'" in err
    assert not out.exists()


def test_nan_row_and_non_unit_truth(work, tmp_path, capsys):
    lines = work.data.read_text().splitlines()
    hdr = next(i for i, ln in enumerate(lines) if ln.startswith('t,'))
    nan_lines = list(lines)
    cells = nan_lines[hdr + 4].split(',')
    cells[5] = 'nan'
    nan_lines[hdr + 4] = ','.join(cells)
    p = tmp_path / 'nan.csv'
    p.write_text('\n'.join(nan_lines) + '\n')
    assert _fit(work, p, tmp_path / 'a.yaml') == 2
    assert 'row 3' in capsys.readouterr().err
    unit_lines = list(lines)
    cells = unit_lines[hdr + 2].split(',')
    cells[3] = str(float(cells[3]) * 1.01)
    unit_lines[hdr + 2] = ','.join(cells)
    p2 = tmp_path / 'unit.csv'
    p2.write_text('\n'.join(unit_lines) + '\n')
    assert _fit(work, p2, tmp_path / 'b.yaml') == 2
    assert 'not a unit vector' in capsys.readouterr().err
    assert not (tmp_path / 'a.yaml').exists() and not (tmp_path / 'b.yaml').exists()


def test_too_few_and_one_angle(work, tmp_path, capsys):
    lines = work.data.read_text().splitlines()
    hdr = next(i for i, ln in enumerate(lines) if ln.startswith('t,'))
    few = tmp_path / 'few.csv'
    few.write_text('\n'.join(lines[:hdr + 11]) + '\n')
    assert _fit(work, few, tmp_path / 'few.yaml') == 2
    assert 'too few samples: 10' in capsys.readouterr().err
    one = tmp_path / 'one.csv'
    assert sim_cli.main(['--sensor', 'quadrant', '--out', str(one), '--params',
                         str(work.base), '--mode', 'sweep_x', '--range-deg', '0.01',
                         '--step-deg', '0.0001', '--effect', 'noise_sigma_v=0.0066',
                         '--seed', '1']) == 0
    assert _fit(work, one, tmp_path / 'one.yaml') == 2
    err = capsys.readouterr().err
    assert 'calibration.poly_x' in err and 'one angle' in err
    assert not (tmp_path / 'one.yaml').exists()


def test_interrupted_write_keeps_old_yaml(work, tmp_path, monkeypatch):
    out = tmp_path / 'keep.yaml'
    out.write_text('old: content\n')
    import sun_sensor_ros.io.params as params_mod
    from sun_sensor_ros.io.atomic import atomic_path

    def boom(path, text):
        with atomic_path(path) as tmp:
            Path(tmp).write_text(text[:20])  # half written, then the disk fills up
            raise OSError('No space left on device')
    monkeypatch.setattr(params_mod, 'atomic_write_text', boom)
    with pytest.raises(OSError, match='No space'):
        _fit(work, work.data, out, '--holdout', '0')
    assert out.read_text() == 'old: content\n'
    assert [p.name for p in tmp_path.iterdir()] == ['keep.yaml']


def test_base_params_without_node_entry(work, tmp_path, capsys):
    other = tmp_path / 'other.yaml'
    write_params_file(other, 'array_sun_sensor', {})
    assert _fit(work, work.data, tmp_path / 'x.yaml', '--base-params', str(other)) == 2
    assert "no entry for node 'quadrant_sun_sensor'" in capsys.readouterr().err


def test_array_fit_cli(tmp_path):
    data = tmp_path / 'arr.csv'
    assert sim_cli.main(['--sensor', 'array', '--out', str(data), '--mode', 'grid',
                         '--range-deg', '45', '--step-deg', '5', '--jitter', '--seed', '3',
                         '--effect', 'mask_offset_mm=0.01,0', '--effect',
                         'dead_pixels_x=50']) == 0
    out = tmp_path / 'arr.yaml'
    assert cli.main(['fit', '--sensor', 'array', '--data', str(data), '--out', str(out),
                     '--no-progress']) == 0
    from sun_sensor_ros.core.array import ArrayConfig
    values, unknown = resolve_params(get_kind('array').specs,
                                     load_params_file(out, 'array_sun_sensor'))
    cfg = ArrayConfig.from_params(values)
    assert unknown == [] and cfg.dead_pixels_x == (50,)
    assert abs(cfg.x.mask_offset_mm - 0.01) < 0.01


def _array_csv(tmp_path, name, *args):
    data = tmp_path / name
    assert sim_cli.main(['--sensor', 'array', '--out', str(data), '--seed', '4'] + list(args)) == 0
    return data


def test_array_fit_on_8bit_data_with_the_shipped_yaml(tmp_path, capsys):
    from sun_sensor_ros.core.array import ARRAY_PARAMS, ArrayConfig
    from sun_sensor_ros.launching import config_file
    data = _array_csv(tmp_path, 'arr8.csv', '--mode', 'grid', '--range-deg', '40',
                      '--step-deg', '5', '--jitter', '--effect', 'readout_bits=8')
    assert int(read_measurements(data).raw[:, 0].max()) > 128
    out = tmp_path / 'arr8.yaml'
    rc = cli.main(['fit', '--sensor', 'array', '--data', str(data), '--out', str(out),
                   '--base-params', str(config_file('descent_array.yaml')), '--no-progress'])
    text = capsys.readouterr().out
    assert rc == 0
    assert 'note: readout.bits: the codes reach' in text and 'readout.bits 8' in text
    values, _ = resolve_params(ARRAY_PARAMS, load_params_file(out, 'array_sun_sensor'))
    cfg = ArrayConfig.from_params(values)
    assert cfg.readout_bits == 8 and 0.3 < cfg.threshold < 0.7
    train = next(ln for ln in text.splitlines() if ln.startswith('training:'))
    assert train.startswith('training: RMS 0.00') and '(100.0%)' in train, train


def test_shuffled_array_set_is_decoded_sample_by_sample(tmp_path, capsys):
    # a serpentine grid with its rows shuffled (times kept increasing): the decoder's jump
    # rejection would take most samples for outliers; the tools decode each on its own
    data = _array_csv(tmp_path, 'grid.csv', '--mode', 'grid', '--range-deg', '30',
                      '--step-deg', '3')
    lines = data.read_text().splitlines()
    head = [ln for ln in lines if ln.startswith('#')] + [lines[sum(
        ln.startswith('#') for ln in lines)]]
    rows = lines[len(head):]
    order = np.random.default_rng(1).permutation(len(rows))
    shuffled = tmp_path / 'shuffled.csv'
    shuffled.write_text('\n'.join(head + [','.join([str(k * 0.01)] + rows[i].split(',')[1:])
                                          for k, i in enumerate(order)]) + '\n')
    out = tmp_path / 'arr.yaml'
    assert cli.main(['fit', '--sensor', 'array', '--data', str(shuffled), '--out', str(out),
                     '--report', str(tmp_path / 'rep'), '--no-progress']) == 0
    text = capsys.readouterr().out
    for part in ('training', 'held out'):
        line = next(ln for ln in text.splitlines() if ln.startswith(part + ':'))
        assert line.endswith('decoded sample by sample (the truth moves' + line.split(
            '(the truth moves')[1]) and '(100.0%)' in line, line
    report = json.loads((tmp_path / 'rep' / 'report.json').read_text())
    assert report['decoding'].startswith('decoded sample by sample')
    assert report['train']['valid_fraction'] == 1.0
    summary_json = tmp_path / 's.json'
    assert cli.main(['evaluate', '--params', str(out), '--data', str(shuffled),
                     '--out-json', str(summary_json)]) == 0
    text = capsys.readouterr().out
    assert 'decoded sample by sample' in text.splitlines()[0]
    assert 'valid fraction: 1.0000' in text and 'OUTLIER_REJECTED' not in text
    assert json.loads(summary_json.read_text())['decoding'].startswith('decoded sample')
    # the same grid in its own order is a time series, and decodes as well
    assert cli.main(['evaluate', '--params', str(out), '--data', str(data)]) == 0
    text = capsys.readouterr().out
    assert 'decoded as a time series (jump rejection on)' in text
    assert 'valid fraction: 1.0000' in text


def test_default_fit_is_never_worse_held_out_than_the_regression(work):
    report = json.loads((work.report / 'report.json').read_text())
    rows = {r['model']: r for r in report['candidates']}
    # the PSD kind reads the same four columns, so its physical model competes too
    assert set(rows) == {'quadrant/physical', 'quadrant/regression', 'psd/physical'}
    chosen = next(r for r in rows.values() if r['chosen'])
    assert report['holdout']['rms'] == chosen['holdout']['rms']
    # the choice compares the classes on the samples both decode, among those that pass the
    # out-of-field check (the regression extrapolates on suns beyond the +-5 deg sweep)
    reg = rows['quadrant/regression']
    if reg['outside'] is not None and not reg['outside']['ok']:
        assert reg['common_rms'] is None and reg['outside']['n_wrong'] > 0
        assert 'quadrant/regression (decodes suns outside the field wrongly' in report['choice']
    else:
        assert chosen['common_rms'] <= reg['common_rms']
    assert chosen['outside']['ok']
    # On its own simulator the physical model is the better class.
    assert chosen['model'] == 'quadrant/physical' and chosen['kind'] == 'quadrant'
    assert report['sensor'] == report['data_sensor'] == 'quadrant'
    assert report['node_command'].startswith('sun_sensor_node quadrant --ros-args --params-file')
