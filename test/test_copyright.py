# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Every Python file starts with the project's copyright and SPDX lines.

ament_copyright is not on PyPI, so this is the project's own check of the same rule.
"""

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
HEADER = ['# Copyright 2026 sun_sensor_ros contributors',
          '# SPDX-License-Identifier: Apache-2.0']
SKIP_PARTS = {'.venv', 'build', 'install', 'log', '.git', '__pycache__', '.pytest_cache',
              '.hypothesis'}


def _python_files():
    for path in sorted(ROOT.rglob('*.py')):
        rel = path.relative_to(ROOT)
        if SKIP_PARTS.isdisjoint(rel.parts):
            yield rel


def _header_ok(path: Path) -> bool:
    lines = path.read_text(encoding='utf-8').splitlines()
    if lines and lines[0].startswith('#!'):
        lines = lines[1:]
    return lines[:2] == HEADER


def test_every_python_file_has_the_copyright_header():
    files = list(_python_files())
    assert any(f.parts[0] == 'sun_sensor_ros' for f in files)  # the walk found the package
    missing = [str(f) for f in files if not _header_ok(ROOT / f)]
    assert not missing, 'missing copyright/SPDX header:\n' + '\n'.join(missing)


def test_header_check_rejects_a_file_without_it(tmp_path):
    bad = tmp_path / 'bad.py'
    bad.write_text('"""No header."""\n', encoding='utf-8')
    assert not _header_ok(bad)
    good = tmp_path / 'good.py'
    good.write_text('#!/usr/bin/env python3\n' + '\n'.join(HEADER) + '\n', encoding='utf-8')
    assert _header_ok(good)
