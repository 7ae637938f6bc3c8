# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The optional ``earth_vector`` input of a sensor node (the CSS kind's albedo correction).

A decoder that corrects for the Earth's albedo offers ``set_earth(stamp_ns, earth)`` with
the Earth direction in its sensor frame (:class:`sun_sensor_ros.core.css.CssDecoder`); the
node looks for it and, when it is there, subscribes to the relative topic ``earth_vector``
(geometry_msgs/Vector3Stamped, the direction from the spacecraft to the Earth's centre in
the BODY frame, as an ADCS orbit and attitude solution gives it). Each message is turned
into the sensor frame by the transpose of the sensor's mounting
(:func:`sun_sensor_ros.core.rates.mounting_matrix` of ``mounting.rpy_deg``) and handed to
the decoder, which uses it for the readings stamped close enough to it.

Without a mounting (``mounting.rpy_deg`` empty) a body-frame vector cannot be turned into
the sensor frame: the input is not subscribed and the node says so once. A zero or
non-finite vector is ignored with a warning (the last good one stays in use).
"""

from typing import Any, Callable, Optional, Sequence

from geometry_msgs.msg import Vector3Stamped
import numpy as np

from sun_sensor_ros.core.errors import InputError
from sun_sensor_ros.core.rates import mounting_matrix

__all__ = ['EARTH_TOPIC', 'EarthInput', 'earth_setter']

#: The relative topic of the Earth direction (body frame).
EARTH_TOPIC = 'earth_vector'


def earth_setter(decoder: Any) -> Optional[Callable[[int, Optional[np.ndarray]], None]]:
    """Return the decoder's ``set_earth`` when it corrects for albedo, else None."""
    setter = getattr(decoder, 'set_earth', None)
    return setter if callable(setter) else None


class EarthInput:
    """The latest body-frame Earth direction, in the sensor frame, for the node's decoder."""

    def __init__(self, rpy_deg: Sequence[float]) -> None:
        """Turn body-frame vectors by the transpose of the mounting ``rpy_deg`` (3,)."""
        self._body_to_sensor = mounting_matrix(rpy_deg).T
        self._last: Optional[tuple] = None
        self.received = 0

    def on_message(self, msg: Vector3Stamped, decoder: Any) -> None:
        """Hand ``msg`` to ``decoder`` in the sensor frame; InputError('earth') if unusable."""
        body = np.array([msg.vector.x, msg.vector.y, msg.vector.z], dtype=np.float64)
        stamp_ns = int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)
        sensor = self._body_to_sensor @ body
        setter = earth_setter(decoder)
        if setter is None:
            return
        setter(stamp_ns, sensor)  # raises InputError for a zero or non-finite vector
        self._last = (stamp_ns, sensor)
        self.received += 1

    def apply_to(self, decoder: Any) -> None:
        """Give a rebuilt decoder (a parameter change) the last good Earth direction."""
        setter = earth_setter(decoder)
        if setter is not None and self._last is not None:
            try:
                setter(*self._last)
            except InputError:  # pragma: no cover - only good vectors are kept
                pass
