# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Earth albedo as an extended source: the geometry both simulators share.

Sunlight reflected by the Earth reaches a sun sensor from a disc tens of degrees wide
(the Earth seen from low orbit is 130-140 deg wide; a sensor sees the part in its field)
in a direction of its own. Over one pass of a measurement set (a slew, a raster, seconds
to minutes of an orbit) the Earth keeps its place relative to the sun: when the attitude
moves the sun through the sensor's field, the Earth moves with it. So the albedo is a
second, wide source at a fixed offset from the sun:

* its centre is the sun's direction turned by ``earth_direction_deg[1]`` (deg) towards the
  azimuth ``earth_direction_deg[0]`` (deg, in the sun's tangent frame,
  :func:`~sun_sensor_ros.core.frames.tangent_basis`: 0 towards the sensor's +X); the disc
  (angular diameter ``earth_diameter_deg``) is uniformly bright and integrated by the same
  quadrature as the sun's disc (:func:`~sun_sensor_ros.core.source.source_directions`);
* its brightness is ``earth_albedo`` (the flux of the fully lit disc as a fraction of the
  sun's) times the lit fraction of the disc the sensor sees, ``(1 - cos psi) / 2`` with
  ``psi`` the sun-Earth angle (the day side faces the sensor when the sun is behind it);
* each kind turns the disc's directions into signals with its own optics: through the
  pinhole onto the quadrants, unevenly; through the slit mask onto a broad band of pixels.

Along an orbit the offset changes slowly; a set is short enough for it to be one value.
The azimuth is measured in the sensor frame, which holds while the attitude moves the sun
without a roll about it (a raster, a slew). A spin turns the Earth about the spin axis
with the sun: the inertial Earth is carried into the sensor frame by the attitude, which
``earth_ref`` gives (:func:`carried_y_axis`: the Y axis of the pass's first sample turned
by the attitude); the azimuth is then measured from that frame.
A point source (diameter 0) is the narrow limit. The catalogues keep the uniform offset
(the same signal on every channel or pixel) as the other limit: a source so wide and so
even that the optics no longer shape it.
"""

import math
from typing import Optional, Tuple

import numpy as np

from sun_sensor_ros.core.frames import tangent_basis
from sun_sensor_ros.core.source import source_directions

__all__ = ['EARTH_ORDER', 'carried_y_axis', 'earth_centres', 'earth_directions',
           'earth_phase']

#: Disc quadrature of the Earth (rings x azimuths): the optics' response is smooth over
#: the disc, so 24 points hold the signal to a few per mille of itself.
EARTH_ORDER = (3, 8)


def carried_y_axis(att: np.ndarray) -> np.ndarray:
    """Return the Y axis of each segment's first sample (N, 3) turned by attitudes (N, 3, 3).

    ``att`` turns a direction fixed in space (given in the sensor frame of the segment's
    first sample) into the sensor frame of each sample
    (:func:`sun_sensor_ros.core.rates.rate_attitudes`).
    """
    return np.asarray(att, dtype=np.float64)[:, :, 1]


def earth_centres(sun: np.ndarray, direction_deg: Tuple[float, float],
                  earth_ref: Optional[np.ndarray] = None) -> np.ndarray:
    """Return the Earth's centre directions (N, 3) for sun vectors (N, 3) (normalised).

    ``earth_ref`` (N, 3): the Y axis the azimuth is measured from (default the sensor's,
    see the module docstring).
    """
    az, off = (math.radians(float(v)) for v in direction_deg)
    s = np.asarray(sun, dtype=np.float64)
    s = s / np.linalg.norm(s, axis=1, keepdims=True)
    tb = tangent_basis(s, earth_ref)
    t = math.cos(az) * tb[:, 0] + math.sin(az) * tb[:, 1]
    return math.cos(off) * s + math.sin(off) * t


def earth_directions(sun: np.ndarray, direction_deg: Tuple[float, float],
                     diameter_deg: float, earth_ref: Optional[np.ndarray] = None
                     ) -> Tuple[np.ndarray, np.ndarray]:
    """Return the disc's quadrature directions (N, M, 3) and weights (M,) summing to 1."""
    order = EARTH_ORDER if diameter_deg > 0 else (1, 1)
    return source_directions(earth_centres(sun, direction_deg, earth_ref),
                             float(diameter_deg), *order)


def earth_phase(direction_deg: Tuple[float, float]) -> float:
    """Return the lit fraction of the Earth disc seen: ``(1 - cos psi) / 2``."""
    return 0.5 * (1.0 - math.cos(math.radians(float(direction_deg[1]))))
