# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Write simulated raw telemetry and truth to a rosbag2 without ROS (batch, fast).

The same topics and layouts as the ``sun_sensor_sim`` node (``<sensor>/raw`` Image,
``<sensor>/truth`` Vector3Stamped, same stamp, log time = stamp), simulated in one batch
along a :class:`~sun_sensor_ros.core.motion.Motion`. Used by the benchmarks and the tests,
and by anyone who wants a bag to try ``sun_sensor_bag process`` or the calibration on.
"""

from typing import Any, Optional, Tuple

import numpy as np

from sun_sensor_ros.core.motion import Motion, MotionParams
from sun_sensor_ros.core.parts import part, SIMULATION
from sun_sensor_ros.core.registry import get_kind
from sun_sensor_ros.io.bags import BagWriter, IMAGE, VECTOR3_STAMPED
from sun_sensor_ros.io.cdr import encode_image, encode_vector3_stamped
from sun_sensor_ros.io.image import encoding_dtype

__all__ = ['simulate_telemetry', 'write_telemetry_bag']


def simulate_telemetry(sensor: str, sun: np.ndarray, lit: np.ndarray, sim_params: Any,
                       rng: np.random.Generator) -> Tuple[np.ndarray, str]:
    """Return ``(values (N, H, W), encoding)``: telemetry images for sun vectors (N, 3).

    Dark (the source off) where ``lit`` is False; ``sim_params`` are the kind's simulator
    parameters. The images are the kind's telemetry layout (:meth:`SensorKind.to_images`).
    """
    kind = get_kind(sensor)
    sim = part(kind, SIMULATION)
    cfg = kind.config({})
    raw = None
    for mask, p in ((lit, sim_params), (~lit, sim.sim_scaled(sim_params, 0.0))):
        if mask.any():
            some = sim.simulate(sun[mask], p, rng)
            if raw is None:
                raw = np.empty((sun.shape[0],) + some.shape[1:], dtype=some.dtype)
            raw[mask] = some
    return kind.to_images(raw, cfg)


def write_telemetry_bag(path: str, sensor: str, n: int, rate_hz: float = 100.0,
                        sim_params: Any = None, motion: Optional[MotionParams] = None,
                        seed: int = 0, start_time_s: float = 1000.0,
                        frame_id: Optional[str] = None, storage: str = 'sqlite3',
                        namespace: Optional[str] = None) -> None:
    """Write ``n`` steps of simulated ``sensor`` telemetry and truth to a new bag.

    Topics ``/<namespace>/raw`` and ``/<namespace>/truth`` (namespace defaults to the
    kind's name). ``sim_params`` defaults to the kind's nominal simulator.
    """
    kind = get_kind(sensor)
    rng = np.random.default_rng(seed)
    m = Motion(motion or MotionParams())
    t_s = np.arange(n) / float(rate_hz)
    sun = m.sun(t_s)
    lit = m.illuminated(t_s)
    if sim_params is None:
        sim_params = part(kind, SIMULATION).sim_params(kind.config({}))
    frame_id = frame_id or f'sun_sensor_{sensor}'
    values, encoding = simulate_telemetry(sensor, sun, lit, sim_params, rng)
    images = values.astype(encoding_dtype(encoding))
    h, w = images.shape[1:]
    step = w * images.dtype.itemsize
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
                                                      images[i].tobytes()))
            x, y, z = sun[i].tolist()
            out.write(f'{ns}/truth', t_ns, encode_vector3_stamped(sec, nsec, frame_id, x, y, z))
