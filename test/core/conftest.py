# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The check every decoder's ``sigma_deg`` is held to: it states the errors it comes with.

What ``sigma_deg`` means (read from the kernels): the total 1-sigma of the angle between
the decoded and the true sun vector, the square root of the trace of the 2x2 covariance of
the direction's error in the tangent plane (quadrant and PSD ``angle_sigma``: ``C_xx +
C_yy`` minus the radial part, over ``|v|^2``; the array: the per-axis sigmas through the
direction's Jacobian; the regression: the per-axis variances summed). For a zero-mean 2-D
error ``e`` of covariance ``C``, ``E |e|^2 = trace C = sigma^2`` whatever its shape and
distribution (Gaussian noise or the uniform error of a 1-bit interval), so the normalised
error ``z = err / sigma`` has ``E z^2 = 1``: the expected RMS of z is 1. (For an isotropic
Gaussian error the median of z is ``sqrt(ln 2)`` = 0.83; the RMS holds for every shape.)

The band: ``|RMS z - 1| <= 0.1`` over all valid samples and in each third of them by the
sun's angle off the boresight (centre, middle, edge), so a sigma right only on average
fails too. Statistics alone spread the RMS of z by about ``1 / (2 sqrt(n))`` (``var z^2 = 1``
for a Gaussian error), 0.013 for the 1,500 samples a part holds at least; the rest of the
band is the first-order propagation. A sigma scaled by 2 (or 0.5) moves the RMS of z to
0.5 (or 2), far outside.
"""

from typing import Callable, List, Tuple

import numpy as np
import pytest

from sun_sensor_ros.core.frames import angular_error_deg

#: Allowed |RMS z - 1|, overall and in each part of the field.
Z_BAND = 0.1
#: Fewest valid samples in each part (centre, middle, edge).
MIN_PER_PART = 1500
_PARTS = ('centre', 'middle', 'edge')


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


def sigma_z(vector: np.ndarray, sigma_deg: np.ndarray, valid: np.ndarray, sun: np.ndarray
            ) -> Tuple[float, List[Tuple[str, float, float, int]]]:
    """Return (RMS z over the valid samples, [(part, off-axis deg up to, RMS z, n)])."""
    err = angular_error_deg(vector[valid], sun[valid])
    z = err / sigma_deg[valid]
    off_deg = angular_error_deg(sun[valid], np.array([0.0, 0.0, 1.0]))
    edges = np.quantile(off_deg, np.linspace(0.0, 1.0, len(_PARTS) + 1))
    part = np.clip(np.searchsorted(edges, off_deg, side='right') - 1, 0, len(_PARTS) - 1)
    return _rms(z), [(name, float(edges[k + 1]), _rms(z[part == k]), int((part == k).sum()))
                     for k, name in enumerate(_PARTS)]


def check_sigma(vector: np.ndarray, sigma_deg: np.ndarray, valid: np.ndarray,
                sun: np.ndarray) -> str:
    """Assert that ``sigma_deg`` states the errors of the valid samples; return a summary.

    RMS z within :data:`Z_BAND` of 1 overall and in each third of the field, each third
    holding at least :data:`MIN_PER_PART` samples.
    """
    overall, parts = sigma_z(vector, sigma_deg, valid, sun)
    text = f'RMS z {overall:.3f}; ' + ', '.join(
        f'{name} (to {hi:.1f} deg) {z:.3f}' for name, hi, z, _ in parts)
    assert min(n for *_, n in parts) >= MIN_PER_PART, text
    assert abs(overall - 1.0) <= Z_BAND, text
    for name, _, z, _ in parts:
        assert abs(z - 1.0) <= Z_BAND, f'{name}: {text}'
    return text


@pytest.fixture
def sigma_check() -> Callable[..., str]:
    """Return :func:`check_sigma` (decoded vectors, sigma_deg, valid, true suns)."""
    return check_sigma
