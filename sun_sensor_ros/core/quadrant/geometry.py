# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Exact overlap areas of the light spot (a disc) with the quadrant elements and their gaps.

Detector plane coordinates in mm, centred on the middle of the quadrant photodiode. The
four square elements of side ``L`` are separated by gaps of width ``g``:

* A covers ``x in [-g/2-L, -g/2]``, ``y in [g/2, g/2+L]``   (-x, +y)
* B covers ``x in [g/2, g/2+L]``,   ``y in [g/2, g/2+L]``   (+x, +y)
* C covers ``x in [g/2, g/2+L]``,   ``y in [-g/2-L, -g/2]`` (+x, -y)
* D covers ``x in [-g/2-L, -g/2]``, ``y in [-g/2-L, -g/2]`` (-x, -y)

The paper (Faizullin et al. 2017, eq. 6-11) writes the gap areas as explicit integrals for
one spot position; here every area is computed from one exact, vectorised primitive: the
signed area of a disc inside the axis-aligned rectangle spanned by the origin (the disc
centre) and a corner point, combined by inclusion-exclusion. Its partial derivatives are
chord lengths, so the forward-model Jacobian is analytic and cheap.

Gap strips (the pair naming of eq. 3-4):

* ``AB``: ``x in [-g/2, g/2]``, ``y in [g/2, g/2+L]`` (between A and B, upper half)
* ``BC``: ``x in [g/2, g/2+L]``, ``y in [-g/2, g/2]`` (between B and C, right half)
* ``CD``: ``x in [-g/2, g/2]``, ``y in [-g/2-L, -g/2]`` (between C and D, lower half)
* ``AD``: ``x in [-g/2-L, -g/2]``, ``y in [-g/2, g/2]`` (between A and D, left half)
* ``ABCD``: all of the gap cross (the four strips and the centre square of side g) inside
  the detector's outer square.
"""

from typing import Tuple

import numpy as np

__all__ = [
    'GAP_NAMES',
    'circle_rect_area',
    'corner_area',
    'element_and_gap_areas',
    'fine_fov_half_width_mm',
    'gap_areas',
    'quadrant_areas',
    'quadrant_areas_jac',
    'segment_area',
]

GAP_NAMES = ('AB', 'BC', 'CD', 'AD', 'ABCD')

# For each element A, B, C, D: (x-edge index lo, hi) and (y-edge index lo, hi) into the edge
# grid [-g/2-L, -g/2, g/2, g/2+L].
_ELEMENT_EDGES = ((0, 1, 2, 3), (2, 3, 2, 3), (2, 3, 0, 1), (0, 1, 0, 1))
_GAP_EDGES = ((1, 2, 2, 3), (2, 3, 1, 2), (1, 2, 0, 1), (0, 1, 1, 2))


def segment_area(r: float, dist: np.ndarray) -> np.ndarray:
    """Area of the part of a disc of radius ``r`` beyond a line at distance ``dist``.

    ``dist`` >= 0 is the distance of the line from the centre (mm); the result (mm^2) is
    ``r^2 acos(d/r) - d sqrt(r^2 - d^2)``, zero for ``d >= r``. Used by the tests as an
    independent check of :func:`corner_area`.
    """
    d = np.clip(np.asarray(dist, dtype=np.float64), 0.0, r)
    return r * r * np.arccos(d / r) - d * np.sqrt(r * r - d * d)


def _strip_integral(u: np.ndarray, r: float) -> np.ndarray:
    """Return ``int_0^u sqrt(r^2 - t^2) dt`` for ``0 <= u <= r`` (the paper's eq. 10 terms)."""
    return 0.5 * (u * np.sqrt(np.maximum(r * r - u * u, 0.0)) + r * r * np.arcsin(u / r))


def corner_area(x: np.ndarray, y: np.ndarray, r: float) -> np.ndarray:
    """Signed area of a centred disc of radius ``r`` inside the rectangle [0, x] x [0, y].

    ``x``, ``y`` broadcast (mm, relative to the disc centre). The sign is
    ``sign(x) * sign(y)``, so that the area of any rectangle is obtained by
    inclusion-exclusion of its four corners. For ``x, y >= 0``: with ``a = min(x, r)``,
    ``b = min(y, r)`` and ``xc = sqrt(r^2 - b^2)`` (where the disc edge crosses ``v = b``),
    the area is ``b * min(a, xc) + int_{min(a, xc)}^{a} sqrt(r^2 - t^2) dt``.
    """
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    a = np.minimum(np.abs(x), r)
    b = np.minimum(np.abs(y), r)
    xc = np.sqrt(np.maximum(r * r - b * b, 0.0))
    m = np.minimum(a, xc)
    area = b * m + _strip_integral(a, r) - _strip_integral(m, r)
    return np.sign(x) * np.sign(y) * area


def _corner_grad(x: np.ndarray, y: np.ndarray, r: float) -> Tuple[np.ndarray, np.ndarray]:
    """Partial derivatives of :func:`corner_area` w.r.t. ``x`` and ``y`` (chord lengths)."""
    sx = np.sqrt(np.maximum(r * r - x * x, 0.0))
    sy = np.sqrt(np.maximum(r * r - y * y, 0.0))
    dfdx = np.sign(y) * np.minimum(np.abs(y), sx)
    dfdy = np.sign(x) * np.minimum(np.abs(x), sy)
    return dfdx, dfdy


def circle_rect_area(cx: np.ndarray, cy: np.ndarray, r: float, x0: np.ndarray,
                     x1: np.ndarray, y0: np.ndarray, y1: np.ndarray) -> np.ndarray:
    """Exact area (mm^2) of the disc (centre ``cx, cy``, radius ``r``) inside a rectangle.

    The rectangle is ``[x0, x1] x [y0, y1]`` (``x0 <= x1``, ``y0 <= y1``); all arguments
    broadcast together.
    """
    cx = np.asarray(cx, dtype=np.float64)
    cy = np.asarray(cy, dtype=np.float64)
    u0, u1 = np.asarray(x0) - cx, np.asarray(x1) - cx
    v0, v1 = np.asarray(y0) - cy, np.asarray(y1) - cy
    return (corner_area(u1, v1, r) - corner_area(u0, v1, r)
            - corner_area(u1, v0, r) + corner_area(u0, v0, r))


def _edges(element_size_mm: float, gap_mm: float) -> np.ndarray:
    h = 0.5 * gap_mm
    return np.array([-h - element_size_mm, -h, h, h + element_size_mm])


def _corner_grid(spot_mm: np.ndarray, r: float, element_size_mm: float, gap_mm: float,
                 with_grad: bool):
    spot = np.asarray(spot_mm, dtype=np.float64)
    e = _edges(element_size_mm, gap_mm)
    u = e[None, :] - spot[:, 0:1]          # (N, 4) x-edges relative to the centre
    v = e[None, :] - spot[:, 1:2]          # (N, 4) y-edges
    uu = u[:, :, None]
    vv = v[:, None, :]
    grid = corner_area(uu, vv, r)          # (N, 4, 4): [x-edge, y-edge]
    if not with_grad:
        return grid, None, None
    gx, gy = _corner_grad(uu, vv, r)
    return grid, gx, gy


def _combine(grid: np.ndarray, idx: Tuple[Tuple[int, int, int, int], ...]) -> np.ndarray:
    out = np.empty(grid.shape[:1] + (len(idx),))
    for k, (i0, i1, j0, j1) in enumerate(idx):
        out[:, k] = grid[:, i1, j1] - grid[:, i0, j1] - grid[:, i1, j0] + grid[:, i0, j0]
    return out


def _inner_areas(spot: np.ndarray, r: float, gap_mm: float, with_grad):
    """Element areas (and gradients) when no spot reaches an outer element edge.

    Then each element is a quarter plane beyond the gap lines, e.g. B = disc inside
    ``{x >= g/2, y >= g/2}``. With ``U, V`` the signed distances of its two gap lines past
    the centre, ``Q(U, V) = f(r, r) - f(U, r) - f(r, V) + f(U, V)`` (``f`` of
    :func:`corner_area`), where ``f(U, r) = sign(U) S(|U|)`` with the strip integral ``S``
    and the unsigned corner term is ``|U| |V|`` when the corner lies inside the disc, else
    ``S(|U|) + S(|V|) - pi r^2 / 4``. Only four arcsines per sample (one per gap line).
    ``with_grad``: True for the gradients, 'gaps' for (areas, gap areas (N, 5), None).
    """
    h = 0.5 * gap_mm
    rr = r * r
    ux = np.stack([h + spot[:, 0], h - spot[:, 0]], axis=1)     # x-lines of (A, D), (B, C)
    uy = np.stack([h - spot[:, 1], h + spot[:, 1]], axis=1)     # y-lines of (A, B), (C, D)
    ax = np.minimum(np.abs(ux), r)
    ay = np.minimum(np.abs(uy), r)
    qx = np.sqrt(rr - ax * ax)
    qy = np.sqrt(rr - ay * ay)
    sx = 0.5 * (ax * qx + rr * np.arcsin(ax / r))
    sy = 0.5 * (ay * qy + rr * np.arcsin(ay / r))
    gx = np.sign(ux)
    gy = np.sign(uy)
    # element k uses x-line ix[k] and y-line iy[k]
    ix = [0, 1, 1, 0]
    iy = [0, 0, 1, 1]
    a, b = ax[:, ix], ay[:, iy]
    qa, qb = qx[:, ix], qy[:, iy]
    su, sv = sx[:, ix], sy[:, iy]
    sgu, sgv = gx[:, ix], gy[:, iy]
    quarter = 0.25 * np.pi * rr
    corner = np.where(a <= qb, a * b, su + sv - quarter)
    areas = quarter - sgu * su - sgv * sv + sgu * sgv * corner
    if with_grad == 'gaps':
        # Beyond a line at signed distance U the disc area is pi r^2 / 2 - 2 T(U) with
        # T(U) = sign(U) S(|U|); a gap arm is that minus its two elements.
        tx, ty = gx * sx, gy * sy
        half = 2.0 * quarter
        gaps = np.empty((spot.shape[0], 5))
        gaps[:, 0] = half - 2.0 * ty[:, 0] - areas[:, 0] - areas[:, 1]     # AB (y >= g/2)
        gaps[:, 1] = half - 2.0 * tx[:, 1] - areas[:, 1] - areas[:, 2]     # BC (x >= g/2)
        gaps[:, 2] = half - 2.0 * ty[:, 1] - areas[:, 2] - areas[:, 3]     # CD (y <= -g/2)
        gaps[:, 3] = half - 2.0 * tx[:, 0] - areas[:, 0] - areas[:, 3]     # AD (x <= -g/2)
        gaps[:, 4] = 2.0 * half - (((areas[:, 0] + areas[:, 1]) + areas[:, 2])
                                   + areas[:, 3])                            # whole cross
        return areas, gaps, None
    if not with_grad:
        return areas, None, None
    dq_du = -qa + sgv * np.minimum(b, qa)
    dq_dv = -qb + sgu * np.minimum(a, qb)
    # d U / d cx = +1 for A, D and -1 for B, C; d V / d cy = -1 for A, B and +1 for C, D.
    return areas, dq_du * _SIGN_X, dq_dv * _SIGN_Y


_SIGN_X = np.array([1.0, -1.0, -1.0, 1.0])
_SIGN_Y = np.array([-1.0, -1.0, 1.0, 1.0])


def _inside_rows(spot: np.ndarray, r: float, element_size_mm: float,
                 gap_mm: float) -> np.ndarray:
    lim = 0.5 * gap_mm + element_size_mm - r
    return (np.abs(spot[:, 0]) <= lim) & (np.abs(spot[:, 1]) <= lim)


def quadrant_areas(spot_mm: np.ndarray, radius_mm: float, element_size_mm: float,
                   gap_mm: float) -> np.ndarray:
    """Areas (N, 4) in mm^2 of the spot on elements [A, B, C, D].

    ``spot_mm`` is (N, 2): the spot centre in detector coordinates (mm).
    """
    return quadrant_areas_jac(spot_mm, radius_mm, element_size_mm, gap_mm, False)[0]


def quadrant_areas_jac(spot_mm: np.ndarray, radius_mm: float, element_size_mm: float,
                       gap_mm: float, with_grad: bool = True):
    """Areas (N, 4) and their derivatives w.r.t. the spot centre x and y, each (N, 4) mm.

    Moving the spot by ``+dx`` moves every rectangle corner by ``-dx`` relative to the
    centre, hence the minus signs. Rows whose spot stays clear of the outer element edges
    take a faster path (see :func:`_inner_areas`); both paths are exact.
    """
    spot = np.asarray(spot_mm, dtype=np.float64).reshape(-1, 2)
    inside = _inside_rows(spot, radius_mm, element_size_mm, gap_mm)
    if inside.all():
        return _inner_areas(spot, radius_mm, gap_mm, with_grad)
    areas = np.empty((spot.shape[0], 4))
    gx = np.empty_like(areas) if with_grad else None
    gy = np.empty_like(areas) if with_grad else None
    if inside.any():
        a, x, y = _inner_areas(spot[inside], radius_mm, gap_mm, with_grad)
        areas[inside] = a
        if with_grad:
            gx[inside], gy[inside] = x, y
    out = ~inside
    grid, cgx, cgy = _corner_grid(spot[out], radius_mm, element_size_mm, gap_mm, with_grad)
    areas[out] = _combine(grid, _ELEMENT_EDGES)
    if with_grad:
        gx[out] = -_combine(cgx, _ELEMENT_EDGES)
        gy[out] = -_combine(cgy, _ELEMENT_EDGES)
    return areas, gx, gy


def element_and_gap_areas(spot_mm: np.ndarray, radius_mm: float, element_size_mm: float,
                          gap_mm: float) -> Tuple[np.ndarray, np.ndarray]:
    """Element areas (N, 4) and gap areas (N, 5) in mm^2 (fast path inside, else one grid)."""
    spot = np.asarray(spot_mm, dtype=np.float64).reshape(-1, 2)
    inside = _inside_rows(spot, radius_mm, element_size_mm, gap_mm)
    if inside.all():
        areas, gaps, _ = _inner_areas(spot, radius_mm, gap_mm, 'gaps')
        return areas, gaps
    elements = np.empty((spot.shape[0], 4))
    gaps = np.empty((spot.shape[0], 5))
    if inside.any():
        elements[inside], gaps[inside], _ = _inner_areas(spot[inside], radius_mm, gap_mm,
                                                         'gaps')
    out = ~inside
    grid, _, _ = _corner_grid(spot[out], radius_mm, element_size_mm, gap_mm, False)
    elements[out] = _combine(grid, _ELEMENT_EDGES)
    gaps[out, :4] = _combine(grid, _GAP_EDGES)
    total = _combine(grid, ((0, 3, 0, 3),))[:, 0]
    gaps[out, 4] = total - elements[out].sum(axis=1)
    return elements, gaps


def gap_areas(spot_mm: np.ndarray, radius_mm: float, element_size_mm: float,
              gap_mm: float) -> np.ndarray:
    """Spot areas on the gaps (N, 5) in mm^2, columns ``GAP_NAMES`` = AB, BC, CD, AD, ABCD.

    ``S_G_ABCD`` is the spot area inside the outer detector square minus the four element
    areas, i.e. the whole gap cross including its centre square.
    """
    return element_and_gap_areas(spot_mm, radius_mm, element_size_mm, gap_mm)[1]


def fine_fov_half_width_mm(radius_mm: float, gap_mm: float) -> float:
    """Half-width (mm) of the square of spot centres lit on both sides of both gaps.

    Inside ``|x|, |y| < r - g/2`` the spot reaches across both gap strips, so at least
    three elements are lit and eq. 1-2 apply (the paper's fine mode, section 2.1.2).
    """
    return radius_mm - 0.5 * gap_mm
