# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Sim-to-real gap diagnosis: where the gap lies, which effect causes it, how far it shrinks.

Entry points: :func:`sun_sensor_ros.gap.diagnose.diagnose` (one measurement set),
:func:`sun_sensor_ros.gap.report.write_report` (report.json, report.md, PNG plots) and
:func:`sun_sensor_ros.gap.validate.run_validation` (withheld-effect validation). The
catalogue of candidate effects is each kind's gap part
(:class:`~sun_sensor_ros.core.parts.GapPart`).
"""

__all__ = ['diagnose', 'run_validation', 'write_report']


def __getattr__(name: str):  # lazy: importing the package must stay cheap
    if name == 'diagnose':
        from sun_sensor_ros.gap.diagnose import diagnose
        return diagnose
    if name == 'write_report':
        from sun_sensor_ros.gap.report import write_report
        return write_report
    if name == 'run_validation':
        from sun_sensor_ros.gap.validate import run_validation
        return run_validation
    raise AttributeError(name)
