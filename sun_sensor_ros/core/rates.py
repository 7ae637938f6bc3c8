# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Measured body rates: the sun direction carried through time by a gyro, ROS-free.

A spacecraft with a gyro but no attitude solution still constrains a sun sensor: between two
samples the sun direction in the sensor frame turns by the rotation the gyro measured. The
rates ``w`` (rad/s, sensor frame, columns :data:`RATE_COLUMNS`) are integrated between
stamps as rotation vectors (the mean of the two rate samples times the step, so a rate
that changes linearly about a fixed axis integrates exactly), minus a gyro ``bias``.
Samples further apart in time than a threshold start a new segment: the integration starts
again with its own unknown sun direction.

For the sun fixed in inertial space, ``s_k = C_k s_start`` where ``C_k`` (3 x 3) maps the
direction at the segment's first sample into the sensor frame at sample ``k``
(``ds/dt = -w x s``).

Rates measured in the spacecraft body frame are turned into the sensor frame once, before
integrating (:func:`rates_in_sensor_frame`), by the mounting rotation of the sensor's
parameters (:data:`sun_sensor_ros.core.params.MOUNTING_RPY_DEG`, URDF roll-pitch-yaw).
"""

import os
from typing import Optional, Sequence

import numpy as np

from sun_sensor_ros.core.errors import ParameterError
from sun_sensor_ros.core.jit import entry_decorator, source_stamp
from sun_sensor_ros.core.params import MOUNTING_RPY_DEG

__all__ = ['RATE_COLUMNS', 'RATES_FRAMES', 'SEGMENT_GAP_FACTOR', 'mounting_matrix', 'propagate',
           'rate_attitudes', 'rates_in_sensor_frame', 'segment_ids']

#: Body-rate columns of a measurement set (rad/s, in one of :data:`RATES_FRAMES`).
RATE_COLUMNS = ('w_x', 'w_y', 'w_z')
#: Frames the rates of a set may be given in: the sensor's own or the spacecraft body.
RATES_FRAMES = ('sensor', 'body')
#: A time step longer than this many median steps starts a new segment (by default).
SEGMENT_GAP_FACTOR = 10.0

_entry = entry_decorator(source_stamp([os.path.abspath(__file__)]), 'rate integration')


@_entry
def _attitudes(t_s: np.ndarray, w: np.ndarray, bias: np.ndarray,
               start: np.ndarray) -> np.ndarray:    # pragma: no cover - compiled
    n = t_s.shape[0]
    out = np.empty((n, 3, 3))
    c = np.eye(3)
    for k in range(n):
        if start[k]:
            c = np.eye(3)
        else:
            dt = t_s[k] - t_s[k - 1]
            # Rotation vector of the frame over the step; the vector turns the other way.
            tx = -(0.5 * (w[k, 0] + w[k - 1, 0]) - bias[0]) * dt
            ty = -(0.5 * (w[k, 1] + w[k - 1, 1]) - bias[1]) * dt
            tz = -(0.5 * (w[k, 2] + w[k - 1, 2]) - bias[2]) * dt
            ang = np.sqrt(tx * tx + ty * ty + tz * tz)
            r = np.eye(3)
            if ang > 0.0:
                ux, uy, uz = tx / ang, ty / ang, tz / ang
                s, cs = np.sin(ang), np.cos(ang)
                v = 1.0 - cs
                r[0, 0] = cs + ux * ux * v
                r[0, 1] = ux * uy * v - uz * s
                r[0, 2] = ux * uz * v + uy * s
                r[1, 0] = uy * ux * v + uz * s
                r[1, 1] = cs + uy * uy * v
                r[1, 2] = uy * uz * v - ux * s
                r[2, 0] = uz * ux * v - uy * s
                r[2, 1] = uz * uy * v + ux * s
                r[2, 2] = cs + uz * uz * v
            c = r @ c
        out[k] = c
    return out


def mounting_matrix(rpy_deg: Sequence[float]) -> np.ndarray:
    """Return ``R`` (3, 3) turning sensor-frame vectors into the body frame.

    ``rpy_deg`` (3,): URDF roll, pitch, yaw in deg, ``R = Rz(yaw) Ry(pitch) Rx(roll)``.
    """
    r, p, y = np.radians(np.asarray(rpy_deg, dtype=np.float64).reshape(3))
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    return rz @ ry @ rx


def rates_in_sensor_frame(w_rad_s: np.ndarray, frame: str,
                          mounting_rpy_deg: Sequence[float] = ()) -> np.ndarray:
    """Return the rates ``w_rad_s`` (N, 3) given in ``frame`` as sensor-frame rates (N, 3).

    ``frame`` is one of :data:`RATES_FRAMES`; body-frame rates are turned by the transpose
    of :func:`mounting_matrix` of ``mounting_rpy_deg`` (3,). Raises ParameterError naming
    :data:`MOUNTING_RPY_DEG` when body-frame rates come without a mounting (empty), and
    ValueError for an unknown frame.
    """
    w = np.asarray(w_rad_s, dtype=np.float64).reshape(-1, 3)
    if frame == 'sensor':
        return w
    if frame != 'body':
        raise ValueError(f"rates frame '{frame}' is not one of {', '.join(RATES_FRAMES)}")
    if len(mounting_rpy_deg) != 3:
        raise ParameterError(MOUNTING_RPY_DEG, 'body-frame rates need the mounting rotation of '
                             'the sensor (roll, pitch, yaw deg in the parameter file); it is '
                             'not given')
    # Row vectors: w_sensor = R^T w_body is w_body @ R.
    return w @ mounting_matrix(mounting_rpy_deg)


def segment_ids(t_s: np.ndarray, max_gap_s: Optional[float] = None) -> np.ndarray:
    """Return the segment index (N,) of each sample of increasing times ``t_s`` (N,).

    A step longer than ``max_gap_s`` (default: :data:`SEGMENT_GAP_FACTOR` median steps)
    starts a new segment. Raises ValueError if the times decrease.
    """
    t = np.asarray(t_s, dtype=np.float64)
    dt = np.diff(t)
    if np.any(dt < 0):
        r = int(np.argmax(dt < 0)) + 1
        raise ValueError(f"row {r}, column 't': time goes backwards ({t[r - 1]:.9g} -> "
                         f'{t[r]:.9g} s); rate integration needs samples in time order')
    if max_gap_s is None:
        pos = dt[dt > 0]
        max_gap_s = SEGMENT_GAP_FACTOR * float(np.median(pos)) if pos.size else 1.0
    return np.concatenate([[0], np.cumsum(dt > max_gap_s)]).astype(np.int64)


def rate_attitudes(t_s: np.ndarray, w_rad_s: np.ndarray, seg: np.ndarray,
                   bias_rad_s: Optional[np.ndarray] = None) -> np.ndarray:
    """Return ``C_k`` (N, 3, 3): segment-start direction -> sensor frame at sample k.

    ``t_s`` (N,) increasing times, ``w_rad_s`` (N, 3) measured rates in the sensor frame,
    ``seg`` (N,) segment indices (:func:`segment_ids`), ``bias_rad_s`` (3,) gyro bias
    subtracted from the rates (default 0).
    """
    t = np.ascontiguousarray(t_s, dtype=np.float64)
    w = np.ascontiguousarray(w_rad_s, dtype=np.float64).reshape(-1, 3)
    b = np.zeros(3) if bias_rad_s is None else np.ascontiguousarray(bias_rad_s,
                                                                    dtype=np.float64)
    seg = np.asarray(seg)
    start = np.ones(len(t), dtype=np.bool_)
    start[1:] = seg[1:] != seg[:-1]
    return _attitudes(t, w, b, start)


def propagate(attitudes: np.ndarray, seg: np.ndarray, sun_start: np.ndarray) -> np.ndarray:
    """Return the sun unit vectors (N, 3) in the sensor frame.

    ``attitudes`` (N, 3, 3) from :func:`rate_attitudes`, ``seg`` (N,) segment indices,
    ``sun_start`` (S, 3) the sun direction at each segment's first sample.
    """
    return np.einsum('nij,nj->ni', attitudes, np.asarray(sun_start)[seg])
