# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""``sun_sensor_demo --spacecraft``: the body-frame vector, who carries it, exit codes."""

import re
import subprocess
import sys


def test_spacecraft_demo_prints_the_body_vector_and_its_sensors():
    r = subprocess.run([sys.executable, '-m', 'sun_sensor_ros.cli.demo', '--spacecraft',
                        '--duration', '4'], capture_output=True, text=True, timeout=240)
    out = r.stdout
    assert r.returncode == 0, out + r.stderr
    rows = [line for line in out.splitlines() if re.match(r'^\s+\d+\.\d\s+[+-]\d\.\d{4}', line)]
    assert 2 <= len(rows) <= 6, out                  # one row a second
    m = re.search(r'fused outputs (\d+), valid (\d+)', out)
    assert m and int(m.group(1)) > 100, out          # the CSS at 50 Hz triggers
    worst = re.search(r'largest error / sigma ([\d.]+)', out)
    assert worst and float(worst.group(1)) < 5.0, out
    assert re.search(r'carried by: .*css \d+ %', out), out
    assert 'sun_sensor_fusion 0' in out and 'sun_sensor_sim 0' in out
