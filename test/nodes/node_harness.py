# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Helpers for the in-process node tests: a toy sensor kind, images, a spin harness."""

import time
from typing import Any, Callable, List, Mapping, Optional, Sequence, Tuple

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3Stamped
import numpy as np
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Image

from sun_sensor_ros.core.errors import InputError, ParameterError
from sun_sensor_ros.core.flags import Flag
from sun_sensor_ros.core.frames import normalize
from sun_sensor_ros.core.kind import SensorKind, StatusExtra
from sun_sensor_ros.core.params import ParamSpec
from sun_sensor_ros.core.parts import part, SIMULATION
from sun_sensor_ros.core.result import DecodeResult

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


class ToyDecoder:
    """Vector = normalize([x - ox, y - oy, gain]); x == 999 raises (a decoder bug)."""

    calls: List[int] = []    # sample count of every decode call, for the batching tests

    def __init__(self, cfg: ToyConfig) -> None:
        self.gain = cfg['signal.gain']
        self.off = np.asarray(cfg['signal.offsets'])

    def decode(self, xy: np.ndarray, stamps_ns: Optional[np.ndarray] = None) -> DecodeResult:
        ToyDecoder.calls.append(xy.shape[0])
        if (xy[:, 0] == 999.0).any():
            raise RuntimeError('boom')
        n = xy.shape[0]
        d = xy - self.off
        v = normalize(np.stack([d[:, 0], d[:, 1], np.full(n, self.gain)], axis=1))
        flags = np.zeros(n, np.uint32)
        dark = (d[:, 0] == 0) & (d[:, 1] == 0)
        flags[dark] = int(Flag.NO_SUN)
        v[dark] = np.nan
        return DecodeResult(v, flags, np.full(n, 0.1 * self.gain),
                            {'lit': np.full(n, 2), 'chan': np.full(n, -1)})

    def reset(self) -> None:
        pass


class ToyKind(SensorKind):
    """A toy sensor kind: a 2x2 float image [[x, y], [0, 0]] (message level only)."""

    name = 'toy'

    def __init__(self, specs: Sequence[ParamSpec] = TOY_PARAMS) -> None:
        self._specs = tuple(specs)

    @property
    def own_specs(self) -> Tuple[ParamSpec, ...]:
        return self._specs

    def config(self, values: Mapping[str, Any]) -> ToyConfig:
        return ToyConfig.from_params(values)

    @property
    def extras(self) -> Tuple[StatusExtra, ...]:
        return (StatusExtra('lit', 'int64', 0), StatusExtra('chan', 'int64', -1))

    def decoder(self, cfg: ToyConfig) -> ToyDecoder:
        return ToyDecoder(cfg)

    def warm_up(self, cfg: ToyConfig) -> None:
        pass

    def from_images(self, values: np.ndarray, encoding: str, cfg: ToyConfig) -> np.ndarray:
        if encoding not in ('64FC1', '32FC1'):
            raise InputError('encoding', f'toy telemetry is 64FC1 or 32FC1, got {encoding}')
        if values.shape[1:] != (2, 2):
            raise InputError('height' if values.shape[1] != 2 else 'width',
                             f'toy telemetry is 2x2, got {values.shape[1:]}')
        if not np.isfinite(values).all():
            raise InputError('data', 'non-finite value')
        return values[:, 0]

    def to_images(self, raw: np.ndarray, cfg: ToyConfig) -> Tuple[np.ndarray, str]:
        out = np.zeros((raw.shape[0], 2, 2))
        out[:, 0] = raw
        return out, '64FC1'


TOY_KIND = ToyKind()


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
    from sun_sensor_ros.core.params import resolve_params
    from sun_sensor_ros.core.quadrant import QUADRANT_PARAMS, QuadrantConfig
    from sun_sensor_ros.core.quadrant.sim import QuadrantSimParams, simulate_quadrant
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


def psd_telemetry(n: int, seed: int = 5, max_deg: float = 15.0):
    """Return ``(images, sun (n, 3))`` of the shipped tetra-lateral PSD within +-max_deg.

    Noise-free readings through the kind's own image conversion (the 2x2 layout).
    """
    from sun_sensor_ros.core.frames import angles_to_vector
    from sun_sensor_ros.core.registry import get_kind
    kind = get_kind('psd')
    cfg = kind.config({})
    rng = np.random.default_rng(seed)
    a = np.radians(rng.uniform(-max_deg, max_deg, size=(n, 2)))
    sun = angles_to_vector(a[:, 0], a[:, 1])
    sim = part(kind, SIMULATION)
    values, encoding = kind.to_images(sim.simulate(sun, sim.sim_params(
        cfg, noise_sigma_v=0.0), None), cfg)
    return [make_image(v, encoding, sec=100 + i, nanosec=1000 * i)
            for i, v in enumerate(values)], sun


def array_telemetry(n: int, seed: int = 4, max_deg: float = 45.0):
    """Return ``(images, sun (n, 3))`` of the nominal DESCENT sensor within +-max_deg.

    The sun moves smoothly (at most 3 deg per axis between frames, the decoder rejects
    jumps over 10 deg) from a random start.
    """
    from sun_sensor_ros.core.array import ARRAY_PARAMS, ArrayConfig
    from sun_sensor_ros.core.array.sim import ArraySimParams, simulate_array
    from sun_sensor_ros.core.frames import angles_to_vector
    from sun_sensor_ros.core.params import resolve_params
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
