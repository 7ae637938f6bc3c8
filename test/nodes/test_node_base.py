# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""In-process tests of SensorNode with a toy sensor kind (no sensor core needed)."""

import math

from node_harness import (Harness, level, make_image, overrides, status_values, TOY_KIND,
                          ToyDecoder, wait_for)
import numpy as np
from pipeline_rows import output_row, run_path
import pytest
from rcl_interfaces.msg import ParameterType
from rclpy.parameter import Parameter

from sun_sensor_ros.core.errors import ParameterError
from sun_sensor_ros.core.flags import Flag
from sun_sensor_ros.core.params import resolve_params
from sun_sensor_ros.nodes.sensor_node import SensorNode
from sun_sensor_ros.pipeline.path import build_state, NODE_PARAMS, StampChecker

FAST = {'qos.raw.reliability': 'reliable', 'qos.raw.depth': 1000}


def _node(ctx, params=None, namespace=''):
    values = dict(FAST)
    values.update(params or {})
    return SensorNode(TOY_KIND, context=ctx, namespace=namespace,
                      parameter_overrides=overrides(values))


@pytest.fixture
def harness(ros_context):
    h = Harness(ros_context, _node(ros_context, {'frame_id': 'toy_sensor'}))
    yield h
    h.close()


def test_one_output_pair_per_input_with_copied_stamp_and_frame(harness):
    msgs = [make_image([[3.0, 4.0], [0.0, 0.0]], sec=10 + i, nanosec=123 * i) for i in range(5)]
    harness.send(msgs)
    harness.settle()
    assert len(harness.vectors) == 5 and len(harness.statuses) == 5
    for i, (vec, st) in enumerate(zip(harness.vectors, harness.statuses)):
        assert (vec.header.stamp.sec, vec.header.stamp.nanosec) == (10 + i, 123 * i)
        assert (st.header.stamp.sec, st.header.stamp.nanosec) == (10 + i, 123 * i)
        assert vec.header.frame_id == 'toy_sensor'
        # normalize([3, 4, 1]) = [3, 4, 1] / sqrt(26)
        n = math.sqrt(26.0)
        assert vec.vector.x == pytest.approx(3 / n)
        assert vec.vector.y == pytest.approx(4 / n)
        assert vec.vector.z == pytest.approx(1 / n)
        assert level(st) == 0
        values = status_values(st)
        assert values['flags'] == '0' and values['flag_names'] == ''
        assert values['lit'] == '2' and values['chan'] == '-1'
        assert float(values['sigma_deg']) == pytest.approx(0.1)
        assert st.status[0].hardware_id == 'toy_sensor'
        assert st.status[0].name == '/toy_sun_sensor'


@pytest.mark.parametrize('mutate, field', [
    (lambda m: setattr(m, 'encoding', 'rgb8'), 'encoding'),
    (lambda m: setattr(m, 'height', 3), 'data'),
    (lambda m: (setattr(m, 'data', b''), setattr(m, 'height', 0)), 'height'),
    (lambda m: setattr(m, 'data', bytes(m.data)[:-1]), 'data'),
    (lambda m: setattr(m, 'step', 4), 'step'),
])
def test_malformed_input_gives_bad_input_error_and_node_keeps_working(harness, mutate, field):
    bad = make_image([[1.0, 2.0], [0.0, 0.0]], sec=5, nanosec=7)
    mutate(bad)
    good = make_image([[1.0, 0.0], [0.0, 0.0]], sec=6)
    harness.send([bad, good])
    vec, st = harness.vectors[0], harness.statuses[0]
    assert (vec.header.stamp.sec, vec.header.stamp.nanosec) == (5, 7)
    assert (st.header.stamp.sec, st.header.stamp.nanosec) == (5, 7)
    assert all(math.isnan(c) for c in (vec.vector.x, vec.vector.y, vec.vector.z))
    assert level(st) == 2
    values = status_values(st)
    assert int(values['flags']) == int(Flag.BAD_INPUT)
    assert values['flag_names'] == 'BAD_INPUT'
    assert f"'{field}'" in values['error']
    assert values['lit'] == '0' and values['chan'] == '-1'
    # The next good message decodes normally.
    assert level(harness.statuses[1]) == 0
    assert harness.vectors[1].vector.x == pytest.approx(1 / math.sqrt(2))


def test_nan_input_and_wrong_shape_are_rejected(harness):
    harness.send([make_image([[np.nan, 1.0], [0.0, 0.0]], sec=1),
                  make_image([[1.0, 2.0, 3.0], [0.0, 0.0, 0.0]], sec=2),
                  make_image([[np.inf, 1.0], [0.0, 0.0]], encoding='32FC1', sec=3)])
    for st in harness.statuses:
        assert level(st) == 2 and status_values(st)['flag_names'] == 'BAD_INPUT'
    assert "'data'" in status_values(harness.statuses[0])['error']
    assert "'width'" in status_values(harness.statuses[1])['error']


def test_decoder_exception_never_escapes(harness):
    harness.send([make_image([[999.0, 0.0], [0.0, 0.0]], sec=3),
                  make_image([[0.0, 1.0], [0.0, 0.0]], sec=4)])
    values = status_values(harness.statuses[0])
    assert values['flag_names'] == 'BAD_INPUT'
    assert 'RuntimeError' in values['error'] and 'boom' in values['error']
    assert level(harness.statuses[1]) == 0


def test_invalid_decode_is_error_with_nan_vector(harness):
    harness.send([make_image([[0.0, 0.0], [0.0, 0.0]])])
    vec, st = harness.vectors[0], harness.statuses[0]
    assert math.isnan(vec.vector.x) and level(st) == 2
    assert status_values(st)['flag_names'] == 'NO_SUN'
    assert 'error' not in status_values(st)


def test_stamp_anomalies_are_flagged_but_decoded(harness):
    stamps = [(10, 0), (10, 0), (9, 5), (11, 0), (0, 0)]
    harness.send([make_image([[1.0, 1.0], [0.0, 0.0]], sec=s, nanosec=n) for s, n in stamps])
    names = [status_values(st)['flag_names'] for st in harness.statuses]
    assert names == ['', 'STAMP_ANOMALY', 'STAMP_ANOMALY', '', 'STAMP_ANOMALY']
    assert [level(st) for st in harness.statuses] == [0, 1, 1, 0, 1]
    for vec, (s, n) in zip(harness.vectors, stamps):
        assert (vec.header.stamp.sec, vec.header.stamp.nanosec) == (s, n)
        assert vec.vector.z == pytest.approx(1 / math.sqrt(3))


def test_stamp_checker_reasons():
    c = StampChecker()
    assert [c.check(*s) for s in [(1, 0), (1, 0), (0, 999), (0, 0), (2, 0)]] == [
        '', 'repeated', 'backwards', 'zero', '']


def test_namespace_moves_all_relative_topics(ros_context):
    h = Harness(ros_context, _node(ros_context, namespace='sat1'), namespace='sat1')
    try:
        h.send([make_image([[1.0, 0.0], [0.0, 0.0]])])
        names = dict(h.driver.get_topic_names_and_types())
        assert {'/sat1/raw', '/sat1/sun_vector', '/sat1/status', '/diagnostics'} <= set(names)
    finally:
        h.close()


def test_diagnostics_report_rates_and_calibration(ros_context):
    h = Harness(ros_context, _node(ros_context, {'diagnostics.period_s': 0.2,
                                                 'hardware_id': 'fm-7'}))
    try:
        h.send([make_image([[1.0, 0.0], [0.0, 0.0]], sec=1 + i) for i in range(4)]
               + [make_image([[0.0, 0.0], [0.0, 0.0]], sec=9)])
        wait_for(lambda: any(status_values(d).get('inputs') not in (None, '0')
                             for d in h.diagnostics), step=lambda: h.executor.spin_once(0.02))
        diag = next(d for d in h.diagnostics if status_values(d).get('inputs') != '0')
        values = status_values(diag)
        assert int(values['inputs']) == 5
        assert float(values['valid_fraction']) == pytest.approx(0.8)
        assert float(values['input_rate_hz']) > 0
        assert values['calibration_status'] == 'nominal-sim'
        assert diag.status[0].hardware_id == 'fm-7'
        assert len(h.statuses) == 5 and h.statuses[0].status[0].hardware_id == 'fm-7'
    finally:
        h.close()


# -- parameters at start-up -----------------------------------------------------------------

def test_alias_and_descriptors(ros_context):
    node = _node(ros_context, {'height_mm': 3.5, 'signal.offsets': [1, 2]})
    try:
        assert node.get_parameter('geometry.height_mm').value == 3.5
        assert not node.has_parameter('height_mm')
        assert list(node.get_parameter('signal.offsets').value) == [1.0, 2.0]
        assert list(node.get_parameter('signal.dead').value) == []
        d = node.describe_parameter('geometry.height_mm')
        assert d.read_only and d.type == ParameterType.PARAMETER_DOUBLE
        assert d.floating_point_range[0].from_value == 0.1
        assert d.floating_point_range[0].to_value == 10.0
        assert 'read-only geometry' in d.description
        assert 'height_mm' in d.additional_constraints
        d = node.describe_parameter('signal.count')
        assert (d.integer_range[0].from_value, d.integer_range[0].to_value) == (1, 9)
        assert 'one of plain, fancy' in node.describe_parameter(
            'decoder.method').additional_constraints
        assert 'length 2' in node.describe_parameter('signal.offsets').additional_constraints
        d = node.describe_parameter('qos.raw.reliability')
        assert d.read_only and 'best_effort' in d.additional_constraints
    finally:
        node.destroy_node()


def test_unknown_parameters_are_reported_by_name(ros_context):
    node = _node(ros_context, {'signal.gian': 2.0, 'use_sim_time': False})
    try:
        assert node.unknown_parameters == ['signal.gian']
    finally:
        node.destroy_node()


@pytest.mark.parametrize('params, name', [
    ({'signal.gain': -1.0}, 'signal.gain'),
    ({'signal.gain': 'high'}, 'signal.gain'),
    ({'signal.count': 2.5}, 'signal.count'),
    ({'signal.offsets': [1.0]}, 'signal.offsets'),
    ({'decoder.method': 'magic'}, 'decoder.method'),
    ({'height_mm': 3.0, 'geometry.height_mm': 3.0}, 'geometry.height_mm'),
    ({'qos.raw.depth': 0}, 'qos.raw.depth'),
    ({'decoder.method': 'fancy', 'signal.gain': 0.0}, 'signal.gain'),
])
def test_bad_start_up_values_raise_parameter_error_naming_it(ros_context, params, name):
    with pytest.raises(ParameterError) as err:
        _node(ros_context, params)
    assert err.value.name.startswith(name)
    assert name in str(err.value)


# -- parameters at run time -----------------------------------------------------------------

def test_runtime_changes_validated_and_applied_from_next_message(harness):
    node = harness.node
    harness.send([make_image([[1.0, 0.0], [0.0, 0.0]], sec=1)])
    assert harness.vectors[-1].vector.z == pytest.approx(1 / math.sqrt(2))

    res = node.set_parameters([Parameter('signal.gain', value=-2.0)])[0]
    assert not res.successful and 'signal.gain' in res.reason
    res = node.set_parameters([Parameter('geometry.height_mm', value=4.0)])[0]
    assert not res.successful and 'geometry.height_mm' in res.reason
    res = node.set_parameters([Parameter('decoder.method', value='fancy'),
                               Parameter('signal.gain', value=0.0)])
    assert not all(r.successful for r in res)
    assert node.get_parameter('signal.gain').value == 1.0
    harness.send([make_image([[1.0, 0.0], [0.0, 0.0]], sec=2)])
    assert harness.vectors[-1].vector.z == pytest.approx(1 / math.sqrt(2))  # old in force

    res = node.set_parameters([Parameter('signal.gain', value=3)])[0]  # int for a double
    assert res.successful, res.reason
    assert node.get_parameter('signal.gain').value == 3.0
    res = node.set_parameters([Parameter('frame_id', value='renamed')])[0]
    assert res.successful
    harness.send([make_image([[4.0, 0.0], [0.0, 0.0]], sec=3)])
    assert harness.vectors[-1].vector.x == pytest.approx(0.8)
    assert harness.vectors[-1].vector.z == pytest.approx(0.6)
    assert harness.vectors[-1].header.frame_id == 'renamed'
    assert node.values['signal.gain'] == 3.0


def test_runtime_array_and_wrong_type(harness):
    node = harness.node
    res = node.set_parameters([Parameter('signal.offsets', value=[1, 0])])[0]
    assert res.successful, res.reason
    res = node.set_parameters([Parameter('signal.offsets', value=[1.0, 2.0, 3.0])])[0]
    assert not res.successful and 'signal.offsets' in res.reason
    res = node.set_parameters([Parameter('signal.count', value='x')])[0]
    assert not res.successful
    res = node.set_parameters([Parameter('signal.dead', value=[7])])[0]
    assert not res.successful and 'signal.dead' in res.reason
    harness.send([make_image([[2.0, 0.0], [0.0, 0.0]], sec=3)])
    assert harness.vectors[-1].vector.x == pytest.approx(1 / math.sqrt(2))  # (2-1, 0, 1)


# -- batched decoding -----------------------------------------------------------------------

def _state():
    values, _ = resolve_params(TOY_KIND.specs + NODE_PARAMS, {})
    return build_state(TOY_KIND, values)


def test_batch_is_one_decoder_call_and_isolates_bad_messages():
    state = _state()
    msgs = [make_image([[float(i), 1.0], [0.0, 0.0]], sec=i) for i in range(1, 6)]
    msgs[2].encoding = 'rgb8'
    ToyDecoder.calls.clear()
    out = run_path(msgs, state, StampChecker())
    assert ToyDecoder.calls == [4]  # the four good messages in one decoder call
    for i, msg in enumerate(msgs):
        alone = output_row(run_path([msg], state, StampChecker()), 0)
        row = output_row(out, i)
        assert (row.problem, row.error, row.flags, row.message) == (
            alone.problem, alone.error, alone.flags, alone.message)
        np.testing.assert_array_equal([row.x, row.y, row.z], [alone.x, alone.y, alone.z])
    row = output_row(out, 2)
    assert row.problem == 'input:encoding' and "'encoding'" in row.error
    assert row.flags & int(Flag.BAD_INPUT)


def test_a_decoder_exception_falls_back_to_one_sample_at_a_time():
    state = _state()
    msgs = [make_image([[999.0, 0.0], [0.0, 0.0]], sec=1),
            make_image([[1.0, 0.0], [0.0, 0.0]], sec=2)]
    ToyDecoder.calls.clear()
    out = run_path(msgs, state, StampChecker())
    assert ToyDecoder.calls == [2, 1, 1]  # the batch call raised: retried one by one
    assert output_row(out, 0).problem == 'decoder' and 'boom' in output_row(out, 0).error
    assert output_row(out, 0).flags & int(Flag.BAD_INPUT) and math.isnan(output_row(out, 0).x)
    row = output_row(out, 1)
    assert row.problem == '' and row.x == pytest.approx(1 / math.sqrt(2))
