# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""A sensor's two topics joined by stamp; the fused status fields."""

import numpy as np

from sun_sensor_ros.core.fusion import FusionConfig, FusionCore
from sun_sensor_ros.core.fusion.report import fused_status, SamplePairs


def test_vector_and_status_pair_by_stamp_in_either_order():
    pairs = SamplePairs()
    assert pairs.vector('css', 5, (0.0, 0.0, 1.0)) is None
    assert pairs.status('css', 6, {'sigma_deg': '0.5', 'flag_names': ''}) is None
    name, stamp, vec, sigma, no_sun = pairs.status('css', 5, {'sigma_deg': '0.5'})
    assert (name, stamp, sigma, no_sun) == ('css', 5, 0.5, False)
    np.testing.assert_array_equal(vec, [0.0, 0.0, 1.0])
    got = pairs.vector('css', 6, (np.nan, np.nan, np.nan))
    assert got[3] == 0.5
    dark = pairs.status('css', 7, {'sigma_deg': 'nan', 'flag_names': 'NO_SUN,NOT_CALIBRATED'})
    assert dark is None
    assert pairs.vector('css', 7, (np.nan,) * 3)[4] is True
    assert pairs.status('q', 8, {'sigma_deg': 'x'}) is None     # unreadable sigma: NaN
    assert np.isnan(pairs.vector('q', 8, (1.0, 0.0, 0.0))[3])
    for k in range(100):                      # halves that never pair are dropped
        pairs.vector('css', 1000 + k, (0.0, 0.0, 1.0))
    assert pairs.dropped == 100 - 64


def test_fused_status_names_every_field():
    core = FusionCore(FusionConfig.from_params({'sensors': ['a', 'b']}))
    core.add_sample('a', 0, np.array([0.0, 0.0, 1.0]), 1.0)
    core.add_sample('b', 0, np.array([0.0, 0.001, 1.0]), 1.0)
    level, message, values = fused_status(core.fuse(0))
    keys = [k for k, _ in values]
    assert level == 0 and message == 'ok'
    assert keys[:6] == ['state', 'sigma_deg', 'contributors', 'excluded', 'suspects',
                        'propagated']
    assert {'residual_deg.a', 'residual_deg.b', 'covariance_rad2'} <= set(keys)
    assert dict(values)['contributors'] == 'a,b'
    assert len(dict(values)['covariance_rad2'].split()) == 9
