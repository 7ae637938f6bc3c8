# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""``sun_sensor_gap`` on a truthless set (body rates, no sun vectors), and its bad input."""

import json
from pathlib import Path

import numpy as np
import pytest

from sun_sensor_ros.cli.gap import main
from sun_sensor_ros.core.params import MOUNTING_RPY_DEG
from sun_sensor_ros.core.rates import mounting_matrix, RATE_COLUMNS
from sun_sensor_ros.gap.truthless_validate import simulate_spin
from sun_sensor_ros.gap.validate import default_values
from sun_sensor_ros.io.measurements import read_measurements, write_measurements_csv

ROOT = Path(__file__).resolve().parents[2]
QYAML = ROOT / 'config' / 'horyu4_quadrant.yaml'
FAST = ['--effects', 'dark_offset,albedo', '--no-plots']


@pytest.fixture(scope='module')
def tl_csv(tmp_path_factory):
    ms, _, _, _ = simulate_spin('quadrant', default_values('quadrant'), ['dark_offset'], 360,
                                np.random.default_rng(8), varying=True)
    path = tmp_path_factory.mktemp('tl') / 'spin.csv'
    write_measurements_csv(path, ms)
    return path


def test_truthless_set_is_detected_and_diagnosed(tmp_path, tl_csv, capsys):
    out = tmp_path / 'report'
    rc = main(['--params', str(QYAML), '--data', str(tl_csv), '--report', str(out)] + FAST)
    assert rc == 0
    doc = json.loads((out / 'report.json').read_text())
    assert doc['verdict'] == 'gap explained by dark_offset'
    assert doc['truthless']['n_segments'] == 3
    assert 'truthless set' in (out / 'report.md').read_text()
    assert 'mode: truthless' in capsys.readouterr().out


def test_body_rates_without_a_mounting_rotation_are_refused(tmp_path, tl_csv, capsys):
    rc = main(['--params', str(QYAML), '--data', str(tl_csv), '--report', str(tmp_path / 'r'),
               '--rates-frame', 'body'] + FAST)
    assert rc == 2
    err = capsys.readouterr().err
    assert MOUNTING_RPY_DEG in err and 'body-frame rates' in err
    assert not (tmp_path / 'r').exists()


def test_body_rates_with_the_mounting_of_the_yaml_give_the_sensor_frame_verdict(tmp_path,
                                                                                tl_csv):
    rpy = [-35.0, 80.0, 10.0]
    ms = read_measurements(tl_csv)
    w_body = ms.rates_rad_s() @ mounting_matrix(rpy).T
    for j, c in enumerate(RATE_COLUMNS):
        ms.extra[c] = w_body[:, j].copy()
    body_csv = tmp_path / 'spin_body.csv'
    write_measurements_csv(body_csv, ms)
    yaml_path = tmp_path / 'mounted.yaml'
    # The shipped file with the mounting added under the node's parameters.
    yaml_path.write_text(QYAML.read_text() + f'    mounting:\n      rpy_deg: {rpy}\n')
    out = tmp_path / 'report'
    rc = main(['--params', str(yaml_path), '--data', str(body_csv), '--report', str(out),
               '--rates-frame', 'body', '--quiet'] + FAST)
    assert rc == 0
    doc = json.loads((out / 'report.json').read_text())
    assert doc['verdict'] == 'gap explained by dark_offset'
    assert doc['truthless']['rates_frame'] == 'body'
    assert doc['truthless']['mounting_rpy_deg'] == rpy


def test_truth_sigma_on_a_truthless_set_is_refused(tmp_path, tl_csv, capsys):
    rc = main(['--params', str(QYAML), '--data', str(tl_csv), '--report', str(tmp_path / 'r'),
               '--truth-sigma-deg', '0.1'] + FAST)
    assert rc == 2
    assert 'truthless' in capsys.readouterr().err


def test_validate_truthless_run_counts_are_checked(capsys):
    assert main(['validate', '--truthless', '--clean-runs', '-1', '--quiet']) == 2
    assert '--clean-runs' in capsys.readouterr().err
    assert main(['validate', '--truthless', '--runs', '0', '--quiet']) == 2
    assert '--runs' in capsys.readouterr().err


def test_validate_truthless_writes_the_summary_per_kind_and_checks_its_bars(tmp_path):
    # Effect-free runs alone: only the no-gap bar is checked, and met (exit 0 with --check).
    out = tmp_path / 'summary.json'
    assert main(['validate', '--truthless', '--sensor', 'psd', '--runs', '0',
                 '--clean-runs', '2', '--samples', '300', '--quiet', '--json', str(out),
                 '--check']) == 0
    doc = json.loads(out.read_text())
    assert list(doc) == ['psd'] and doc['psd']['bars_met'] == {'no_gap_on_clean': True}
    assert doc['psd']['n_clean'] == 2
