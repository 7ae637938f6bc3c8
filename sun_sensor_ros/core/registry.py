# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The registry of sensor kinds: one line per kind, the only list of kinds in the package.

A kind is the module that exports ``KIND`` (a :class:`~sun_sensor_ros.core.kind.SensorKind`);
it is imported the first time it is asked for, so listing the kinds costs nothing.
Adding a kind is a new folder under ``sun_sensor_ros/core/`` and one line here.

Model classes of parts without a kind of their own (the gap diagnosis's alternatives to a
nominal class, :mod:`sun_sensor_ros.core.model_class`) are listed the same way: a module
exporting ``MODEL``, one line each; :func:`model_classes` adds the kinds' own classes (their
gap parts', :meth:`~sun_sensor_ros.core.parts.GapPart.model_classes`).
"""

from importlib import import_module
from typing import List, Optional, Tuple, TYPE_CHECKING

from sun_sensor_ros.core.errors import ParameterError
from sun_sensor_ros.core.kind import SensorKind

if TYPE_CHECKING:  # pragma: no cover - typing only
    from sun_sensor_ros.core.model_class import ModelClass

__all__ = ['get_kind', 'kind_names', 'kinds', 'model_classes']

# name -> module exporting KIND (the kind's folder).
_KINDS = {
    'quadrant': 'sun_sensor_ros.core.quadrant',
    'array': 'sun_sensor_ros.core.array',
    'psd': 'sun_sensor_ros.core.psd',
    'css': 'sun_sensor_ros.core.css',
}

# name -> module exporting MODEL (a model class without a kind).
_MODEL_CLASSES = {
    'cosine_diodes': 'sun_sensor_ros.core.cosine_diodes',
}


def kind_names() -> Tuple[str, ...]:
    """Return the names of every registered kind, in registry order."""
    return tuple(_KINDS)


def get_kind(name: str) -> SensorKind:
    """Return the kind called ``name``; ParameterError('sensor') naming the choices else."""
    module = _KINDS.get(name)
    if module is None:
        raise ParameterError('sensor', f"'{name}' is not one of {', '.join(_KINDS)}")
    kind = import_module(module).KIND
    assert kind.name == name, f'{module}.KIND is called {kind.name!r}, registered as {name!r}'
    return kind


def kinds() -> Tuple[SensorKind, ...]:
    """Return every registered kind (imports each)."""
    return tuple(get_kind(n) for n in _KINDS)


def model_classes(sample_shape: Optional[Tuple[int, ...]] = None) -> Tuple['ModelClass', ...]:
    """Return every registered model class (of raw samples of ``sample_shape`` if given).

    The registered classes without a kind first, then each kind's own, in registry order.
    """
    out: List['ModelClass'] = [import_module(m).MODEL for m in _MODEL_CLASSES.values()]
    from sun_sensor_ros.core.parts import find_part, GAP
    for kind in kinds():
        gap = find_part(kind, GAP)
        out.extend(gap.model_classes() if gap is not None else ())
    if sample_shape is not None:
        out = [c for c in out if tuple(c.sample_shape) == tuple(sample_shape)]
    return tuple(out)
