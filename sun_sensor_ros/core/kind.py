# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The plug-in contract of a sensor kind.

A sensor kind (the HORYU-IV quadrant sensor, the DESCENT array sensor, ...) lives in one
folder under :mod:`sun_sensor_ros.core` and exports one :class:`SensorKind` object. The
generic layers never branch on the kind: the node, the bag tool, the measurement-set I/O,
calibration, the gap diagnosis and the demo take a kind from
:mod:`sun_sensor_ros.core.registry` and call what it provides here:

* identity: :attr:`~SensorKind.name`, the ROS node name, the shipped parameter file;
* parameters: the :class:`~sun_sensor_ros.core.params.ParamSpec` tuple (the kind's own,
  then the common ones every kind has, such as the mounting) and the configuration built
  from validated values;
* messages: telemetry images ``(n, H, W)`` to the decoder's raw samples and back;
* decoding: a :class:`Decoder` and the status extras it reports (:class:`StatusExtra`);
* measurement sets: the raw columns of a CSV;
* simulation: simulator parameters from a configuration, the simulator, the catalogue of
  unmodelled effects of the gap diagnosis;
* calibration and the gap diagnosis: the kind's fitting recipe and its measurement model.

Raw samples are numpy arrays ``(n, *sample_shape)``: the decoder, the simulator and the
measurement sets use the same layout (quadrant ``(n, 4)`` volts ``[A, B, C, D]``; array
``(n, 2, P)`` or ``(n, 2, R, P)`` codes, axis 1 the X and Y arrays).
"""

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import (Any, Callable, Dict, List, Mapping, Optional, Protocol, Sequence, Tuple,
                    TYPE_CHECKING)

import numpy as np

from sun_sensor_ros.core.params import COMMON_PARAMS, ParamSpec
from sun_sensor_ros.core.result import DecodeResult

if TYPE_CHECKING:  # pragma: no cover - typing only
    from sun_sensor_ros.core.effects import Effect
    from sun_sensor_ros.core.measurements import MeasurementSet
    from sun_sensor_ros.core.model_class import ModelClass

__all__ = ['Decoder', 'SensorKind', 'StatusExtra']


@dataclass(frozen=True)
class StatusExtra:
    """One per-sample extra of a decoder's result, as the status reports it.

    Attributes:
        name: the key in :attr:`DecodeResult.extras` and in the status values.
        dtype: numpy dtype name of the column ('int64', 'float64').
        fill: the value of a sample that was not decoded (rejected input).
        description: what the value means (units in the name).

    """

    name: str
    dtype: str
    fill: float
    description: str = ''

    def column(self, n: int) -> np.ndarray:
        """Return an ``(n,)`` column holding :attr:`fill`."""
        return np.full(n, self.fill, dtype=self.dtype)


class Decoder(Protocol):
    """What a kind's decoder offers: raw samples in, one result row per sample out."""

    def decode(self, raw: np.ndarray, stamps_ns: Optional[np.ndarray] = None
               ) -> DecodeResult:
        """Decode raw samples ``(n, *sample_shape)`` with their stamps ``(n,)`` int64 ns.

        Returns one row per sample, with the kind's extras in :attr:`SensorKind.extras`
        order; a sample with impossible values is a BAD_INPUT row, never an exception.
        A stateful decoder (the array's jump rejection) keeps its history between calls
        in stamp order; ``stamps_ns`` None decodes every sample on its own.
        """

    def reset(self) -> None:
        """Forget any history (a stateless decoder does nothing)."""


class SensorKind(ABC):
    """The descriptor of one sensor kind (see the module docstring).

    Subclasses set the class attributes and implement the methods; the methods import
    the kind's heavier modules (simulator, calibration, gap model) only when called, so a
    node loads only what decoding needs.
    """

    #: Registry key and the tools' ``--sensor`` value, e.g. 'quadrant'.
    name: str = ''
    #: One-line description for help texts and reports.
    title: str = ''
    #: Default ROS node name; parameter files are keyed ``/**/<node_name>``.
    node_name: str = ''
    #: The shipped parameter file, in the package's ``config/`` folder.
    params_file: str = ''
    #: sensor_msgs/Image encodings accepted on the ``raw`` topic.
    encodings: Tuple[str, ...] = ()
    #: True when the decoder keeps history between messages (decode in stamp order).
    stateful: bool = False
    #: The raw CSV columns in words, for error messages ('A, B, C, D').
    raw_columns_text: str = ''
    #: Names of the kind's own calibration options (keyword arguments of :meth:`calibrate`).
    calibration_options: Tuple[str, ...] = ()
    #: Model classes :meth:`calibrate` fits (its option ``model``, the first the default).
    #: With several, a calibration without ``--model`` and ``--fit`` fits them all and
    #: keeps the one of the lowest held-out error (:mod:`sun_sensor_ros.calibration.choose`).
    calibration_models: Tuple[str, ...] = ()
    #: Those of :attr:`calibration_models` whose decoder is the same for every kind of this
    #: raw layout (the geometry-free regression): a calibration of another kind's data fits
    #: them once, as that kind's own, not again as this kind's.
    shared_models: Tuple[str, ...] = ()
    #: The shape of one raw sample when it is the same for every configuration (a
    #: four-channel kind: ``(4,)``), else None (the array's depends on its pixel count).
    #: Kinds of one fixed shape and as many raw columns read each other's measurement sets
    #: column by column, so a calibration also fits their models
    #: (:mod:`sun_sensor_ros.calibration.candidates`).
    fixed_sample_shape: Optional[Tuple[int, ...]] = None
    #: Default half-width (deg) and step (deg) of a simulated sweep or grid per axis.
    sweep_range_deg: float = 0.0
    sweep_step_deg: float = 0.0
    #: Half-width (deg) of the per-axis field the gap validation draws directions from.
    validation_fov_deg: float = 0.0

    # -- parameters and configuration -------------------------------------------------

    @property
    def specs(self) -> Tuple[ParamSpec, ...]:
        """Return the sensor-level parameter specs: :attr:`own_specs`, then the common ones.

        The common ones (:data:`sun_sensor_ros.core.params.COMMON_PARAMS`, the mounting)
        every kind has without spelling them.
        """
        return tuple(self.own_specs) + COMMON_PARAMS

    @property
    @abstractmethod
    def own_specs(self) -> Tuple[ParamSpec, ...]:
        """Return the kind's own parameter specs: sensor level, dotted names."""

    @abstractmethod
    def config(self, values: Mapping[str, Any]) -> Any:
        """Build the kind's configuration from validated values; ParameterError if invalid."""

    # -- decoding ---------------------------------------------------------------------

    @property
    @abstractmethod
    def extras(self) -> Tuple[StatusExtra, ...]:
        """Return the decoder's per-sample extras, in status order."""

    @abstractmethod
    def decoder(self, cfg: Any) -> Decoder:
        """Return a decoder for configuration ``cfg``."""

    @abstractmethod
    def warm_up(self, cfg: Any) -> None:
        """Compile or load every compiled kernel decoding ``cfg`` uses (node start-up)."""

    # -- messages ---------------------------------------------------------------------

    @abstractmethod
    def from_images(self, values: np.ndarray, encoding: str, cfg: Any) -> np.ndarray:
        """Turn telemetry images ``(n, H, W)`` float64 (values as sent) into raw samples.

        Raises :class:`~sun_sensor_ros.core.errors.InputError` naming the field (encoding,
        height, width, data) when the images are not this kind's telemetry.
        """

    @abstractmethod
    def to_images(self, raw: np.ndarray, cfg: Any) -> Tuple[np.ndarray, str]:
        """Return ``(values (n, H, W), encoding)``: the telemetry images of raw samples."""

    # -- measurement sets -------------------------------------------------------------

    @abstractmethod
    def raw_columns(self, sample_shape: Tuple[int, ...]) -> List[str]:
        """Return the CSV column names of raw samples of ``sample_shape``, in sample order."""

    @abstractmethod
    def find_raw_columns(self, names: Sequence[str]
                         ) -> Optional[Tuple[List[int], Tuple[int, ...]]]:
        """Find this kind's raw columns among CSV header ``names``.

        Returns ``(column indices in flattened sample order, sample_shape)``, or None when
        the header holds none of them; raises MeasurementSetError naming a missing or
        misnamed column when it holds some.
        """

    @abstractmethod
    def check_raw(self, raw: np.ndarray, columns: Sequence[str]) -> None:
        """Raise MeasurementSetError naming row and column of an impossible raw value."""

    def measurement_from_images(self, values: np.ndarray, encoding: str) -> np.ndarray:
        """Turn recorded telemetry images into raw samples when no parameter file is known.

        (Reading a measurement set from a bag.) The default converts with the default
        configuration; a kind whose images carry their own layout (the array's width)
        overrides it.
        """
        return self.from_images(values, encoding, self.config({}))

    def measurement_raw(self, raw: np.ndarray) -> np.ndarray:
        """Return checked raw samples as a measurement set stores them (dtype, one read)."""
        return np.asarray(raw, dtype=np.float64)

    # -- simulation -------------------------------------------------------------------

    @abstractmethod
    def sim_params(self, cfg: Any, **overrides: Any) -> Any:
        """Return the simulator parameters that model configuration ``cfg``."""

    @abstractmethod
    def simulate(self, sun: np.ndarray, params: Any,
                 rng: Optional[np.random.Generator] = None,
                 earth_ref: Optional[np.ndarray] = None) -> np.ndarray:
        """Simulate raw samples ``(n, *sample_shape)`` for sun vectors ``(n, 3)``.

        ``earth_ref`` (n, 3): the frame of an extended Earth albedo's azimuth when the
        attitude rolls (:func:`sun_sensor_ros.core.albedo.earth_centres`; default the
        sensor's); a kind without Earth albedo has nothing to turn.
        """

    @abstractmethod
    def corrupt(self, raw: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Return raw samples ``(m, ...)`` grossly corrupted (outliers for the tests)."""

    @property
    @abstractmethod
    def sim_node_specs(self) -> Tuple[ParamSpec, ...]:
        """Return the simulator node's parameters for this kind (without the kind prefix)."""

    @abstractmethod
    def sim_node_params(self, cfg: Any, values: Mapping[str, Any]) -> Any:
        """Return the simulator parameters of ``cfg`` with the node's overrides ``values``."""

    @abstractmethod
    def sim_scaled(self, params: Any, factor: float) -> Any:
        """Return ``params`` with the source brightness times ``factor`` (0: eclipse)."""

    @abstractmethod
    def effect_context(self, sun: np.ndarray, params: Any) -> Dict[str, Any]:
        """Return what the effects' random draws need to know of these directions.

        (For example the peak channel, or the pixels that are lit; see each kind's effects.)
        """

    @abstractmethod
    def effects(self) -> Mapping[str, 'Effect']:
        """Return the catalogue of unmodelled effects, by name."""

    # -- calibration and the gap diagnosis --------------------------------------------

    @abstractmethod
    def calibrate(self, ms: 'MeasurementSet', base: Mapping[str, Any],
                  fit: Optional[Sequence[str]] = None, clip_sigma: float = 4.0,
                  progress: Optional[Callable[[int], Any]] = None, **options: Any) -> Any:
        """Fit the kind's parameters to ``ms`` from resolved ``base`` values.

        ``fit`` names the parameters to fit (default: all the data constrains);
        ``options`` are the kind's own (see its calibrate module). Returns a
        :class:`~sun_sensor_ros.core.fitting.CalibrationFit`; raises CalibrationError.
        """

    @abstractmethod
    def min_calibration_samples(self) -> int:
        """Return the fewest samples a calibration needs."""

    @abstractmethod
    def gap_model(self, ms: 'MeasurementSet', values: Mapping[str, Any]) -> Any:
        """Return the kind's gap model of ``ms`` with nominal ``values`` (gap diagnosis)."""

    @abstractmethod
    def nominal_params(self, **options: Any) -> Tuple[Dict[str, Any], str]:
        """Return the values of the shipped parameter file, recomputed, and its YAML header."""

    def time_series(self, stamps_ns: np.ndarray, angles_deg: np.ndarray, cfg: Any
                    ) -> Tuple[bool, str]:
        """Say whether samples with these stamps and truth angles form a time series.

        Only a stateful decoder cares (its history only means something along a time
        series): returns ``(False, reason)`` unless the kind overrides it.
        """
        return False, f'the {self.name} decoder keeps no history'

    def model_classes(self) -> Tuple['ModelClass', ...]:
        """Return this kind's physics as parameter-file-free model classes (gap diagnosis).

        The diagnosis of data of another kind with the same sample shape fits them as
        alternatives to its nominal class (:mod:`sun_sensor_ros.core.model_class`); the
        default is none.
        """
        return ()

    def effect(self, name: str) -> 'Effect':
        """Return one effect of the catalogue; ValueError naming an unknown one."""
        catalogue = self.effects()
        if name not in catalogue:
            raise ValueError(f"effect '{name}' is not in the {self.name} catalogue "
                             f"({', '.join(catalogue)})")
        return catalogue[name]
