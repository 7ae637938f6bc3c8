# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Configuration of the body-frame fusion: the sensors, their mountings, the gates.

One fusion YAML names the sensors (``sensors: [css, quadrant, array]``) and gives each its
namespace (where its ``sun_vector`` and ``status`` are) and its mounting
(``<name>.mounting.rpy_deg``: URDF roll, pitch, yaw of the sensor frame in the body frame,
as every sensor node's own ``mounting.rpy_deg``). :func:`fusion_specs` declares the
parameters of a list of names; :meth:`FusionConfig.from_params` builds the frozen view the
core uses.
"""

from dataclasses import dataclass
import math
from typing import Any, Dict, Mapping, Sequence, Tuple

import numpy as np

from sun_sensor_ros.core.errors import ParameterError
from sun_sensor_ros.core.params import MOUNTING_RPY_DEG, ParamSpec, resolve_params
from sun_sensor_ros.core.rates import mounting_matrix

__all__ = ['FUSION_PARAMS', 'FusionConfig', 'MOUNTING_SIGMA_DEG', 'NODE_NAME', 'SensorMount',
           'fusion_specs', 'sensor_specs']

#: The fusion node's name (its YAML is keyed ``/**/<NODE_NAME>``).
NODE_NAME = 'sun_sensor_fusion'

SENSORS = 'sensors'
#: Per-sensor key of the mounting's 1-sigma (deg about the body axes).
MOUNTING_SIGMA_DEG = 'mounting.sigma_deg'

#: The fusion's own parameters (the per-sensor ones: :func:`sensor_specs`).
FUSION_PARAMS: Tuple[ParamSpec, ...] = (
    ParamSpec(SENSORS, ['css'], 'names of the fused sensors (each a <name>.* block)',
              read_only=True, min_length=1),
    ParamSpec('trigger', [], 'sensors whose samples are fused and published at their stamp '
              '(empty: the first of sensors)', kind='string_array', read_only=True),
    ParamSpec('frame_id', 'base_link', 'frame_id of body/sun_vector (the body frame)',
              read_only=True),
    ParamSpec('time_tolerance_s', 0.02, 'without rates: a sample older (or newer) than this '
              'at the fused stamp is left out (s)', min=0.0, max=10.0),
    ParamSpec('rate_max_age_s', 0.1, 'with rates (imu): samples are carried to the fused '
              'stamp by the gyro when the rates cover the interval within this (s)',
              min=0.0, max=10.0),
    ParamSpec('max_propagation_s', 1.0, 'longest interval a sample is carried by the gyro '
              '(s); older: left out', min=0.0, max=100.0),
    ParamSpec('gyro_noise_deg_s', 0.01, 'angle random walk of the gyro (deg / sqrt(s)): a '
              "carried sample's sigma grows with it", min=0.0, max=10.0),
    ParamSpec('gate_probability', 1e-4, 'false-alarm probability of the consistency test '
              'of one sensor against the others (chi-square, 2 dof)', min=1e-12, max=0.5),
    ParamSpec('rejoin_samples', 3, 'an excluded sensor rejoins after agreeing this many '
              'fused samples in a row', min=1, max=100000),
    ParamSpec('track_window_s', 5.0, 'with rates: a sensor is checked against its own '
              'samples this far back carried by the gyro (a stuck sensor: long enough for '
              'the coarsest sensor to drift beyond its gate; s)', min=0.0, max=100.0),
    ParamSpec('prior_max_age_s', 1.0, 'the last fused vector, carried by the gyro, arbitrates '
              'a disagreement when it is younger than this (s; 0: never)', min=0.0,
              max=100.0),
)


def sensor_specs(name: str) -> Tuple[ParamSpec, ...]:
    """Return the parameters of fused sensor ``name`` (``<name>.namespace``, mounting)."""
    return (
        ParamSpec(f'{name}.namespace', f'/{name}', f'namespace of the {name} node (its '
                  'sun_vector and status topics)', read_only=True),
        ParamSpec(f'{name}.{MOUNTING_RPY_DEG}', [0.0, 0.0, 0.0], f'orientation of the {name} '
                  'sensor frame in the body frame (URDF roll, pitch, yaw deg; as the sensor '
                  "node's own mounting.rpy_deg)", kind='double_array', min=-180.0, max=180.0,
                  lengths=(3,), read_only=True),
        ParamSpec(f'{name}.{MOUNTING_SIGMA_DEG}', [], f'1-sigma (deg) of the {name} '
                  'mounting about the body x, y, z (a relative mounting calibration writes '
                  'it; added to the sigma floor)', kind='double_array', min=0.0, max=90.0,
                  lengths=(0, 3), read_only=True),
        ParamSpec(f'{name}.sigma_floor_deg', 0.0, f'smallest 1-sigma (deg) the {name} is '
                  'trusted to (added in quadrature to the sigma it reports: mounting '
                  'knowledge)', min=0.0, max=90.0, read_only=True),
    )


def fusion_specs(names: Sequence[str]) -> Tuple[ParamSpec, ...]:
    """Return every parameter of a fusion of the sensors ``names``."""
    out = FUSION_PARAMS
    for n in names:
        out += sensor_specs(n)
    return out


@dataclass(frozen=True)
class SensorMount:
    """One fused sensor: its name, namespace and body-from-sensor rotation."""

    name: str
    namespace: str
    rpy_deg: Tuple[float, float, float]
    sigma_floor_deg: float = 0.0       # with the mounting's 1-sigma in quadrature

    @property
    def matrix(self) -> np.ndarray:
        """Return R (3, 3): body = R sensor."""
        return mounting_matrix(self.rpy_deg)


@dataclass(frozen=True)
class FusionConfig:
    """The frozen fusion configuration (see :data:`FUSION_PARAMS`)."""

    sensors: Tuple[SensorMount, ...]
    trigger: Tuple[str, ...] = ()
    frame_id: str = 'base_link'
    time_tolerance_s: float = 0.02
    rate_max_age_s: float = 0.1
    max_propagation_s: float = 1.0
    gyro_noise_deg_s: float = 0.01
    gate_probability: float = 1e-4
    rejoin_samples: int = 3
    prior_max_age_s: float = 1.0
    track_window_s: float = 5.0

    def __post_init__(self) -> None:
        """Check the sensor names are unique and non-empty."""
        names = [s.name for s in self.sensors]
        if not names or len(set(names)) != len(names) or not all(names):
            raise ParameterError(SENSORS, f'expected distinct non-empty names, got {names}')

    @property
    def gate_chi2(self) -> float:
        """Return the chi-square (2 dof) above which a sensor disagrees.

        The 2-dof tail is ``exp(-x / 2)``, so the bound is ``-2 ln p`` (no scipy in a node).
        """
        return -2.0 * math.log(self.gate_probability)

    @property
    def names(self) -> Tuple[str, ...]:
        """Return the sensor names in order."""
        return tuple(s.name for s in self.sensors)

    @classmethod
    def from_params(cls, values: Mapping[str, Any]) -> 'FusionConfig':
        """Build from dotted names (validated here; missing ones take their defaults)."""
        names = list(values.get(SENSORS, FUSION_PARAMS[0].default))
        if not names or not all(isinstance(n, str) and n.isidentifier() for n in names):
            raise ParameterError(SENSORS, f'expected a list of names, got {names}')
        given = {k: v for k, v in values.items() if k != SENSORS}
        full, _ = resolve_params(fusion_specs(names), given)
        mounts = tuple(SensorMount(n, str(full[f'{n}.namespace']),
                                   tuple(float(a) for a in full[f'{n}.{MOUNTING_RPY_DEG}']),
                                   math.hypot(float(full[f'{n}.sigma_floor_deg']),
                                              *full[f'{n}.{MOUNTING_SIGMA_DEG}']))
                       for n in names)
        own: Dict[str, Any] = {s.name: full[s.name] for s in FUSION_PARAMS[1:]}
        own['rejoin_samples'] = int(own['rejoin_samples'])
        own['trigger'] = tuple(own['trigger']) or (names[0],)
        bad = [n for n in own['trigger'] if n not in names]
        if bad:
            raise ParameterError('trigger', f"'{bad[0]}' is not one of {', '.join(names)}")
        return cls(sensors=mounts, **own)
