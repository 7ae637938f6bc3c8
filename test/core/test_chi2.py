# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The scipy-free chi-square tail and inverse against scipy's."""

import pytest
from scipy.stats import chi2

from sun_sensor_ros.core.chi2 import chi2_isf, chi2_sf


@pytest.mark.parametrize('dof', [1, 2, 3, 4, 5, 8, 13, 32])
@pytest.mark.parametrize('p', [0.5, 0.01, 1e-6, 1e-15])
def test_the_inverse_matches_scipy(dof, p):
    x = chi2_isf(p, dof)
    assert x == pytest.approx(chi2.isf(p, dof), rel=1e-9)
    assert chi2_sf(x, dof) == pytest.approx(p, rel=1e-8)


@pytest.mark.parametrize('dof', [1, 2, 7])
def test_the_tail_matches_scipy(dof):
    for x in (0.0, 0.3, 2.0, 10.0, 60.0):
        assert chi2_sf(x, dof) == pytest.approx(chi2.sf(x, dof), rel=1e-10, abs=1e-300)


@pytest.mark.parametrize('p, dof', [(0.0, 2), (1.0, 2), (0.5, 0), (0.5, 1.5)])
def test_bad_arguments_are_refused(p, dof):
    with pytest.raises(ValueError):
        chi2_isf(p, dof)
