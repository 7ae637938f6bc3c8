# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Rate integration: known rotations, segments and the gyro bias."""

import numpy as np
import pytest

from sun_sensor_ros.core.errors import ParameterError
from sun_sensor_ros.core.params import MOUNTING_RPY_DEG
from sun_sensor_ros.core.rates import (mounting_matrix, propagate, rate_attitudes,
                                       rates_in_sensor_frame, segment_ids)


def _rot_z(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def test_constant_spin_about_boresight_is_a_known_rotation():
    t = np.linspace(0.0, 10.0, 201)
    w = np.tile([0.0, 0.0, 0.3], (len(t), 1))
    c = rate_attitudes(t, w, np.zeros(len(t), dtype=int))
    s0 = np.array([np.sin(0.05), 0.0, np.cos(0.05)])
    s = propagate(c, np.zeros(len(t), dtype=int), s0[None])
    # The frame turns by +0.3 t about +Z, so a fixed direction turns by -0.3 t in it.
    expected = np.stack([_rot_z(-0.3 * tk) @ s0 for tk in t])
    np.testing.assert_allclose(s, expected, atol=1e-12)


def test_linearly_changing_rate_about_fixed_axis_integrates_exactly():
    t = np.sort(np.random.default_rng(0).uniform(0.0, 4.0, 300))
    axis = np.array([1.0, 2.0, 2.0]) / 3.0
    rate = 0.1 + 0.05 * t                                # rad/s, linear in time
    c = rate_attitudes(t, rate[:, None] * axis, np.zeros(len(t), dtype=int))
    angle = 0.1 * (t - t[0]) + 0.025 * (t ** 2 - t[0] ** 2)
    v = np.array([0.0, 0.6, 0.8])
    got = propagate(c, np.zeros(len(t), dtype=int), v[None])
    # Rodrigues for the rotation by -angle about the axis.
    k = axis
    exp = (v[None] * np.cos(-angle)[:, None] + np.cross(k, v)[None] * np.sin(-angle)[:, None]
           + (k @ v) * k[None] * (1 - np.cos(-angle))[:, None])
    np.testing.assert_allclose(got, exp, atol=1e-10)


def test_bias_is_subtracted_and_segments_restart():
    t = np.concatenate([np.arange(0.0, 1.0, 0.1), 50.0 + np.arange(0.0, 1.0, 0.1)])
    seg = segment_ids(t)
    assert list(np.unique(seg)) == [0, 1] and seg[10] == 1 and seg[9] == 0
    w = np.tile([0.2, 0.0, 0.0], (len(t), 1))
    c = rate_attitudes(t, w, seg, bias_rad_s=np.array([0.2, 0.0, 0.0]))
    np.testing.assert_allclose(c, np.broadcast_to(np.eye(3), c.shape), atol=1e-15)
    c2 = rate_attitudes(t, w, seg)
    np.testing.assert_allclose(c2[10], np.eye(3))            # new segment starts at identity
    assert abs(np.arccos(np.clip((np.trace(c2[9]) - 1) / 2, -1, 1)) - 0.18) < 1e-12


def test_time_going_backwards_is_named():
    with pytest.raises(ValueError, match=r"row 2, column 't'"):
        segment_ids(np.array([0.0, 1.0, 0.5]))


def test_mounting_matrix_follows_the_urdf_roll_pitch_yaw_convention():
    # Yaw 90 deg: the sensor's +X lies along the body's +Y; roll 90: sensor +Y along body +Z.
    np.testing.assert_allclose(mounting_matrix([0.0, 0.0, 90.0]) @ [1.0, 0.0, 0.0],
                               [0.0, 1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(mounting_matrix([90.0, 0.0, 0.0]) @ [0.0, 1.0, 0.0],
                               [0.0, 0.0, 1.0], atol=1e-15)
    # Pitch 90 deg: the sensor's +Z (boresight) lies along the body's +X.
    np.testing.assert_allclose(mounting_matrix([0.0, 90.0, 0.0]) @ [0.0, 0.0, 1.0],
                               [1.0, 0.0, 0.0], atol=1e-15)
    # Composition order: yaw after pitch after roll, about the fixed body axes.
    rpy = np.radians([10.0, -20.0, 35.0])
    rx = np.array([[1, 0, 0], [0, np.cos(rpy[0]), -np.sin(rpy[0])],
                   [0, np.sin(rpy[0]), np.cos(rpy[0])]])
    ry = np.array([[np.cos(rpy[1]), 0, np.sin(rpy[1])], [0, 1, 0],
                   [-np.sin(rpy[1]), 0, np.cos(rpy[1])]])
    np.testing.assert_allclose(mounting_matrix([10.0, -20.0, 35.0]),
                               _rot_z(rpy[2]) @ ry @ rx, atol=1e-15)


def test_body_rates_are_turned_into_the_sensor_frame():
    w_s = np.random.default_rng(3).normal(0.0, 0.5, (50, 3))
    rpy = [30.0, -50.0, 120.0]
    w_b = w_s @ mounting_matrix(rpy).T                 # what a body-frame gyro measures
    np.testing.assert_allclose(rates_in_sensor_frame(w_b, 'body', rpy), w_s, atol=1e-14)
    assert rates_in_sensor_frame(w_s, 'sensor', ()) is not None
    np.testing.assert_array_equal(rates_in_sensor_frame(w_s, 'sensor', rpy), w_s)


def test_body_rates_without_mounting_name_the_parameter():
    w = np.zeros((5, 3))
    with pytest.raises(ParameterError, match=MOUNTING_RPY_DEG.replace('.', r'\.')):
        rates_in_sensor_frame(w, 'body', [])
    with pytest.raises(ValueError, match="'inertial'"):
        rates_in_sensor_frame(w, 'inertial', [0.0, 0.0, 0.0])
