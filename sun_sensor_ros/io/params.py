# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Parameter specifications and ROS 2 parameter YAML files, without rclpy.

Every sensor module declares its parameters once, as a tuple of :class:`ParamSpec`. The
nodes turn the specs into rclpy ParameterDescriptors; the command-line tools validate a
YAML file against the same specs. Parameter YAML follows the ROS 2 layout::

    /**/quadrant_sun_sensor:
      ros__parameters:
        frame_id: sun_sensor
        geometry:
          pinhole_height_mm: 5.0

Nested maps flatten to dotted names (``geometry.pinhole_height_mm``).
"""

from dataclasses import dataclass
import math
import os
from pathlib import Path
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import yaml

from sun_sensor_ros.errors import ParameterError
from sun_sensor_ros.io.atomic import atomic_write_text

__all__ = [
    'ParamSpec',
    'coerce_value',
    'dump_params_yaml',
    'load_params_file',
    'resolve_params',
    'unflatten',
    'write_params_file',
]

_SCALAR_KINDS = ('double', 'integer', 'bool', 'string')


@dataclass(frozen=True)
class ParamSpec:
    """One parameter: its full dotted name, typed default, description and bounds.

    The kind (double, integer, bool, string or an ``_array`` of one of them) is taken from
    ``kind`` or, if empty, from the default. ``min``/``max`` bound scalars and every element
    of numeric arrays; ``length`` fixes an array's length (``min_length`` bounds it);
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


def _flatten(prefix: str, tree: Mapping[str, Any], out: Dict[str, Any]) -> None:
    for k, v in tree.items():
        key = f'{prefix}.{k}' if prefix else str(k)
        if isinstance(v, Mapping):
            _flatten(key, v, out)
        else:
            out[key] = v


def _key_matches(key: str, node_name: str, namespace: str) -> int:
    """Return a match priority (0 = no match) of a YAML top-level key for a node."""
    key = key.rstrip('/')
    full = (namespace.rstrip('/') + '/' + node_name) if namespace.strip('/') else '/' + node_name
    if key in ('/**', '**'):
        return 1
    if key.startswith('/**/') and key[len('/**/'):] == node_name:
        return 2
    if key == node_name and not namespace.strip('/'):
        return 3
    if key == full or ('/' + key.lstrip('/')) == full:
        return 3
    return 0


def load_params_file(path: Union[str, os.PathLike], node_name: str,
                     namespace: str = '/') -> Dict[str, Any]:
    """Read a ROS 2 parameter YAML and return the flat overrides that apply to a node.

    Entries are merged from the least to the most specific key (``/**``, then
    ``/**/node_name``, then the node's full name), as rcl does. Raises
    :class:`ParameterError` (name ``params_file``) for a missing or unreadable file or a
    layout that is not a parameter file.
    """
    p = Path(path)
    if not p.is_file():
        raise ParameterError('params_file', f"no such file: '{p}'")
    try:
        doc = yaml.safe_load(p.read_text(encoding='utf-8'))
    except (OSError, yaml.YAMLError) as exc:
        raise ParameterError('params_file', f"cannot parse '{p}': {exc}") from None
    if not isinstance(doc, Mapping):
        raise ParameterError('params_file', f"'{p}' is not a map of node names")
    matches = []
    for key, body in doc.items():
        prio = _key_matches(str(key), node_name, namespace)
        if not prio:
            continue
        if not isinstance(body, Mapping) or not isinstance(body.get('ros__parameters'),
                                                           Mapping):
            raise ParameterError('params_file',
                                 f"'{p}': entry '{key}' has no 'ros__parameters' map")
        matches.append((prio, body['ros__parameters']))
    out: Dict[str, Any] = {}
    for _, params in sorted(matches, key=lambda m: m[0]):
        _flatten('', params, out)
    return out


def unflatten(values: Mapping[str, Any]) -> Dict[str, Any]:
    """Turn flat dotted names into nested maps (the inverse of the YAML flattening)."""
    root: Dict[str, Any] = {}
    for name, value in values.items():
        node = root
        *parents, leaf = name.split('.')
        for part in parents:
            node = node.setdefault(part, {})
        node[leaf] = value
    return root


class _ParamsDumper(yaml.SafeDumper):
    """Block-style maps, flow-style lists of scalars: how hand-written params files look."""


def _represent_list(dumper: yaml.SafeDumper, data: list) -> yaml.Node:
    flow = all(not isinstance(v, (list, dict)) for v in data)
    return dumper.represent_sequence('tag:yaml.org,2002:seq', data, flow_style=flow)


_ParamsDumper.add_representer(list, _represent_list)


def dump_params_yaml(node_name: str, values: Mapping[str, Any], header: str = '') -> str:
    """Render a parameter YAML keyed ``/**/node_name`` (loads in any namespace)."""
    body = yaml.dump({f'/**/{node_name}': {'ros__parameters': unflatten(values)}},
                     Dumper=_ParamsDumper, sort_keys=False, default_flow_style=False, width=99)
    lines = ''.join(f'# {line}\n' if line else '#\n' for line in header.splitlines())
    return lines + body


def write_params_file(path: Union[str, os.PathLike], node_name: str,
                      values: Mapping[str, Any], header: str = '',
                      specs: Optional[Iterable[ParamSpec]] = None) -> None:
    """Validate (if ``specs`` is given) and write a parameter YAML atomically."""
    if specs is not None:
        resolve_params(list(specs), values)
    atomic_write_text(path, dump_params_yaml(node_name, values, header))
