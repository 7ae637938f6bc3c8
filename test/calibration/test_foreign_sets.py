# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The practice sets of sensors that are not ours, fitted with no flag (issue 21).

``../shared/foreign`` (or ``$FOREIGN_SETS``) holds train and test CSV of foreign parts and
an anchor per set (the held-out RMS an engineer who knows the front end reaches with a
2-D polynomial). ``fit --sensor quadrant --data TRAIN --out Y`` alone must give a YAML
whose decoding of the test set (another lamp intensity) is within 1.15x of the anchor with
at least 95 % valid; the test is skipped, with the reason, where the sets are absent.
"""

import json
import os
from pathlib import Path

import numpy as np
import pytest

from sun_sensor_ros.calibration.common import decode_set, sample_errors
from sun_sensor_ros.cli import calibrate as cli
from sun_sensor_ros.io.measurements import read_measurements
from sun_sensor_ros.io.params import load_params_file

SETS = Path(os.environ.get('FOREIGN_SETS', Path(__file__).resolve().parents[3] / 'shared'
                           / 'foreign'))
RATIO, VALID = 1.15, 0.95


def _anchors():
    path = SETS / 'anchors.json'
    return json.loads(path.read_text()) if path.is_file() else {}


@pytest.mark.parametrize('name', sorted(_anchors()) or [pytest.param(
    'none', marks=pytest.mark.skip(reason=f'no foreign practice sets in {SETS}'))])
def test_no_flag_fit_meets_the_anchor(name, tmp_path):
    anchor = _anchors()[name]['anchor_rms_deg']
    out, rep = tmp_path / f'{name}.yaml', tmp_path / 'report'
    rc = cli.main(['fit', '--sensor', 'quadrant', '--data', str(SETS / f'{name}_train.csv'),
                   '--out', str(out), '--report', str(rep), '--no-progress'])
    assert rc == 0
    report = json.loads((rep / 'report.json').read_text())
    assert report['front_end']['inferred']          # nothing was stated: all read
    test = read_measurements(SETS / f'{name}_test.csv')
    values = cli.evaluate(str(out), test)['stats']
    assert values['valid_fraction'] >= VALID
    assert values['rms'] <= RATIO * anchor, (values['rms'], anchor)
    # the YAML's values decode the set as evaluate did (the node's parameters)
    from sun_sensor_ros.core.params import resolve_params
    from sun_sensor_ros.core.registry import get_kind
    kind = get_kind(report['sensor'])
    resolved, unknown = resolve_params(kind.specs, load_params_file(out, kind.node_name))
    assert unknown == []
    res = decode_set(test, resolved)
    err = sample_errors(test, res)['err_deg'][res.valid]
    assert float(np.sqrt(np.mean(err ** 2))) == pytest.approx(values['rms'], rel=1e-9)
