# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Bad-input matrix for both sensor nodes (issue 7): one case per kind of bad message.

For every case the node under test (in process, real core, shipped YAML) must:

* not let an exception out of its callback (no 'unexpected error' warning, outputs arrive);
* publish the output pair (``sun_vector`` + ``status``) with the input's stamp and the
  configured frame_id, an ERROR status with BAD_INPUT or the specific flag (NO_SUN for a
  dark readout, SATURATED_UNCORRECTABLE / READOUT_ERROR for a saturated one), or, for the
  stamp cases, a WARN status with STAMP_ANOMALY and the measurement still decoded;
* log a throttled warning naming the problem (malformed input and stamp anomalies; a dark
  or saturated readout is a physical state reported in the status, not a fault to log);
* keep running with its state intact: the good message sent afterwards decodes to exactly
  the vector it decoded to before any bad input.

One process-level test per node checks the same through the middleware, from another
process, with the node started from its console script.
"""

from dataclasses import dataclass
import math
from pathlib import Path
import time
from typing import Callable, Dict, List, Tuple

from node_harness import (angle_error_deg, Harness, level, make_image, overrides,
                          status_values)
import numpy as np
import pytest
from sensor_msgs.msg import Image

from sun_sensor_ros.core.flags import Flag, INVALID
from sun_sensor_ros.core.frames import angles_to_vector
from sun_sensor_ros.core.params import resolve_params
from sun_sensor_ros.core.parts import part, SIMULATION
from sun_sensor_ros.core.registry import get_kind
from sun_sensor_ros.io.params import load_params_file
from sun_sensor_ros.nodes.sensor_node import SensorNode

ROOT = Path(__file__).resolve().parents[2]
FAST = {'qos.raw.reliability': 'reliable', 'qos.raw.depth': 1000}
# The good measurement sent after every bad one: sun at these angles (deg) per axis.
GOOD_DEG = {'quadrant': (2.0, -1.5), 'array': (10.0, -20.0), 'psd': (8.0, -5.0)}
TOL_DEG = {'quadrant': 0.1, 'array': 0.5, 'psd': 0.05}
# The kinds under test; the PSD sends the quadrant's 2x2 image layout (its cases are the
# quadrant's).
SENSORS = ['quadrant', 'array', 'psd']
_TWO_BY_TWO = ('quadrant', 'psd')


class LogSpy:
    """Stand-in for the node's logger: records warnings, passes everything else on."""

    def __init__(self, logger) -> None:
        self._logger = logger
        self.warnings: List[str] = []

    def warning(self, text: str, *args, **kwargs) -> None:
        self.warnings.append(text)

    warn = warning

    def __getattr__(self, name: str):
        return getattr(self._logger, name)


@dataclass
class Expect:
    """What the output of one bad message must show."""

    flag: int                 # a bit that must be set
    level: int                # DiagnosticStatus level
    field: str = ''           # the status 'error' value names this input field
    error: str = ''           # ... or contains this text
    warn: str = ''            # substring of the warning ('' = no warning required)
    decoded: bool = False     # the vector is the good decode (stamp anomalies only)


class Sensor:
    """One node under test, its good message and a stamp counter."""

    def __init__(self, name: str, ctx) -> None:
        self.name = name
        self.stamp_s = 1000
        if name == 'quadrant':
            from sun_sensor_ros.core.quadrant import QUADRANT_PARAMS, QuadrantConfig
            from sun_sensor_ros.core.quadrant.sim import QuadrantSimParams, simulate_quadrant
            yaml_values = load_params_file(ROOT / 'config' / 'horyu4_quadrant.yaml',
                                           'quadrant_sun_sensor')
            cfg = QuadrantConfig.from_params(resolve_params(QUADRANT_PARAMS, yaml_values)[0])
            a = np.radians(GOOD_DEG[name])
            self.sun = angles_to_vector(np.array([a[0]]), np.array([a[1]]))[0]
            s = simulate_quadrant(self.sun[None], QuadrantSimParams.from_config(
                cfg, noise_sigma_v=0.0, adc_bits=0))[0]
            self.good = np.array([[s[0], s[1]], [s[3], s[2]]])    # rows [A, B] / [D, C]
            self.encoding = '32FC1'
        elif name == 'psd':
            kind = get_kind('psd')
            yaml_values = load_params_file(ROOT / 'config' / kind.params_file, kind.node_name)
            cfg = kind.config(resolve_params(kind.specs, yaml_values)[0])
            a = np.radians(GOOD_DEG[name])
            self.sun = angles_to_vector(np.array([a[0]]), np.array([a[1]]))[0]
            sim = part(kind, SIMULATION)
            raw = sim.simulate(self.sun[None], sim.sim_params(cfg, noise_sigma_v=0.0), None)
            self.good = kind.to_images(raw, cfg)[0][0]
            self.encoding = '32FC1'
        else:
            from sun_sensor_ros.core.array import ARRAY_PARAMS, ArrayConfig
            from sun_sensor_ros.core.array.sim import ArraySimParams, simulate_array
            path = ROOT / 'config' / 'descent_array.yaml'
            yaml_values = load_params_file(path, 'array_sun_sensor') if path.is_file() else {}
            cfg = ArrayConfig.from_params(resolve_params(ARRAY_PARAMS, yaml_values)[0])
            a = np.radians(GOOD_DEG[name])
            self.sun = angles_to_vector(np.array([a[0]]), np.array([a[1]]))[0]
            cx, cy = simulate_array(self.sun[None], ArraySimParams.from_config(cfg),
                                    np.random.default_rng(7))
            self.good = np.stack([cx.reshape(-1), cy.reshape(-1)]).astype(np.uint8)
            self.encoding = 'mono8'
        values = dict(yaml_values)
        values.update(FAST)
        node = SensorNode(get_kind(name), context=ctx, namespace=f'matrix_{name}',
                          parameter_overrides=overrides(values))
        self.spy = LogSpy(node.get_logger())
        node.get_logger = lambda: self.spy
        self.frame_id = node.values['frame_id']
        self.harness = Harness(ctx, node, namespace=f'matrix_{name}')
        self.node = node
        # The reference answer to the good message, before any bad input.
        self.harness.send([self.good_msg()])
        v = self.harness.vectors[-1].vector
        self.good_vector = (v.x, v.y, v.z)
        assert level(self.harness.statuses[-1]) == 0, status_values(self.harness.statuses[-1])
        assert angle_error_deg(self.harness.vectors[-1], self.sun) < TOL_DEG[name]

    def next_stamp(self) -> Tuple[int, int]:
        self.stamp_s += 1
        return self.stamp_s, 250_000_000

    def msg(self, values, encoding: str = '', stamp: Tuple[int, int] = None) -> Image:
        sec, nanosec = stamp if stamp is not None else self.next_stamp()
        return make_image(values, encoding or self.encoding, sec=sec, nanosec=nanosec)

    def good_msg(self, stamp: Tuple[int, int] = None) -> Image:
        return self.msg(self.good, stamp=stamp)


@pytest.fixture(scope='module')
def sensors(ros_context):
    made: Dict[str, Sensor] = {}

    def get(name: str) -> Sensor:
        if name not in made:
            made[name] = Sensor(name, ros_context)
        return made[name]
    yield get
    for s in made.values():
        s.harness.close()


# -- the cases: (sensor) -> [(message, Expect or None for a message that must be fine)] -----

Case = Callable[[Sensor], List[Tuple[Image, object]]]
BAD = int(Flag.BAD_INPUT)
ERR = 2


def _bad(field: str) -> Expect:
    return Expect(BAD, ERR, field=field, warn=f"'{field}'")


def _values_rejected() -> Expect:
    return Expect(BAD, ERR, error='rejected by the decoder', warn='raw values rejected')


def _with(msg: Image, **fields) -> Image:
    for k, v in fields.items():
        setattr(msg, k, v)
    return msg


def wrong_encoding(s: Sensor):
    other = 'bgr8' if s.name in _TWO_BY_TWO else '32FC1'
    if s.name in _TWO_BY_TWO:
        return [(_with(s.good_msg(), encoding=other), _bad('encoding')),
                (s.msg(np.ones((2, 2), np.uint8), 'mono8'), _bad('encoding'))]
    return [(s.msg(s.good.astype(np.float32), other), _bad('encoding'))]


def wrong_height(s: Sensor):
    return [(s.msg(np.vstack([s.good, s.good[:1]])), _bad('height'))]


def wrong_width(s: Sensor):
    wide = np.hstack([s.good, s.good[:, :1]])
    return [(s.msg(wide), _bad('width')), (s.msg(s.good[:, :-1]), _bad('width'))]


def empty_data(s: Sensor):
    return [(_with(s.good_msg(), data=b''), _bad('data')),
            (_with(s.good_msg(), data=b'', height=0, width=0, step=0), _bad('height'))]


def data_length_mismatch(s: Sensor):
    short = s.good_msg()
    short.data = bytes(short.data)[:-1]
    long = s.good_msg()
    long.data = bytes(long.data) + b'\x00' * long.step
    return [(short, _bad('data')), (long, _bad('data')),
            (_with(s.good_msg(), step=1), _bad('step'))]


def nan_values(s: Sensor):
    if s.name == 'array':
        # mono8 cannot carry NaN: a float image is refused by its encoding.
        v = s.good.astype(np.float32)
        v[0, 3] = np.nan
        return [(s.msg(v, '32FC1'), _bad('encoding'))]
    v = s.good.copy()
    v[1, 0] = np.nan
    return [(s.msg(v), _bad('data')), (s.msg(np.full((2, 2), np.nan), '64FC1'), _bad('data'))]


def inf_values(s: Sensor):
    if s.name == 'array':
        v = s.good.astype(np.float64)
        v[1, 7] = np.inf
        return [(s.msg(v, '64FC1'), _bad('encoding'))]
    v = s.good.copy()
    v[0, 1] = np.inf
    w = s.good.copy()
    w[1, 1] = -np.inf
    return [(s.msg(v), _bad('data')), (s.msg(w, '64FC1'), _bad('data'))]


def negative_currents(s: Sensor):
    if s.name == 'array':
        # A signed driver's -1 arrives as byte 255: a code outside the 1-bit range.
        v = s.good.copy()
        v[0, 70] = 255
        return [(s.msg(v), _bad('data'))]
    v = s.good.copy()
    v[0, 1] = -0.5
    return [(s.msg(v), _values_rejected()), (s.msg(-s.good), _values_rejected())]


def all_dark(s: Sensor):
    return [(s.msg(np.zeros_like(s.good)), Expect(int(Flag.NO_SUN), ERR))]


def all_saturated(s: Sensor):
    if s.name == 'array':
        # Every pixel lit: no edge anywhere, a readout no mask position explains.
        return [(s.msg(np.ones_like(s.good)), Expect(int(Flag.READOUT_ERROR), ERR))]
    # Every channel at the ADC top code (4095 = 3.3 V = U_sat).
    return [(s.msg(np.full((2, 2), 4095), '16UC1'),
             Expect(int(Flag.SATURATED_UNCORRECTABLE), ERR))]


def _stamp(anomaly: str) -> Expect:
    return Expect(int(Flag.STAMP_ANOMALY), 1, warn=f'input stamp {anomaly}', decoded=True)


def zero_stamp(s: Sensor):
    return [(s.good_msg(stamp=(0, 0)), _stamp('zero'))]


def stamps_backwards(s: Sensor):
    sec, ns = s.next_stamp()
    return [(s.good_msg(stamp=(sec, ns)), None),
            (s.good_msg(stamp=(sec, ns - 1000)), _stamp('backwards')),
            (s.good_msg(stamp=(sec - 5, 0)), _stamp('backwards')),
            # a zero (unset) stamp between must not hide the next step backwards
            (s.good_msg(stamp=(0, 0)), _stamp('zero')),
            (s.good_msg(stamp=(sec - 6, 0)), _stamp('backwards'))]


def duplicated_message(s: Sensor):
    msg = s.good_msg()
    return [(msg, None), (msg, _stamp('repeated')), (msg, _stamp('repeated'))]


def extreme_values(s: Sensor):
    if s.name == 'array':
        return [(s.msg(np.full_like(s.good, 255)), _bad('data'))]
    return [(s.msg(np.full((2, 2), 1e308), '64FC1'), _values_rejected()),
            (s.msg(np.full((2, 2), -1e308), '64FC1'), _values_rejected()),
            (s.msg(np.full((2, 2), 3.0e38), '32FC1'), _values_rejected()),
            (s.msg(np.array([[1e308, 5e-324], [0.0, 1e-300]]), '64FC1'), _values_rejected())]


def huge_counts(s: Sensor):
    if s.name == 'array':
        return [(s.msg(np.full(s.good.shape, 65535), 'mono16'), _bad('encoding'))]
    return [(s.msg(np.full((2, 2), 65535), '16UC1'), _values_rejected()),
            (s.msg(np.array([[65535, 0], [0, 0]]), 'mono16'), _values_rejected())]


CASES: Dict[str, Case] = {f.__name__: f for f in (
    wrong_encoding, wrong_height, wrong_width, empty_data, data_length_mismatch, nan_values,
    inf_values, negative_currents, all_dark, all_saturated, zero_stamp, stamps_backwards,
    duplicated_message, extreme_values, huge_counts)}


def _stamp_of(m) -> Tuple[int, int]:
    return (m.header.stamp.sec, m.header.stamp.nanosec)


def _vector(v) -> Tuple[float, float, float]:
    return (v.vector.x, v.vector.y, v.vector.z)


def _check_output(s: Sensor, msg: Image, vec, st, exp: Expect) -> None:
    assert _stamp_of(vec) == _stamp_of(msg) == _stamp_of(st)
    assert vec.header.frame_id == s.frame_id == st.header.frame_id
    values = status_values(st)
    flags = int(values['flags'])
    assert level(st) == exp.level, values
    assert flags & exp.flag, values
    assert Flag(exp.flag).name in values['flag_names'].split(','), values
    if exp.field:
        assert f"input field '{exp.field}'" in values['error'], values
    if exp.error:
        assert exp.error in values['error'], values
    if exp.level == ERR:
        assert flags & int(INVALID)
        assert all(math.isnan(c) for c in _vector(vec))
        assert values['sigma_deg'] == 'nan'
        assert st.status[0].message.startswith('invalid: ')
    if exp.decoded:
        assert _vector(vec) == pytest.approx(s.good_vector, abs=1e-12)


@pytest.mark.parametrize('case', sorted(CASES))
@pytest.mark.parametrize('sensor', SENSORS)
def test_bad_message_gives_flagged_output_pair_and_node_recovers(sensors, sensor, case):
    s = sensors(sensor)
    s.node._throttle._last.clear()  # test-only: each case sees its own first warning
    s.spy.warnings.clear()
    items = CASES[case](s) + [(s.good_msg(), None)]
    start = len(s.harness.vectors)
    s.harness.send([m for m, _ in items])
    s.harness.settle(0.05)
    vectors = s.harness.vectors[start:]
    statuses = s.harness.statuses[start:]
    assert len(vectors) == len(statuses) == len(items), 'one output pair per input'
    for (msg, exp), vec, st in zip(items, vectors, statuses):
        if exp is None:
            assert level(st) == 0, status_values(st)
            assert _vector(vec) == pytest.approx(s.good_vector, abs=1e-12)
            assert _stamp_of(vec) == _stamp_of(msg)
        else:
            _check_output(s, msg, vec, st, exp)
    assert not any('unexpected error' in w or 'decoder error' in w for w in s.spy.warnings), \
        s.spy.warnings
    for warn in {exp.warn for _, exp in items if exp is not None and exp.warn}:
        assert any(warn in w for w in s.spy.warnings), (warn, s.spy.warnings)
    # State intact: the good message afterwards decodes as before any bad input.
    assert angle_error_deg(vectors[-1], s.sun) < TOL_DEG[sensor]


@pytest.mark.parametrize('sensor', ['quadrant', 'array'])
def test_warnings_are_throttled_per_problem(sensors, sensor):
    s = sensors(sensor)
    s.node._throttle._last.clear()
    s.spy.warnings.clear()
    bad = [_with(s.good_msg(), encoding='rgb8') for _ in range(30)]
    s.harness.send(bad + [s.msg(np.zeros_like(s.good), 'mono16')] + [s.good_msg()])
    enc = [w for w in s.spy.warnings if "input field 'encoding'" in w]
    # 31 rejected messages within the 2 s throttle period: one warning for the kind of
    # problem, not one per message; every message still got its output pair.
    assert len(enc) == 1, s.spy.warnings
    assert "unsupported encoding 'rgb8'" in enc[0]
    assert level(s.harness.statuses[-1]) == 0
    stamps = [_stamp_of(v) for v in s.harness.vectors[-32:]]
    assert stamps == [_stamp_of(m) for m in bad] + stamps[-2:]


@pytest.mark.parametrize('sensor', ['quadrant', 'array'])
def test_burst_far_above_nominal_rate_is_answered_in_order(sensors, sensor):
    """A burst of 400 messages published at once (tens of kHz), every 10th one malformed."""
    s = sensors(sensor)
    msgs, bad = [], set()
    for i in range(400):
        m = s.good_msg()
        if i % 10 == 3:
            m.data = bytes(m.data)[:-1]
            bad.add(_stamp_of(m))
        msgs.append(m)
    start = len(s.harness.vectors)
    t0 = time.monotonic()
    for m in msgs:
        s.harness.pub.publish(m)
    publish_s = time.monotonic() - t0
    n = len(msgs)
    s.harness.spin_until(lambda: len(s.harness.vectors) - start >= n
                         and len(s.harness.statuses) - start >= n, timeout_s=60.0)
    s.harness.settle(0.1)
    vectors = s.harness.vectors[start:]
    statuses = s.harness.statuses[start:]
    assert len(vectors) == len(statuses) == n, f'published in {publish_s:.3f} s'
    assert [_stamp_of(v) for v in vectors] == [_stamp_of(m) for m in msgs]
    for vec, st in zip(vectors, statuses):
        values = status_values(st)
        if _stamp_of(vec) in bad:
            assert values['flag_names'] == 'BAD_INPUT'
        else:
            assert level(st) == 0, values
            assert _vector(vec) == pytest.approx(s.good_vector, abs=1e-12)


def test_burst_with_sensor_data_qos_drops_but_never_invents_or_repeats(ros_context):
    """With the default sensor-data QoS (best effort, depth 5) an overload drops input.

    What does arrive is answered once, in order, with its own stamp, and the node keeps
    decoding afterwards.
    """
    values = load_params_file(ROOT / 'config' / 'horyu4_quadrant.yaml', 'quadrant_sun_sensor')
    node = SensorNode(get_kind('quadrant'), context=ros_context, namespace='burst_default_qos',
                      parameter_overrides=overrides(values))
    h = Harness(ros_context, node, namespace='burst_default_qos')
    try:
        good = np.array([[0.5, 0.5], [0.5, 0.5]])
        msgs = [make_image(good, '32FC1', sec=10 + i // 1000, nanosec=1000 * (i % 1000))
                for i in range(2000)]
        for m in msgs:
            h.pub.publish(m)
        h.settle(1.0)
        h.send([make_image(good, '32FC1', sec=99)])
        got = [_stamp_of(v) for v in h.vectors]
        sent = [_stamp_of(m) for m in msgs] + [(99, 0)]
        assert len(got) == len(set(got)) == len(h.statuses)
        assert got == [st for st in sent if st in set(got)]   # a subsequence, in order
        assert got[-1] == (99, 0) and level(h.statuses[-1]) == 0
        assert h.vectors[-1].vector.z == pytest.approx(1.0)
    finally:
        h.close()


# -- through the middleware, node as a separate process --------------------------------------

@pytest.mark.parametrize('sensor', ['quadrant', 'array'])
def test_node_process_survives_bad_input_mix(sensors, ros_context, sensor):
    from test_node_processes import _Client

    from sun_sensor_ros.launching import Launcher
    s = sensors(sensor)
    exe = {'quadrant': 'quadrant_sun_sensor', 'array': 'array_sun_sensor'}[sensor]
    yaml_path = ROOT / 'config' / ('horyu4_quadrant.yaml' if sensor == 'quadrant'
                                   else 'descent_array.yaml')
    items = [(s.good_msg(), None)]
    for case in ('wrong_encoding', 'data_length_mismatch', 'nan_values', 'negative_currents',
                 'all_dark', 'zero_stamp', 'extreme_values'):
        items += CASES[case](s)
    items.append((s.good_msg(), None))
    with Launcher() as launcher:
        proc = launcher.start(exe, name=exe, namespace='robust',
                              params_files=[yaml_path] if yaml_path.is_file() else [])
        client = _Client(launcher, '/robust')
        try:
            client.exchange([m for m, _ in items])
            client.settle(0.2)
            launcher.check_alive()
            # The first (good) message may have been sent twice (see _Client.exchange),
            # the copy then flagged as a repeated stamp: check the others one to one.
            extra = len(client.vectors) - len(items)
            assert extra in (0, 1) and len(client.statuses) == len(client.vectors)
            assert _stamp_of(client.vectors[0]) == _stamp_of(items[0][0])
            vectors, statuses = client.vectors[extra + 1:], client.statuses[extra + 1:]
            assert len(vectors) == len(statuses) == len(items) - 1
            for (msg, exp), vec, st in zip(items[1:], vectors, statuses):
                if exp is None:
                    assert level(st) == 0
                    assert _vector(vec) == pytest.approx(s.good_vector, abs=1e-9)
                else:
                    _check_output(s, msg, vec, st, exp)
        finally:
            client.close()
        codes = launcher.stop()
        output = proc.output()
    assert codes[exe] == 0, output
    assert 'raw message rejected (BAD_INPUT)' in output
    assert "input field 'encoding'" in output
    assert 'input stamp zero' in output
    assert 'Traceback' not in output
