# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Chi-square tail and its inverse for whole degrees of freedom, without scipy.

The nodes must run on an install without the tools' libraries (scipy among them), and
their decoders need chi-square bounds only for whole degrees of freedom, where the
survival function has a closed form: with ``h = x / 2``, ``exp(-h) sum_{j<k} h^j / j!``
for ``2k`` degrees, ``erfc(sqrt(h)) + exp(-h) sum_{j=1..k} h^(j-1/2) / Gamma(j+1/2)`` for
``2k+1``. The inverse is found by bisection (the tail falls monotonically).
"""

import math

__all__ = ['chi2_isf', 'chi2_sf']


def chi2_sf(x: float, dof: int) -> float:
    """Return P(X > x) for X chi-square with ``dof`` >= 1 whole degrees of freedom."""
    if dof < 1 or int(dof) != dof:
        raise ValueError(f'dof {dof}: a whole number >= 1 is needed')
    if x <= 0.0:
        return 1.0
    h = 0.5 * x
    if dof % 2 == 0:
        term, total = 1.0, 1.0
        for j in range(1, dof // 2):
            term *= h / j
            total += term
        return math.exp(-h) * total
    total = math.erfc(math.sqrt(h))
    term = math.exp(-h) * math.sqrt(h) * 2.0 / math.sqrt(math.pi)  # h^(1/2) / Gamma(3/2)
    for j in range(1, (dof - 1) // 2 + 1):
        total += term
        term *= h / (j + 0.5)
    return total


def chi2_isf(p: float, dof: int) -> float:
    """Return x with P(X > x) = ``p`` (0 < p < 1) for ``dof`` whole degrees of freedom."""
    if not 0.0 < p < 1.0:
        raise ValueError(f'probability {p}: must be in (0, 1)')
    lo, hi = 0.0, max(1.0, 2.0 * dof)
    while chi2_sf(hi, dof) > p:
        lo, hi = hi, 2.0 * hi
    while hi - lo > 1e-13 * hi:
        mid = 0.5 * (lo + hi)
        if chi2_sf(mid, dof) > p:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)
