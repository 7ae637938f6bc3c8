# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Fleet jobs on dask end to end.

The same outputs as single-bag runs, failed bags as rows, a degrading satellite flagged, an
existing cluster, workers without ROS state.
"""

import json
from pathlib import Path

import numpy as np
import pytest

from sun_sensor_ros.cli.bag import main as bag_main
from sun_sensor_ros.cli.gap import main as gap_main
from sun_sensor_ros.core.errors import FleetError
from sun_sensor_ros.core.frames import angular_error_deg
from sun_sensor_ros.core.motion import MotionParams
from sun_sensor_ros.core.quadrant.sim import QuadrantSimParams
from sun_sensor_ros.fleet.cluster import check_workers, code_fingerprint, worker_report
from sun_sensor_ros.gap.truthless_validate import simulate_spin
from sun_sensor_ros.gap.validate import default_values, simulate_case
from sun_sensor_ros.io.bags import BagReader, deserialize
from sun_sensor_ros.io.measurements import write_measurements_csv
from sun_sensor_ros.io.telemetry_bag import write_telemetry_bag
from sun_sensor_ros.pipeline.bags import process_bag

ROOT = Path(__file__).resolve().parents[2]
QYAML = ROOT / 'config' / 'horyu4_quadrant.yaml'
DAYS = ('2026-03-01', '2026-03-02', '2026-03-03', '2026-03-04')
HEALTHY = ('sat-a', 'sat-b', 'sat-d')
DEGRADING = 'sat-c'
N = 150


def _offset_mm(sat, k):
    """Return the pinhole offset of ``sat`` on day ``k``: 0.03 mm more a day (about 0.3 deg)."""
    return (0.03 * k, 0.0) if sat == DEGRADING else (0.0, 0.0)


@pytest.fixture(scope='module')
def fleet_in(tmp_path_factory):
    """Four quadrant satellites over four days (one degrading) and one unreadable bag."""
    root = tmp_path_factory.mktemp('fleet') / 'in'
    for s, sat in enumerate(HEALTHY[:2] + (DEGRADING,) + HEALTHY[2:]):
        for k, day in enumerate(DAYS):
            write_telemetry_bag(str(root / sat / day), 'quadrant', N, seed=10 * s + k,
                                sim_params=QuadrantSimParams(noise_sigma_v=0.002,
                                                             pinhole_offset_mm=_offset_mm(sat, k)),
                                motion=MotionParams(kind='spin', cone_deg=3.0,
                                                    eclipse_windows_s=()))
    (root / 'sat-x').mkdir()
    (root / 'sat-x' / f'{DAYS[0]}.db3').write_bytes(b'this is no sqlite file' * 10)
    return root


@pytest.fixture(scope='module')
def fleet_out(fleet_in):
    """``sun_sensor_bag process`` over the folder on an embedded cluster of 2 workers."""
    out = fleet_in.parent / 'out'
    rc = bag_main(['process', str(fleet_in), str(out), '--params', str(QYAML), '--workers',
                   '2', '--quiet'])
    return rc, out, json.loads((out / 'fleet.json').read_text())


def _messages(path):
    with BagReader(path) as bag:
        return ({t: m.msgtype for t, m in bag.topics.items()},
                [(m.topic, m.log_time_ns, bytes(m.data)) for m in bag.messages()])


def test_outputs_equal_the_single_bag_runs(fleet_in, fleet_out, tmp_path):
    rc, out, doc = fleet_out
    ok = [r for r in doc['bags'] if r['status'] == 'ok']
    assert len(ok) == 4 * len(DAYS)
    for r in ok:
        single = tmp_path / r['satellite'] / r['day']
        process_bag(r['input'], str(single), str(QYAML), progress=False)
        fleet_topics, fleet_msgs = _messages(r['output'])
        single_topics, single_msgs = _messages(single)
        assert fleet_topics == single_topics and len(fleet_msgs) == 2 * N
        assert fleet_msgs == single_msgs, r['output']
        assert Path(r['output']) == out / r['satellite'] / r['day']


def test_a_failed_bag_is_a_row_and_the_job_goes_on(fleet_out):
    rc, out, doc = fleet_out
    assert rc == 3
    failed = [r for r in doc['bags'] if r['status'] != 'ok']
    assert [(r['satellite'], r['status']) for r in failed] == [('sat-x', 'failed')]
    assert failed[0]['error'] and failed[0]['valid_fraction'] is None
    csv_rows = (out / 'fleet.csv').read_text().splitlines()
    assert len(csv_rows) == 1 + len(doc['bags']) == 2 + 4 * len(DAYS)
    assert sum(',failed,' in line for line in csv_rows) == 1
    assert (out / 'fleet_trend.png').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_rows_hold_the_valid_fraction_and_the_error_against_the_truth(fleet_out):
    _, _, doc = fleet_out
    for r in (r for r in doc['bags'] if r['status'] == 'ok'):
        with BagReader(r['input']) as bag:
            truth = {m.log_time_ns: deserialize(m.data, m.msgtype).vector
                     for m in bag.messages(['/quadrant/truth'])}
        with BagReader(r['output']) as bag:
            pairs = [(deserialize(m.data, m.msgtype).vector, truth[m.log_time_ns])
                     for m in bag.messages(['/quadrant/sun_vector'])]
        est = np.array([[a.x, a.y, a.z] for a, _ in pairs])
        ref = np.array([[b.x, b.y, b.z] for _, b in pairs])
        err = angular_error_deg(est, ref)
        good = np.isfinite(err)
        assert r['valid_fraction'] == pytest.approx(good.mean())
        assert r['n_compared'] == good.sum() and r['n_inputs'] == N
        assert r['error_rms_deg'] == pytest.approx(np.sqrt(np.mean(err[good] ** 2)), rel=1e-9)


def test_the_degrading_satellite_stands_out(fleet_out):
    _, _, doc = fleet_out
    assert doc['flagged'] == [DEGRADING, 'sat-x']
    flags = doc['satellites'][DEGRADING]['flags']
    trend = [f for f in flags if f['kind'] == 'trend' and f['metric'] == 'error_rms_deg']
    assert trend and trend[0]['first_day'] == DAYS[0] and trend[0]['last_day'] == DAYS[-1]
    rms = [d['error_rms_deg'] for d in doc['satellites'][DEGRADING]['days']]
    assert rms == sorted(rms) and rms[-1] > 5 * rms[0]
    assert [f['kind'] for f in doc['satellites']['sat-x']['flags']] == ['failed']
    for sat in HEALTHY:
        assert doc['satellites'][sat]['flags'] == []


@pytest.fixture(scope='module')
def gap_sets(tmp_path_factory):
    """Measurement sets (CSV) of two satellites over two days; sat-b's pinhole is off."""
    root = tmp_path_factory.mktemp('gapfleet') / 'sets'
    values = default_values('quadrant')
    for s, (sat, effects) in enumerate((('sat-a', []), ('sat-b', ['pinhole_offset']))):
        for k, day in enumerate(DAYS[:2]):
            ms, _, _ = simulate_case('quadrant', values, effects, 300,
                                     np.random.default_rng(10 * s + k))
            path = root / sat / f'{day}.csv'
            path.parent.mkdir(parents=True, exist_ok=True)
            write_measurements_csv(path, ms)
    return root


@pytest.fixture(scope='module')
def cluster():
    """Start a cluster as `dask scheduler` and `dask worker` would (2 spawned workers)."""
    import dask
    from distributed import LocalCluster
    with dask.config.set({'distributed.worker.multiprocessing-method': 'spawn'}):
        with LocalCluster(n_workers=2, threads_per_worker=1, host='127.0.0.1',
                          dashboard_address=None) as c:
            yield c


GAP = ['--params', str(QYAML), '--effects', 'pinhole_offset,albedo,dark_offset', '--seed', '3',
       '--quiet']


def test_gap_on_an_existing_cluster_equals_single_runs(gap_sets, cluster, tmp_path):
    out = tmp_path / 'fleet'
    assert gap_main(GAP + ['--data', str(gap_sets / '*'), '--report', str(out),
                           '--scheduler', cluster.scheduler_address]) == 0
    doc = json.loads((out / 'fleet.json').read_text())
    assert doc['job']['cluster'] == cluster.scheduler_address and len(doc['bags']) == 4
    for r in doc['bags']:
        single = tmp_path / 'single' / r['satellite'] / r['day']
        assert gap_main(GAP + ['--data', r['input'], '--report', str(single)]) == 0
        assert json.loads((Path(r['output']) / 'report.json').read_text()) == \
            json.loads((single / 'report.json').read_text())
        assert r['significant_gap'] == (r['satellite'] == 'sat-b')
        assert r['top_effect'] == ('pinhole_offset' if r['satellite'] == 'sat-b' else None)
    assert doc['satellites']['sat-b']['flags'][0]['kind'] == 'persistent_gap'


@pytest.fixture(scope='module')
def truthless_sets(tmp_path_factory):
    """Two truthless spins of one satellite (body rates, no sun vectors): a gap, then none."""
    root = tmp_path_factory.mktemp('tl_fleet') / 'in'
    values = default_values('quadrant')
    for k, effects in enumerate((['dark_offset'], [])):
        ms, _, _, _ = simulate_spin('quadrant', values, effects, 360,
                                    np.random.default_rng(8 - 2 * k), varying=k == 0)
        path = root / 'sat-t' / f'{DAYS[k]}.csv'
        path.parent.mkdir(parents=True, exist_ok=True)
        write_measurements_csv(path, ms)
    return root


def test_gap_fleet_of_truthless_sets_reports_their_verdicts(truthless_sets, cluster, tmp_path):
    out = tmp_path / 'fleet'
    assert gap_main(['--params', str(QYAML), '--effects', 'dark_offset,albedo', '--no-plots',
                     '--quiet', '--data', str(truthless_sets), '--report', str(out),
                     '--scheduler', cluster.scheduler_address]) == 0
    doc = json.loads((out / 'fleet.json').read_text())
    rows = {r['day']: r for r in doc['bags']}
    assert [r['status'] for r in doc['bags']] == ['ok', 'ok']
    assert all(r['gap_mode'] == 'truthless' and r['n_reference'] == 0
               and r['error_rms_deg'] is None for r in doc['bags'])
    assert rows[DAYS[0]]['gap_verdict'] == 'gap explained by dark_offset'
    assert rows[DAYS[0]]['top_effect'] == 'dark_offset'
    assert rows[DAYS[1]]['gap_verdict'] == 'no significant gap'
    days = doc['satellites']['sat-t']['days']
    assert [d['significant_gap'] for d in days] == [True, False]
    assert days[0]['gap_verdict'] == 'gap explained by dark_offset'
    header = (out / 'fleet.csv').read_text().splitlines()[0].split(',')
    assert 'gap_mode' in header and 'gap_unobservable' in header


def test_workers_carry_no_ros_state_and_run_this_code(cluster):
    from distributed import Client
    import rclpy  # noqa: F401 - loaded here, it must not be in the workers
    with Client(cluster.scheduler_address, set_as_default=False) as client:
        reports = client.run(worker_report)
        assert len(reports) == 2 and worker_report()['rclpy_loaded']
        assert all(not r['rclpy_loaded'] and r['fingerprint'] == code_fingerprint()
                   for r in reports.values())
        with pytest.raises(FleetError, match='run another sun_sensor_ros'):
            check_workers(client, expected='0' * 64)


def test_an_unreachable_scheduler_is_named_and_leaves_nothing(fleet_in, tmp_path, monkeypatch,
                                                              capsys):
    from sun_sensor_ros.fleet import cluster as cluster_mod
    monkeypatch.setattr(cluster_mod, 'CONNECT_TIMEOUT_S', 1.0)
    out = tmp_path / 'out'
    assert bag_main(['process', str(fleet_in / 'sat-a'), str(out), '--params', str(QYAML),
                     '--scheduler', 'tcp://127.0.0.1:9']) == 2
    assert "--scheduler 'tcp://127.0.0.1:9': cannot connect" in capsys.readouterr().err
    assert not out.exists()


def test_ctrl_c_cancels_what_is_left(cluster):
    import time
    from distributed import Client
    from sun_sensor_ros.fleet.cluster import run_tasks

    def interrupt(item, exc):  # the first bag to fail stands for a Ctrl-C meanwhile
        raise KeyboardInterrupt
    # time.sleep(-1) fails at once (ValueError); the others would take 30 s each.
    with Client(cluster.scheduler_address, set_as_default=False) as client:
        t0 = time.perf_counter()
        results, interrupted = run_tasks(client, time.sleep, [-1, 30, 30, 30], interrupt)
        assert interrupted and results == [None] * 4
        assert time.perf_counter() - t0 < 15.0
