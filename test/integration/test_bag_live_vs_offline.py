# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Record the simulator, replay into live nodes (use_sim_time), compare with offline process.

1. ``sun_sensor_sim`` (both sensors, its own /clock) is recorded by ``sun_sensor_bag record``
   (rosbags writer); malformed raw messages and a repeated stamp are then injected.
2. The quadrant and array nodes run as processes with their YAML and ``use_sim_time``;
   ``sun_sensor_bag play --clock`` replays the bag into them while ``sun_sensor_bag record``
   captures their outputs.
3. ``sun_sensor_bag process`` decodes the same bag offline; both output bags must be equal
   message for message (header stamps, frame_id, every status field, and every vector
   component bit for bit: both decoders are independent of the batch a sample is in).
4. Every process exits 0 on SIGINT (or by itself).
"""

from pathlib import Path
import subprocess
import sys
import time

from bag_helpers import assert_same_outputs, inject_bad_messages, read_topics
import pytest

from sun_sensor_ros.launching import Launcher

ROOT = Path(__file__).resolve().parents[2]
QUADRANT_YAML = ROOT / 'config' / 'horyu4_quadrant.yaml'
ARRAY_YAML = ROOT / 'config' / 'descent_array.yaml'
OUT_TOPICS = ['/quadrant/sun_vector', '/quadrant/status', '/array/sun_vector', '/array/status']
TYPES = ['/quadrant/sun_vector=geometry_msgs/msg/Vector3Stamped',
         '/array/sun_vector=geometry_msgs/msg/Vector3Stamped',
         '/quadrant/status=diagnostic_msgs/msg/DiagnosticArray',
         '/array/status=diagnostic_msgs/msg/DiagnosticArray']


def _wait_exit(proc, timeout_s):
    deadline = time.monotonic() + timeout_s
    while proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    return proc.poll()


@pytest.fixture(scope='module')
def sim_bag(tmp_path_factory):
    """Record 3 s of simulated telemetry of both sensors, then inject bad messages."""
    tmp = tmp_path_factory.mktemp('sim')
    recorded = tmp / 'recorded'
    with Launcher(stop_timeout_s=10.0) as launcher:
        rec = launcher.start('sun_sensor_bag', name='record', args=[
            'record', str(recorded), '--duration', '60', '--topics', '/quadrant/raw',
            '/quadrant/truth', '/array/raw', '/array/truth', '--type',
            '/quadrant/raw=sensor_msgs/msg/Image', '/array/raw=sensor_msgs/msg/Image',
            '/quadrant/truth=geometry_msgs/msg/Vector3Stamped',
            '/array/truth=geometry_msgs/msg/Vector3Stamped'])
        # As rosbag2, the recorder subscribes once it sees a publisher (taking its QoS); the
        # simulator holds its first message until every topic has a subscriber.
        sim = launcher.start('sun_sensor_sim', name='sim', params={
            'sensors': ['quadrant', 'array'],  # the recorded ones (default: every kind)
            'duration_s': 3.0, 'rate_hz': 50.0, 'publish_clock': True, 'seed': 7,
            'wait_for_subscribers': True, 'wait_timeout_s': 120.0,
            'quadrant.params_file': str(QUADRANT_YAML), 'array.params_file': str(ARRAY_YAML)})
        launcher.wait_for_topics(subscribers=['/quadrant/raw', '/array/raw',
                                              '/quadrant/truth', '/array/truth'],
                                 timeout_s=60.0)
        assert _wait_exit(sim.popen, 60.0) == 0, sim.output()
        time.sleep(0.5)  # the last messages reach the recorder
        codes = launcher.stop()
    assert codes == {'record': 0, 'sim': 0}, rec.output() + sim.output()
    raw = read_topics(str(recorded), ['/quadrant/raw', '/array/raw', '/quadrant/truth'])
    assert len(raw['/quadrant/raw']) == 150 and len(raw['/array/raw']) == 150
    assert len(raw['/quadrant/truth']) == 150
    bag = tmp / 'with_bad'
    counts = inject_bad_messages(str(recorded), str(bag))
    assert counts == {'/quadrant/raw': 155, '/array/raw': 155}
    return bag, counts


def _bag_cli(*args):
    return subprocess.run([sys.executable, '-m', 'sun_sensor_ros.cli.bag', *args],
                          capture_output=True, text=True, timeout=120)


def test_live_nodes_equal_offline_process(sim_bag, tmp_path):
    bag, counts = sim_bag
    for sensor, yaml in (('quadrant', QUADRANT_YAML), ('array', ARRAY_YAML)):
        r = _bag_cli('process', str(bag), str(tmp_path / f'off_{sensor}'), '--params',
                     str(yaml), '--sensor', sensor, '--raw-topic', f'/{sensor}/raw')
        assert r.returncode == 0, r.stderr + r.stdout
        assert 'bad input 4' in r.stdout and 'stamp anomalies' in r.stdout
    live_path = tmp_path / 'live'
    with Launcher(stop_timeout_s=10.0) as launcher:
        # Replay is lossless only with a reliable raw subscription (the default sensor-data
        # QoS is best effort, depth 5: a replayed burst could overflow it).
        lossless = {'qos.raw.reliability': 'reliable', 'qos.raw.depth': 1000}
        nodes = [launcher.start('quadrant_sun_sensor', name='quadrant', namespace='quadrant',
                                params_files=[QUADRANT_YAML], use_sim_time=True,
                                params=lossless),
                 launcher.start('array_sun_sensor', name='array', namespace='array',
                                params_files=[ARRAY_YAML], use_sim_time=True,
                                params=lossless)]
        rec = launcher.start('sun_sensor_bag', name='record', args=[
            'record', str(live_path), '--duration', '90', '--count',
            str(2 * sum(counts.values())), '--topics', *OUT_TOPICS, '--type', *TYPES])
        launcher.wait_for_topics(publishers=OUT_TOPICS,
                                 subscribers=['/quadrant/raw', '/array/raw'])
        launcher.wait_for_topics(subscribers=OUT_TOPICS)
        play = launcher.start('sun_sensor_bag', name='play', args=[
            'play', str(bag), '--clock', '--wait-for-subscribers', '--topics',
            '/quadrant/raw', '/array/raw'])
        assert _wait_exit(play.popen, 60.0) == 0, play.output()
        _wait_exit(rec.popen, 30.0)
        codes = launcher.stop()
    assert codes == {'quadrant': 0, 'array': 0, 'record': 0, 'play': 0}, \
        '\n'.join(p.output() for p in nodes)
    live = read_topics(str(live_path), OUT_TOPICS)
    for sensor in ('quadrant', 'array'):
        off = read_topics(str(tmp_path / f'off_{sensor}'),
                          [f'/{sensor}/sun_vector', f'/{sensor}/status'])
        assert_same_outputs(live, off, [f'/{sensor}/sun_vector', f'/{sensor}/status'])
        statuses = [m for _, m in off[f'/{sensor}/status']]
        levels = [s.status[0].level for s in statuses]
        assert levels.count(2) >= 4  # the injected bad messages are errors
        assert any('STAMP_ANOMALY' in kv.value for s in statuses for kv in s.status[0].values)
