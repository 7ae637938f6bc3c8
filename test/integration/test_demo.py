# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""``sun_sensor_demo`` end to end (short run): table, summary, exit codes, non-tty output."""

import re
import subprocess
import sys

from sun_sensor_ros.core.registry import kind_names

# Mean error bar near boresight per kind (the PSD's 5 mm half length over a 5 mm height
# trades angle resolution for its +-25 deg field: ~0.4 deg at the shared 6.6 mV noise;
# the coarse sun sensor's six cosine-law diodes at its shipped 1 % noise: ~0.9 deg).
_BAR_DEG = {'psd': 0.6, 'css': 1.5}


def test_short_demo_prints_table_and_summary():
    r = subprocess.run([sys.executable, '-m', 'sun_sensor_ros.cli.demo', '--duration', '3'],
                       capture_output=True, text=True, timeout=180)
    out = r.stdout
    assert r.returncode == 0, out + r.stderr
    header = next(line for line in out.splitlines() if line.startswith(' t [s]'))
    assert all(k in header for k in kind_names())
    assert '\x1b[' not in out  # plain text in a non-tty
    rows = [line for line in out.splitlines() if re.match(r'^\s*\d+\.\d\d \|', line)]
    assert 2 <= len(rows) <= 8  # about one row per second of a 3 s run, not one per message
    summary = {m.group(1): m for m in re.finditer(
        r'^\s+(' + '|'.join(kind_names()) + r')\s+(\d+)\s+(\d+)\s+([\d.]+)%\s+([\d.]+) deg',
        out, re.M)}
    assert set(summary) == set(kind_names())
    for name, m in summary.items():
        truth, outputs, valid = int(m.group(2)), int(m.group(3)), float(m.group(4))
        assert truth == 150 and outputs >= 140, name  # 3 s at 50 Hz
        assert valid > 90.0 and float(m.group(5)) < _BAR_DEG.get(name, 0.3), name
    codes = ', '.join(f'{k} 0' for k in kind_names())
    assert f'exit codes: {codes}, sim 0' in out
