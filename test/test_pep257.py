# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Docstring style with ament_pep257 over the package, tests and tools."""

from pathlib import Path

from ament_pep257.main import main
import pytest

ROOT = Path(__file__).resolve().parents[1]
PATHS = ['sun_sensor_ros', 'test', 'bench', 'setup.py']


@pytest.mark.pep257
def test_pep257(monkeypatch):
    # The ament convention, except D213: the project writes the summary on the first line
    # of a multi-line docstring (D212 style, also what ament ignores), and D406/D407: its
    # docstrings use Google-style sections (``Args:``), not numpy underlines.
    monkeypatch.chdir(ROOT)
    paths = [p for p in PATHS if (ROOT / p).exists()]
    rc = main(argv=['--add-ignore', 'D213', 'D406', 'D407'] + paths)
    assert rc == 0, 'Found code style errors / warnings'
