# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The tracker's parameters (``tracking.*``), declared once, and its frozen configuration.

:data:`TRACKING_PARAMS` is the table a node or a tool appends to a kind's parameters when it
runs a tracker (one declaration per parameter); :class:`TrackingConfig` is the typed view the
core uses. The noise parameters are those of the gyro's data sheet (angle random walk in
deg/s/sqrt(Hz), bias instability as a rate random walk) and, without a gyro, of the motion the
constant-rate model must follow (angular acceleration noise).
"""

from dataclasses import dataclass, fields
import math
from typing import Any, Dict, Mapping, Tuple

import numpy as np

from sun_sensor_ros.core.errors import ParameterError
from sun_sensor_ros.core.params import MOUNTING_RPY_DEG, ParamSpec, resolve_params

__all__ = ['GYRO_FRAMES', 'TRACKING_PARAMS', 'TrackingConfig']

#: Frames the gyro rates may be given in: the sensor's own, or the spacecraft body (turned
#: into the sensor frame by ``mounting.rpy_deg``).
GYRO_FRAMES = ('sensor', 'body')


def _row(name: str, field: str, **spec: Any) -> Tuple[str, str, Dict[str, Any]]:
    """Return one table row: (parameter name, dataclass field, ParamSpec keywords)."""
    return name, field, spec


_TABLE: Tuple[Tuple[str, str, Dict[str, Any]], ...] = (
    _row('tracking.enabled', 'enabled',
         default=False, read_only=True,
         description='run the tracking estimator: filtered/sun_vector and filtered/status, '
                     'and samples the memoryless decoder rejects decoded against its '
                     'prediction (flag TRACKED)'),
    _row('tracking.gyro_topic', 'gyro_topic',
         default='imu', read_only=True,
         description="sensor_msgs/Imu topic of the body rates ('' = no gyro: the "
                     'constant-rate model)'),
    _row('tracking.gyro_frame', 'gyro_frame',
         default='sensor', choices=GYRO_FRAMES, read_only=True,
         description="frame of the gyro rates: 'sensor', or 'body' (turned into the sensor "
                     'frame by mounting.rpy_deg)'),
    _row('tracking.gyro_noise_deg_s_rt_hz', 'gyro_noise_deg_s_rt_hz',
         default=0.005, min=1e-7, max=10.0,
         description='gyro angle random walk: white rate noise density (deg/s/sqrt(Hz))'),
    _row('tracking.gyro_bias_sigma_deg_s', 'gyro_bias_sigma_deg_s',
         default=0.1, min=1e-6, max=100.0,
         description='1-sigma of each gyro bias component before any sun measurement '
                     '(deg/s); the filter estimates the bias'),
    _row('tracking.gyro_bias_walk_deg_s_rt_s', 'gyro_bias_walk_deg_s_rt_s',
         default=1e-4, min=0.0, max=1.0,
         description='gyro bias instability as a rate random walk (deg/s/sqrt(s))'),
    _row('tracking.gyro_max_gap_s', 'gyro_max_gap_s',
         default=0.1, min=1e-4, max=60.0,
         description='a prediction that needs rates older than this (s) is stale: the gyro '
                     'stream stopped'),
    _row('tracking.rate_sigma_deg_s', 'rate_sigma_deg_s',
         default=1.0, min=1e-6, max=1000.0,
         description='without a gyro: 1-sigma of each component of the sun direction rate '
                     'when the filter starts (deg/s)'),
    _row('tracking.accel_noise_deg_s2_rt_hz', 'accel_noise_deg_s2_rt_hz',
         default=0.2, min=1e-7, max=1000.0,
         description='without a gyro: white angular acceleration density the constant-rate '
                     'model allows (deg/s^2/sqrt(Hz))'),
    _row('tracking.max_prediction_age_s', 'max_prediction_age_s',
         default=120.0, min=0.0, max=1e6,
         description='a prediction longer than this (s) after its last accepted measurement '
                     'is stale: no valid filtered output, the next measurement restarts the '
                     'filter'),
    _row('tracking.max_coast_s', 'max_coast_s',
         default=0.0, min=0.0, max=1e6,
         description='without a gyro: the filtered output stays valid this long (s) '
                     'without a measurement (the constant-rate model cannot see an '
                     'unexpected slew: 0, the default, publishes it only at '
                     'measurements); with a gyro the staleness limits apply'),
    _row('tracking.max_prediction_sigma_deg', 'max_prediction_sigma_deg',
         default=0.5, min=1e-6, max=90.0,
         description='a prediction whose 1-sigma angle exceeds this (deg) is stale'),
    _row('tracking.gate_probability', 'gate_probability',
         default=0.9999, min=0.5, max=1.0 - 1e-12,
         description='innovation test: a measurement outside this probability of the '
                     'prediction (chi-square, 2 dof) is rejected'),
    _row('tracking.reset_after', 'reset_after',
         default=3, min=1, max=1000,
         description='this many consecutive rejected measurements (an unexpected slew, a '
                     'wrong gyro, a diverged filter) restart the filter from the last one'),
    _row('tracking.lock_after', 'lock_after',
         default=10, min=1, max=100000,
         description='consecutive accepted measurements before the prediction may decode '
                     'samples the memoryless decoder rejects'),
    _row('tracking.resolve_max_sigma_deg', 'resolve_max_sigma_deg',
         default=0.1, min=0.0, max=10.0,
         description='largest 1-sigma (deg) of a prediction that may decode a rejected '
                     'sample (the kind also requires it to tell the alternatives apart)'),
    _row('tracking.resolve_prior_inflation', 'resolve_prior_inflation',
         default=3.0, min=1.0, max=1e3,
         description='a TRACKED sample is decoded with the prediction as a prior of this '
                     'times its 1-sigma: it chooses the alternative and bounds what the '
                     'sample leaves open, the sample itself decides the rest'),
)

#: The tracker's parameters, one declaration each (a node appends them to the kind's).
TRACKING_PARAMS: Tuple[ParamSpec, ...] = tuple(ParamSpec(name=n, **kw) for n, _, kw in _TABLE)
_FIELD_OF = {name: fname for name, fname, _ in _TABLE}


@dataclass(frozen=True)
class TrackingConfig:
    """Typed, validated tracker configuration (see :data:`TRACKING_PARAMS`).

    ``mounting_rpy_deg`` is the sensor's ``mounting.rpy_deg`` (empty: not known), needed
    when the gyro rates are in the body frame.
    """

    enabled: bool = False
    gyro_topic: str = 'imu'
    gyro_frame: str = 'sensor'
    gyro_noise_deg_s_rt_hz: float = 0.005
    gyro_bias_sigma_deg_s: float = 0.1
    gyro_bias_walk_deg_s_rt_s: float = 1e-4
    gyro_max_gap_s: float = 0.1
    rate_sigma_deg_s: float = 1.0
    accel_noise_deg_s2_rt_hz: float = 0.2
    max_prediction_age_s: float = 120.0
    max_coast_s: float = 0.0
    max_prediction_sigma_deg: float = 0.5
    gate_probability: float = 0.9999
    reset_after: int = 3
    lock_after: int = 10
    resolve_max_sigma_deg: float = 0.1
    resolve_prior_inflation: float = 3.0
    mounting_rpy_deg: Tuple[float, ...] = ()

    def __post_init__(self) -> None:
        """Check what one value alone cannot (the body frame needs the mounting)."""
        if self.gyro_frame not in GYRO_FRAMES:
            raise ParameterError('tracking.gyro_frame', f"'{self.gyro_frame}' is not one of "
                                 + ', '.join(GYRO_FRAMES))
        if self.has_gyro and self.gyro_frame == 'body' and len(self.mounting_rpy_deg) != 3:
            raise ParameterError(MOUNTING_RPY_DEG, 'tracking.gyro_frame body needs the '
                                 'mounting rotation of the sensor (roll, pitch, yaw deg); it '
                                 'is not given')

    @property
    def has_gyro(self) -> bool:
        """Return True when rates come from a gyro (a topic is named)."""
        return bool(self.gyro_topic)

    @property
    def gate_chi2(self) -> float:
        """Return the chi-square (2 dof) bound of :attr:`gate_probability`."""
        return -2.0 * math.log1p(-self.gate_probability)

    def gyro_to_sensor(self) -> np.ndarray:
        """Return the 3 x 3 matrix turning gyro-frame rates into sensor-frame rates."""
        if self.gyro_frame == 'sensor':
            return np.eye(3)
        from sun_sensor_ros.core.rates import mounting_matrix
        return mounting_matrix(self.mounting_rpy_deg).T

    @classmethod
    def from_params(cls, values: Mapping[str, Any]) -> 'TrackingConfig':
        """Build from a node's or a file's values: the ``tracking.*`` names and the mounting.

        Other names are ignored (they are the kind's); an unknown ``tracking.*`` name or a
        bad value raises :class:`ParameterError` naming it.
        """
        own = {k: v for k, v in values.items() if k.startswith('tracking.')}
        resolved, unknown = resolve_params(TRACKING_PARAMS, own)
        if unknown:
            raise ParameterError(unknown[0], 'unknown tracking parameter')
        kw = {_FIELD_OF[k]: v for k, v in resolved.items()}
        kw['mounting_rpy_deg'] = tuple(float(x) for x in values.get(MOUNTING_RPY_DEG, ()))
        return cls(**kw)

    def to_params(self) -> Dict[str, Any]:
        """Return the ``tracking.*`` values (from_params round trip, without the mounting)."""
        return {name: getattr(self, fname) for name, fname in _FIELD_OF.items()}


assert {f.name for f in fields(TrackingConfig)} == set(_FIELD_OF.values()) | {
    'mounting_rpy_deg'}, 'table and fields differ'
