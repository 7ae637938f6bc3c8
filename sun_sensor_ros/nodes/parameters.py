# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""ROS 2 parameters from :class:`sun_sensor_ros.core.params.ParamSpec` tuples.

Start-up: the node's overrides (``--params-file``, ``-p`` or the ``parameter_overrides``
constructor argument) are read, top-level aliases mapped to their full names (for example
``pinhole_height_mm`` -> ``geometry.pinhole_height_mm``), unknown names reported, and every
value validated by :func:`sun_sensor_ros.core.params.resolve_params` *before* anything is
declared, so a bad value raises :class:`ParameterError` naming the parameter instead of an
rclpy type exception. Each spec is then declared with a ParameterDescriptor (description,
range, read_only, additional constraints) and its validated value.

Every declared parameter holds a value, also an empty array: rclpy keeps a parameter
declared by type only NOT_SET, and its GetParameters service then answers nothing for a whole
request (``ros2 param dump`` printed ``ros__parameters: {}``). An empty array is declared
writable by type, set to the typed empty value, and made read-only afterwards if the spec is.

Run time: :class:`RuntimeParameters` installs the three rclpy callbacks: pre-set (an
integer given for a double becomes a float; an empty array of any type, as the ``ros2`` CLI
sends ``[]``, becomes the empty array of the declared type; a change of calibration values
without a ``calibration.status`` in the same call also sets the status to say so, see
:func:`hand_set_status`), on-set (validation; rejects with a reason that names the
parameter, the previous values stay in force) and post-set (hands the new values and the
names that changed to the node, which rebuilds its decoder so the change applies from the
next message).
"""

import array
from typing import Any, Callable, Dict, List, Mapping, Sequence, Tuple

from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                SetParametersResult)
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.parameter import Parameter

from sun_sensor_ros.core.errors import ParameterError
from sun_sensor_ros.core.params import CALIBRATION_STATUS, coerce_value, ParamSpec, UNCALIBRATED

__all__ = [
    'HAND_SET_SUFFIX',
    'RuntimeParameters',
    'declare_specs',
    'descriptor_for',
    'hand_set_status',
    'read_overrides',
]

# The parameter that says where the calibration values come from, and what it gets when
# they are changed at run time without it (see hand_set_status).
HAND_SET_SUFFIX = '+manual'
_CALIBRATION_PREFIX = 'calibration.'

_TYPES = {
    'bool': Parameter.Type.BOOL,
    'integer': Parameter.Type.INTEGER,
    'double': Parameter.Type.DOUBLE,
    'string': Parameter.Type.STRING,
    'bool_array': Parameter.Type.BOOL_ARRAY,
    'integer_array': Parameter.Type.INTEGER_ARRAY,
    'double_array': Parameter.Type.DOUBLE_ARRAY,
    'string_array': Parameter.Type.STRING_ARRAY,
}
# Every array type a client may send an empty array as (rclpy infers BYTE_ARRAY for []).
_ARRAY_TYPES = frozenset(t for name, t in _TYPES.items() if name.endswith('_array')) | {
    Parameter.Type.BYTE_ARRAY}


def descriptor_for(spec: ParamSpec) -> ParameterDescriptor:
    """Return the ParameterDescriptor of a spec.

    Numeric bounds become a FloatingPointRange (doubles) or IntegerRange (integers, bounds
    rounded inwards); for arrays the bounds apply to every element, so they go into
    ``additional_constraints`` text instead (rclpy checks ranges on scalars only), together
    with choices and length limits.
    """
    kind = spec.type_name
    desc = ParameterDescriptor(name=spec.name, type=_TYPES[kind].value,
                               description=spec.description, read_only=spec.read_only)
    has_range = spec.min is not None or spec.max is not None
    if has_range and kind == 'double':
        desc.floating_point_range = [FloatingPointRange(
            from_value=float(spec.min) if spec.min is not None else -float('inf'),
            to_value=float(spec.max) if spec.max is not None else float('inf'), step=0.0)]
    elif has_range and kind == 'integer':
        lo = int(-(-spec.min // 1)) if spec.min is not None else -(2 ** 63)
        hi = int(spec.max // 1) if spec.max is not None else 2 ** 63 - 1
        desc.integer_range = [IntegerRange(from_value=lo, to_value=hi, step=0)]
    text = spec.range_text()
    if text:
        desc.additional_constraints = ('each element in ' + text) if (
            spec.is_array and has_range) else text
    if spec.aliases:
        extra = 'also accepted at start-up as: ' + ', '.join(spec.aliases)
        desc.additional_constraints = '; '.join(p for p in (desc.additional_constraints, extra)
                                                if p)
    return desc


def _plain(value: Any) -> Any:
    """Turn rclpy array values (array.array, tuples, numpy) into lists."""
    if isinstance(value, (array.array, tuple)):
        return list(value)
    if hasattr(value, 'tolist') and not isinstance(value, (str, bytes)):
        return value.tolist()
    return value


def read_overrides(node: Node) -> Dict[str, Any]:
    """Return the node's start-up parameter overrides as ``{name: python value}``.

    rclpy keeps them (params files, ``-p`` arguments and the constructor's
    ``parameter_overrides``) in ``Node._parameter_overrides``; there is no public accessor
    before declaration, so this is the one place that reads it.
    """
    overrides = getattr(node, '_parameter_overrides', {}) or {}
    return {name: _plain(param.value) for name, param in overrides.items()}


def declare_specs(node: Node, specs: Sequence[ParamSpec], values: Mapping[str, Any]) -> None:
    """Declare every spec on ``node`` with its descriptor and validated value.

    Overrides are ignored here on purpose: ``values`` already holds them, validated and in
    canonical types (an integer written for a double is a float), so rclpy's type check of
    raw overrides cannot fire. rclpy exceptions are re-raised as ParameterError naming the
    parameter.
    """
    for spec in specs:
        value = values[spec.name]
        desc = descriptor_for(spec)
        try:
            if spec.is_array and not value:
                _declare_empty_array(node, spec, desc)
            else:
                node.declare_parameter(spec.name, value, desc, ignore_override=True)
        except (ParameterException, TypeError, ValueError) as exc:
            raise ParameterError(spec.name, f'cannot declare: {exc}') from None


def _declare_empty_array(node: Node, spec: ParamSpec, desc: ParameterDescriptor) -> None:
    """Declare an array spec whose value is empty, with that typed empty value.

    ``declare_parameter(name, [])`` would infer BYTE_ARRAY from the empty list, and a
    declaration by type alone stays NOT_SET. So: declare by type with a writable copy of
    the descriptor, set ``Parameter(name, <type>, [])``, then apply the real descriptor
    (read-only geometry becomes read-only only once it holds its value).
    """
    kind = _TYPES[spec.type_name]
    writable = descriptor_for(spec)
    writable.read_only = False
    node.declare_parameter(spec.name, kind, writable, ignore_override=True)
    result = node.set_parameters([Parameter(spec.name, kind, [])])[0]
    if not result.successful:
        raise ValueError(result.reason)
    if desc.read_only:
        node.set_descriptor(spec.name, desc)


def _from_parameter(spec: ParamSpec, param: Parameter) -> Any:
    """Return the validated Python value of a runtime parameter (raises ParameterError)."""
    return coerce_value(spec, _plain(param.value))


def hand_set_status(status: str) -> str:
    """Return the ``calibration.status`` after calibration values were changed by hand.

    ``status`` with :data:`HAND_SET_SUFFIX` appended ('nominal-sim' -> 'nominal-sim+manual'):
    the values no longer are the ones the status names, and where they started from stays
    visible. 'uncalibrated' stays as it is (hand-set values are no calibration, the decoders
    keep flagging NOT_CALIBRATED), and so does a status already marked.
    """
    if status == UNCALIBRATED or status.endswith(HAND_SET_SUFFIX):
        return status
    return status + HAND_SET_SUFFIX


def _typed(spec: ParamSpec, param: Parameter) -> Parameter:
    """Return ``param`` in the declared type where the type only looks different.

    An integer for a double (array) becomes a float (array); an empty array of any type
    (the CLI types ``[]`` as BOOL_ARRAY, ``Parameter(name, value=[])`` is BYTE_ARRAY) is the
    empty array of the declared type.
    """
    kind = _TYPES[spec.type_name]
    if param.type_ == kind:
        return param
    if spec.is_array and param.type_ in _ARRAY_TYPES and len(param.value) == 0:
        return Parameter(param.name, kind, [])
    if kind == Parameter.Type.DOUBLE and param.type_ == Parameter.Type.INTEGER:
        return Parameter(param.name, kind, float(param.value))
    if kind == Parameter.Type.DOUBLE_ARRAY and param.type_ == Parameter.Type.INTEGER_ARRAY:
        return Parameter(param.name, kind, [float(v) for v in param.value])
    return param


class RuntimeParameters:
    """Validate and apply runtime ``set_parameters`` against the specs.

    ``check(values)`` is called with the full candidate values (every spec name) and must
    raise ParameterError (or ValueError) to reject the change: the node uses it to build
    its configuration once, so cross-parameter rules are enforced too. ``apply(values,
    built, changed)`` is called after rclpy stored the parameters, with the names whose
    value changed (never empty); it must not fail. A set that changes no value of the specs
    (the values in force again, as ``ros2 param load`` of the node's own dump sends them,
    or only rclpy's own parameters such as ``use_sim_time``) neither checks nor applies
    anything.

    Calibration values (``calibration.*``) changed without ``calibration.status`` get the
    status of :func:`hand_set_status` in the same atomic set, unless the same call sets the
    status itself: the same ``set_parameters_atomically``, or the same SetParameters
    request (``ros2 param set`` / ``ros2 param load`` send one request that rclpy applies
    parameter by parameter; the node's set_parameters service callback is wrapped to see
    the whole request, whatever the order of its parameters).
    """

    def __init__(self, node: Node, specs: Sequence[ParamSpec], values: Dict[str, Any],
                 check: Callable[[Dict[str, Any]], Any],
                 apply: Callable[[Dict[str, Any], Any, List[str]], None]) -> None:
        """Install the pre-, on- and post-set callbacks on ``node``."""
        self._node = node
        self._specs = {s.name: s for s in specs}
        self.values = dict(values)
        self._check = check
        self._apply = apply
        self._pending: Tuple[Dict[str, Any], Any] = ({}, None)
        self._status_in_request = False
        node.add_pre_set_parameters_callback(self._pre_set)
        node.add_on_set_parameters_callback(self._on_set)
        node.add_post_set_parameters_callback(self._post_set)
        service = node.get_fully_qualified_name().rstrip('/') + '/set_parameters'
        for srv in node.services:  # none with start_parameter_services=False
            if srv.service_name == service:
                srv.callback = self._request_scope(srv.callback)

    def _request_scope(self, callback: Callable[[Any, Any], Any]) -> Callable[[Any, Any], Any]:
        """Wrap the SetParameters service callback: note whether the request sets the status."""
        def handle(request: Any, response: Any) -> Any:
            self._status_in_request = any(p.name == CALIBRATION_STATUS
                                          for p in request.parameters)
            try:
                return callback(request, response)
            finally:
                self._status_in_request = False
        return handle

    def _pre_set(self, params: List[Parameter]) -> List[Parameter]:
        out = [_typed(self._specs[p.name], p) if p.name in self._specs else p for p in params]
        names = {p.name for p in out}
        if (CALIBRATION_STATUS in self._specs and CALIBRATION_STATUS not in names
                and not self._status_in_request and self._calibration_changed(out)):
            status = hand_set_status(str(self.values[CALIBRATION_STATUS]))
            out.append(Parameter(CALIBRATION_STATUS, Parameter.Type.STRING, status))
        return out

    def _calibration_changed(self, params: List[Parameter]) -> bool:
        """Return True if ``params`` give a calibration value other than the one in force."""
        for p in params:
            spec = self._specs.get(p.name)
            if (spec is not None and p.name.startswith(_CALIBRATION_PREFIX)
                    and not spec.read_only and _plain(p.value) != self.values[p.name]):
                return True
        return False

    def _on_set(self, params: List[Parameter]) -> SetParametersResult:
        candidate = dict(self.values)
        try:
            for p in params:
                spec = self._specs.get(p.name)
                if spec is None:
                    continue  # rclpy's own parameters (use_sim_time, ...)
                if spec.read_only:
                    raise ParameterError(p.name, 'is read-only (geometry and QoS are fixed '
                                         'at start-up)')
                if p.type_ == Parameter.Type.NOT_SET:
                    raise ParameterError(p.name, 'cannot be undeclared')
                candidate[p.name] = _from_parameter(spec, p)
            if candidate == self.values:
                self._pending = ({}, None)
                return SetParametersResult(successful=True)
            built = self._check(candidate)
        except ParameterError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        except (ValueError, TypeError) as exc:
            names = ', '.join(p.name for p in params)
            return SetParametersResult(successful=False,
                                       reason=f"parameter '{names}': rejected: {exc}")
        self._pending = (candidate, built)
        return SetParametersResult(successful=True)

    def _post_set(self, params: List[Parameter]) -> None:
        candidate, built = self._pending
        if not candidate:
            return
        changed = [name for name, value in candidate.items() if value != self.values[name]]
        self.values = candidate
        self._pending = ({}, None)
        self._apply(candidate, built, changed)
