# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Relative mounting calibration written into the fusion YAML.

From the samples where a reference sensor A and another sensor B both see the sun
(:func:`sun_sensor_ros.core.fusion.mounting.relative_mounting`), B's
``<B>.mounting.rpy_deg`` becomes ``R_A R`` and its ``<B>.mounting.sigma_deg`` the fit's
1-sigma about the body axes; every other value of the file is kept.
"""

import os
from typing import Any, Dict, Union

from sun_sensor_ros.core.errors import ParameterError
from sun_sensor_ros.core.fusion.config import (fusion_specs, FusionConfig, MOUNTING_SIGMA_DEG,
                                               NODE_NAME)
from sun_sensor_ros.core.fusion.mounting import RelativeMounting
from sun_sensor_ros.core.params import MOUNTING_RPY_DEG, resolve_params
from sun_sensor_ros.io.params import load_params_file, write_params_file

__all__ = ['write_relative_mounting']


def write_relative_mounting(fusion_yaml: Union[str, os.PathLike], out: Union[str, os.PathLike],
                            reference: str, sensor: str, fit: RelativeMounting
                            ) -> Dict[str, Any]:
    """Write ``fusion_yaml`` with ``sensor``'s mounting from ``fit`` against ``reference``.

    Returns the values written. Raises ParameterError when the file is not a valid fusion
    YAML or does not name both sensors.
    """
    given = load_params_file(fusion_yaml, NODE_NAME)
    cfg = FusionConfig.from_params(given)       # validates, names the bad parameter
    for name in (reference, sensor):
        if name not in cfg.names:
            raise ParameterError('sensors', f"'{name}' is not one of {', '.join(cfg.names)}")
    rpy_a = next(s.rpy_deg for s in cfg.sensors if s.name == reference)
    values, _ = resolve_params(fusion_specs(cfg.names), {k: v for k, v in given.items()
                                                         if k != 'sensors'})
    values['sensors'] = list(cfg.names)
    values[f'{sensor}.{MOUNTING_RPY_DEG}'] = [round(float(v), 6) for v in
                                              fit.mounting_of_b(rpy_a)]
    values[f'{sensor}.{MOUNTING_SIGMA_DEG}'] = [round(float(v), 6) for v in
                                                fit.sigma_in_body_deg(rpy_a)]
    header = (f'{sensor} mounting fitted against {reference} from {fit.pairs} overlapping '
              f'samples: residual RMS {fit.rms_deg:.4f} deg, chi-square per dof '
              f'{fit.chi2_per_dof:.3f}.')
    write_params_file(out, NODE_NAME, values, header, specs=fusion_specs(cfg.names))
    return values
