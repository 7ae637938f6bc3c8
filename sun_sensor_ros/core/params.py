# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Parameter specifications: name, type, default, range, description; validation of values.

Every sensor kind declares its parameters once, as a tuple of :class:`ParamSpec`. The
nodes turn the specs into rclpy ParameterDescriptors (:mod:`sun_sensor_ros.nodes.parameters`),
the tools validate YAML files against the same specs (:mod:`sun_sensor_ros.io.params`),
and the configurations are built from the validated values. Names are dotted
(``geometry.pinhole_height_mm``), as nested YAML maps flatten to.
"""

from dataclasses import dataclass
import math
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

from sun_sensor_ros.core.errors import ParameterError

__all__ = ['CALIBRATION_STATUS', 'COMMON_PARAMS', 'DECODER_METHOD', 'FRAME_ID',
           'MOUNTING_RPY_DEG', 'ParamSpec', 'UNCALIBRATED', 'coerce_value',
           'fields_from_table', 'params_from_fields', 'resolve_params']

# Parameter names every kind's specs use the same way (the node and the tools read them).
#: frame_id of the published sun vector.
FRAME_ID = 'frame_id'
#: Where the calibration values came from ('nominal-sim', 'fitted', 'uncalibrated', ...).
CALIBRATION_STATUS = 'calibration.status'
#: The status of a sensor running on built-in defaults (no calibration of its own).
UNCALIBRATED = 'uncalibrated'
#: The decoder method in force.
DECODER_METHOD = 'decoder.method'

_SCALAR_KINDS = ('double', 'integer', 'bool', 'string')


@dataclass(frozen=True)
class ParamSpec:
    """One parameter: its full dotted name, typed default, description and bounds.

    The kind (double, integer, bool, string or an ``_array`` of one of them) is taken from
    ``kind`` or, if empty, from the default. ``min``/``max`` bound scalars and every element
    of numeric arrays; ``length`` fixes an array's length (``min_length`` bounds it;
    ``lengths`` lists the accepted ones, e.g. ``(0, 3)`` for an optional vector);
    ``choices`` restricts strings; ``aliases`` are other accepted names (for example the
    top-level ``pinhole_height_mm`` for ``geometry.pinhole_height_mm``). ``read_only``
    parameters (geometry) cannot change after start-up.
    """

    name: str
    default: Any
    description: str
    min: Optional[float] = None
    max: Optional[float] = None
    read_only: bool = False
    choices: Tuple[str, ...] = ()
    length: Optional[int] = None
    min_length: int = 0
    aliases: Tuple[str, ...] = ()
    kind: str = ''
    lengths: Tuple[int, ...] = ()

    @property
    def type_name(self) -> str:
        """Return the kind: 'double', 'integer', 'bool', 'string' or '<scalar>_array'."""
        if self.kind:
            return self.kind
        return _kind_of(self.default, self.name)

    @property
    def is_array(self) -> bool:
        """Return True for array parameters."""
        return self.type_name.endswith('_array')

    def range_text(self) -> str:
        """Human-readable bounds, for descriptors and error messages."""
        parts = []
        if self.min is not None or self.max is not None:
            parts.append(f'[{self.min if self.min is not None else "-inf"}, '
                         f'{self.max if self.max is not None else "inf"}]')
        if self.choices:
            parts.append('one of ' + ', '.join(self.choices))
        if self.length is not None:
            parts.append(f'length {self.length}')
        elif self.lengths:
            parts.append('length ' + ' or '.join(str(n) for n in self.lengths))
        elif self.min_length:
            parts.append(f'length >= {self.min_length}')
        return '; '.join(parts)


def _kind_of(value: Any, name: str) -> str:
    if isinstance(value, bool):
        return 'bool'
    if isinstance(value, int):
        return 'integer'
    if isinstance(value, float):
        return 'double'
    if isinstance(value, str):
        return 'string'
    if isinstance(value, (list, tuple)):
        if not value:
            raise ValueError(f'{name}: empty array default needs an explicit kind')
        return _kind_of(value[0], name) + '_array'
    raise ValueError(f'{name}: unsupported default type {type(value).__name__}')


def _coerce_scalar(kind: str, value: Any, name: str) -> Any:
    if kind == 'bool':
        if isinstance(value, bool):
            return value
        raise ParameterError(name, f'expected a bool, got {value!r}')
    if kind == 'integer':
        if isinstance(value, bool) or not isinstance(value, int):
            raise ParameterError(name, f'expected an integer, got {value!r}')
        return int(value)
    if kind == 'double':
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ParameterError(name, f'expected a number, got {value!r}')
        v = float(value)
        if not math.isfinite(v):
            raise ParameterError(name, f'expected a finite number, got {value!r}')
        return v
    if kind == 'string':
        if not isinstance(value, str):
            raise ParameterError(name, f'expected a string, got {value!r}')
        return value
    raise ValueError(kind)


def coerce_value(spec: ParamSpec, value: Any) -> Any:
    """Validate ``value`` against ``spec`` and return it in canonical Python type.

    Integers are accepted for doubles; bools never stand for numbers. Raises
    :class:`ParameterError` naming ``spec.name`` and the reason.
    """
    kind = spec.type_name
    if spec.is_array:
        if not isinstance(value, (list, tuple)):
            raise ParameterError(spec.name, f'expected a list, got {value!r}')
        base = kind[:-len('_array')]
        out = [_coerce_scalar(base, v, f'{spec.name}[{i}]') for i, v in enumerate(value)]
        if spec.length is not None and len(out) != spec.length:
            raise ParameterError(spec.name, f'expected {spec.length} values, got {len(out)}')
        if spec.lengths and len(out) not in spec.lengths:
            raise ParameterError(spec.name, 'expected ' + ' or '.join(
                str(k) for k in spec.lengths) + f' values, got {len(out)}')
        if len(out) < spec.min_length:
            raise ParameterError(spec.name,
                                 f'expected at least {spec.min_length} values, got {len(out)}')
        for i, v in enumerate(out):
            _check_bounds(spec, v, f'{spec.name}[{i}]')
        return out
    out = _coerce_scalar(kind, value, spec.name)
    _check_bounds(spec, out, spec.name)
    return out


def _check_bounds(spec: ParamSpec, v: Any, label: str) -> None:
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        if spec.min is not None and v < spec.min:
            raise ParameterError(label, f'{v} is below the minimum {spec.min}')
        if spec.max is not None and v > spec.max:
            raise ParameterError(label, f'{v} is above the maximum {spec.max}')
    if spec.choices and isinstance(v, str) and v not in spec.choices:
        raise ParameterError(label, f"'{v}' is not one of {', '.join(spec.choices)}")


#: Mounting of the sensor on the spacecraft (every kind has it, :data:`COMMON_PARAMS`).
MOUNTING_RPY_DEG = 'mounting.rpy_deg'

#: Sensor-level parameters every kind has, after its own (:attr:`SensorKind.specs`).
COMMON_PARAMS: Tuple[ParamSpec, ...] = (
    ParamSpec(MOUNTING_RPY_DEG, [], 'orientation of the sensor frame in the spacecraft body '
              'frame as URDF roll, pitch, yaw (deg): R = Rz(yaw) Ry(pitch) Rx(roll) turns '
              'sensor-frame vectors into the body frame; empty: not known (body-frame gyro '
              'rates cannot then be used)', kind='double_array', min=-180.0, max=180.0,
              lengths=(0, 3), read_only=True),
)


def resolve_params(specs: Sequence[ParamSpec], overrides: Mapping[str, Any]
                   ) -> Tuple[Dict[str, Any], List[str]]:
    """Merge ``overrides`` (flat dotted names) over the spec defaults and validate.

    Returns ``(values, unknown)``: every spec name with its validated value, and the sorted
    override names that match no spec or alias (callers warn about those by name). Raises
    :class:`ParameterError` for the first invalid value, or for a parameter given twice
    (under its name and an alias).
    """
    by_name = {s.name: s for s in specs}
    alias_of = {a: s.name for s in specs for a in s.aliases}
    values = {s.name: coerce_value(s, s.default) for s in specs}
    seen: Dict[str, str] = {}
    unknown = []
    for key, value in overrides.items():
        name = key if key in by_name else alias_of.get(key)
        if name is None:
            unknown.append(key)
            continue
        if name in seen:
            raise ParameterError(name, f"given twice, as '{seen[name]}' and '{key}'")
        seen[name] = key
        values[name] = coerce_value(by_name[name], value)
    return values, sorted(unknown)


# A parameter table: rows (dotted name, config field name, ParamSpec keyword arguments).
ParamTable = Sequence[Tuple[str, str, Mapping[str, Any]]]


def _element_type(spec: Mapping[str, Any]) -> type:
    """Return int for an integer-array parameter, else float (element type of a list)."""
    default = spec.get('default')
    return int if isinstance(default, list) and default and isinstance(default[0], int) \
        else float


def fields_from_table(table: ParamTable, specs: Sequence[ParamSpec],
                      values: Mapping[str, Any], what: str) -> Dict[str, Any]:
    """Return config field values (arrays as tuples) of ``values`` resolved against ``specs``.

    ``table`` maps each dotted name to its config field; ParameterError names the first
    unknown parameter (``what``: the kind, for the message) or the first bad value.
    """
    # The common parameters are no config field of any kind, but belong to its values.
    resolved, unknown = resolve_params(tuple(specs) + COMMON_PARAMS, values)
    if unknown:
        raise ParameterError(unknown[0], f'unknown {what} parameter')
    out = {}
    for name, fname, spec in table:
        v = resolved[name]
        out[fname] = tuple(_element_type(spec)(x) for x in v) if isinstance(v, list) else v
    return out


def params_from_fields(table: ParamTable, config: Any) -> Dict[str, Any]:
    """Return the dotted-name mapping of ``config``'s fields (tuples as lists)."""
    out: Dict[str, Any] = {}
    for name, fname, spec in table:
        v = getattr(config, fname)
        out[name] = [_element_type(spec)(x) for x in v] if isinstance(v, tuple) else v
    return out
