# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The Imu rates read straight from the CDR (the tracking node's gyro input)."""

import pytest

from sun_sensor_ros.io.cdr import decode_imu_rates


@pytest.mark.parametrize('frame_id', ['', 'a', 'imu', 'imu_link', 'body_frame_x', 'x' * 13])
def test_rates_and_stamp_as_rclpy_serializes_them(frame_id):
    rclpy_serialization = pytest.importorskip('rclpy.serialization')
    from sensor_msgs.msg import Imu
    msg = Imu()
    msg.header.stamp.sec, msg.header.stamp.nanosec = 1234, 567890123
    msg.header.frame_id = frame_id
    msg.orientation.w = 0.5
    msg.orientation_covariance[8] = 7.0
    msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z = 0.1, -2.5, 3e-7
    msg.linear_acceleration.z = 9.81
    data = bytes(rclpy_serialization.serialize_message(msg))
    assert decode_imu_rates(data) == (1234 * 10**9 + 567890123, 0.1, -2.5, 3e-7)


def test_bad_buffers_are_value_errors():
    with pytest.raises(ValueError, match='little-endian'):
        decode_imu_rates(b'\x00\x00\x00\x00' + bytes(200))
    with pytest.raises(ValueError):
        decode_imu_rates(b'\x00\x01\x00\x00' + bytes(20))
