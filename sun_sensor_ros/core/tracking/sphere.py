# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Unit-sphere geometry of the tracker, per sample (compiled kernels on 3-tuples).

The filter's state is a unit vector ``s``; its error lives in the tangent plane at ``s``,
in the basis of :func:`sun_sensor_ros.core.frames.tangent_basis` (``e1 = ref x s``
normalised, ``e2 = s x e1``, ``ref`` the sensor's Y axis unless ``|s_y| >= 0.9``, then X):
near the boresight ``e1`` and ``e2`` are the directions of the two per-axis angles. A
rotation carries the tangent plane of ``s`` to that of ``R s``; :func:`transport` is the
2 x 2 matrix that re-expresses an error vector in the new basis.
"""

import math

from sun_sensor_ros.core.jit import kernel

__all__ = ['angles', 'angles_jacobian', 'basis', 'from_angles', 'rotate', 'transport']


@kernel
def dot3(a, b):
    """Return ``a . b`` of two 3-tuples."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@kernel
def cross3(a, b):
    """Return ``a x b`` of two 3-tuples."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@kernel
def unit3(a):
    """Return ``a / |a|``."""
    inv = 1.0 / math.sqrt(dot3(a, a))
    return (a[0] * inv, a[1] * inv, a[2] * inv)


@kernel
def basis(s):
    """Return the tangent basis ``(e1, e2)`` at the unit vector ``s`` (module docstring)."""
    ref = (0.0, 1.0, 0.0) if abs(s[1]) < 0.9 else (1.0, 0.0, 0.0)
    e1 = unit3(cross3(ref, s))
    return e1, cross3(s, e1)


@kernel
def rotate(v, phi):
    """Return ``v`` turned by the rotation vector ``phi`` (rad, right hand, Rodrigues)."""
    ang = math.sqrt(dot3(phi, phi))
    if ang == 0.0:
        return v
    k = (phi[0] / ang, phi[1] / ang, phi[2] / ang)
    c, s = math.cos(ang), math.sin(ang)
    kv = cross3(k, v)
    kd = dot3(k, v) * (1.0 - c)
    return (v[0] * c + kv[0] * s + k[0] * kd, v[1] * c + kv[1] * s + k[1] * kd,
            v[2] * c + kv[2] * s + k[2] * kd)


@kernel
def transport(e1, e2, phi, f1, f2):
    """Return ``T`` (t11, t12, t21, t22): the basis ``(e1, e2)`` turned by ``phi``, in ``f``.

    An error ``d`` in the old basis is ``T d`` in the new one (``f`` the basis at ``R s``).
    """
    r1 = rotate(e1, phi)
    r2 = rotate(e2, phi)
    return dot3(f1, r1), dot3(f1, r2), dot3(f2, r1), dot3(f2, r2)


@kernel
def angles(s):
    """Return the per-axis angles ``(atan2(s_x, s_z), atan2(s_y, s_z))`` in rad."""
    return math.atan2(s[0], s[2]), math.atan2(s[1], s[2])


@kernel
def from_angles(ax, ay):
    """Return the unit vector of the per-axis angles (rad), ``s_z > 0``."""
    return unit3((math.tan(ax), math.tan(ay), 1.0))


@kernel
def angles_jacobian(s, e1, e2):
    """Return ``H`` (h11, h12, h21, h22): d(per-axis angles) / d(tangent error) at ``s``."""
    nx = s[0] * s[0] + s[2] * s[2]
    ny = s[1] * s[1] + s[2] * s[2]
    gx = (s[2] / nx, 0.0, -s[0] / nx)
    gy = (0.0, s[2] / ny, -s[1] / ny)
    return dot3(gx, e1), dot3(gx, e2), dot3(gy, e1), dot3(gy, e2)
