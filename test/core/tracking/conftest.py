# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Fixtures of the tracking tests: the shipped quadrant, array and CSS configurations."""

from pathlib import Path

import pytest

from sun_sensor_ros.calibration.common import load_sensor_params
from sun_sensor_ros.core.registry import get_kind

ROOT = Path(__file__).resolve().parents[3]


def _shipped(name: str, yaml: str):
    kind = get_kind(name)
    values, _ = load_sensor_params(ROOT / 'config' / yaml, name)
    return kind, kind.config(values)


@pytest.fixture(scope='session')
def quadrant():
    """Return (kind, configuration) of the shipped HORYU-IV quadrant YAML."""
    return _shipped('quadrant', 'horyu4_quadrant.yaml')


@pytest.fixture(scope='session')
def array():
    """Return (kind, configuration) of the shipped DESCENT array YAML."""
    return _shipped('array', 'descent_array.yaml')


@pytest.fixture(scope='session')
def css():
    """Return (kind, configuration) of the shipped six-face coarse sun sensor YAML."""
    return _shipped('css', 'css_six_faces.yaml')
