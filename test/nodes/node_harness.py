# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Helpers for the in-process node tests: a toy sensor adapter, images, a spin harness."""

import time
from typing import Any, Callable, List, Mapping, Optional, Sequence

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3Stamped
import numpy as np
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Image

from sun_sensor_ros.core.flags import Flag
from sun_sensor_ros.core.frames import normalize
from sun_sensor_ros.core.result import DecodeResult
from sun_sensor_ros.errors import InputError, ParameterError
from sun_sensor_ros.io.params import ParamSpec
from sun_sensor_ros.nodes.base import SensorAdapter

# A toy sensor: a 2x2 float image [[x, y], [0, 0]]; vector = normalize([x, y, gain]).
TOY_PARAMS = (
    ParamSpec('frame_id', 'toy_frame', 'frame of the output'),
    ParamSpec('geometry.height_mm', 2.0, 'a read-only geometry value', min=0.1, max=10.0,
              read_only=True, aliases=('height_mm',)),
    ParamSpec('signal.gain', 1.0, 'z component before normalisation', min=0.0, max=100.0),
    ParamSpec('signal.offsets', [0.0, 0.0], 'x/y offsets', length=2),
    ParamSpec('signal.dead', [], 'dead channel indices', kind='integer_array', min=0, max=3),
    ParamSpec('signal.count', 3, 'an integer in range', min=1, max=9),
    ParamSpec('calibration.status', 'nominal-sim', 'calibration provenance'),
    ParamSpec('decoder.method', 'plain', 'decoder', choices=('plain', 'fancy')),
)


class ToyConfig(dict):
    """Config of the toy sensor (a dict; gain 0 with method fancy is rejected)."""

    @classmethod
    def from_params(cls, values: Mapping[str, Any]) -> 'ToyConfig':
        if values['decoder.method'] == 'fancy' and values['signal.gain'] == 0.0:
            raise ParameterError('signal.gain', 'must be > 0 with decoder.method fancy')
        return cls(values)


def toy_convert(arr: np.ndarray, encoding: str, cfg: ToyConfig) -> np.ndarray:
    if arr.shape != (2, 2):
        raise InputError('height' if arr.shape[0] != 2 else 'width',
                         f'toy telemetry is 2x2, got {arr.shape}')
    if not np.isfinite(arr).all():
        raise InputError('data', 'non-finite value')
    return arr[0:1]


def toy_decoder(cfg: ToyConfig) -> Callable[[np.ndarray], DecodeResult]:
    gain = cfg['signal.gain']
    off = np.asarray(cfg['signal.offsets'])

    def decode(xy: np.ndarray) -> DecodeResult:
        if xy[0, 0] == 999.0:
            raise RuntimeError('boom')
        xy = xy - off
        v = normalize(np.array([[xy[0, 0], xy[0, 1], gain]]))
        flags = np.zeros(1, np.uint32)
        if xy[0, 0] == 0 and xy[0, 1] == 0:
            flags[0] = int(Flag.NO_SUN)
            v[:] = np.nan
        return DecodeResult(v, flags, np.array([0.1 * gain]),
                            {'lit': np.array([2]), 'chan': np.array([-1])})
    return decode


TOY_ADAPTER = SensorAdapter(sensor='toy', node_name='toy_sun_sensor', specs=TOY_PARAMS,
                            build_config=ToyConfig.from_params, convert=toy_convert,
                            make_decoder=toy_decoder, invalid_extras={'lit': 0, 'chan': -1})


def make_image(values: np.ndarray, encoding: str = '64FC1', sec: int = 1, nanosec: int = 0,
               bigendian: bool = False, frame_id: str = 'raw') -> Image:
    """Build an rclpy Image from a 2-D array, with the dtype the encoding asks for."""
    dtype = {'32FC1': 'f4', '64FC1': 'f8', '16UC1': 'u2', 'mono16': 'u2', 'mono8': 'u1',
             '8UC1': 'u1'}[encoding]
    arr = np.asarray(values).astype(('>' if bigendian else '<') + dtype)
    msg = Image()
    msg.header.stamp.sec = sec
    msg.header.stamp.nanosec = nanosec
    msg.header.frame_id = frame_id
    msg.height, msg.width = arr.shape
    msg.encoding = encoding
    msg.is_bigendian = int(bigendian)
    msg.step = arr.shape[1] * arr.itemsize
    msg.data = arr.tobytes()
    return msg


def overrides(values: Mapping[str, Any]) -> List[Parameter]:
    return [Parameter(k, value=v) for k, v in values.items()]


class Harness:
    """A node under test plus a driver node (publisher on raw, output subscribers)."""

    def __init__(self, context: Any, node: Any, namespace: str = '') -> None:
        self.node = node
        self.driver = rclpy.create_node('test_driver', namespace=namespace, context=context,
                                        start_parameter_services=False)
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        self.pub = self.driver.create_publisher(Image, 'raw', qos)
        self.vectors: List[Vector3Stamped] = []
        self.statuses: List[DiagnosticArray] = []
        self.diagnostics: List[DiagnosticArray] = []
        self.driver.create_subscription(Vector3Stamped, 'sun_vector', self.vectors.append, qos)
        self.driver.create_subscription(DiagnosticArray, 'status', self.statuses.append, qos)
        self.driver.create_subscription(DiagnosticArray, '/diagnostics',
                                        self.diagnostics.append, 10)
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(node)
        self.executor.add_node(self.driver)
        self.spin_until(lambda: self.pub.get_subscription_count() > 0
                        and self.driver.count_publishers(self._abs('sun_vector')) > 0
                        and self.driver.count_publishers(self._abs('status')) > 0)
        # Matching is seen by the graph before the data readers know each other; wait for
        # the output subscriptions to report a matched publisher too.
        time.sleep(0.05)

    def _abs(self, topic: str) -> str:
        ns = self.driver.get_namespace().rstrip('/')
        return f'{ns}/{topic}'

    def spin_until(self, cond: Callable[[], bool], timeout_s: float = 10.0) -> None:
        deadline = time.monotonic() + timeout_s
        while not cond():
            if time.monotonic() > deadline:
                raise TimeoutError('condition not reached')
            self.executor.spin_once(timeout_sec=0.01)

    def send(self, msgs: Sequence[Image], timeout_s: float = 10.0) -> None:
        """Publish each message and spin until its output pair arrived (one at a time)."""
        for msg in msgs:
            nv, ns = len(self.vectors) + 1, len(self.statuses) + 1
            self.pub.publish(msg)
            self.spin_until(lambda: len(self.vectors) >= nv and len(self.statuses) >= ns,
                            timeout_s)

    def settle(self, duration_s: float = 0.2) -> None:
        """Spin for a while, so late or extra messages would show up."""
        end = time.monotonic() + duration_s
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.01)

    def close(self) -> None:
        self.executor.shutdown()
        self.driver.destroy_node()
        self.node.destroy_node()


def status_values(arr: DiagnosticArray) -> dict:
    assert len(arr.status) == 1
    return {kv.key: kv.value for kv in arr.status[0].values}


def level(arr: DiagnosticArray) -> int:
    return arr.status[0].level[0]


def wait_for(cond: Callable[[], bool], timeout_s: float = 10.0,
             step: Optional[Callable[[], None]] = None) -> None:
    deadline = time.monotonic() + timeout_s
    while not cond():
        if time.monotonic() > deadline:
            raise TimeoutError('condition not reached')
        if step:
            step()
        else:
            time.sleep(0.01)


# -- telemetry of the real sensors, from their simulators -----------------------------------

def quadrant_telemetry(n: int, seed: int = 3, max_deg: float = 4.0, noise_v: float = 0.0,
                       encoding: str = '32FC1'):
    """Return ``(images, sun (n, 3))`` of the nominal HORYU-IV sensor within +-max_deg."""
    from sun_sensor_ros.core.frames import angles_to_vector
    from sun_sensor_ros.core.quadrant import QUADRANT_PARAMS, QuadrantConfig
    from sun_sensor_ros.io.params import resolve_params
    from sun_sensor_ros.sim.quadrant import QuadrantSimParams, simulate_quadrant
    rng = np.random.default_rng(seed)
    cfg = QuadrantConfig.from_params(resolve_params(QUADRANT_PARAMS, {})[0])
    a = np.radians(rng.uniform(-max_deg, max_deg, size=(n, 2)))
    sun = angles_to_vector(a[:, 0], a[:, 1])
    sig = simulate_quadrant(sun, QuadrantSimParams.from_config(cfg, noise_sigma_v=noise_v), rng)
    images = []
    for i, s in enumerate(sig):
        values = np.array([[s[0], s[1]], [s[3], s[2]]])  # rows [A, B] / [D, C]
        if encoding in ('16UC1', 'mono16'):
            values = np.round(values / cfg.counts_to_v)
        images.append(make_image(values, encoding, sec=100 + i, nanosec=1000 * i))
    return images, sun


def array_telemetry(n: int, seed: int = 4, max_deg: float = 45.0):
    """Return ``(images, sun (n, 3))`` of the nominal DESCENT sensor within +-max_deg.

    The sun moves smoothly (at most 3 deg per axis between frames, the decoder rejects
    jumps over 10 deg) from a random start.
    """
    from sun_sensor_ros.core.array import ARRAY_PARAMS, ArrayConfig
    from sun_sensor_ros.core.frames import angles_to_vector
    from sun_sensor_ros.io.params import resolve_params
    from sun_sensor_ros.sim.array import ArraySimParams, simulate_array
    rng = np.random.default_rng(seed)
    cfg = ArrayConfig.from_params(resolve_params(ARRAY_PARAMS, {})[0])
    steps = rng.uniform(-3.0, 3.0, size=(n, 2))
    steps[0] = rng.uniform(-max_deg, max_deg, size=2)
    # Reflect the walk at the FOV limits to stay within +-max_deg.
    walk = np.cumsum(steps, axis=0) + max_deg
    walk = np.abs((walk + 2 * max_deg) % (4 * max_deg) - 2 * max_deg) - max_deg
    a = np.radians(walk)
    sun = angles_to_vector(a[:, 0], a[:, 1])
    cx, cy = simulate_array(sun, ArraySimParams.from_config(cfg), rng)
    images = [make_image(np.stack([x.reshape(-1), y.reshape(-1)]), 'mono8', sec=200 + i,
                         nanosec=7 * i) for i, (x, y) in enumerate(zip(cx, cy))]
    return images, sun


def angle_error_deg(vec_msg: Vector3Stamped, sun: np.ndarray) -> float:
    v = np.array([vec_msg.vector.x, vec_msg.vector.y, vec_msg.vector.z])
    return float(np.degrees(np.arccos(np.clip(v @ sun / np.linalg.norm(sun), -1.0, 1.0))))
