# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Fixtures for the node tests: an rclpy context in a private ROS domain."""

import os

import pytest
import rclpy
from rclpy.context import Context
from rclpy.signals import SignalHandlerOptions

from sun_sensor_ros.launching import reserve_domain_id

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'


@pytest.fixture(scope='module')
def ros_context():
    """Yield an initialised rclpy Context on a domain id no other run holds."""
    lock = reserve_domain_id()
    ctx = Context()
    rclpy.init(context=ctx, domain_id=lock.domain_id,
               signal_handler_options=SignalHandlerOptions.NO)
    try:
        yield ctx
    finally:
        ctx.try_shutdown()
        lock.release()
