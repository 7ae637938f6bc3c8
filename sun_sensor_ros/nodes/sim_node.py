# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""``sun_sensor_sim``: simulated raw telemetry and truth along a scripted attitude motion.

Publishes, at ``rate_hz``, for each sensor kind in ``sensors`` (any registered kind,
:mod:`sun_sensor_ros.core.registry`):

- ``<kind>/raw``: the kind's telemetry image (:meth:`SensorKind.to_images` of its
  simulator's output, e.g. 2x2 32FC1 volts for the quadrant, mono8 2R x P codes for the
  array);
- ``<kind>/truth``: the true sun vector (geometry_msgs/Vector3Stamped, the sensor frame,
  same stamp as the raw message; the geometric direction, also during eclipses);
- ``<kind>/imu`` (``imu.enabled``): the body rates a gyro would read (sensor_msgs/Imu,
  ``angular_velocity`` in the sensor frame, rad/s; the other fields unknown, covariance
  ``[-1, ...]`` by REP 145): the mean rate over the step ending at the stamp that turns
  the sun as the motion does (no roll about the sun line), plus ``imu.bias_deg_s`` and
  white noise of ``imu.noise_deg_s_rt_hz``; published before the raw messages of the same
  step, so a node tracking with it (``tracking.enabled``) has the rate when the sample
  comes.

Topic names are relative (a namespace or a remap moves them). The motion (slow spin,
tumble, eclipses, passes out of the field of view) comes from ``motion.*``
(:mod:`sun_sensor_ros.core.motion`). Each simulator is built from the sensor's own parameter
YAML (``<kind>.params_file``, empty: nominal defaults) so that geometry and calibration
match the node decoding it; the kind's ``<kind>.*`` overrides change the YAML when set
(the kind's simulation part, :class:`~sun_sensor_ros.core.parts.Simulation`); a kind
without one is not simulated.

With ``body_frame_file`` (a fusion YAML) the motion's sun is the spacecraft body's: each
kind sees it through its mounting in that file (``<kind>.mounting.rpy_deg``), its truth
is in its own frame, and ``body/truth`` carries the body-frame sun.

Time: stamps are the node clock (``use_sim_time`` as usual). With ``publish_clock`` the
simulator is the time source: it publishes ``/clock`` at every step, starting at
``start_time_s``, and stamps with that time. With ``duration_s`` > 0 it stops after that
much simulated time and exits 0 (SIGINT and SIGTERM also exit 0, at any moment).
"""

from typing import Any, Dict, List, Mapping, Optional, Tuple

from geometry_msgs.msg import Vector3Stamped
import numpy as np
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Image, Imu

from sun_sensor_ros.core.errors import ParameterError
from sun_sensor_ros.core.kind import SensorKind
from sun_sensor_ros.core.motion import Motion, MOTION_PARAMS, MotionParams
from sun_sensor_ros.core.params import ParamSpec, resolve_params
from sun_sensor_ros.core.parts import find_part, part, SIMULATION
from sun_sensor_ros.core.registry import get_kind, kinds
from sun_sensor_ros.io.image import encoding_dtype
from sun_sensor_ros.io.params import load_params_file
from sun_sensor_ros.nodes.parameters import declare_specs, read_overrides
from sun_sensor_ros.nodes.process import run_node
from sun_sensor_ros.nodes.signals import StopSignals
from sun_sensor_ros.pipeline.path import resolve_node_params

__all__ = ['NODE_NAME', 'SIM_PARAMS', 'SunSensorSimNode', 'body_rate', 'main']

NODE_NAME = 'sun_sensor_sim'


def _prefixed(prefix: str, specs: Tuple[ParamSpec, ...]) -> Tuple[ParamSpec, ...]:
    """Return read-only copies of ``specs`` named ``<prefix><name>``."""
    return tuple(ParamSpec(prefix + s.name, s.default, s.description, min=s.min, max=s.max,
                           read_only=True, choices=s.choices, length=s.length,
                           min_length=s.min_length, kind=s.kind) for s in specs)


def _simulated() -> Tuple[str, ...]:
    """Return the names of the registered kinds that have a simulation part."""
    return tuple(k.name for k in kinds() if find_part(k, SIMULATION) is not None)


def _kind_params() -> Tuple[ParamSpec, ...]:
    out: Tuple[ParamSpec, ...] = ()
    for name in _simulated():
        kind = get_kind(name)
        out += (ParamSpec(f'{kind.name}.params_file', '', f'{kind.node_name} parameter YAML '
                          'the simulator is built from (empty: nominal defaults)',
                          read_only=True),)
        out += _prefixed(f'{kind.name}.', part(kind, SIMULATION).sim_node_specs)
    return out


SIM_PARAMS: Tuple[ParamSpec, ...] = (
    # Every registered kind by default: a new kind is simulated without naming it here.
    ParamSpec('sensors', list(_simulated()), 'sensor kinds to simulate (' +
              ', '.join(_simulated()) + ')', read_only=True, min_length=1),
    ParamSpec('rate_hz', 50.0, 'telemetry rate of each sensor (Hz)', min=0.1, max=10000.0,
              read_only=True),
    ParamSpec('seed', 0, 'seed of the noise generator', min=0, read_only=True),
    ParamSpec('duration_s', 0.0, 'stop after this much simulated time (s); 0 = run until '
              'SIGINT', min=0.0, read_only=True),
    ParamSpec('publish_clock', False, 'publish /clock and stamp with the simulation time',
              read_only=True),
    ParamSpec('start_time_s', 1000.0, 'simulation time of the first step with publish_clock '
              '(s)', min=0.0, read_only=True),
    ParamSpec('wait_for_subscribers', False, 'start the motion only when every raw and truth '
              'topic has a subscriber (so recorders and nodes get the first message)',
              read_only=True),
    ParamSpec('wait_timeout_s', 30.0, 'with wait_for_subscribers: start anyway after this '
              'long (s)', min=0.0, read_only=True),
    ParamSpec('reliable', True, 'publish raw and truth reliable (else best effort)',
              read_only=True),
    ParamSpec('body_frame_file', '', "fusion YAML: the motion's sun is then the BODY's and each "
              "kind sees it through that file's <kind>.mounting.rpy_deg (a spacecraft); "
              "also publishes body/truth. Empty: every kind's sensor frame is the motion's",
              read_only=True),
    ParamSpec('imu.enabled', True, 'publish <kind>/imu: the body rates of a gyro (tracking)',
              read_only=True),
    ParamSpec('imu.noise_deg_s_rt_hz', 0.005, 'gyro angle random walk: white rate noise '
              'density (deg/s/sqrt(Hz))', min=0.0, max=10.0, read_only=True),
    ParamSpec('imu.bias_deg_s', [0.05, -0.03, 0.04], 'gyro bias per axis (deg/s, sensor '
              'frame)', length=3, read_only=True),
) + _kind_params() + _prefixed('', MOTION_PARAMS)


class _KindSim:
    """One kind's simulator, built from its node YAML plus the simulator node's overrides."""

    def __init__(self, kind: SensorKind, values: Mapping[str, Any]) -> None:
        self.kind = kind
        self.sim = part(kind, SIMULATION)
        prefix = f'{kind.name}.'
        self.cfg = kind.config(_sensor_values(kind, values[prefix + 'params_file']))
        own = {s.name: values[prefix + s.name] for s in self.sim.sim_node_specs}
        self.params = self.sim.sim_node_params(self.cfg, own)
        self.dark = self.sim.sim_scaled(self.params, 0.0)
        self.frame_id = str(self.cfg.frame_id)
        # Warm: the first step must not wait for the simulator's compiled kernels.
        self.sim.simulate(np.array([[0.0, 0.0, 1.0]]), self.params, np.random.default_rng(0))

    def image(self, sun: np.ndarray, lit: bool, rng: np.random.Generator, msg: Image) -> None:
        """Simulate one sample and write it into ``msg`` (layout fields included)."""
        raw = self.sim.simulate(sun[None], self.params if lit else self.dark, rng)
        values, encoding = self.kind.to_images(raw, self.cfg)
        data = values[0].astype(encoding_dtype(encoding))
        msg.height, msg.width = data.shape
        msg.encoding = encoding
        msg.step = data.shape[1] * data.itemsize
        msg.data = data.tobytes()


def _sensor_values(kind: SensorKind, path: str) -> Dict[str, Any]:
    """Resolve a sensor YAML against the kind's specs (node-level keys such as qos.* skipped)."""
    given = load_params_file(path, kind.node_name) if path else {}
    names = {n for s in kind.specs for n in (s.name, *s.aliases)}
    try:
        values, _ = resolve_params(kind.specs, {k: v for k, v in given.items() if k in names})
    except ParameterError as exc:
        raise ParameterError(f'{kind.name}.params_file', f"'{path}': {exc}") from None
    return values


def _body_turns(path: str, sensors: List[str]) -> Dict[str, np.ndarray]:
    """Return each kind's body-from-sensor rotation of fusion YAML ``path`` ({} if none)."""
    if not path:
        return {}
    from sun_sensor_ros.core.fusion import FusionConfig
    from sun_sensor_ros.core.fusion.config import NODE_NAME as FUSION_NODE
    try:
        cfg = FusionConfig.from_params(load_params_file(path, FUSION_NODE))
    except ParameterError as exc:
        raise ParameterError('body_frame_file', f"'{path}': {exc}") from None
    missing = [s for s in sensors if s not in cfg.names]
    if missing:
        raise ParameterError('body_frame_file', f"'{path}' names no mounting of "
                             f"{', '.join(missing)}")
    return {m.name: m.matrix for m in cfg.sensors}


class SunSensorSimNode(Node):
    """The simulator node (see the module docstring)."""

    def __init__(self, node_name: str = NODE_NAME, **node_kwargs: Any) -> None:
        """Create the node; raises ParameterError naming a bad parameter."""
        super().__init__(node_name, **node_kwargs)
        try:
            self._setup()
        except BaseException:
            self.destroy_node()
            raise

    def _setup(self) -> None:
        values, unknown = resolve_node_params(SIM_PARAMS, read_overrides(self))
        for name in unknown:
            self.get_logger().warning(f"unknown parameter '{name}' ignored")
        for s in values['sensors']:
            if s not in _simulated():
                raise ParameterError('sensors', f"'{s}' is not one of {', '.join(_simulated())}")
        self.motion = Motion(MotionParams.from_params(values))
        declare_specs(self, SIM_PARAMS, values)
        self.values = values
        self._rng = np.random.default_rng(int(values['seed']))
        self._dt_s = 1.0 / float(values['rate_hz'])
        self._step = 0
        self._max_steps = (int(round(float(values['duration_s']) / self._dt_s))
                           if values['duration_s'] > 0 else 0)
        self._own_clock = bool(values['publish_clock'])
        self._t0_ns = int(round(float(values['start_time_s']) * 1e9))
        qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE
                         if values['reliable'] else ReliabilityPolicy.BEST_EFFORT)
        self._sims: List[Tuple[str, Any, Any, Any, Image, Vector3Stamped]] = []
        turns = _body_turns(str(values['body_frame_file']), values['sensors'])
        self._body_pub = (self.create_publisher(Vector3Stamped, 'body/truth', qos)
                          if turns else None)
        self._body_msg = Vector3Stamped()
        self._body_msg.header.frame_id = 'base_link'
        self._turns = turns
        for name in dict.fromkeys(values['sensors']):
            sim = _KindSim(get_kind(name), values)
            img = Image()
            img.header.frame_id = sim.frame_id
            truth = Vector3Stamped()
            truth.header.frame_id = sim.frame_id
            self._sims.append((name, sim,
                               self.create_publisher(Image, f'{name}/raw', qos),
                               self.create_publisher(Vector3Stamped, f'{name}/truth', qos),
                               img, truth))
        self._imus = [self.create_publisher(Imu, f'{name}/imu', qos)
                      for name, *_ in self._sims] if values['imu.enabled'] else []
        self._imu_msg = Imu()
        self._imu_msg.orientation_covariance[0] = -1.0
        self._imu_msg.linear_acceleration_covariance[0] = -1.0
        self._imu_bias = np.radians(np.asarray(values['imu.bias_deg_s'], dtype=np.float64))
        self._imu_sigma = np.radians(float(values['imu.noise_deg_s_rt_hz'])) / np.sqrt(
            self._dt_s)
        self._clock_pub = self.create_publisher(Clock, '/clock', 10) if self._own_clock \
            else None
        self._clock_msg = Clock()
        self.finished = False
        self.executor_kind = 'single_threaded'
        self.published = 0
        self._started = False
        self._created = self.get_clock().now()
        self._timer = self.create_timer(self._dt_s, self._on_timer)
        self.get_logger().info(
            f"simulating {', '.join(n for n, *_ in self._sims)} at {values['rate_hz']:g} Hz, "
            f"motion '{self.motion.params.kind}' (period {self.motion.period_s:g} s), seed "
            f"{values['seed']}{', publishing /clock' if self._own_clock else ''}")

    def on_finished(self) -> None:
        """Log the step count (run_node calls this at every stop, then flushes)."""
        self.get_logger().info(f'done: {self.published} steps published')

    def _ready(self) -> bool:
        """Return True once stepping may start (subscribers matched or waited long enough)."""
        if self._started:
            return True
        if self.values['wait_for_subscribers']:
            waited_s = (self.get_clock().now() - self._created).nanoseconds * 1e-9
            matched = all(pub.get_subscription_count() > 0
                          for _, _, raw_pub, truth_pub, *_ in self._sims
                          for pub in (raw_pub, truth_pub))
            if not matched and waited_s < float(self.values['wait_timeout_s']):
                return False
            if not matched:
                self.get_logger().warning('no subscriber on every raw topic after '
                                          f"{self.values['wait_timeout_s']:g} s; starting")
        self._started = True
        return True

    def _on_timer(self) -> None:
        if self.finished or not self._ready():
            return
        t_s = self._step * self._dt_s
        if self._own_clock:
            stamp_ns = self._t0_ns + int(round(t_s * 1e9))
            sec, nsec = divmod(stamp_ns, 1_000_000_000)
            self._clock_msg.clock.sec, self._clock_msg.clock.nanosec = sec, nsec
            self._clock_pub.publish(self._clock_msg)
            stamp = self._clock_msg.clock
        else:
            stamp = self.get_clock().now().to_msg()
        sun, before = self.motion.sun(np.array([t_s, t_s - self._dt_s]))
        lit = bool(self.motion.illuminated(np.array([t_s]))[0])
        if self._body_pub is not None:
            self._body_msg.header.stamp = stamp
            self._body_msg.vector.x, self._body_msg.vector.y, self._body_msg.vector.z = (
                float(c) for c in sun)
            self._body_pub.publish(self._body_msg)
        if self._imus:
            self._publish_imu(stamp, before, sun)
        body_sun = sun
        for name, sim, raw_pub, truth_pub, img, truth in self._sims:
            if self._turns:
                sun = self._turns[name].T @ body_sun    # the sensor frame of its mounting
            sim.image(sun, lit, self._rng, img)
            img.header.stamp = stamp
            truth.header.stamp = stamp
            truth.vector.x, truth.vector.y, truth.vector.z = (float(c) for c in sun)
            raw_pub.publish(img)
            truth_pub.publish(truth)
        self.published += 1
        self._step += 1
        if self._max_steps and self._step >= self._max_steps:
            self.finished = True

    def _publish_imu(self, stamp: Any, before: np.ndarray, sun: np.ndarray) -> None:
        """Publish the gyro reading of the step from ``before`` to ``sun`` (module doc)."""
        msg = self._imu_msg
        msg.header.stamp = stamp
        w = body_rate(before, sun, self._dt_s) + self._imu_bias \
            + self._rng.normal(0.0, 1.0, 3) * self._imu_sigma
        for (name, sim, *_), pub in zip(self._sims, self._imus):
            # with a body frame each kind's gyro reads the body rate in its own mounting
            w_s = self._turns[name].T @ w if self._turns else w
            msg.header.frame_id = sim.frame_id
            msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z = \
                (float(c) for c in w_s)
            pub.publish(msg)


def body_rate(before: np.ndarray, after: np.ndarray, dt_s: float) -> np.ndarray:
    """Return the rate (3,) rad/s that turns unit vector ``before`` into ``after`` in dt_s.

    The smallest rotation (its axis perpendicular to both), with the tracker's convention:
    a body turning at ``w`` sees the sun turn by ``-w`` (``ds/dt = -w x s``).
    """
    axis = np.cross(before, after)
    sin = float(np.linalg.norm(axis))
    if sin == 0.0:
        return np.zeros(3)
    angle = float(np.arctan2(sin, float(np.dot(before, after))))
    return -axis / sin * angle / dt_s


def main(args: Optional[List[str]] = None, stop: Optional[StopSignals] = None) -> int:
    """Run ``sun_sensor_sim``; returns the exit code (0 after SIGINT / SIGTERM)."""
    return run_node(SunSensorSimNode, args, prog=NODE_NAME, stop=stop)


if __name__ == '__main__':
    raise SystemExit(main(stop=StopSignals().install()))
