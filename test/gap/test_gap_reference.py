# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Diagnosis with references that are not truth (``sun_sigma_deg``, errors in variables)."""

import json
from pathlib import Path

import numpy as np
import pytest

from sun_sensor_ros.cli.gap import main
from sun_sensor_ros.core.reference import SIGMA_COLUMN
from sun_sensor_ros.gap.diagnose import diagnose
from sun_sensor_ros.gap.validate import default_values, run_case, simulate_case
from sun_sensor_ros.io.measurements import read_measurements, write_measurements_csv

QYAML = Path(__file__).resolve().parents[2] / 'config' / 'horyu4_quadrant.yaml'
SUBSET = ['dark_offset', 'pinhole_offset', 'albedo', 'rotation_about_boresight']


@pytest.fixture(scope='module')
def qvalues():
    return default_values('quadrant')


def test_effect_free_data_with_a_noisy_reference_has_no_gap_when_stated(qvalues):
    stated = run_case('quadrant', qvalues, [], 800, seed=41, effect_names=SUBSET,
                      ref_sigma_deg=0.1)
    assert stated['verdict'] == 'no significant gap'
    # The same references taken as truth: the reference error passes for a gap.
    unstated = run_case('quadrant', qvalues, [], 800, seed=41, effect_names=SUBSET,
                        ref_sigma_deg=0.1, state_reference=False)
    assert unstated['verdict'] != 'no significant gap'


def test_an_effect_is_identified_with_a_noisy_reference(qvalues):
    r = run_case('quadrant', qvalues, ['pinhole_offset'], 800, seed=42, effect_names=SUBSET,
                 ref_sigma_deg=0.1)
    assert r['predicted'] == 'pinhole_offset' and r['selected'] == ['pinhole_offset']
    assert r['shrink_pct'] >= 0.9 * r['oracle_shrink_pct']


def test_the_noise_is_not_inflated_by_the_reference_error(qvalues):
    ms, truth, _ = simulate_case('quadrant', qvalues, [], 800, np.random.default_rng(43),
                                 ref_sigma_deg=0.1)
    rep = diagnose(ms, qvalues, seed=43, localise_gap=False, effect_names=['albedo'])
    noise = rep['noise']
    assert noise['used'] == pytest.approx(truth.noise_sigma_v, rel=0.2)
    assert noise['reference_sigma_deg_median'] == pytest.approx(0.1)
    assert noise['reference_rms_v'] > 2 * truth.noise_sigma_v
    assert rep['reference']['stated'] and rep['reference']['weighed']
    ms.extra.pop(SIGMA_COLUMN)
    plain = diagnose(ms, qvalues, seed=43, localise_gap=False, effect_names=['albedo'])
    assert plain['noise']['used'] > 1.5 * truth.noise_sigma_v
    assert not plain['reference']['stated']


def test_csv_column_and_whole_set_option(tmp_path, qvalues):
    ms, _, _ = simulate_case('quadrant', qvalues, [], 400, np.random.default_rng(44),
                             ref_sigma_deg=0.1)
    path = tmp_path / 'orbit.csv'
    write_measurements_csv(path, ms)
    back = read_measurements(path)
    assert back.extra[SIGMA_COLUMN] == pytest.approx(np.full(400, 0.1))
    out = tmp_path / 'report'
    rc = main(['--params', str(QYAML), '--data', str(path), '--report', str(out),
               '--effects', 'albedo', '--no-plots', '--quiet'])
    assert rc == 0
    doc = json.loads((out / 'report.json').read_text())
    assert doc['noise']['reference_sigma_deg_median'] == pytest.approx(0.1)
    # The option replaces the column for the whole set.
    rc = main(['--params', str(QYAML), '--data', str(path), '--report', str(out),
               '--effects', 'albedo', '--no-plots', '--quiet', '--truth-sigma-deg', '0.2'])
    assert rc == 0
    doc = json.loads((out / 'report.json').read_text())
    assert doc['noise']['reference_sigma_deg_median'] == pytest.approx(0.2)


def test_a_bad_sigma_is_named(tmp_path, qvalues, capsys):
    ms, _, _ = simulate_case('quadrant', qvalues, [], 200, np.random.default_rng(45),
                             ref_sigma_deg=0.1)
    ms.extra[SIGMA_COLUMN][7] = -0.1
    path = tmp_path / 'bad.csv'
    write_measurements_csv(path, ms)
    out = tmp_path / 'report'
    rc = main(['--params', str(QYAML), '--data', str(path), '--report', str(out),
               '--effects', 'albedo', '--no-plots', '--quiet'])
    assert rc == 2
    assert "'sun_sigma_deg', row 7" in capsys.readouterr().err
    assert not out.exists()


def test_the_array_integrates_a_stated_reference_error_out():
    # Effect-free 1-bit codes with a 0.1 deg reference error, stated: the diagnosis weighs
    # it (each frame's likelihood integrated over the error) and finds no gap.
    avalues = default_values('array')
    ms, _, _ = simulate_case('array', avalues, [], 600, np.random.default_rng(46),
                             ref_sigma_deg=0.1)
    rep = diagnose(ms, avalues, seed=46, localise_gap=False,
                   effect_names=['stray_light', 'threshold_offset'])
    assert rep['verdict'] == 'no significant gap'
    assert rep['reference']['weighed'] and 'integrated out' in rep['reference']['note']
    assert rep['noise']['reference_sigma_deg_median'] == pytest.approx(0.1)
