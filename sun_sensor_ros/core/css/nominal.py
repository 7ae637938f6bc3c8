# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The shipped parameter file of the coarse sun sensor (config/css_six_faces.yaml).

The cosine law needs no fitted coefficients: the shipped values are the nominal
geometry (one diode on each face of the spacecraft, in the body's axes), a 12-bit ADC
over 3.3 V with the full sun at 2.0 V and 1 % noise (20 mV), the LEO Earth of the albedo
correction, ``calibration.status`` 'nominal-model'. Other geometries: :func:`pyramid`.
"""

import math
from typing import Any, Dict, List, Tuple

from sun_sensor_ros.core.css.config import CSS_PARAMS, CssConfig, SIX_FACES
from sun_sensor_ros.core.params import MOUNTING_RPY_DEG

__all__ = ['nominal_params', 'pyramid']


def pyramid(n_side: int, tilt_deg: float, boresight: bool = True) -> List[float]:
    """Return the normals (flat, 3 N) of a pyramid: ``n_side`` faces tilted from +Z.

    The faces sit at azimuths ``360 k / n_side`` deg from +X; ``boresight`` adds a diode
    facing +Z first.
    """
    t = math.radians(float(tilt_deg))
    out = [0.0, 0.0, 1.0] if boresight else []
    for k in range(int(n_side)):
        a = 2.0 * math.pi * k / int(n_side)
        out += [math.sin(t) * math.cos(a), math.sin(t) * math.sin(a), math.cos(t)]
    return out


def nominal_params(**options: Any) -> Tuple[Dict[str, Any], str]:
    """Return the shipped values (every spec, in spec order) and their YAML header."""
    values = CssConfig(frame_id='css', normals=SIX_FACES,
                       calibration_status='nominal-model').to_params()
    header = ('Coarse sun sensor (CSS): one cosine-law photodiode on each face of the\n'
              'spacecraft, +X, -X, +Y, -Y, +Z, -Z, in the body axes (mounting.rpy_deg\n'
              'zero). Parameters of the css_sun_sensor node, keyed /**/ so it loads in any\n'
              'namespace. Telemetry: a 1 x 6 image, column k diode k (32FC1 volts or\n'
              '16UC1 counts).\n'
              '\n'
              'Nominal values: 12-bit ADC over 3.3 V, full sun 2.0 V at normal incidence,\n'
              '1 % noise; the albedo correction of a 500 km orbit (Earth 136 deg wide,\n'
              'albedo 0.3) when an Earth direction is given. Made with:\n'
              '  sun_sensor_calibrate nominal --sensor css --out <this file>\n'
              'For a real assembly fit normals, gains and dark levels from measurements\n'
              'with sun_sensor_calibrate fit --sensor css.\n')
    out = {s.name: values[s.name] for s in CSS_PARAMS}
    out[MOUNTING_RPY_DEG] = [0.0, 0.0, 0.0]     # the faces are the body's
    return out, header
