# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The tracker's contract: live equals offline, order, staleness, bad input, parameters."""

import numpy as np
import pytest

from sun_sensor_ros.core.errors import InputError, ParameterError
from sun_sensor_ros.core.flags import Flag
from sun_sensor_ros.core.tracking import filter as kf
from sun_sensor_ros.core.tracking import scenarios as sc
from sun_sensor_ros.core.tracking.config import TRACKING_PARAMS, TrackingConfig
from sun_sensor_ros.core.tracking.model import track_model, TrackModel
from sun_sensor_ros.core.tracking.paths import gyro_samples, make_path, sensor_samples
from sun_sensor_ros.core.tracking.tracker import SunTracker


@pytest.fixture(scope='module')
def stream(quadrant):
    """Return a 20 s path over the fine-field edge, its samples and gyro samples."""
    kind, cfg = quadrant
    path = make_path((0.0, 0.0), [((5.0, 4.0), 0.5), ((-1.0, 4.9), 0.5)], hold_s=1.0)
    rng = np.random.default_rng(3)
    raw, res = sensor_samples(kind, cfg, path, rng)
    g_t, g_w = gyro_samples(path, sc.GYRO_NOISE_DEG_S_RT_HZ, sc.GYRO_BIAS_DEG_S, rng,
                            rate_hz=250.0)
    return path, raw, res, g_t, g_w


def _rows(res, a, b):
    """Return rows a..b of a DecodeResult."""
    return type(res)(res.vector[a:b], res.flags[a:b], res.sigma_deg[a:b],
                     {k: v[a:b] for k, v in res.extras.items()})


def _tracker(quadrant, **kw):
    kind, cfg = quadrant
    values = {'tracking.enabled': True}
    values.update(kw)
    return SunTracker(kind, cfg, TrackingConfig.from_params(values))


def test_one_call_equals_message_by_message(quadrant, stream):
    path, raw, res, g_t, g_w = stream
    whole = _tracker(quadrant).step(path.stamps_ns, res, raw, g_t, g_w)
    assert ((whole.measurement.flags & int(Flag.TRACKED)) != 0).sum() > 50
    live = _tracker(quadrant)
    decoder = quadrant[0].decoder(quadrant[1])
    parts_m, parts_f = [], []
    gi = 0
    for i in range(len(path)):
        # as a node: decode the message, then track it with the gyro samples received
        gj = int(np.searchsorted(g_t, path.stamps_ns[i], side='right'))
        st = path.stamps_ns[i:i + 1]
        out = live.step(st, decoder.decode(raw[i:i + 1], st), raw[i:i + 1], g_t[gi:gj],
                        g_w[gi:gj])
        gi = gj
        parts_m.append(out.measurement)
        parts_f.append(out.filtered)
    vec = np.concatenate([p.vector for p in parts_m])
    np.testing.assert_array_equal(vec, whole.measurement.vector)
    np.testing.assert_array_equal(np.concatenate([p.flags for p in parts_m]),
                                  whole.measurement.flags)
    for name in ('vector', 'sigma_deg', 'state', 'nis', 'cov_rad2'):
        np.testing.assert_array_equal(np.concatenate([getattr(p, name) for p in parts_f]),
                                      getattr(whole.filtered, name), err_msg=name)


def test_out_of_order_and_late_gyro(quadrant, stream):
    path, raw, res, g_t, g_w = stream
    tr = _tracker(quadrant)
    n = 300
    first = g_t <= path.stamps_ns[n - 1]
    tr.step(path.stamps_ns[:n], _rows(res, 0, n), raw[:n], g_t[first], g_w[first])
    again = tr.step(path.stamps_ns[n - 5:n - 4], res.row(n - 5), raw[n - 5:n - 4])
    assert again.filtered.state_names() == ('out_of_order',)
    assert not again.filtered.valid.any()
    # a gyro sample older than the last sensor sample cannot be used: counted, dropped
    tr.step(path.stamps_ns[n:n + 1], res.row(n), raw[n:n + 1], g_t[:3], g_w[:3])
    assert tr.late_gyro == 3


def test_gyro_outage_makes_the_prediction_stale(quadrant, stream):
    path, raw, res, g_t, g_w = stream
    tr = _tracker(quadrant)
    n = 400
    first = g_t <= path.stamps_ns[n - 1]
    tr.step(path.stamps_ns[:n], _rows(res, 0, n), raw[:n], g_t[first], g_w[first])
    # the gyro stops; the sun is dark: no valid filtered output once the rates are old
    kind, cfg = quadrant
    st = path.stamps_ns[n:n + 50]
    dark = kind.decoder(cfg).decode(np.zeros((50, 4)), st)
    assert (dark.flags & int(Flag.NO_SUN)).all()
    out = tr.step(st, dark, np.zeros((50, 4)))
    names = out.filtered.state_names()
    assert names[0] == 'coasting'                       # 10 ms: the last rate holds
    assert 'stale' in names and not out.filtered.valid[-1]


def test_bad_gyro_rows_and_inputs(quadrant, stream):
    path, raw, res, g_t, g_w = stream
    tr = _tracker(quadrant)
    w = g_w[:20].copy()
    w[3] = np.nan
    tr.step(path.stamps_ns[:5], _rows(res, 0, 5), raw[:5], g_t[:20], w)
    assert tr.counters.bad_gyro == 1
    with pytest.raises(InputError, match='gyro_rates'):
        tr.step(path.stamps_ns[5:6], res.row(5), raw[5:6], g_t[20:22], g_w[20:22, :2])
    with pytest.raises(InputError, match='stamps_ns'):
        tr.step(np.zeros(2), _rows(res, 6, 8), raw[6:8])


def test_parameters():
    assert {p.name for p in TRACKING_PARAMS} >= {'tracking.enabled', 'tracking.gyro_topic'}
    assert TrackingConfig.from_params({}).enabled is False            # off by default
    assert TrackingConfig.from_params({}).gyro_topic == 'imu'
    with pytest.raises(ParameterError, match='tracking.nonsense'):
        TrackingConfig.from_params({'tracking.nonsense': 1})
    with pytest.raises(ParameterError, match='mounting'):
        TrackingConfig.from_params({'tracking.gyro_frame': 'body'})
    t = TrackingConfig.from_params({'tracking.gyro_frame': 'body',
                                    'mounting.rpy_deg': [0.0, 0.0, 90.0]})
    # a body-frame rate about body X is, for a sensor yawed 90 deg, a rate about -Y or +Y
    r = t.gyro_to_sensor() @ np.array([1.0, 0.0, 0.0])
    assert abs(abs(r[1]) - 1.0) < 1e-12
    assert TrackingConfig.from_params(t.to_params() | {'mounting.rpy_deg': [0, 0, 90]}) == t


def test_kinds_track_models(quadrant, array):
    assert track_model(quadrant[0]).resolvable == int(Flag.OUT_OF_FINE_FOV
                                                      | Flag.TOO_FEW_LIT)
    assert type(track_model(array[0])).__name__ == 'ArrayTrack'
    assert kf.STATE_NAMES[kf.S_UNVERIFIED] == 'unverified'
    assert isinstance(track_model(array[0]), TrackModel)


def test_innovations_reported(quadrant, stream):
    path, raw, res, g_t, g_w = stream
    out = _tracker(quadrant).step(path.stamps_ns, res, raw, g_t, g_w)
    f = out.filtered
    tested = np.isfinite(f.nis)
    assert tested.mean() > 0.9
    np.testing.assert_array_equal(np.isfinite(f.innovation_rad).all(axis=1), tested)
    # a consistent filter's innovations are a few of its sigmas, not more
    inn_deg = np.degrees(np.abs(f.innovation_rad[tested]))
    assert np.median(inn_deg) < 0.05


def test_body_frame_gyro_turned_by_the_mounting(quadrant, stream):
    from sun_sensor_ros.core.rates import mounting_matrix
    path, raw, res, g_t, g_w = stream
    rpy = [10.0, -20.0, 90.0]
    m = mounting_matrix(rpy)
    body = g_w @ m.T                     # the same rates seen in the body frame
    a = _tracker(quadrant).step(path.stamps_ns, res, raw, g_t, g_w)
    b = _tracker(quadrant, **{'tracking.gyro_frame': 'body', 'mounting.rpy_deg': rpy}).step(
        path.stamps_ns, res, raw, g_t, body)
    np.testing.assert_array_equal(a.filtered.state, b.filtered.state)
    np.testing.assert_allclose(b.filtered.vector, a.filtered.vector, atol=1e-12)
    # the unturned body rates are a wrong gyro: the innovation test sees it
    c = _tracker(quadrant).step(path.stamps_ns, res, raw, g_t, body)
    assert (c.filtered.state == kf.S_REJECTED).sum() > 10 * max(
        (a.filtered.state == kf.S_REJECTED).sum(), 1)
