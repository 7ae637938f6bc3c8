# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Parameters of the regression decoder, shared by every four-channel kind.

:func:`regression_rows` returns the table rows (``(name, dataclass field, ParamSpec
keywords)``) a kind appends to its own; the kind's configuration dataclass then has the
fields named here and :func:`check_regression` validates them together.
"""

from dataclasses import dataclass
from typing import Any, Dict, Sequence, Tuple

from sun_sensor_ros.core.errors import ParameterError
from sun_sensor_ros.core.kernels.regression import FORM_ODD, FORM_POLY2D, N_COEF

__all__ = [
    'RegressionFields',
    'FORMS',
    'MAX_DEGREE',
    'METHOD',
    'N_COEF_MAX',
    'PREFIX',
    'check_regression',
    'n_coefficients',
    'poly2d_exponents',
    'regression_rows',
]

#: The ``decoder.method`` value of the regression decoder.
METHOD = 'regression'
#: Every regression parameter name starts with this.
PREFIX = 'regression.'
#: The forms, in the order of their kernel codes.
FORMS = ('odd', 'poly2d')
assert (FORMS.index('odd'), FORMS.index('poly2d')) == (FORM_ODD, FORM_POLY2D)
#: Highest degree per form: the odd polynomial's order, the 2-D polynomial's total degree.
MAX_DEGREE = {'odd': 11, 'poly2d': 7}
#: Largest coefficient count of an axis (the 2-D polynomial of degree 7).
N_COEF_MAX = N_COEF
# A polynomial whose value stays within +-90 deg for |t| <= 1 has monomial coefficients
# of at most 90 x 2816 deg (the largest coefficient of the Chebyshev T_11, the extreme
# case); anything beyond is a fit extrapolating noise.
_COEF_MAX_DEG = 90.0 * 2816.0


def _row(name: str, field: str, **spec: Any) -> Tuple[str, str, Dict[str, Any]]:
    return PREFIX + name, field, spec


@dataclass(frozen=True)
class RegressionFields:
    """The regression decoder's fields of a kind's config (their rows: :func:`regression_rows`).

    A base of the four-channel kinds' frozen config dataclasses (the defaults are the
    identity calibration of an uncalibrated sensor).
    """

    reg_form: str = 'odd'
    reg_pattern_x: Tuple[int, ...] = (-1, 1, 1, -1)
    reg_pattern_y: Tuple[int, ...] = (1, 1, -1, -1)
    reg_degree_x: int = 1
    reg_degree_y: int = 1
    reg_center: Tuple[float, ...] = (0.0, 0.0)
    reg_scale: Tuple[float, ...] = (1.0, 1.0)
    reg_coef_x: Tuple[float, ...] = (0.0, 1.0)
    reg_coef_y: Tuple[float, ...] = (0.0, 1.0)
    reg_range_margin: float = 0.05
    reg_residual_deg: Tuple[float, ...] = (0.0, 0.0)


def regression_rows() -> Tuple[Tuple[str, str, Dict[str, Any]], ...]:
    """Return the regression parameter rows (defaults: the quadrant ratios, identity)."""
    return (
        _row('form', 'reg_form', default='odd', choices=FORMS,
             description="'odd': per axis an odd polynomial of its ratio plus a constant "
                         "(eq. 13-14); 'poly2d': 2-D polynomial of both ratios"),
        _row('pattern_x', 'reg_pattern_x', default=[-1, 1, 1, -1], min=-1, max=1, length=4,
             description='channel weights [A, B, C, D] of the x ratio (w . u) / sum(u)'),
        _row('pattern_y', 'reg_pattern_y', default=[1, 1, -1, -1], min=-1, max=1, length=4,
             description='channel weights [A, B, C, D] of the y ratio'),
        _row('degree_x', 'reg_degree_x', default=1, min=0, max=11,
             description='degree of the x polynomial (odd: its order, 0 = constant; '
                         'poly2d: total degree)'),
        _row('degree_y', 'reg_degree_y', default=1, min=0, max=11,
             description='degree of the y polynomial'),
        _row('center', 'reg_center', default=[0.0, 0.0], min=-1.0, max=1.0, length=2,
             description='ratio normalisation: t = (r - center) / scale, per ratio'),
        _row('scale', 'reg_scale', default=[1.0, 1.0], min=1e-9, max=2.0, length=2,
             description='ratio normalisation scale (half the calibrated ratio range)'),
        _row('coef_x', 'reg_coef_x', default=[0.0, 1.0], min=-_COEF_MAX_DEG, max=_COEF_MAX_DEG,
             min_length=1, description='x angle (deg) coefficients: odd [c0, p1, p3, ...]; '
                                       'poly2d t_x^i t_y^j by total degree, then i falling'),
        _row('coef_y', 'reg_coef_y', default=[0.0, 1.0], min=-_COEF_MAX_DEG, max=_COEF_MAX_DEG,
             min_length=1, description='y angle (deg) coefficients'),
        _row('range_margin', 'reg_range_margin', default=0.05, min=0.0, max=1.0,
             description='|t| up to 1 + this is decoded; beyond, the output is an '
                         'extrapolation (OUT_OF_FINE_FOV)'),
        _row('residual_deg', 'reg_residual_deg', default=[0.0, 0.0], min=0.0, max=90.0,
             length=2, description='cross-validated RMS residual per axis (deg), added to '
                                   'sigma_deg'),
    )


def n_coefficients(form: str, degree: int) -> int:
    """Return the coefficient count of one axis of ``form`` at ``degree``."""
    if form == 'odd':
        return 1 + (int(degree) + 1) // 2
    return (int(degree) + 1) * (int(degree) + 2) // 2


def poly2d_exponents(degree: int) -> Tuple[Tuple[int, int], ...]:
    """Return the exponents ``(i, j)`` of ``t_x^i t_y^j`` in coefficient order.

    By total degree, then ``i`` falling: (0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2), ...
    (the order the kernel evaluates).
    """
    return tuple((d - j, j) for d in range(int(degree) + 1) for j in range(d + 1))


def check_regression(form: str, degrees: Sequence[int], coefs: Sequence[Sequence[float]],
                     patterns: Sequence[Sequence[int]]) -> None:
    """Raise ParameterError naming the regression parameter that is inconsistent.

    The degrees must fit the form (odd: an odd order or 0, at most 11; poly2d: at most 7),
    each coefficient list must have the length the degree implies, each pattern must
    weigh its channels with -1, 0, +1 and not all 0.
    """
    for axis, deg, coef in zip('xy', degrees, coefs):
        name = f'{PREFIX}degree_{axis}'
        if deg > MAX_DEGREE[form] or (form == 'odd' and deg > 0 and deg % 2 == 0):
            raise ParameterError(name, f'{deg} is not a degree of the {form} form (odd: 0 or '
                                 f'an odd order up to 11; poly2d: up to 7)')
        need = n_coefficients(form, deg)
        if len(coef) != need:
            raise ParameterError(f'{PREFIX}coef_{axis}', f'{len(coef)} coefficients, the '
                                 f'{form} form of degree {deg} has {need}')
    for axis, pat in zip('xy', patterns):
        if any(int(w) not in (-1, 0, 1) for w in pat) or not any(pat):
            raise ParameterError(f'{PREFIX}pattern_{axis}', f'{list(pat)}: weights must be '
                                 '-1, 0 or +1, not all 0')
