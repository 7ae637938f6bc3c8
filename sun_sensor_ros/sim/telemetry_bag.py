# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Write simulated raw telemetry and truth to a rosbag2 without ROS (batch, fast).

The same topics and layouts as the ``sun_sensor_sim`` node (``<sensor>/raw`` Image,
``<sensor>/truth`` Vector3Stamped, same stamp, log time = stamp), simulated in one batch
along a :class:`~sun_sensor_ros.sim.motion.Motion`. Used by the benchmarks and the tests,
and by anyone who wants a bag to try ``sun_sensor_bag process`` or the calibration on.
"""

from typing import Any, Optional

import numpy as np

from sun_sensor_ros.io.bags import BagWriter, IMAGE, VECTOR3_STAMPED
from sun_sensor_ros.io.cdr import encode_image, encode_vector3_stamped
from sun_sensor_ros.sim.motion import Motion, MotionParams

__all__ = ['simulate_telemetry', 'write_telemetry_bag']


def simulate_telemetry(sensor: str, sun: np.ndarray, lit: np.ndarray, sim_params: Any,
                       rng: np.random.Generator) -> np.ndarray:
    """Return raw images (N, H, W) for sun vectors (N, 3); dark where ``lit`` is False.

    Quadrant: float32 (N, 2, 2) rows [A, B], [D, C]. Array: uint8 (N, 2R, P), rows 2r / 2r+1
    the X / Y array of read r. ``sim_params`` is a QuadrantSimParams / ArraySimParams.
    """
    from dataclasses import replace
    n = sun.shape[0]
    if sensor == 'quadrant':
        from sun_sensor_ros.sim.quadrant import simulate_quadrant
        v = np.empty((n, 4))
        dark = replace(sim_params, intensity_v=0.0)
        for mask, p in ((lit, sim_params), (~lit, dark)):
            if mask.any():
                v[mask] = simulate_quadrant(sun[mask], p, rng)
        return v[:, [0, 1, 3, 2]].reshape(n, 2, 2).astype(np.float32)
    from sun_sensor_ros.sim.array import simulate_array
    r = int(sim_params.n_reads)
    px = int(sim_params.pixel_count)
    out = np.empty((n, 2 * r, px), dtype=np.uint8)
    dark = replace(sim_params, intensity=0.0)
    for mask, p in ((lit, sim_params), (~lit, dark)):
        if mask.any():
            cx, cy = simulate_array(sun[mask], p, rng)
            out[mask, 0::2] = cx.reshape(-1, r, px)
            out[mask, 1::2] = cy.reshape(-1, r, px)
    return out


def write_telemetry_bag(path: str, sensor: str, n: int, rate_hz: float = 100.0,
                        sim_params: Any = None, motion: Optional[MotionParams] = None,
                        seed: int = 0, start_time_s: float = 1000.0,
                        frame_id: Optional[str] = None, storage: str = 'sqlite3',
                        namespace: Optional[str] = None) -> None:
    """Write ``n`` steps of simulated ``sensor`` telemetry and truth to a new bag.

    Topics ``/<namespace>/raw`` and ``/<namespace>/truth`` (namespace defaults to the
    sensor name). ``sim_params`` defaults to the nominal simulator of the sensor.
    """
    rng = np.random.default_rng(seed)
    m = Motion(motion or MotionParams())
    t_s = np.arange(n) / float(rate_hz)
    sun = m.sun(t_s)
    lit = m.illuminated(t_s)
    if sim_params is None:
        if sensor == 'quadrant':
            from sun_sensor_ros.sim.quadrant import QuadrantSimParams
            sim_params = QuadrantSimParams()
        else:
            from sun_sensor_ros.sim.array import ArraySimParams
            sim_params = ArraySimParams()
    frame_id = frame_id or f'sun_sensor_{sensor}'
    images = simulate_telemetry(sensor, sun, lit, sim_params, rng)
    h, w = images.shape[1:]
    encoding, step = ('32FC1', 4 * w) if sensor == 'quadrant' else ('mono8', w)
    ns = '/' + (namespace if namespace is not None else sensor).strip('/')
    ns = '' if ns == '/' else ns
    stamps = int(round(start_time_s * 1e9)) + np.round(t_s * 1e9).astype(np.int64)
    with BagWriter(path, storage=storage) as out:
        out.add_topic(f'{ns}/raw', IMAGE)
        out.add_topic(f'{ns}/truth', VECTOR3_STAMPED)
        for i in range(n):
            t_ns = int(stamps[i])
            sec, nsec = divmod(t_ns, 1_000_000_000)
            out.write(f'{ns}/raw', t_ns, encode_image(sec, nsec, frame_id, h, w, encoding, step,
                                                      images[i].astype('<f4' if encoding ==
                                                                       '32FC1' else 'u1')
                                                      .tobytes()))
            x, y, z = sun[i].tolist()
            out.write(f'{ns}/truth', t_ns, encode_vector3_stamped(sec, nsec, frame_id, x, y, z))
