# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Offline fusion of a bag of several sensors' raw topics (sun_sensor_bag process --fusion)."""

from pathlib import Path

import numpy as np

from sun_sensor_ros.cli.bag import main
from sun_sensor_ros.core.fusion.spacecraft import default_sensors, tumble
from sun_sensor_ros.core.parts import part, SIMULATION
from sun_sensor_ros.core.registry import get_kind
from sun_sensor_ros.io.bags import (BagReader, BagWriter, deserialize, IMAGE, serialize,
                                    stamp_ns, typestore, VECTOR3_STAMPED)
from sun_sensor_ros.io.cdr import encode_image, encode_vector3_stamped
from sun_sensor_ros.io.image import encoding_dtype

ROOT = Path(__file__).resolve().parents[2]
FUSION = ROOT / 'config' / 'spacecraft_fusion.yaml'
IMU = 'sensor_msgs/msg/Imu'


def _imu(sec, nanosec, w):
    t = typestore().types
    header = t['std_msgs/msg/Header'](stamp=t['builtin_interfaces/msg/Time'](
        sec=sec, nanosec=nanosec), frame_id='base_link')
    vec = t['geometry_msgs/msg/Vector3']
    msg = t[IMU](header=header, orientation=t['geometry_msgs/msg/Quaternion'](
        x=0.0, y=0.0, z=0.0, w=1.0), orientation_covariance=np.full(9, -1.0),
        angular_velocity=vec(x=float(w[0]), y=float(w[1]), z=float(w[2])),
        angular_velocity_covariance=np.zeros(9), linear_acceleration=vec(x=0.0, y=0.0, z=0.0),
        linear_acceleration_covariance=np.full(9, -1.0))
    return serialize(msg, IMU)


def _bag(path, n=300):
    """Write a tumbling spacecraft's raw telemetry, gyro and body truth; return the truth."""
    traj = tumble(n, orbit_period_s=600.0, seed=5)
    rng = np.random.default_rng(6)
    with BagWriter(path) as out:
        sensors = default_sensors()
        for s in sensors:
            out.add_topic(f'/{s.name}/raw', IMAGE)
        out.add_topic('/imu', IMU)
        out.add_topic('/body/truth', VECTOR3_STAMPED)
        raws = {}
        for s in sensors:
            kind = get_kind(s.kind)
            cfg = kind.config({})
            sim = part(kind, SIMULATION)
            p = sim.sim_params(cfg, **dict(s.sim))
            raw = np.array([sim.simulate((traj.sun[k] @ s.matrix)[None],
                                         p if traj.lit[k] else sim.sim_scaled(p, 0.0), rng)[0]
                            for k in range(n)])
            raws[s.name] = (kind.to_images(raw, cfg), cfg)
        for k, t in enumerate(traj.stamps_ns):
            sec, nsec = divmod(int(t), 1_000_000_000)
            out.write('/imu', int(t), _imu(sec, nsec, traj.w_gyro[k]))
            for s in sensors:
                (values, enc), _ = raws[s.name]
                data = values[k].astype(encoding_dtype(enc))
                out.write(f'/{s.name}/raw', int(t), encode_image(
                    sec, nsec, s.name, data.shape[0], data.shape[1], enc,
                    data.shape[1] * data.itemsize, data.tobytes()))
            body = encode_vector3_stamped(sec, nsec, 'base_link', *traj.sun[k])
            out.write('/body/truth', int(t), body)
    return traj


def test_process_fusion_decodes_every_sensor_and_fuses_in_the_body_frame(tmp_path):
    traj = _bag(tmp_path / 'in')
    out = tmp_path / 'out'
    assert main(['process', str(tmp_path / 'in'), str(out), '--fusion', str(FUSION),
                 '--quiet']) == 0
    with BagReader(out) as r:
        assert {'/css/sun_vector', '/quadrant/status', '/array/sun_vector',
                '/body/sun_vector', '/body/status'} <= set(r.topics)
        vec = [deserialize(m.data, m.msgtype) for m in r.messages(['/body/sun_vector'])]
        st = [deserialize(m.data, m.msgtype) for m in r.messages(['/body/status'])]
    assert len(vec) == len(st) == len(traj.t_s)     # one per CSS sample (the trigger)
    truth = {int(t): s for t, s in zip(traj.stamps_ns, traj.sun)}
    z, valid = [], 0
    for v, s in zip(vec, st):
        a = np.array([v.vector.x, v.vector.y, v.vector.z])
        values = {kv.key: kv.value for kv in s.status[0].values}
        assert v.header.frame_id == 'base_link'
        if np.isfinite(a).all():
            valid += 1
            err = np.degrees(np.arccos(np.clip(a @ truth[stamp_ns(v.header.stamp)], -1, 1)))
            z.append(err / float(values['sigma_deg']))
    lit = int(traj.lit.sum())
    assert lit > 100 and valid >= lit
    assert max(z) < 5.0
    # the same bag again: the same bytes
    again = tmp_path / 'again'
    assert main(['process', str(tmp_path / 'in'), str(again), '--fusion', str(FUSION),
                 '--quiet']) == 0
    with BagReader(out) as a, BagReader(again) as b:
        assert [m.data for m in a.messages(['/body/status'])] == \
            [m.data for m in b.messages(['/body/status'])]


def test_process_fusion_names_a_bad_argument(tmp_path):
    _bag(tmp_path / 'in', n=20)
    assert main(['process', str(tmp_path / 'in'), str(tmp_path / 'o'), '--fusion', str(FUSION),
                 '--sensor-params', 'css']) == 1
    assert main(['process', str(tmp_path / 'in'), str(tmp_path / 'o2'), '--fusion',
                 str(tmp_path / 'none.yaml')]) in (1, 2)
