# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Tests for sun_sensor_ros.io.bags (+ bag_salvage, cdr): write, read, damage, recover."""

import math
import shutil

from cdr_reference import encode_diagnostic_array, encode_status
import numpy as np
import pytest

from sun_sensor_ros.core.errors import BagError
from sun_sensor_ros.io.bags import (BagReader, BagWriter, deserialize, IMAGE, known_type,
                                    read_raw_and_truth, read_topic_types, serialize, stamp_ns,
                                    typestore, VECTOR3_STAMPED)
from sun_sensor_ros.io.cdr import (decode_image, decode_vector3_stamped, encode_image,
                                   encode_vector3_stamped, OutputEncoder)

T = typestore().types
CUSTOM_TYPE = 'my_pkg/msg/Gizmo'
CUSTOM_DEF = 'float64 speed\nstring label\n'


def _header(sec, nanosec=0, frame_id='f'):
    return T['std_msgs/msg/Header'](stamp=T['builtin_interfaces/msg/Time'](
        sec=sec, nanosec=nanosec), frame_id=frame_id)


def _image(sec, payload=16):
    return encode_image(sec, 0, 'sensor', 2, 2, '32FC1', 8, bytes(range(payload)))


def _write(path, n=300, storage='sqlite3', custom=False):
    with BagWriter(path, storage=storage) as out:
        out.add_topic('/q/raw', IMAGE)
        out.add_topic('/q/truth', VECTOR3_STAMPED)
        if custom:
            from rosbags.typesys import get_types_from_msg
            store = typestore()
            if CUSTOM_TYPE not in store.types:
                store.register(get_types_from_msg(CUSTOM_DEF, CUSTOM_TYPE))
            msgdef, _ = store.generate_msgdef(CUSTOM_TYPE, ros_version=2)
            digest = store.hash_rihs01(CUSTOM_TYPE)
            # Written with the definition, then forgotten: the reader sees an unknown type.
            out.add_topic('/gizmo', CUSTOM_TYPE, msgdef, digest)
            del store.types[CUSTOM_TYPE]
            if hasattr(store, 'cache'):
                store.cache.pop(CUSTOM_TYPE, None)
        for i in range(n):
            t = 1_000_000_000 * (i + 1)
            out.write('/q/raw', t, _image(i + 1))
            out.write('/q/truth', t, encode_vector3_stamped(i + 1, 0, 'sensor', 0.0, 0.0, 1.0))
            if custom:
                out.write('/gizmo', t, b'\x00\x01\x00\x00' + bytes(16))
    return path


@pytest.mark.parametrize('storage', ['sqlite3', 'mcap'])
def test_write_then_read_round_trip(tmp_path, storage):
    path = _write(tmp_path / 'bag', n=50, storage=storage)
    with BagReader(path) as bag:
        assert bag.storage == storage
        assert {t: (m.msgtype, m.count) for t, m in bag.topics.items()} == {
            '/q/raw': (IMAGE, 50), '/q/truth': (VECTOR3_STAMPED, 50)}
        msgs = list(bag.messages(['/q/raw']))
    assert [m.log_time_ns for m in msgs] == [1_000_000_000 * (i + 1) for i in range(50)]
    assert all(m.data == _image(i + 1) for i, m in enumerate(msgs))
    img = deserialize(msgs[3].data, IMAGE)
    assert (img.header.stamp.sec, img.encoding, bytes(img.data)) == (4, '32FC1', bytes(range(16)))
    assert read_topic_types(path)['/q/truth'] == VECTOR3_STAMPED


def test_writer_refuses_existing_output_and_keeps_partial_on_error(tmp_path):
    path = _write(tmp_path / 'bag', n=5)
    with pytest.raises(BagError, match='already exists'):
        with BagWriter(path):
            pass
    target = tmp_path / 'out'
    with pytest.raises(RuntimeError) as info:
        with BagWriter(target) as out:
            out.add_topic('/q/raw', IMAGE)
            for i in range(7):
                out.write('/q/raw', i + 1, _image(i))
            raise RuntimeError('stop here')
    assert not target.exists()
    partial = tmp_path / 'out.partial'
    assert '7 messages written so far were kept in' in ''.join(info.value.__notes__)
    with BagReader(partial) as bag:
        assert len(list(bag.messages())) == 7
    assert not [p for p in tmp_path.iterdir() if p.name.startswith('.out.')]


def test_writer_rejects_unknown_type_without_definition(tmp_path):
    with BagWriter(tmp_path / 'x') as out:
        with pytest.raises(BagError, match="unknown message type 'no_pkg/msg/Nope'"):
            out.add_topic('/a', 'no_pkg/msg/Nope')
        with pytest.raises(BagError, match="topic '/b' was not added"):
            out.write('/b', 1, b'')


@pytest.mark.parametrize('storage', ['sqlite3', 'mcap'])
@pytest.mark.parametrize('fraction', [0.4, 0.85])
def test_truncated_bag_yields_what_survives_then_reports(tmp_path, storage, fraction):
    path = _write(tmp_path / 'bag', n=6000, storage=storage)
    store = next(p for p in path.iterdir() if p.suffix in ('.db3', '.mcap'))
    with open(store, 'r+b') as fh:
        fh.truncate(int(store.stat().st_size * fraction))
    got = []
    with BagReader(path) as bag:
        assert bag.salvaged and 'truncated' in bag.errors[0]
        with pytest.raises(BagError, match='truncated or corrupt; [0-9]+ messages recovered'):
            for m in bag.messages(['/q/raw']):
                got.append(deserialize(m.data, IMAGE).header.stamp.sec)
    # A prefix of the bag survives, in order, and every recovered message is intact.
    assert 0.5 * fraction * 6000 < len(got) < 6000
    assert got == list(range(1, len(got) + 1))


def test_missing_metadata_reads_the_storage_file(tmp_path):
    path = _write(tmp_path / 'bag', n=10)
    (path / 'metadata.yaml').unlink()
    with BagReader(path) as bag:
        assert 'metadata.yaml missing' in bag.errors[0]
        assert len(list(bag.messages(['/q/raw']))) == 10


def test_not_a_bag_and_missing_bag(tmp_path):
    with pytest.raises(BagError, match='no such file or folder'):
        BagReader(tmp_path / 'nothing').__enter__()
    junk = tmp_path / 'junk.db3'
    junk.write_bytes(b'this is not sqlite' * 20)
    with pytest.raises(BagError, match='cannot open'):
        BagReader(junk).__enter__()
    empty = tmp_path / 'empty'
    empty.mkdir()
    with pytest.raises(BagError, match='no metadata.yaml and 0 storage files'):
        BagReader(empty).__enter__()


def test_unknown_type_is_listed_named_and_copyable(tmp_path):
    path = _write(tmp_path / 'bag', n=5, custom=True)
    assert not known_type(CUSTOM_TYPE)
    with BagReader(path) as bag:
        meta = bag.topics['/gizmo']
        assert meta.msgtype == CUSTOM_TYPE and meta.msgdef and meta.digest
        m = next(iter(bag.messages(['/gizmo'])))
        with pytest.raises(BagError, match=f"topic '/gizmo': unknown message type "
                                           f"'{CUSTOM_TYPE}'"):
            deserialize(m.data, m.msgtype, m.topic)
        with BagWriter(tmp_path / 'copy') as out:
            out.add_topic('/gizmo', meta.msgtype, meta.msgdef, meta.digest)
            for m in bag.messages(['/gizmo']):
                out.write(m.topic, m.log_time_ns, m.data)
    with BagReader(tmp_path / 'copy') as copy:
        assert copy.topics['/gizmo'].msgtype == CUSTOM_TYPE
        assert len(list(copy.messages())) == 5


def test_wrong_typed_and_missing_topic_are_named(tmp_path):
    path = _write(tmp_path / 'bag', n=3)
    with BagReader(path) as bag:
        with pytest.raises(BagError, match="topic '/q/truth' has type 'geometry_msgs/msg/"
                                           "Vector3Stamped', expected 'sensor_msgs/msg/Image'"):
            bag.check_type('/q/truth', IMAGE)
        with pytest.raises(BagError, match="no topic '/q/nope'"):
            bag.check_type('/q/nope', IMAGE)
    with pytest.raises(BagError, match="'/q/raw' has type 'sensor_msgs/msg/Image', expected "
                                       "'geometry_msgs/msg/Vector3Stamped'"):
        read_raw_and_truth(path, '/q/truth', '/q/raw', raw_type=VECTOR3_STAMPED)


def test_raw_and_truth_are_matched_by_stamp(tmp_path):
    path = tmp_path / 'bag'
    with BagWriter(path) as out:
        out.add_topic('/q/raw', IMAGE)
        out.add_topic('/q/truth', VECTOR3_STAMPED)
        for sec in (1, 2, 3, 5):
            out.write('/q/raw', sec * 10, _image(sec))
        for sec, z in ((2, 0.5), (3, 0.25), (4, 1.0), (1, 0.75)):  # truth out of order
            out.write('/q/truth', sec * 10 + 1,
                      encode_vector3_stamped(sec, 0, 'sensor', 0.0, 0.0, z))
    matched, problems = read_raw_and_truth(path, '/q/raw', '/q/truth')
    assert problems == []
    assert matched.stamp_ns.tolist() == [1_000_000_000, 2_000_000_000, 3_000_000_000]
    assert matched.sun[:, 2].tolist() == [0.75, 0.5, 0.25]
    assert [stamp_ns(m.header.stamp) for m in matched.raw] == matched.stamp_ns.tolist()
    assert (matched.unmatched_raw, matched.unmatched_truth) == (1, 1)


@pytest.mark.parametrize('frame_id', ['', 'a', 'ab', 'abc', 'abcd', 'sun_sensor_quadrant'])
def test_cdr_encoders_equal_rosbags(frame_id):
    vec = T[VECTOR3_STAMPED](header=_header(5, 7, frame_id),
                             vector=T['geometry_msgs/msg/Vector3'](x=1.5, y=math.nan, z=-2.0))
    assert encode_vector3_stamped(5, 7, frame_id, 1.5, math.nan, -2.0) == \
        serialize(vec, VECTOR3_STAMPED)
    values = [('flags', '65'), ('flag_names', 'NO_SUN,BAD_INPUT'), ('x', ''), ('sigma', 'nan')]
    for level in (0, 1, 2):
        for vals in (values, values[:1], []):
            kvs = [T['diagnostic_msgs/msg/KeyValue'](key=k, value=v) for k, v in vals]
            st = T['diagnostic_msgs/msg/DiagnosticStatus'](
                level=level, name='/ns/node', message='invalid: NO_SUN', hardware_id=frame_id,
                values=kvs)
            diag = T['diagnostic_msgs/msg/DiagnosticArray'](
                header=_header(5, 7, frame_id), status=[st])
            want = serialize(diag, 'diagnostic_msgs/msg/DiagnosticArray')
            assert encode_diagnostic_array(5, 7, frame_id, [
                (level, '/ns/node', 'invalid: NO_SUN', frame_id, vals)]) == want
            enc = OutputEncoder(frame_id, '/ns/node', frame_id)
            assert encode_status(enc, 5, 7, level, 'invalid: NO_SUN', vals) == want
    img = T[IMAGE](header=_header(-3, 9, frame_id), height=2, width=3, encoding='mono8',
                   is_bigendian=0, step=3, data=np.arange(6, dtype=np.uint8))
    raw = serialize(img, IMAGE)
    assert encode_image(-3, 9, frame_id, 2, 3, 'mono8', 3, bytes(range(6))) == raw
    view = decode_image(raw)
    assert (view.header.stamp.sec, view.header.stamp.nanosec, view.header.frame_id,
            view.height, view.width, view.encoding, view.is_bigendian, view.step,
            bytes(view.data)) == (-3, 9, frame_id, 2, 3, 'mono8', 0, 3, bytes(range(6)))


@pytest.mark.parametrize('frame_id', ['', 'a', 'abc', 'abcd', 'sun_sensor_quadrant'])
def test_decode_vector3_stamped_reads_rosbags_bytes(frame_id):
    vec = T[VECTOR3_STAMPED](header=_header(-5, 7, frame_id),
                             vector=T['geometry_msgs/msg/Vector3'](x=1.5, y=-0.25, z=3e-9))
    raw = serialize(vec, VECTOR3_STAMPED)
    assert decode_vector3_stamped(raw) == (-5, 7, 1.5, -0.25, 3e-9)
    x = decode_vector3_stamped(encode_vector3_stamped(1, 2, frame_id, math.nan, 0.0, 1.0))[2]
    assert math.isnan(x)
    for bad in (raw[:-1], raw + b'\x00' * 8, b'\x01\x00\x00\x00' + raw[4:], raw[:12]):
        with pytest.raises((ValueError, IndexError)):
            decode_vector3_stamped(bad)


def test_decode_image_rejects_damaged_buffers():
    raw = encode_image(1, 2, 'frame', 2, 2, '32FC1', 8, bytes(16))
    for bad in (raw[:-1], raw[:20], b'\x01\x00\x00\x00' + raw[4:]):
        with pytest.raises((ValueError, IndexError)):
            decode_image(bad)


def test_salvage_copy_is_independent(tmp_path):
    """Salvage never modifies the damaged input file."""
    path = _write(tmp_path / 'bag', n=2000)
    store = path / 'bag.db3'
    with open(store, 'r+b') as fh:
        fh.truncate(store.stat().st_size // 2)
    before = store.read_bytes()
    shutil.copy(store, tmp_path / 'copy.db3')
    with BagReader(path) as bag:
        with pytest.raises(BagError):
            list(bag.messages())
    assert store.read_bytes() == before


def test_checkpoint_keeps_committed_messages_of_a_killed_writer(tmp_path):
    target = tmp_path / 'rec'
    writer = BagWriter(target)
    writer.__enter__()
    writer.add_topic('/q/raw', IMAGE)
    for i in range(10):
        writer.write('/q/raw', i + 1, _image(i))
    writer.checkpoint()
    for i in range(5):
        writer.write('/q/raw', 100 + i, _image(i))  # never committed: the process "dies"
    folder = next(tmp_path.glob('.rec.*')) / 'rec'
    assert not (folder / 'metadata.yaml').exists()
    with BagReader(folder) as bag:
        assert 'metadata.yaml missing' in bag.errors[0]
        assert [m.log_time_ns for m in bag.messages()] == list(range(1, 11))
    writer._writer.abort()
