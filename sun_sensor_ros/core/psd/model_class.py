# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The PSD under a pinhole as a parameter-file-free model class (gap diagnosis, calibration).

The physics of :mod:`sun_sensor_ros.core.psd.physics`, written so that it needs nothing a
lab file does not say: the spot centroid ``p = p0 - r (s_x, s_y) / s_z`` in units of the
half active length (``r`` the pinhole height over that half length), no light once it
leaves the detector; each channel an electrode on the side at azimuth ``phi_c`` of the detector
plane, whose signal follows the distorted position along its own axis,

``raw_c = offset_c + gain_c s_z^q (1 + w_c (1 - k v_c^2) + m (w_c^2 - v_c^2))``,
``w_c = u_c . p``, ``v_c = u_c_perp . p``,

(duo-lateral: ``k = m = 0``; tetra-lateral with electrodes on the edges: the pincushion
``k``; electrodes at the corners, the pincushion-improved type, whose currents go as
``(1 +- xi)(1 +- eta)``: ``m = 1/4`` with ``u_c`` on the diagonals and ``p`` scaled by
``sqrt 2``; ``q`` the cosine factor of the aperture, 0 for a lamp model without it).
Per-channel azimuths make the class blind to the channel order, the mounting rotation and
a mirror; signed gains and free offsets make it blind to the unit and an inverting front
end. A position ratio decoder reads the same
``w_c``, so this class describing a set means ``--sensor psd`` can calibrate it.
"""

from typing import List, Tuple

import numpy as np

from sun_sensor_ros.core.effects import EffectParam
from sun_sensor_ros.core.model_class import ModelClass

__all__ = ['MODEL', 'PsdPinhole']

_CHANNELS = 'abcd'
# Gains and offsets are in the data's own unit (counts, nA, mV, V): no bound binds.
_FREE = 1e12
# The electrodes' sides of the standard order [X1, X2, Y1, Y2] (deg).
_SIDES_DEG = (180.0, 0.0, 270.0, 90.0)
_SHARED = 6
#: ``m`` of electrodes at the corners (module docstring).
CORNER_M = 0.25


def _unpack(theta: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    th = np.asarray(theta, dtype=np.float64)
    return th[:_SHARED], th[_SHARED:].reshape(4, 3)


class PsdPinhole(ModelClass):
    """A pinhole over a duo- or tetra-lateral PSD, channels in any order (module docstring)."""

    name = 'psd_pinhole'
    title = 'a pinhole over a position-sensitive detector (PSD)'
    sample_shape = (4,)
    kind = 'psd'

    @property
    def params(self) -> Tuple[EffectParam, ...]:
        """Return r, x0, y0, k, q and m, then per channel azimuth, gain and offset."""
        out = [EffectParam('height_over_half', '', 2.0, 0.05, 50.0, 0.0, 0.0, False, 1.0),
               EffectParam('spot_x0', '', 0.0, -0.9, 0.9, 0.0, 0.0, False, 0.1),
               EffectParam('spot_y0', '', 0.0, -0.9, 0.9, 0.0, 0.0, False, 0.1),
               EffectParam('pincushion_k', '', 0.0, -0.1, 0.45, 0.0, 0.0, False, 0.1),
               EffectParam('cosine_power', '', 1.0, 0.0, 3.0, 0.0, 0.0, False, 0.5),
               EffectParam('corner_m', '', 0.0, -2.0, 2.0, 0.0, 0.0, False, 0.1)]
        for c in _CHANNELS:
            out += [EffectParam(f'azimuth_{c}_deg', 'deg', 0.0, -360.0, 360.0, 0.0, 0.0,
                                False, 5.0, period=360.0),
                    EffectParam(f'gain_{c}', '', 1.0, -_FREE, _FREE, 0.0, 0.0, False, 1.0),
                    EffectParam(f'offset_{c}', '', 0.0, -_FREE, _FREE, 0.0, 0.0, False, 1.0)]
        return tuple(out)

    def predict(self, theta: np.ndarray, sun: np.ndarray) -> np.ndarray:
        """Return the four channels (n, 4) for sun vectors (n, 3) (normalised here)."""
        (r, x0, y0, k, q, m), ch = _unpack(theta)
        s = np.asarray(sun, dtype=np.float64)
        s = s / np.linalg.norm(s, axis=1, keepdims=True)
        sz = np.maximum(s[:, 2], 1e-6)
        p = np.stack([x0 - r * s[:, 0] / sz, y0 - r * s[:, 1] / sz], axis=1)
        # a spot beyond the detector's edge puts no light on it (as the PSD kind's
        # simulator): what a sun outside the field gives, not the edge's signal
        on = np.all(np.abs(p) <= 1.0, axis=1) & (s[:, 2] > 0.0)
        phi = np.radians(ch[:, 0])
        u = np.stack([np.cos(phi), np.sin(phi)], axis=1)                  # (4, 2)
        w = p @ u.T
        v = p @ np.stack([-u[:, 1], u[:, 0]], axis=1).T
        light = (on * sz ** q)[:, None] * (1.0 + w * (1.0 - k * v * v) + m * (w * w - v * v))
        return ch[None, :, 2] + ch[None, :, 1] * light

    def starts(self, sun: np.ndarray, raw: np.ndarray) -> List[np.ndarray]:
        """Return starts from each channel's linear response to the tangent angles.

        ``raw_c ~ a_c + b_c . t`` (``t = (s_x, s_y) / s_z``) gives the electrode's side
        (``u_c`` against the gradient ``b_c``) and ``|gain| r = |b_c|``; electrodes on the
        edges, then at the corners, with the field's edge well inside the detector, then
        edges with a larger spot travel.
        """
        s = np.asarray(sun, dtype=np.float64)
        s = s / np.linalg.norm(s, axis=1, keepdims=True)
        t = s[:, :2] / np.maximum(s[:, 2:3], 1e-6)
        x = np.asarray(raw, dtype=np.float64)
        design = np.column_stack([np.ones(len(t)), t])
        coef, *_ = np.linalg.lstsq(design, x, rcond=None)                # (3, 4)
        # (the gain's sign: the light falls off axis with the aperture's cosine, so the
        # channel moves with s_z as its gain does; without that the two signs are alike)
        tilt = np.column_stack([design, s[:, 2] - np.mean(s[:, 2])])
        sign = np.where(np.linalg.lstsq(tilt, x, rcond=None)[0][3] < 0.0, -1.0, 1.0)
        reach = max(float(np.max(np.abs(t))), 1e-3)
        out = []
        for r, m in ((0.8 / reach, 0.0), (0.8 / reach, CORNER_M), (1.6 / reach, 0.0)):
            th = [r, 0.0, 0.0, 0.0, 1.0, m]
            for c in range(4):
                b = coef[1:, c]
                gain = sign[c] * max(float(np.hypot(*b)), 1e-12) / r
                phi = float(np.degrees(np.arctan2(-b[1] / sign[c], -b[0] / sign[c])))
                th += [phi, gain, float(coef[0, c]) - gain]
            out.append(np.array(th, dtype=np.float64))
        return out

    def sample(self, rng: np.random.Generator, sun: np.ndarray, peak: float) -> np.ndarray:
        """Draw a PSD whose field holds ``sun``: duo or tetra, rotated, any channel order."""
        s = np.asarray(sun, dtype=np.float64)
        reach = float(np.max(np.abs(s[:, :2] / np.maximum(s[:, 2:3], 1e-6))))
        shared = [rng.uniform(0.5, 0.9) / max(reach, 1e-3), rng.uniform(-0.05, 0.05),
                  rng.uniform(-0.05, 0.05), float(rng.choice([0.0, 0.3])),
                  float(rng.choice([0.0, 1.0])), 0.0]
        rot = rng.uniform(0.0, 360.0)
        ch = []
        for c in rng.permutation(4):
            ch += [_SIDES_DEG[c] + rot, 1.0, 0.0]
        th = np.array(shared + ch, dtype=np.float64)
        unit = self.predict(th, s)
        gains = peak / max(float(np.max(unit)), 1e-9) * rng.uniform(0.9, 1.1, 4)
        th[_SHARED + 1::3] = gains
        th[_SHARED + 2::3] = rng.uniform(-0.02, 0.02, 4) * peak
        return th


MODEL = PsdPinhole()
