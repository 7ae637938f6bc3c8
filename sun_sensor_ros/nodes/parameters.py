# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""ROS 2 parameters from :class:`sun_sensor_ros.io.params.ParamSpec` tuples.

Start-up: the node's overrides (``--params-file``, ``-p`` or the ``parameter_overrides``
constructor argument) are read, top-level aliases mapped to their full names (for example
``pinhole_height_mm`` -> ``geometry.pinhole_height_mm``), unknown names reported, and every
value validated by :func:`sun_sensor_ros.io.params.resolve_params` *before* anything is
declared, so a bad value raises :class:`ParameterError` naming the parameter instead of an
rclpy type exception. Each spec is then declared with a ParameterDescriptor (description,
range, read_only, additional constraints) and its validated value.

Run time: :class:`RuntimeParameters` installs the three rclpy callbacks: pre-set (an
integer given for a double becomes a float), on-set (validation; rejects with a reason that
names the parameter, the previous values stay in force) and post-set (hands the new values to
the node, which rebuilds its decoder so the change applies from the next message).
"""

import array
from typing import Any, Callable, Dict, List, Mapping, Sequence, Tuple

from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                SetParametersResult)
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.parameter import Parameter

from sun_sensor_ros.errors import ParameterError
from sun_sensor_ros.io.params import coerce_value, ParamSpec
# The ROS-free part (node-level specs, start-up validation) lives in the shared pipeline.
from sun_sensor_ros.pipeline import IGNORED_PARAMETERS, NODE_PARAMS, resolve_node_params

__all__ = [
    'IGNORED_PARAMETERS',
    'NODE_PARAMS',
    'RuntimeParameters',
    'declare_specs',
    'descriptor_for',
    'read_overrides',
    'resolve_node_params',
]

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
                # An empty list carries no element type: declare by type, then set it.
                node.declare_parameter(spec.name, _TYPES[spec.type_name], desc,
                                       ignore_override=True)
                if not spec.read_only:
                    node.set_parameters([Parameter(spec.name, _TYPES[spec.type_name], [])])
            else:
                node.declare_parameter(spec.name, value, desc, ignore_override=True)
        except (ParameterException, TypeError, ValueError) as exc:
            raise ParameterError(spec.name, f'cannot declare: {exc}') from None


def _from_parameter(spec: ParamSpec, param: Parameter) -> Any:
    """Return the validated Python value of a runtime parameter (raises ParameterError)."""
    return coerce_value(spec, _plain(param.value))


class RuntimeParameters:
    """Validate and apply runtime ``set_parameters`` against the specs.

    ``check(values)`` is called with the full candidate values (every spec name) and must
    raise ParameterError (or ValueError) to reject the change: the node uses it to build
    its configuration once, so cross-parameter rules are enforced too. ``apply(values)``
    is called after rclpy stored the parameters; it must not fail.
    """

    def __init__(self, node: Node, specs: Sequence[ParamSpec], values: Dict[str, Any],
                 check: Callable[[Dict[str, Any]], Any],
                 apply: Callable[[Dict[str, Any], Any], None]) -> None:
        """Install the pre-, on- and post-set callbacks on ``node``."""
        self._specs = {s.name: s for s in specs}
        self.values = dict(values)
        self._check = check
        self._apply = apply
        self._pending: Tuple[Dict[str, Any], Any] = ({}, None)
        node.add_pre_set_parameters_callback(self._pre_set)
        node.add_on_set_parameters_callback(self._on_set)
        node.add_post_set_parameters_callback(self._post_set)

    def _pre_set(self, params: List[Parameter]) -> List[Parameter]:
        out = []
        for p in params:
            spec = self._specs.get(p.name)
            if spec is not None and spec.type_name == 'double' \
                    and p.type_ == Parameter.Type.INTEGER:
                p = Parameter(p.name, Parameter.Type.DOUBLE, float(p.value))
            elif spec is not None and spec.type_name == 'double_array' \
                    and p.type_ == Parameter.Type.INTEGER_ARRAY:
                p = Parameter(p.name, Parameter.Type.DOUBLE_ARRAY, [float(v) for v in p.value])
            out.append(p)
        return out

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
        self.values = candidate
        self._pending = ({}, None)
        self._apply(candidate, built)
