# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Tests for sun_sensor_ros.nodes.parameters (descriptors and start-up resolution)."""

from node_harness import overrides, TOY_KIND, ToyKind
import pytest
from rcl_interfaces.msg import ParameterType
from rclpy.parameter import Parameter

from sun_sensor_ros.core.errors import ParameterError
from sun_sensor_ros.core.params import ParamSpec
from sun_sensor_ros.nodes.parameters import descriptor_for, hand_set_status, HAND_SET_SUFFIX
from sun_sensor_ros.nodes.sensor_node import SensorNode
from sun_sensor_ros.pipeline.path import NODE_PARAMS, resolve_node_params


def test_descriptor_of_a_bounded_double():
    d = descriptor_for(ParamSpec('a.b_mm', 1.0, 'a length', min=0.5, max=2.0, read_only=True))
    assert d.name == 'a.b_mm' and d.type == ParameterType.PARAMETER_DOUBLE
    assert d.read_only and d.description == 'a length'
    r = d.floating_point_range[0]
    assert (r.from_value, r.to_value, r.step) == (0.5, 2.0, 0.0)
    assert d.additional_constraints == '[0.5, 2.0]'


def test_descriptor_of_an_integer_rounds_bounds_inwards():
    d = descriptor_for(ParamSpec('n', 3, 'count', min=0.5, max=9.7))
    assert d.type == ParameterType.PARAMETER_INTEGER
    assert (d.integer_range[0].from_value, d.integer_range[0].to_value) == (1, 9)
    d = descriptor_for(ParamSpec('m', 3, 'count', min=2))
    assert (d.integer_range[0].from_value, d.integer_range[0].to_value) == (2, 2 ** 63 - 1)


def test_descriptor_of_arrays_and_strings():
    d = descriptor_for(ParamSpec('g', [1.0, 1.0], 'gains', min=0.0, max=5.0, length=2,
                                 aliases=('gains',)))
    assert d.type == ParameterType.PARAMETER_DOUBLE_ARRAY
    assert not d.floating_point_range  # rclpy checks ranges on scalars only
    assert d.additional_constraints == ('each element in [0.0, 5.0]; length 2; also accepted '
                                        'at start-up as: gains')
    d = descriptor_for(ParamSpec('m', 'a', 'mode', choices=('a', 'b')))
    assert d.type == ParameterType.PARAMETER_STRING
    assert d.additional_constraints == 'one of a, b'
    d = descriptor_for(ParamSpec('d', [], 'dead', kind='integer_array'))
    assert d.type == ParameterType.PARAMETER_INTEGER_ARRAY


def test_every_node_level_parameter_has_a_description():
    assert all(s.description for s in NODE_PARAMS)
    names = [s.name for s in NODE_PARAMS]
    assert len(names) == len(set(names))


def test_resolution_ignores_rclpy_parameters_and_maps_empty_lists():
    specs = (ParamSpec('dead', [], 'dead', kind='integer_array', aliases=('dead_pixels',)),
             ParamSpec('x', 1.0, 'x'))
    values, unknown = resolve_node_params(specs, {
        'use_sim_time': True, 'qos_overrides./raw.subscription.depth': 3,
        'dead_pixels': None, 'x': 2, 'y': 1})
    assert values == {'dead': [], 'x': 2.0}
    assert unknown == ['y']
    with pytest.raises(ParameterError, match="'x'"):
        resolve_node_params(specs, {'x': None})


def test_empty_list_override_reaches_the_node(ros_context):
    node = SensorNode(TOY_KIND, context=ros_context,
                      parameter_overrides=overrides({'signal.dead': [2, 3]}))
    try:
        assert list(node.get_parameter('signal.dead').value) == [2, 3]
        assert node.values['signal.dead'] == [2, 3]
    finally:
        node.destroy_node()


# -- every parameter holds a value; empty arrays of any type -------------------------------

READ_ONLY_EMPTY = ParamSpec('geometry.extra_mm', [], 'a read-only array left empty',
                            kind='double_array', read_only=True)
CAL_SCALE = ParamSpec('calibration.scale', 1.0, 'a calibration value', min=0.1, max=10.0)
KIND = ToyKind(TOY_KIND.own_specs + (READ_ONLY_EMPTY, CAL_SCALE))


@pytest.fixture
def node(ros_context):
    n = SensorNode(KIND, context=ros_context)
    yield n
    n.destroy_node()


def test_empty_arrays_are_declared_with_a_typed_value(node):
    names = [s.name for s in KIND.specs]
    params = node.get_parameters(names)  # raised ParameterUninitializedException before
    assert all(p.type_ != Parameter.Type.NOT_SET for p in params)
    p = node.get_parameter('geometry.extra_mm')
    assert p.type_ == Parameter.Type.DOUBLE_ARRAY and list(p.value) == []
    assert node.describe_parameter('geometry.extra_mm').read_only
    res = node.set_parameters([Parameter('geometry.extra_mm', value=[1.0])])[0]
    assert not res.successful and 'read-only' in res.reason
    p = node.get_parameter('signal.dead')
    assert p.type_ == Parameter.Type.INTEGER_ARRAY and list(p.value) == []


@pytest.mark.parametrize('empty', [
    Parameter('signal.dead', Parameter.Type.BOOL_ARRAY, []),     # the CLI's '[]'
    Parameter('signal.dead', value=[]),                          # BYTE_ARRAY
    Parameter('signal.dead', Parameter.Type.STRING_ARRAY, []),
    Parameter('signal.dead', Parameter.Type.DOUBLE_ARRAY, []),
], ids=['bool', 'byte', 'string', 'double'])
def test_an_empty_array_of_any_type_clears_the_array(node, empty):
    assert node.set_parameters([Parameter('signal.dead', value=[1, 3])])[0].successful
    res = node.set_parameters_atomically([empty])
    assert res.successful, res.reason
    p = node.get_parameter('signal.dead')
    assert p.type_ == Parameter.Type.INTEGER_ARRAY and list(p.value) == []
    assert node.values['signal.dead'] == []
    # Not an empty list: still a type error, named.
    res = node.set_parameters([Parameter('signal.dead', value=[True])])[0]
    assert not res.successful


# -- calibration.status after hand-set calibration values ---------------------------------

def test_hand_set_status():
    assert hand_set_status('nominal-sim') == 'nominal-sim' + HAND_SET_SUFFIX
    assert hand_set_status('fitted+manual') == 'fitted+manual'
    assert hand_set_status('uncalibrated') == 'uncalibrated'


def test_changed_calibration_value_marks_the_status(node):
    status = node.values['calibration.status']
    assert node.set_parameters([Parameter('calibration.scale', value=1.0)])[0].successful
    assert node.values['calibration.status'] == status  # the value in force: no change
    assert node.set_parameters([Parameter('signal.gain', value=2.0)])[0].successful
    assert node.values['calibration.status'] == status  # not a calibration value
    assert node.set_parameters([Parameter('calibration.scale', value=2)])[0].successful
    assert node.get_parameter('calibration.status').value == status + HAND_SET_SUFFIX
    assert node.values['calibration.status'] == status + HAND_SET_SUFFIX
    assert node._state.calibration_status == status + HAND_SET_SUFFIX  # in /diagnostics
    res = node.set_parameters_atomically([Parameter('calibration.scale', value=3.0),
                                          Parameter('calibration.status', value='lab')])
    assert res.successful and node.values['calibration.status'] == 'lab'
    # A rejected change marks nothing.
    assert not node.set_parameters([Parameter('calibration.scale', value=50.0)])[0].successful
    assert node.values['calibration.status'] == 'lab'


def test_uncalibrated_stays_uncalibrated(ros_context):
    n = SensorNode(KIND, context=ros_context,
                   parameter_overrides=overrides({'calibration.status': 'uncalibrated'}))
    try:
        assert n.set_parameters([Parameter('calibration.scale', value=2.0)])[0].successful
        assert n.values['calibration.status'] == 'uncalibrated'
    finally:
        n.destroy_node()


class _Logger:
    """Stands in for the node's logger: records (level, message)."""

    def __init__(self):
        self.lines = []

    def __getattr__(self, level):
        return lambda msg, *a, **k: self.lines.append((level, msg))


def test_a_value_set_to_the_one_in_force_changes_nothing_and_logs_nothing(node):
    log = _Logger()
    node.get_logger = lambda: log
    state = node._state
    gain = node.values['signal.gain']
    same = [Parameter('signal.gain', value=gain), Parameter('calibration.scale', value=1.0),
            Parameter('use_sim_time', value=False)]
    assert all(r.successful for r in node.set_parameters(same))
    assert node.set_parameters_atomically(same).successful
    assert node._state is state and log.lines == []        # no rebuild, no INFO line
    assert node.values['calibration.status'] == 'nominal-sim'
    # A change still rebuilds and says which parameter changed.
    assert node.set_parameters([Parameter('signal.gain', value=gain + 1.0)])[0].successful
    assert node._state is not state
    assert [lv for lv, _ in log.lines] == ['info'] and 'signal.gain' in log.lines[0][1]


class _LoggedNode(SensorNode):
    """A SensorNode whose log lines (from start-up on) land in :attr:`log`."""

    log = None

    def get_logger(self):
        return type(self).log


@pytest.mark.parametrize('status, warned', [('uncalibrated', True), ('nominal-sim', False),
                                            ('fitted', False)])
def test_a_node_running_uncalibrated_warns(ros_context, status, warned):
    _LoggedNode.log = _Logger()
    n = _LoggedNode(KIND, context=ros_context,
                    parameter_overrides=overrides({'calibration.status': status}))
    try:
        warnings = [m for lv, m in _LoggedNode.log.lines if lv in ('warning', 'warn')]
        assert bool(warnings) is warned, _LoggedNode.log.lines
        if warned:
            assert "running uncalibrated (calibration.status 'uncalibrated')" in warnings[0]
            assert '--params-file' in warnings[0]
        # Set so at run time: said then (the value in force already: nothing at all).
        _LoggedNode.log.lines.clear()
        assert n.set_parameters([Parameter('calibration.status',
                                           value='uncalibrated')])[0].successful
        assert [lv for lv, _ in _LoggedNode.log.lines] == ([] if warned else ['info', 'warning'])
    finally:
        n.destroy_node()
