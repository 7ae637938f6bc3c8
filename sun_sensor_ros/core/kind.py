# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The plug-in contract of a sensor kind: the message path, and where its optional parts are.

A sensor kind (the HORYU-IV quadrant sensor, the DESCENT array sensor, ...) lives in one
folder under :mod:`sun_sensor_ros.core` and exports one :class:`SensorKind` object,
``KIND``. The contract is what the node and the bag tool need to run the message path,
and nothing else:

* identity: :attr:`~SensorKind.name` (the registry key, the tools' ``--sensor``), the ROS
  node name derived from it, the shipped parameter file;
* parameters: the :class:`~sun_sensor_ros.core.params.ParamSpec` tuple (the kind's own,
  then the common ones every kind has, such as the mounting) and the configuration built
  from validated values;
* decoding: a :class:`Decoder`, the status extras it reports (:class:`StatusExtra`), the
  warm-up of its compiled kernels, whether it keeps history between messages;
* messages: telemetry images ``(n, H, W)`` to the decoder's raw samples and back.

Everything else a kind may offer (measurement sets, simulation, calibration, the gap
diagnosis; later tracking and fusion) is an optional *part*: :attr:`SensorKind.parts`
says where each one lives, and the layer that needs it looks it up with
:func:`sun_sensor_ros.core.parts.part` (so a kind without a simulator is a valid kind for
the node, and the node never imports a part).

Raw samples are numpy arrays ``(n, *sample_shape)``: the decoder, the simulator and the
measurement sets use the same layout (quadrant ``(n, 4)`` volts ``[A, B, C, D]``; array
``(n, 2, P)`` or ``(n, 2, R, P)`` codes, axis 1 the X and Y arrays).
"""

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any, Generic, Mapping, Optional, Protocol, Tuple, TypeVar

import numpy as np

from sun_sensor_ros.core.params import COMMON_PARAMS, ParamSpec
from sun_sensor_ros.core.result import DecodeResult

__all__ = ['Decoder', 'NODE_SUFFIX', 'SensorKind', 'StatusExtra']

#: A kind's ROS node (and executable) is ``<name><NODE_SUFFIX>``, e.g. quadrant_sun_sensor.
NODE_SUFFIX = '_sun_sensor'

#: The kind's configuration type (what :meth:`SensorKind.config` builds).
Config = TypeVar('Config')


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


class SensorKind(ABC, Generic[Config]):
    """The descriptor of one sensor kind's message path (see the module docstring).

    A subclass sets :attr:`name`, :attr:`params_file` (and :attr:`stateful`, :attr:`parts`
    where they apply) and implements the seven abstract members; importing it must stay
    cheap (what decoding needs, no simulator, calibration or gap code).
    """

    #: Registry key and the tools' ``--sensor`` value, e.g. 'quadrant'.
    name: str = ''
    #: The shipped parameter file, in the package's ``config/`` folder ('' if none).
    params_file: str = ''
    #: True when the decoder keeps history between messages (decode in stamp order).
    stateful: bool = False
    #: The optional parts: part name -> ``'module:factory'`` (a leading '.' is relative to
    #: the kind's package); the factory is called with the kind. See
    #: :mod:`sun_sensor_ros.core.parts` for the part names and what each part provides.
    parts: Mapping[str, str] = {}

    @property
    def node_name(self) -> str:
        """Return the ROS node name, ``<name>_sun_sensor`` (parameter files key it)."""
        return self.name + NODE_SUFFIX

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
    def config(self, values: Mapping[str, Any]) -> Config:
        """Build the kind's configuration from validated values; ParameterError if invalid."""

    @property
    @abstractmethod
    def extras(self) -> Tuple[StatusExtra, ...]:
        """Return the decoder's per-sample extras, in status order."""

    @abstractmethod
    def decoder(self, cfg: Config) -> Decoder:
        """Return a decoder for configuration ``cfg``."""

    @abstractmethod
    def warm_up(self, cfg: Config) -> None:
        """Compile or load every compiled kernel decoding ``cfg`` uses (node start-up)."""

    @abstractmethod
    def from_images(self, values: np.ndarray, encoding: str, cfg: Config) -> np.ndarray:
        """Turn telemetry images ``(n, H, W)`` float64 (values as sent) into raw samples.

        Raises :class:`~sun_sensor_ros.core.errors.InputError` naming the field (encoding,
        height, width, data) when the images are not this kind's telemetry.
        """

    @abstractmethod
    def to_images(self, raw: np.ndarray, cfg: Config) -> Tuple[np.ndarray, str]:
        """Return ``(values (n, H, W), encoding)``: the telemetry images of raw samples."""
