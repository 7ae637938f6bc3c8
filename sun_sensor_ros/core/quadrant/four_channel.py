# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""What the kinds of four analog channels in a 2x2 image share (quadrant, PSD).

A subclass names its channels (:attr:`FourChannelKind.channels`, the measurement-set
columns in raw order); the telemetry image layout is the quadrant's
(:mod:`sun_sensor_ros.core.quadrant.image`), the simulator parameters carry ``intensity_v``.
"""

from dataclasses import replace
from typing import Any, Callable, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from sun_sensor_ros.core.errors import CalibrationError, MeasurementSetError
from sun_sensor_ros.core.kind import SensorKind
from sun_sensor_ros.core.measurements import missing_columns_text
from sun_sensor_ros.core.params import ParamSpec
from sun_sensor_ros.core.quadrant import image  # the 2x2 layout the kinds share
from sun_sensor_ros.core.regression.params import METHOD as REGRESSION

__all__ = ['FourChannelKind']


class FourChannelKind(SensorKind):
    """A kind whose raw sample is four channels ``(n, 4)`` sent as a 2x2 image."""

    #: The four channel names, in raw order (the measurement-set columns).
    channels: Tuple[str, str, str, str] = ('A', 'B', 'C', 'D')
    encodings = image.ENCODINGS
    stateful = False
    fixed_sample_shape = (4,)
    # The regression decoder is one for every four-channel kind.
    shared_models = (REGRESSION,)

    @property
    def raw_columns_text(self) -> str:  # type: ignore[override]
        """Return the channel names joined by commas."""
        return ', '.join(self.channels)

    def from_images(self, values: np.ndarray, encoding: str, cfg: Any) -> np.ndarray:
        """Return channel readings (n, 4) of 2x2 images (module ``image``)."""
        return image.signals_from_images(values, encoding, cfg)

    def to_images(self, raw: np.ndarray, cfg: Any) -> Tuple[np.ndarray, str]:
        """Return 2x2 32FC1 images of channel readings."""
        return image.images_from_signals(raw, cfg)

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
            raise MeasurementSetError(f'{missing_columns_text(missing, names)}; the {self.name} '
                                      f'sensor needs {self.raw_columns_text}')
        return [list(names).index(c) for c in self.channels], (4,)

    def check_raw(self, raw: np.ndarray, columns: Sequence[str]) -> None:
        """Accept any finite readings of shape (N, 4) (the generic check already ran)."""
        if raw.shape[1:] != (4,):
            raise MeasurementSetError(f'raw: shape {raw.shape}, expected (N, 4) '
                                      f'[{self.raw_columns_text}]')

    def corrupt(self, raw: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Return ``raw`` with one channel +0.5 per sample."""
        out = np.array(raw, dtype=np.float64)
        out[np.arange(len(out)), rng.integers(0, 4, len(out))] += 0.5
        return out

    def sim_scaled(self, params: Any, factor: float) -> Any:
        """Return ``params`` with ``intensity_v`` times ``factor``."""
        return replace(params, intensity_v=params.intensity_v * factor)

    @property
    def sim_node_specs(self) -> Tuple[ParamSpec, ...]:
        """Return the simulator node's overrides (noise, ADC, source, albedo)."""
        from sun_sensor_ros.core.quadrant.sim import SIM_NODE_PARAMS
        return SIM_NODE_PARAMS

    def sim_node_params(self, cfg: Any, values: Mapping[str, Any]) -> Any:
        """Return :meth:`sim_params` with :func:`sim_node_overrides` of ``values``."""
        from sun_sensor_ros.core.quadrant.sim import sim_node_overrides
        return self.sim_params(cfg, **sim_node_overrides(values))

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
        """Fit the kind's physical model (see :meth:`SensorKind.calibrate`)."""
        raise NotImplementedError(f'{self.name}: no physical calibration')
