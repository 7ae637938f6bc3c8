# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The optional parts every four-channel kind shares, or builds its own on.

* :class:`ChannelColumns`: the measurement-set format (one CSV column per channel);
* :class:`FourChannelSimulation`: what a simulator with ``intensity_v``, noise, ADC,
  source and albedo fields offers the tools (a kind names its parameters class and its
  simulate function);
* :class:`FourChannelCalibration`: the choice between the kind's physical fit and the
  shared geometry-free regression (:mod:`sun_sensor_ros.core.regression`);
* :class:`FourChannelGap`: the gap part over a catalogue and a four-channel gap model.

Each is built with the kind (:func:`sun_sensor_ros.core.parts.part`). Importing this
module imports no simulator, fit or gap model: a kind's subclass does, in its own module.
"""

from dataclasses import replace
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from sun_sensor_ros.core.errors import CalibrationError, MeasurementSetError
from sun_sensor_ros.core.four_channel.kind import FourChannelKind
from sun_sensor_ros.core.measurements import missing_columns_text
from sun_sensor_ros.core.params import ParamSpec
from sun_sensor_ros.core.parts import part, SIMULATION
from sun_sensor_ros.core.regression.params import METHOD as REGRESSION

__all__ = ['ChannelColumns', 'FourChannelCalibration', 'FourChannelGap',
           'FourChannelSimulation']


class ChannelColumns:
    """The measurement-set format of a four-channel kind: columns named like its channels."""

    fixed_sample_shape = (4,)

    def __init__(self, kind: FourChannelKind) -> None:
        """Read and write the columns of ``kind.channels``."""
        self.kind = kind
        self.channels = tuple(kind.channels)
        self.raw_columns_text = ', '.join(self.channels)

    def raw_columns(self, sample_shape: Tuple[int, ...]) -> List[str]:
        """Return the channel names."""
        return list(self.channels)

    def find_raw_columns(self, names: Sequence[str]
                         ) -> Optional[Tuple[List[int], Tuple[int, ...]]]:
        """Return the indices of the four channels (all, or MeasurementSetError), or None."""
        present = [c for c in self.channels if c in names]
        if not present:
            return None
        missing = [c for c in self.channels if c not in names]
        if missing:
            raise MeasurementSetError(f'{missing_columns_text(missing, names)}; the '
                                      f'{self.kind.name} sensor needs {self.raw_columns_text}')
        return [list(names).index(c) for c in self.channels], (4,)

    def check_raw(self, raw: np.ndarray, columns: Sequence[str]) -> None:
        """Accept any finite readings of shape (N, 4) (the generic check already ran)."""
        if raw.shape[1:] != (4,):
            raise MeasurementSetError(f'raw: shape {raw.shape}, expected (N, 4) '
                                      f'[{self.raw_columns_text}]')

    def measurement_from_images(self, values: np.ndarray, encoding: str) -> np.ndarray:
        """Convert recorded 2x2 images with the kind's default configuration."""
        return self.kind.from_images(values, encoding, self.kind.config({}))

    def measurement_raw(self, raw: np.ndarray) -> np.ndarray:
        """Return the readings as float64 (N, 4)."""
        return np.asarray(raw, dtype=np.float64)

    def time_series(self, stamps_ns: np.ndarray, angles_deg: np.ndarray, cfg: Any
                    ) -> Tuple[bool, str]:
        """Return ``(False, reason)``: the decoder keeps no history."""
        return False, f'the {self.kind.name} decoder keeps no history'


#: The simulator node's overrides of a four-channel simulator (``<kind>.<name>``); a
#: negative value keeps what the sensor's parameter YAML says.
SIM_NODE_PARAMS: Tuple[ParamSpec, ...] = (
    ParamSpec('noise_sigma_v', -1.0, "per-channel noise 1-sigma (V); < 0: the YAML's "
              'signal.noise_sigma_v', read_only=True),
    ParamSpec('adc_bits', -1, 'ADC bits (0 = analog); < 0: the YAML value', min=-1, max=24,
              read_only=True),
    ParamSpec('source_diameter_deg', -1.0, 'source disc diameter (deg); < 0: the YAML value',
              max=10.0, read_only=True),
    ParamSpec('albedo_v', 0.0, 'diffuse light added to every channel (V)', min=0.0,
              read_only=True),
)


def sim_node_overrides(values: Mapping[str, Any]) -> Dict[str, Any]:
    """Return simulator-parameter overrides from :data:`SIM_NODE_PARAMS` values."""
    over: Dict[str, Any] = {'albedo_v': float(values['albedo_v'])}
    for name, cast in (('noise_sigma_v', float), ('adc_bits', int),
                       ('source_diameter_deg', float)):
        if values[name] >= 0:
            over[name] = cast(values[name])
    return over


class FourChannelSimulation:
    """The simulation part of a four-channel kind (a subclass names its simulator).

    :attr:`params_class` has ``from_config(cfg, **overrides)`` and the fields
    ``intensity_v``, ``noise_sigma_v``, ``adc_bits``, ``source_diameter_deg``,
    ``albedo_v``; :meth:`simulate` is the kind's.
    """

    params_class: Any = None
    sweep_range_deg = 0.0
    sweep_step_deg = 0.0
    sim_node_specs = SIM_NODE_PARAMS

    def __init__(self, kind: FourChannelKind) -> None:
        """Simulate ``kind``."""
        self.kind = kind

    def sim_params(self, cfg: Any, **overrides: Any) -> Any:
        """Return the simulator parameters of ``cfg`` (``params_class.from_config``)."""
        return self.params_class.from_config(cfg, **overrides)

    def simulate(self, sun: np.ndarray, params: Any,
                 rng: Optional[np.random.Generator] = None,
                 earth_ref: Optional[np.ndarray] = None) -> np.ndarray:
        """Return raw readings (n, 4) for sun vectors (n, 3) (the kind's simulator)."""
        raise NotImplementedError(f'{self.kind.name}: no simulator')

    def sim_scaled(self, params: Any, factor: float) -> Any:
        """Return ``params`` with ``intensity_v`` times ``factor``."""
        return replace(params, intensity_v=params.intensity_v * factor)

    def sim_node_params(self, cfg: Any, values: Mapping[str, Any]) -> Any:
        """Return :meth:`sim_params` with :func:`sim_node_overrides` of ``values``."""
        return self.sim_params(cfg, **sim_node_overrides(values))

    def corrupt(self, raw: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Return ``raw`` with one channel +0.5 per sample."""
        out = np.array(raw, dtype=np.float64)
        out[np.arange(len(out)), rng.integers(0, 4, len(out))] += 0.5
        return out


class FourChannelCalibration:
    """The calibration part of a four-channel kind: its physical fit or the regression.

    A subclass implements :meth:`calibrate_physical` and :meth:`nominal_params`.
    """

    calibration_options = ('model',)
    calibration_models = ('physical', REGRESSION)
    # The regression decoder is one for every four-channel kind.
    shared_models = (REGRESSION,)

    def __init__(self, kind: FourChannelKind) -> None:
        """Calibrate ``kind``."""
        self.kind = kind

    def calibrate(self, ms: Any, base: Mapping[str, Any], fit: Optional[Sequence[str]] = None,
                  clip_sigma: float = 4.0, progress: Optional[Callable[[int], Any]] = None,
                  **options: Any) -> Any:
        """Fit ``model``: the shared regression, or the kind's :meth:`calibrate_physical`.

        The regression is :func:`~sun_sensor_ros.core.regression.calibrate.
        fit_regression_calibration` (``fit`` names parameters of the physical model only).
        """
        model = options.pop('model', self.calibration_models[0])
        if model not in self.calibration_models:
            raise CalibrationError(f"model '{model}' is not one of "
                                   + ', '.join(self.calibration_models))
        if model == REGRESSION:
            if fit is not None:
                raise CalibrationError('--fit names parameters of the physical model; the '
                                       'regression model fits its coefficients only')
            from sun_sensor_ros.core.regression.calibrate import fit_regression_calibration
            return fit_regression_calibration(ms, base)
        return self.calibrate_physical(ms, base, fit, clip_sigma, progress, **options)

    def calibrate_physical(self, ms: Any, base: Mapping[str, Any],
                           fit: Optional[Sequence[str]], clip_sigma: float,
                           progress: Optional[Callable[[int], Any]], **options: Any) -> Any:
        """Fit the kind's physical model (see :meth:`calibrate`)."""
        raise NotImplementedError(f'{self.kind.name}: no physical calibration')

    def nominal_params(self, **options: Any) -> Tuple[Dict[str, Any], str]:
        """Return the shipped parameter file's values and YAML header."""
        raise NotImplementedError(f'{self.kind.name}: no shipped parameter file')


class FourChannelGap:
    """The gap part of a four-channel kind: its catalogue and its gap model.

    A subclass sets :attr:`catalogue` and :attr:`validation_fov_deg` and returns its
    :class:`~sun_sensor_ros.core.four_channel.gap_model.FourChannelGapModel` from
    :meth:`gap_model`.
    """

    catalogue: Mapping[str, Any] = {}
    validation_fov_deg = 0.0

    def __init__(self, kind: FourChannelKind) -> None:
        """Diagnose ``kind``."""
        self.kind = kind

    def gap_model(self, ms: Any, values: Mapping[str, Any]) -> Any:
        """Return the kind's gap model of ``ms`` with nominal ``values``."""
        raise NotImplementedError(f'{self.kind.name}: no gap model')

    def effects(self) -> Mapping[str, Any]:
        """Return the catalogue of unmodelled effects."""
        return self.catalogue

    def effect_context(self, sun: np.ndarray, params: Any) -> Dict[str, Any]:
        """Return ``peak_channel_v``: the noise-free largest channel over sun vectors (n, 3).

        (The saturation and front-end draws scale with it.)
        """
        sim = part(self.kind, SIMULATION)
        v = sim.simulate(sun, replace(params, noise_sigma_v=0.0, adc_bits=0), None)
        return {'peak_channel_v': float(np.max(v))}

    def model_classes(self) -> Tuple[Any, ...]:
        """Return no model classes of the kind's own (the registry has the others)."""
        return ()
