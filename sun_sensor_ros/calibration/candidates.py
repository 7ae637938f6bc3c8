# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Which model classes a calibration fits: the requested kind's and its look-alikes'.

A measurement set of one kind is also the data of every registered kind of the same fixed
raw layout (:attr:`~sun_sensor_ros.core.parts.MeasurementFormat.fixed_sample_shape`, as
many raw columns, read column by column): a PSD measured as a four-channel ``quadrant`` set
is the ``psd`` kind's data. So the default fit tries the ``calibration_models`` of the
requested kind's calibration part and each look-alike kind's own (not its
``shared_models``, which the requested kind already fits), each labelled ``KIND/MODEL``
and decoded by its kind's decoder; the winner's kind is the one whose node loads the
written YAML. No kind is named here: the look-alikes come from
:mod:`sun_sensor_ros.core.registry`.
"""

from dataclasses import dataclass, replace
from typing import Any, Dict, List, Mapping, Optional, Tuple

from sun_sensor_ros.core.errors import CalibrationError
from sun_sensor_ros.core.kind import SensorKind
from sun_sensor_ros.core.measurements import MeasurementSet
from sun_sensor_ros.core.params import resolve_params
from sun_sensor_ros.core.parts import (CALIBRATION, find_part, MeasurementFormat, MEASUREMENTS,
                                       part)
from sun_sensor_ros.core.registry import kinds

__all__ = ['ModelChoice', 'as_kind', 'kind_base', 'look_alikes', 'model_choices',
           'node_command', 'SEPARATOR']

#: Between kind and model in a candidate's label and in ``--model KIND/MODEL``.
SEPARATOR = '/'


@dataclass(frozen=True)
class ModelChoice:
    """One candidate to fit: a kind and one of its models (None: the kind's default)."""

    kind: SensorKind
    model: Optional[str]

    @property
    def label(self) -> str:
        """Return ``KIND/MODEL`` (the kind's name alone for its default fit)."""
        if self.model is None:
            return self.kind.name
        return f'{self.kind.name}{SEPARATOR}{self.model}'


def look_alikes(kind: SensorKind, sample_shape: Tuple[int, ...]) -> List[SensorKind]:
    """Return the other registered kinds that read raw samples ``sample_shape`` of ``kind``.

    Both must have that fixed sample shape and as many raw columns; the registry's order.
    """
    shape = tuple(sample_shape)

    def fixed(k: SensorKind) -> Optional[MeasurementFormat]:
        # The kind's format when its samples have the one shape ``shape``, else None.
        fmt = find_part(k, MEASUREMENTS)
        ok = fmt is not None and fmt.fixed_sample_shape is not None
        return fmt if ok and tuple(fmt.fixed_sample_shape) == shape else None

    own = fixed(kind)
    if own is None:
        return []
    n_columns = len(own.raw_columns(shape))
    return [k for k in kinds() if k.name != kind.name and _models(k) and fixed(k) is not None
            and len(fixed(k).raw_columns(shape)) == n_columns]


def _models(kind: SensorKind) -> Tuple[str, ...]:
    """Return the model classes ``kind``'s calibration part fits (none without the part)."""
    cal = find_part(kind, CALIBRATION)
    return () if cal is None else tuple(cal.calibration_models)


def model_choices(kind: SensorKind, sample_shape: Tuple[int, ...],
                  forced: Optional[str] = None, fit_given: bool = False
                  ) -> List[ModelChoice]:
    """Return the candidates of a calibration of ``kind`` data of ``sample_shape``.

    ``forced`` (``--model``) is one of ``kind``'s models or ``KIND/MODEL`` of a look-alike
    (any of its models); CalibrationError naming the choices else. ``fit_given``
    (``--fit`` names parameters of the kind's default model) fits that model alone.
    """
    others = look_alikes(kind, sample_shape)
    if forced is not None:
        every = [ModelChoice(kind, m) for m in _models(kind)] + [
            ModelChoice(k, m) for k in others for m in _models(k)]
        for c in every:
            if forced in (c.label, c.model if c.kind is kind else None):
                return [c]
        raise CalibrationError(
            f"model '{forced}' is not one of the {kind.name} models: "
            f"{', '.join(_models(kind)) or 'none'}"
            + (f" (or KIND{SEPARATOR}MODEL: {', '.join(c.label for c in every)})"
               if others else ''))
    if fit_given or not _models(kind):
        return [ModelChoice(kind, None)]
    return [ModelChoice(kind, m) for m in _models(kind)] + [
        ModelChoice(k, m) for k in others for m in _models(k)
        if m not in part(k, CALIBRATION).shared_models]


def kind_base(kind: SensorKind, requested: SensorKind, base: Mapping[str, Any]
              ) -> Dict[str, Any]:
    """Return resolved base values of ``kind`` for data of ``requested`` kind with ``base``.

    The values of parameters both kinds declare with the same spec (the shared front end:
    unit, full scale, polarity, dark levels; the regression rows) carry over, the rest are
    ``kind``'s defaults (its geometry is what its fit finds).
    """
    if kind is requested:
        return dict(base)
    own = {s.name: s for s in requested.specs}
    shared = {s.name: base[s.name] for s in kind.specs
              if own.get(s.name) == s and s.name in base}
    values, _ = resolve_params(kind.specs, shared)
    return values


def as_kind(ms: Optional[MeasurementSet], kind: SensorKind) -> Optional[MeasurementSet]:
    """Return ``ms`` read as ``kind``'s data (the same arrays, column by column), or None."""
    if ms is None or ms.sensor == kind.name:
        return ms
    return replace(ms, sensor=kind.name)


def node_command(kind: SensorKind, params_path: str) -> str:
    """Return the command line of the node that decodes the parameter file of ``kind``."""
    return f'sun_sensor_node {kind.name} --ros-args --params-file {params_path}'
