# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Relative mounting calibration written into the fusion YAML.

From the samples where a reference sensor A and another sensor B both see the sun
(:func:`sun_sensor_ros.core.fusion.mounting.relative_mounting`), B's
``<B>.mounting.rpy_deg`` becomes ``R_A R`` and its ``<B>.mounting.sigma_deg`` the fit's
1-sigma about the body axes; every other value of the file is kept.
"""

import os
from typing import Any, Dict, Tuple, Union

import numpy as np

from sun_sensor_ros.core.errors import ParameterError
from sun_sensor_ros.core.fusion.config import (fusion_specs, FusionConfig, MOUNTING_SIGMA_DEG,
                                               NODE_NAME)
from sun_sensor_ros.core.fusion.mounting import RelativeMounting
from sun_sensor_ros.core.params import MOUNTING_RPY_DEG, resolve_params
from sun_sensor_ros.io.params import load_params_file, write_params_file

__all__ = ['pairs_from_bag', 'write_relative_mounting']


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


def _samples(bag: Any, ns: str) -> Dict[int, Tuple[np.ndarray, float]]:
    """Return ``{stamp: (vector, sigma_deg)}`` of the valid samples of one sensor's outputs."""
    from sun_sensor_ros.io.bags import deserialize, stamp_ns
    vectors: Dict[int, np.ndarray] = {}
    sigmas: Dict[int, float] = {}
    for m in bag.messages([f'{ns}/sun_vector', f'{ns}/status']):
        msg = deserialize(m.data, m.msgtype, m.topic)
        t = stamp_ns(msg.header.stamp)
        if m.topic.endswith('/sun_vector'):
            vectors[t] = np.array([msg.vector.x, msg.vector.y, msg.vector.z])
        else:
            values = {kv.key: kv.value for st in msg.status[:1] for kv in st.values}
            try:
                sigmas[t] = float(values.get('sigma_deg', 'nan'))
            except ValueError:
                sigmas[t] = float('nan')
    return {t: (v, sigmas[t]) for t, v in vectors.items()
            if t in sigmas and np.isfinite(v).all() and np.isfinite(sigmas[t])}


def pairs_from_bag(path: Union[str, os.PathLike], fusion_yaml: Union[str, os.PathLike],
                   reference: str, sensor: str) -> Tuple[np.ndarray, ...]:
    """Return ``(a, sigma_a, b, sigma_b)`` of the stamps where both sensors are valid.

    The bag holds the sensors' outputs (``<namespace>/sun_vector`` and ``status``, as
    ``sun_sensor_bag process --fusion`` writes them); the namespaces are the fusion
    YAML's. Raises ParameterError for a sensor the YAML does not name.
    """
    from sun_sensor_ros.io.bags import BagReader
    cfg = FusionConfig.from_params(load_params_file(fusion_yaml, NODE_NAME))
    ns = {m.name: m.namespace.rstrip('/') for m in cfg.sensors}
    for name in (reference, sensor):
        if name not in ns:
            raise ParameterError('sensors', f"'{name}' is not one of {', '.join(cfg.names)}")
    with BagReader(path) as bag:
        a, b = _samples(bag, ns[reference]), _samples(bag, ns[sensor])
    both = sorted(set(a) & set(b))
    return (np.array([a[t][0] for t in both]).reshape(-1, 3),
            np.array([a[t][1] for t in both]),
            np.array([b[t][0] for t in both]).reshape(-1, 3),
            np.array([b[t][1] for t in both]))
