# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Lint with ament_flake8 (the ROS 2 configuration) over the package, tests and tools."""

from pathlib import Path

import ament_flake8.main
from ament_flake8.main import main_with_errors
import pytest

ROOT = Path(__file__).resolve().parents[1]
PATHS = ['sun_sensor_ros', 'test', 'bench', 'setup.py']


def _config(tmp_path: Path) -> Path:
    """Return ament_flake8's own configuration plus the project's two additions.

    ``application-import-names`` makes the import-order check treat ``sun_sensor_ros`` as
    the local group (stdlib, third party, local). A003 (``ParamSpec.min``/``.max`` are
    dataclass fields, not shadowed builtins) and A005 (the ``sun_sensor_ros.io`` subpackage
    never shadows the stdlib ``io`` module) are ignored for good reasons.
    """
    base = Path(ament_flake8.main.__file__).parent / 'configuration' / 'ament_flake8.ini'
    text = base.read_text(encoding='utf-8')
    lines = []
    for line in text.splitlines():
        if line.startswith('extend-ignore'):
            line += ',A003,A005'
        lines.append(line)
    lines.append('application-import-names = sun_sensor_ros')
    cfg = tmp_path / 'flake8.ini'
    cfg.write_text('\n'.join(lines) + '\n', encoding='utf-8')
    return cfg


@pytest.mark.flake8
def test_flake8(tmp_path, monkeypatch):
    monkeypatch.chdir(ROOT)
    paths = [p for p in PATHS if (ROOT / p).exists()]
    rc, errors = main_with_errors(argv=['--config', str(_config(tmp_path))] + paths)
    assert rc == 0, f'Found {len(errors)} code style errors / warnings:\n' + '\n'.join(errors)
