# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Tests for ``sun_sensor_bag`` (offline process, info, argument and bag errors)."""

import math
from pathlib import Path

import numpy as np
import pytest

from sun_sensor_ros.cli.bag import main
from sun_sensor_ros.core.errors import BagError
from sun_sensor_ros.core.frames import angular_error_deg
from sun_sensor_ros.core.motion import MotionParams
from sun_sensor_ros.core.quadrant.sim import QuadrantSimParams
from sun_sensor_ros.io.bags import (BagReader, BagWriter, deserialize, IMAGE, stamp_ns,
                                    VECTOR3_STAMPED)
from sun_sensor_ros.io.cdr import encode_image
from sun_sensor_ros.io.telemetry_bag import write_telemetry_bag
from sun_sensor_ros.pipeline import bags, serialized
from sun_sensor_ros.pipeline.bags import process_bag

ROOT = Path(__file__).resolve().parents[2]
QUADRANT_YAML = ROOT / 'config' / 'horyu4_quadrant.yaml'
N = 400


@pytest.fixture(scope='module')
def quadrant_bag(tmp_path_factory):
    """400 simulated quadrant steps (slow spin 3 deg off boresight) + 3 malformed images."""
    tmp = tmp_path_factory.mktemp('qbag')
    clean = tmp / 'clean'
    write_telemetry_bag(str(clean), 'quadrant', N, rate_hz=100.0, seed=3,
                        sim_params=QuadrantSimParams(noise_sigma_v=0.002),
                        motion=MotionParams(kind='spin', cone_deg=3.0, eclipse_windows_s=()))
    path = tmp / 'bag'
    with BagReader(clean) as src, BagWriter(path) as out:
        for name, meta in src.topics.items():
            out.add_topic(name, meta.msgtype)
        out.add_topic('/other/pose', VECTOR3_STAMPED)
        k = 0
        for m in src.messages():
            out.write(m.topic, m.log_time_ns, m.data)
            if m.topic != '/quadrant/raw':
                continue
            k += 1
            if k in (20, 21):
                img = deserialize(m.data, IMAGE)
                s, ns = img.header.stamp.sec, img.header.stamp.nanosec
                out.write(m.topic, m.log_time_ns + 1, encode_image(
                    s, ns + 1, 'sun_sensor_quadrant', 2, 2, 'bgr8', 8, bytes(img.data)))
                out.write(m.topic, m.log_time_ns + 2, encode_image(
                    s, ns + 2, 'sun_sensor_quadrant', 2, 3, '32FC1', 12, bytes(24)))
            if k == 40:
                out.write(m.topic, m.log_time_ns + 1, m.data)  # repeated stamp
    return path


def _read(path, topic):
    with BagReader(path) as bag:
        return [(m.log_time_ns, deserialize(m.data, m.msgtype)) for m in bag.messages([topic])]


def test_process_writes_one_output_pair_per_input(quadrant_bag, tmp_path, capsys):
    out = tmp_path / 'out'
    code = main(['process', str(quadrant_bag), str(out), '--params', str(QUADRANT_YAML)])
    text = capsys.readouterr().out
    assert code == 0, text
    assert f'{N + 5} raw messages on /quadrant/raw (quadrant)' in text
    assert 'bad input 4' in text and 'stamp anomalies 1' in text
    raw = _read(quadrant_bag, '/quadrant/raw')
    vec = _read(out, '/quadrant/sun_vector')
    stat = _read(out, '/quadrant/status')
    truth_msgs = _read(quadrant_bag, '/quadrant/truth')
    truth = {stamp_ns(m.header.stamp): m.vector for _, m in truth_msgs}
    assert len(vec) == len(stat) == len(raw) == N + 5
    errors = []
    for (t_raw, r), (t_vec, v), (t_st, s) in zip(raw, vec, stat):
        assert t_raw == t_vec == t_st  # log time copied
        assert stamp_ns(r.header.stamp) == stamp_ns(v.header.stamp) == \
            stamp_ns(s.header.stamp)
        assert v.header.frame_id == s.header.frame_id == 'sun_sensor_quadrant'
        st = s.status[0]
        assert st.name == '/quadrant/quadrant_sun_sensor'
        values = {kv.key: kv.value for kv in st.values}
        if r.encoding != '32FC1' or r.width != 2:
            assert st.level == 2 and 'BAD_INPUT' in values['flag_names']
            assert 'error' in values and ('encoding' in values['error']
                                          or 'width' in values['error'])
            assert all(math.isnan(c) for c in (v.vector.x, v.vector.y, v.vector.z))
            continue
        t = truth[stamp_ns(r.header.stamp)]
        if st.level < 2:
            errors.append(float(angular_error_deg(np.array([v.vector.x, v.vector.y, v.vector.z]),
                                                  np.array([t.x, t.y, t.z]))))
    assert len(errors) >= N - 5
    assert np.sqrt(np.mean(np.square(errors))) < 0.2  # the shipped calibration decodes


def test_chunking_does_not_change_the_output(quadrant_bag, tmp_path, monkeypatch):
    process_bag(str(quadrant_bag), str(tmp_path / 'big'), str(QUADRANT_YAML), progress=False)
    monkeypatch.setattr(bags, '_BATCH', 7)
    process_bag(str(quadrant_bag), str(tmp_path / 'small'), str(QUADRANT_YAML), progress=False)
    with BagReader(tmp_path / 'big') as a, BagReader(tmp_path / 'small') as b:
        topic = '/quadrant/status'
        assert [m.data for m in a.messages([topic])] == [m.data for m in b.messages([topic])]
        topic = '/quadrant/sun_vector'
        va = [deserialize(m.data, m.msgtype) for m in a.messages([topic])]
        vb = [deserialize(m.data, m.msgtype) for m in b.messages([topic])]
    assert len(va) == len(vb) == N + 5
    for x, y in zip(va, vb):
        # The quadrant decoder rounds a sample differently depending on its batch: the
        # vectors agree to rounding, stamps and statuses exactly.
        assert stamp_ns(x.header.stamp) == stamp_ns(y.header.stamp)
        np.testing.assert_allclose([x.vector.x, x.vector.y, x.vector.z],
                                   [y.vector.x, y.vector.y, y.vector.z], rtol=0, atol=1e-12)


def test_parallel_jobs_give_the_same_bytes(quadrant_bag, tmp_path, monkeypatch):
    # Put a chunk boundary between a message and its repeated-stamp copy: the stamp check
    # must carry over from one worker's chunk to the next.
    raw = _read(quadrant_bag, '/quadrant/raw')
    stamps = [stamp_ns(m.header.stamp) for _, m in raw]
    dup = next(i for i in range(1, len(stamps)) if stamps[i] == stamps[i - 1])
    monkeypatch.setattr(bags, '_BATCH', dup)
    one = process_bag(str(quadrant_bag), str(tmp_path / 'one'), str(QUADRANT_YAML),
                      progress=False, jobs=1)
    two = process_bag(str(quadrant_bag), str(tmp_path / 'two'), str(QUADRANT_YAML),
                      progress=False, jobs=2)
    assert two.jobs == 2 and one.counts == two.counts and two.counts['stamp_anomaly'] == 1
    for topic in ('/quadrant/sun_vector', '/quadrant/status'):
        with BagReader(tmp_path / 'one') as a, BagReader(tmp_path / 'two') as b:
            assert [(m.log_time_ns, m.data) for m in a.messages([topic])] == \
                [(m.log_time_ns, m.data) for m in b.messages([topic])]


def test_copy_inputs_and_mcap_output(quadrant_bag, tmp_path):
    out = tmp_path / 'out'
    summary = process_bag(str(quadrant_bag), str(out), str(QUADRANT_YAML), copy_inputs=True,
                          storage='mcap', progress=False)
    assert summary.copied == 2 * N + 5
    with BagReader(out) as bag:
        assert bag.storage == 'mcap'
        assert sorted(bag.topics) == ['/other/pose', '/quadrant/raw', '/quadrant/status',
                                      '/quadrant/sun_vector', '/quadrant/truth']
        assert bag.topics['/quadrant/raw'].count == N + 5


def test_truncated_input_is_processed_up_to_the_damage(quadrant_bag, tmp_path, capsys):
    import shutil
    damaged = tmp_path / 'damaged'
    shutil.copytree(quadrant_bag, damaged)
    store = damaged / 'bag.db3'
    with open(store, 'r+b') as fh:
        fh.truncate(store.stat().st_size * 6 // 10)
    out = tmp_path / 'out'
    code = main(['process', str(damaged), str(out), '--params', str(QUADRANT_YAML)])
    text = capsys.readouterr().out
    assert code == 3, text
    assert 'truncated' in text
    vec = _read(out, '/quadrant/sun_vector')
    assert N // 4 < len(vec) < N  # what was readable was processed and written


def test_interrupted_process_keeps_partial_output(quadrant_bag, tmp_path, monkeypatch):
    calls = []
    original = serialized.SensorPipeline.run

    def flaky(self, raw):
        calls.append(len(raw))
        if len(calls) == 3:
            raise KeyboardInterrupt
        return original(self, raw)
    monkeypatch.setattr(serialized.SensorPipeline, 'run', flaky)
    monkeypatch.setattr(bags, '_BATCH', 50)
    out = tmp_path / 'out'
    with pytest.raises(KeyboardInterrupt):
        process_bag(str(quadrant_bag), str(out), str(QUADRANT_YAML), progress=False)
    assert not out.exists()
    with BagReader(tmp_path / 'out.partial') as bag:
        assert bag.topics['/quadrant/sun_vector'].count == 100


def test_bag_and_parameter_errors(quadrant_bag, tmp_path, capsys):
    out = str(tmp_path / 'out')
    assert main(['process', str(quadrant_bag), out, '--raw-topic', '/quadrant/truth',
                 '--sensor', 'quadrant']) == 2
    assert "topic '/quadrant/truth' has type 'geometry_msgs/msg/Vector3Stamped', expected " \
           "'sensor_msgs/msg/Image'" in capsys.readouterr().err
    assert main(['process', str(tmp_path / 'none'), out]) == 2
    assert 'no such file or folder' in capsys.readouterr().err
    assert main(['process', str(quadrant_bag), out, '--params', str(tmp_path / 'x.yaml')]) == 1
    assert "parameter 'params_file'" in capsys.readouterr().err
    bad = tmp_path / 'bad.yaml'
    bad.write_text('/**/quadrant_sun_sensor:\n  ros__parameters:\n    decoder:\n'
                   '      method: magic\n    not_a_param: 3\n')
    assert main(['process', str(quadrant_bag), out, '--params', str(bad)]) == 1
    assert 'decoder.method' in capsys.readouterr().err
    unknown = tmp_path / 'unknown.yaml'
    unknown.write_text('/**/quadrant_sun_sensor:\n  ros__parameters:\n    not_a_param: 3\n')
    assert main(['process', str(quadrant_bag), out, '--params', str(unknown)]) == 0
    assert "unknown parameter 'not_a_param' ignored" in capsys.readouterr().out
    assert main(['process', str(quadrant_bag), out]) == 2  # exists now
    assert 'already exists' in capsys.readouterr().err
    assert main(['process', str(quadrant_bag), out, '--overwrite']) == 0
    assert main(['process']) == 1


def test_raw_topic_choice_and_output_names(tmp_path):
    from sun_sensor_ros.pipeline.bags import output_topics
    assert output_topics('/quadrant/raw') == ('/quadrant', '/quadrant/sun_vector',
                                              '/quadrant/status')
    assert output_topics('/sat/qss1/raw') == ('/sat/qss1', '/sat/qss1/sun_vector',
                                              '/sat/qss1/status')
    assert output_topics('/raw') == ('/', '/sun_vector', '/status')
    two = tmp_path / 'two'
    with BagWriter(two) as out:
        for t in ('/a/raw', '/b/raw'):
            out.add_topic(t, IMAGE)
            out.write(t, 1, encode_image(1, 0, 'f', 2, 2, '32FC1', 8, bytes(16)))
    with pytest.raises(BagError, match='several raw topics'):
        process_bag(str(two), str(tmp_path / 'o'), None, sensor='quadrant')
    s = process_bag(str(two), str(tmp_path / 'o'), None, sensor='quadrant', raw_topic='b/raw',
                    progress=False)
    assert s.output_topics == ('/b/sun_vector', '/b/status') and s.counts['inputs'] == 1


def test_info_lists_topics(quadrant_bag, capsys):
    assert main(['info', str(quadrant_bag)]) == 0
    text = capsys.readouterr().out
    assert f'/quadrant/raw  sensor_msgs/msg/Image  {N + 5}' in text
