# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The optional parts of a sensor kind, and how the layer that needs one finds it.

A kind's contract (:class:`~sun_sensor_ros.core.kind.SensorKind`) is its message path. What
else it offers is a part, declared in :attr:`SensorKind.parts` as ``name -> 'module:factory'``
and built on first use by :func:`part` (the factory is called with the kind; the module is
imported then, so the node, which asks for no part, never loads a simulator or a fit):

=================  ========================================  ===============================
part               used by                                   protocol
=================  ========================================  ===============================
``measurements``   measurement-set CSV and bag I/O, the      :class:`MeasurementFormat`
                   calibration's look-alike kinds
``simulation``     the simulator node and tool, telemetry    :class:`Simulation`
                   bags, simulated calibration sets, the
                   gap validation
``calibration``    ``sun_sensor_calibrate`` (fit, nominal)   :class:`Calibration`
``gap``            ``sun_sensor_gap`` (the diagnosis and     :class:`GapPart`
                   its validation)
=================  ========================================  ===============================

A new part (tracking, fusion) is one more name in :data:`PART_NAMES` and a protocol here;
the kinds that have it add one line to their ``parts``. Consumers ask :func:`part` (which
names the kind and the part in its error when the kind has none) or :func:`find_part`
(None), never the kind's modules.
"""

from functools import lru_cache
from importlib import import_module
from typing import (Any, Callable, Dict, List, Mapping, Optional, Protocol, Sequence, Tuple,
                    TYPE_CHECKING)

import numpy as np

from sun_sensor_ros.core.errors import SunSensorError
from sun_sensor_ros.core.kind import SensorKind
from sun_sensor_ros.core.params import ParamSpec

if TYPE_CHECKING:  # pragma: no cover - typing only
    from sun_sensor_ros.core.effects import Effect
    from sun_sensor_ros.core.fitting import CalibrationFit
    from sun_sensor_ros.core.measurements import MeasurementSet
    from sun_sensor_ros.core.model_class import ModelClass

__all__ = ['CALIBRATION', 'Calibration', 'GAP', 'GapPart', 'MEASUREMENTS', 'MeasurementFormat',
           'MissingPart', 'PART_NAMES', 'SIMULATION', 'Simulation', 'find_part', 'part']

MEASUREMENTS = 'measurements'
SIMULATION = 'simulation'
CALIBRATION = 'calibration'
GAP = 'gap'
#: Every part name a kind may declare.
PART_NAMES = (MEASUREMENTS, SIMULATION, CALIBRATION, GAP)


class MissingPart(SunSensorError, ValueError):
    """A kind does not have the part a tool needs (the message names both)."""


class MeasurementFormat(Protocol):
    """How a kind's raw samples are stored in measurement sets (CSV columns, bags)."""

    #: The raw CSV columns in words, for error messages ('A, B, C, D').
    raw_columns_text: str
    #: The shape of one raw sample when it is the same for every configuration, else None.
    #: Kinds of one fixed shape and as many raw columns read each other's measurement sets
    #: column by column (:mod:`sun_sensor_ros.calibration.candidates`).
    fixed_sample_shape: Optional[Tuple[int, ...]]

    def raw_columns(self, sample_shape: Tuple[int, ...]) -> List[str]:
        """Return the CSV column names of raw samples of ``sample_shape``, in sample order."""

    def find_raw_columns(self, names: Sequence[str]
                         ) -> Optional[Tuple[List[int], Tuple[int, ...]]]:
        """Find the kind's raw columns among CSV header ``names``.

        Returns ``(column indices in flattened sample order, sample_shape)``, or None when
        the header holds none of them; raises MeasurementSetError naming a missing or
        misnamed column when it holds some.
        """

    def check_raw(self, raw: np.ndarray, columns: Sequence[str]) -> None:
        """Raise MeasurementSetError naming row and column of an impossible raw value."""

    def measurement_from_images(self, values: np.ndarray, encoding: str) -> np.ndarray:
        """Turn recorded telemetry images into raw samples without a parameter file."""

    def measurement_raw(self, raw: np.ndarray) -> np.ndarray:
        """Return checked raw samples as a measurement set stores them (dtype, one read)."""

    def time_series(self, stamps_ns: np.ndarray, angles_deg: np.ndarray, cfg: Any
                    ) -> Tuple[bool, str]:
        """Say whether samples with these stamps and truth angles form a time series.

        Only a stateful decoder cares (its history only means something along one).
        """


class Simulation(Protocol):
    """A kind's physics simulator and what the tools built on it need."""

    #: Default half-width (deg) and step (deg) of a simulated sweep or grid per axis.
    sweep_range_deg: float
    sweep_step_deg: float
    #: The simulator node's parameters for this kind (without the kind prefix).
    sim_node_specs: Tuple[ParamSpec, ...]

    def sim_params(self, cfg: Any, **overrides: Any) -> Any:
        """Return the simulator parameters that model configuration ``cfg``."""

    def simulate(self, sun: np.ndarray, params: Any,
                 rng: Optional[np.random.Generator] = None,
                 earth_ref: Optional[np.ndarray] = None) -> np.ndarray:
        """Simulate raw samples ``(n, *sample_shape)`` for sun vectors ``(n, 3)``.

        ``earth_ref`` (n, 3): the frame of an extended Earth albedo's azimuth when the
        attitude rolls (:func:`sun_sensor_ros.core.albedo.earth_centres`); a kind without
        Earth albedo has nothing to turn.
        """

    def sim_scaled(self, params: Any, factor: float) -> Any:
        """Return ``params`` with the source brightness times ``factor`` (0: eclipse)."""

    def sim_node_params(self, cfg: Any, values: Mapping[str, Any]) -> Any:
        """Return the simulator parameters of ``cfg`` with the node's overrides ``values``."""

    def corrupt(self, raw: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Return raw samples ``(m, ...)`` grossly corrupted (outliers for the tests)."""


class Calibration(Protocol):
    """A kind's fitting recipe and its shipped parameter file."""

    #: Names of the kind's own calibration options (keyword arguments of :meth:`calibrate`).
    calibration_options: Tuple[str, ...]
    #: Model classes :meth:`calibrate` fits (its option ``model``, the first the default).
    #: With several, a calibration without ``--model`` and ``--fit`` fits them all and
    #: keeps the one of the lowest held-out error (:mod:`sun_sensor_ros.calibration.choose`).
    calibration_models: Tuple[str, ...]
    #: Those of :attr:`calibration_models` whose decoder is the same for every kind of this
    #: raw layout (the geometry-free regression): a calibration of another kind's data fits
    #: them once, as that kind's own.
    shared_models: Tuple[str, ...]

    def calibrate(self, ms: 'MeasurementSet', base: Mapping[str, Any],
                  fit: Optional[Sequence[str]] = None, clip_sigma: float = 4.0,
                  progress: Optional[Callable[[int], Any]] = None,
                  **options: Any) -> 'CalibrationFit':
        """Fit the kind's parameters to ``ms`` from resolved ``base`` values.

        ``fit`` names the parameters to fit (default: all the data constrains);
        ``options`` are the kind's own. Raises CalibrationError.
        """

    def nominal_params(self, **options: Any) -> Tuple[Dict[str, Any], str]:
        """Return the values of the shipped parameter file, recomputed, and its YAML header."""


class GapPart(Protocol):
    """What the sim-to-real gap diagnosis and its validation need of a kind."""

    #: Half-width (deg) of the per-axis field the gap validation draws directions from.
    validation_fov_deg: float

    def gap_model(self, ms: 'MeasurementSet', values: Mapping[str, Any]) -> Any:
        """Return the kind's gap model of ``ms`` with nominal ``values``."""

    def effects(self) -> Mapping[str, 'Effect']:
        """Return the catalogue of unmodelled effects, by name."""

    def effect_context(self, sun: np.ndarray, params: Any) -> Dict[str, Any]:
        """Return what the effects' random draws need to know of these directions."""

    def model_classes(self) -> Tuple['ModelClass', ...]:
        """Return the kind's physics as parameter-file-free model classes (may be none)."""


def find_part(kind: SensorKind, name: str) -> Any:
    """Return part ``name`` of ``kind`` (built once), or None when the kind has none."""
    if name not in PART_NAMES:
        raise ValueError(f"'{name}' is not a part name ({', '.join(PART_NAMES)})")
    spec = kind.parts.get(name)
    return None if spec is None else _build(kind, spec)


def part(kind: SensorKind, name: str) -> Any:
    """Return part ``name`` of ``kind``; :class:`MissingPart` naming both if it has none."""
    got = find_part(kind, name)
    if got is None:
        have = ', '.join(kind.parts) or 'none'
        raise MissingPart(f'the {kind.name} sensor kind has no {name} part (its parts: '
                          f'{have})')
    return got


@lru_cache(maxsize=None)
def _build(kind: SensorKind, spec: str) -> Any:
    module, _, attr = spec.partition(':')
    package = type(kind).__module__.rpartition('.')[0]
    factory: Callable[[SensorKind], Any] = getattr(import_module(module, package), attr)
    return factory(kind)
