# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Kinds of the same raw layout compete in a calibration; the winner's node decodes the YAML."""

import json
from types import SimpleNamespace

import pytest

from sun_sensor_ros.calibration.candidates import (as_kind, kind_base, look_alikes,
                                                   model_choices)
from sun_sensor_ros.calibration.common import (decode_set, error_stats, load_sensor_params,
                                               make_config)
from sun_sensor_ros.calibration.lab_sensors import grid_deg, lab_set, psd_light
from sun_sensor_ros.calibration.run import split_holdout
from sun_sensor_ros.cli import calibrate as cli
from sun_sensor_ros.core.errors import CalibrationError
from sun_sensor_ros.core.registry import get_kind
from sun_sensor_ros.io.measurements import read_measurements, write_measurements_csv
from sun_sensor_ros.io.params import load_params_file, write_params_file

QUADRANT, PSD, ARRAY = get_kind('quadrant'), get_kind('psd'), get_kind('array')
# An inverting front end in volts about a 3 V reference (the lab PSD of bench_models).
_BASE = {'signal.polarity': [-1] * 4, 'signal.dark_offset_v': [3.0] * 4,
         'signal.adc_bits': 0, 'signal.noise_sigma_v': 0.0027,
         'thresholds.sun_presence_v': 0.2}


def test_look_alikes_come_from_the_registry_by_layout():
    assert look_alikes(QUADRANT, (4,)) == [PSD]
    assert look_alikes(PSD, (4,)) == [QUADRANT]
    assert look_alikes(QUADRANT, (2, 4)) == []
    assert look_alikes(ARRAY, (2, 64)) == []


def test_default_candidates_fit_the_shared_regression_once():
    labels = [c.label for c in model_choices(QUADRANT, (4,))]
    assert labels == ['quadrant/physical', 'quadrant/regression', 'psd/physical']
    assert [c.label for c in model_choices(PSD, (4,))] == [
        'psd/physical', 'psd/regression', 'quadrant/physical']
    assert [c.label for c in model_choices(QUADRANT, (4,), 'psd/physical')] == [
        'psd/physical']
    assert [c.label for c in model_choices(QUADRANT, (4,), 'regression')] == [
        'quadrant/regression']
    assert [c.label for c in model_choices(QUADRANT, (4,), fit_given=True)] == ['quadrant']
    with pytest.raises(CalibrationError, match='psd/physical'):
        model_choices(QUADRANT, (4,), 'x/y')


def test_a_look_alike_takes_the_shared_front_end_and_its_own_geometry():
    base, _ = load_sensor_params(None, 'quadrant', dict(
        _BASE, **{'geometry.pinhole_height_mm': 2.0}))
    values = kind_base(PSD, QUADRANT, base)
    assert values['signal.polarity'] == [-1] * 4
    assert values['signal.dark_offset_v'] == [3.0] * 4
    default, _ = load_sensor_params(None, 'psd')
    # same name, another sensor's geometry: not carried over
    assert values['geometry.pinhole_height_mm'] == default['geometry.pinhole_height_mm']
    assert kind_base(QUADRANT, QUADRANT, base) == base


def _psd_data(tmp_path, lateral):
    ms = lab_set(grid_deg(20.0, 1.0), lambda s: psd_light(s, lateral, 5.0, 2.5, 0.3), 2.0,
                 (3.0,) * 4, (-1,) * 4, 0.0027, 0, 3.3, 5)
    data = tmp_path / f'psd_{lateral}.csv'
    write_measurements_csv(data, ms)
    base = tmp_path / 'base.yaml'
    write_params_file(base, QUADRANT.node_name, _BASE)
    return data, base


def _fit(tmp_path, data, base, *extra):
    out, rep = tmp_path / 'fitted.yaml', tmp_path / 'rep'
    rc = cli.main(['fit', '--sensor', 'quadrant', '--data', str(data), '--out', str(out),
                   '--base-params', str(base), '--report', str(rep), '--no-progress',
                   *extra])
    return SimpleNamespace(rc=rc, out=out,
                           report=json.loads((rep / 'report.json').read_text()))


def _yaml_holdout(out, data, kind):
    """Decode the written YAML with ``kind``'s node parameters and decoder: held-out stats."""
    ms = as_kind(read_measurements(data, sensor='quadrant'), kind)
    hold, _ = split_holdout(ms, 0.25, 'random', 0)
    values, unknown = load_sensor_params(out, kind.name)
    assert unknown == []
    return error_stats(ms, decode_set(ms, values, make_config(kind.name, values)), hold)


@pytest.mark.parametrize('lateral', ['duo', 'tetra'])
def test_psd_lab_data_as_quadrant_choose_no_worse_than_the_regression(tmp_path, capsys,
                                                                      lateral):
    data, base = _psd_data(tmp_path, lateral)
    fit = _fit(tmp_path, data, base)
    assert fit.rc == 0
    rows = {r['model']: r for r in fit.report['candidates']}
    assert set(rows) == {'quadrant/physical', 'quadrant/regression', 'psd/physical'}
    chosen = next(r for r in rows.values() if r['chosen'])
    assert chosen['model'] in ('psd/physical', 'quadrant/regression')
    assert chosen['holdout']['rms'] <= rows['quadrant/regression']['holdout']['rms']
    kind = get_kind(chosen['kind'])
    assert fit.report['sensor'] == kind.name and fit.report['data_sensor'] == 'quadrant'
    command = f'sun_sensor_node {kind.name} --ros-args --params-file {fit.out}'
    assert fit.report['node_command'] == command
    assert f"model '{chosen['model']}' chosen" in fit.report['choice']
    stdout = capsys.readouterr().out
    assert f'decoded by: {command}' in stdout and fit.report['choice'] in stdout
    assert load_params_file(fit.out, kind.node_name)     # the winning kind's parameter file
    stats = _yaml_holdout(fit.out, data, kind)
    assert stats.rms == fit.report['holdout']['rms']
    assert stats.n_valid == fit.report['holdout']['n_valid']


def test_forced_psd_model_writes_a_psd_file_decoded_bit_for_bit(tmp_path, capsys):
    data, base = _psd_data(tmp_path, 'tetra')
    fit = _fit(tmp_path, data, base, '--model', 'psd/physical')
    assert fit.rc == 0
    assert fit.report['sensor'] == 'psd' and fit.report['candidates'] == []
    assert fit.report['values']['decoder.method'] == 'ratio'
    assert fit.report['node_command'].startswith('sun_sensor_node psd --ros-args')
    assert 'sun_sensor_node psd --ros-args' in capsys.readouterr().out
    stats = _yaml_holdout(fit.out, data, PSD)
    assert stats.rms == fit.report['holdout']['rms']
    assert stats.n_valid == fit.report['holdout']['n_valid']
    assert stats.rms < 0.5


def test_forced_psd_model_on_horyu_data_runs_and_reports(tmp_path, capsys):
    from sun_sensor_ros.calibration.simdata import make_directions, simulate_set
    values, _ = load_sensor_params(None, 'quadrant')
    ms = simulate_set('quadrant', make_directions('grid', 4.5, 0.5, seed=2), values, {},
                      seed=2)
    data = tmp_path / 'horyu.csv'
    write_measurements_csv(data, ms)
    out, rep = tmp_path / 'psd.yaml', tmp_path / 'rep'
    rc = cli.main(['fit', '--sensor', 'quadrant', '--data', str(data), '--out', str(out),
                   '--model', 'psd/physical', '--report', str(rep), '--no-progress'])
    captured = capsys.readouterr()
    text = captured.out
    report = json.loads((rep / 'report.json').read_text())
    # The PSD's ratio decoder does not describe a quadrant behind a pinhole (it decodes
    # about half the samples, 2.5 deg RMS): fitted, scored, reported, rejected as absurd.
    assert rc == 3 and not out.exists()
    assert report['sensor'] == 'psd' and report['holdout']['n'] > 0
    assert report['absurd'] and 'psd calibration' in text
    assert 'calibration rejected' in captured.err


def test_unknown_kind_model_exits_2_naming_the_choices(tmp_path, capsys):
    data, base = _psd_data(tmp_path, 'duo')
    rc = cli.main(['fit', '--sensor', 'quadrant', '--data', str(data), '--out',
                   str(tmp_path / 'x.yaml'), '--model', 'x/y', '--no-progress'])
    assert rc == 2
    err = capsys.readouterr().err
    assert "model 'x/y' is not one of the quadrant models: physical, regression" in err
    assert 'quadrant/physical, quadrant/regression, psd/physical, psd/regression' in err
    assert not (tmp_path / 'x.yaml').exists()
