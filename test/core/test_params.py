# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Parameter specs: accepted array lengths and the parameters every kind has."""

import pytest

from sun_sensor_ros.core.errors import ParameterError
from sun_sensor_ros.core.params import (COMMON_PARAMS, MOUNTING_RPY_DEG, ParamSpec,
                                        resolve_params)
from sun_sensor_ros.core.registry import get_kind, kind_names


def test_accepted_lengths_are_checked_and_described():
    spec = ParamSpec('m.v', [], 'optional vector', kind='double_array', lengths=(0, 3))
    assert resolve_params([spec], {})[0]['m.v'] == []
    assert resolve_params([spec], {'m.v': [1, 2, 3]})[0]['m.v'] == [1.0, 2.0, 3.0]
    with pytest.raises(ParameterError, match=r"'m\.v'.*expected 0 or 3 values, got 2"):
        resolve_params([spec], {'m.v': [1.0, 2.0]})
    assert 'length 0 or 3' in spec.range_text()


@pytest.mark.parametrize('name', kind_names())
def test_every_kind_has_the_mounting_once_and_builds_its_config_with_it(name):
    kind = get_kind(name)
    names = [s.name for s in kind.specs]
    assert names.count(MOUNTING_RPY_DEG) == 1
    assert MOUNTING_RPY_DEG not in [s.name for s in kind.own_specs]
    values, unknown = resolve_params(kind.specs, {MOUNTING_RPY_DEG: [1.0, -2.0, 90.0]})
    assert not unknown and values[MOUNTING_RPY_DEG] == [1.0, -2.0, 90.0]
    assert kind.config(values) is not None      # the config takes the kind's values as is


def test_mounting_angles_are_ranged():
    (spec,) = [s for s in COMMON_PARAMS if s.name == MOUNTING_RPY_DEG]
    with pytest.raises(ParameterError, match='above the maximum'):
        resolve_params(COMMON_PARAMS, {MOUNTING_RPY_DEG: [0.0, 0.0, 200.0]})
    assert spec.read_only and spec.description
