# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Calibration results, their text report, and the ``--report DIR`` outputs.

A :class:`CalibrationResult` holds the full resolved parameter values to write, every
fitted scalar with its 1-sigma uncertainty (quoted as +-2 sigma, about 95 %), what the data
did not constrain, the outlier rejection, and the training / held-out error statistics.
"""

from dataclasses import dataclass, field
import json
import os
from pathlib import Path
from typing import Any, Dict, List, Optional, Union

import numpy as np

from sun_sensor_ros.calibration.candidates import node_command
from sun_sensor_ros.calibration.choose import Candidate
from sun_sensor_ros.calibration.common import ErrorStats, sample_errors
from sun_sensor_ros.core.fitting import COVERAGE_FACTOR, FitParam
from sun_sensor_ros.core.measurements import MeasurementSet
from sun_sensor_ros.core.registry import get_kind
from sun_sensor_ros.core.result import DecodeResult
from sun_sensor_ros.io.atomic import atomic_write_text

__all__ = ['CalibrationResult', 'format_report', 'write_fit_report', 'write_params']


@dataclass
class CalibrationResult:
    """Everything a fit produced.

    Attributes:
        sensor: the kind of the values (the chosen candidate's), e.g. 'quadrant'.
        values: full resolved parameter values (dotted names) to write to the YAML.
        params: every fitted (or deliberately kept) scalar with its uncertainty.
        train, holdout: error statistics of the calibrated decoder (holdout None if no split).
        split: how the held-out samples were chosen.
        notes: what the data did not constrain, method choices, warnings.
        rejected: outlying samples removed from the fit, with ``reject_reason``.
        stages: per fitting stage: name, samples used, rejected, residual RMS.
        decoded: the calibrated decode of the whole set (for plots), and ``holdout_mask``.
        decoding: how the set was decoded for the statistics ('decoded as a time series
            (jump rejection on)' or 'decoded sample by sample (...)'); ``holdout_decoding``
            the same for a separate held-out set ('' when there is none).
        candidates: the candidate model classes tried (rows of
            :meth:`~sun_sensor_ros.calibration.choose.Candidate.row`; empty when one model
            was fitted), ``choice`` why the chosen one won, ``candidate_lines`` the text
            table.
        absurd: why the chosen calibration is not usable ('' when it is): the tool then
            exits non-zero and writes no parameter file.
        data_sensor: the kind the data were given as (``--sensor``); ``sensor`` is the
            chosen candidate's kind, whose node loads the written file ('' : the same).
        params_path: where the parameter file is written (set by the tool; '' unknown).
        front_end: what of the front end was read from the data, and how.
        outside: the chosen values' decoding of suns outside the field.

    """

    sensor: str
    values: Dict[str, Any]
    params: List[FitParam]
    train: ErrorStats
    holdout: Optional[ErrorStats]
    split: str
    notes: List[str] = field(default_factory=list)
    rejected: int = 0
    reject_reason: str = ''
    stages: List[Dict[str, Any]] = field(default_factory=list)
    decoded: Optional[DecodeResult] = None
    holdout_mask: Optional[np.ndarray] = None
    decoding: str = ''
    holdout_decoding: str = ''
    candidates: List[Dict[str, Any]] = field(default_factory=list)
    choice: str = ''
    absurd: str = ''
    candidate_lines: List[str] = field(default_factory=list)
    data_sensor: str = ''
    params_path: str = ''
    front_end: Optional[Dict[str, Any]] = None
    outside: Dict[str, Any] = field(default_factory=dict)

    def node_command(self) -> str:
        """Return the command of the node that decodes the written parameter file."""
        return node_command(get_kind(self.sensor), self.params_path or 'PARAMS.yaml')

    def param(self, name: str) -> FitParam:
        """Return the FitParam called ``name`` (KeyError if absent)."""
        for p in self.params:
            if p.name == name:
                return p
        raise KeyError(name)

    def as_dict(self) -> Dict[str, Any]:
        """JSON-friendly summary (no per-sample arrays)."""
        return {
            'sensor': self.sensor,
            'data_sensor': self.data_sensor or self.sensor,
            'node_command': self.node_command(),
            'coverage_factor': COVERAGE_FACTOR,
            'parameters': [p.as_dict() for p in self.params],
            'train': self.train.as_dict(),
            'holdout': None if self.holdout is None else self.holdout.as_dict(),
            'split': self.split,
            'decoding': self.decoding,
            'holdout_decoding': self.holdout_decoding,
            'rejected_samples': self.rejected,
            'reject_reason': self.reject_reason,
            'stages': self.stages,
            'notes': self.notes,
            'candidates': self.candidates,
            'choice': self.choice,
            'absurd': self.absurd,
            'front_end': self.front_end,
            'outside': self.outside,
            'values': dict(self.values),
        }


def format_report(res: CalibrationResult) -> str:
    """Plain-text report: fitted values +- 2 sigma, kept values, errors, rejections."""
    k = COVERAGE_FACTOR
    lines = []
    if res.front_end is not None:
        lines += ['front end read from the data:'] + [
            f'  {t}' for t in res.front_end['findings']] + ['']
    if res.candidate_lines:
        lines += [f'{res.data_sensor or res.sensor} data: candidate model classes (RMS deg)',
                  '', Candidate.header()]
        lines += res.candidate_lines + ['', res.choice, '']
    if res.params_path:
        lines += [f'decoded by: {res.node_command()}', '']
    lines += [f'{res.sensor} calibration: uncertainties are +-{k:g} sigma (about 95 %)', '',
              f'{"parameter":38s} {"value":>14s} {"+-" + format(k, "g") + " sigma":>12s} '
              f'{"base":>12s}  status']
    for p in res.params:
        unc = f'{k * p.sigma:12.4g}' if p.fitted and np.isfinite(p.sigma) else f'{"-":>12s}'
        status = 'fitted' if p.fitted else 'kept (not constrained)'
        if p.note:
            status += f': {p.note}'
        lines.append(f'{p.name:38s} {p.value:14.6g} {unc} {p.base:12.6g}  {status}')
    lines.append('')
    for st in res.stages:
        lines.append(f"stage {st['name']}: {st['n_used']} samples used, {st['n_rejected']} "
                     f"rejected, residual RMS {st['rms']:.4g} {st.get('unit', '')}")
    lines.append(f'outlying samples rejected: {res.rejected}'
                 + (f' ({res.reject_reason})' if res.rejected else ''))
    lines.append(f'split: {res.split}')
    lines.append(f'training: {res.train.line()}; {res.decoding}')
    if res.holdout is not None:
        lines.append(f'held out: {res.holdout.line()}; '
                     f'{res.holdout_decoding or res.decoding}')
    for n in res.notes:
        lines.append(f'note: {n}')
    if res.absurd:
        lines.append(f'REJECTED: {res.absurd}')
    return '\n'.join(lines) + '\n'


def write_params(path: Union[str, os.PathLike], res: CalibrationResult,
                 header: str = '') -> None:
    """Write the calibrated parameter YAML atomically, validated against the spec.

    Keyed ``/**/<node name>`` with ``ros__parameters``, so the node loads it unchanged in
    any namespace.
    """
    kind = get_kind(res.sensor)
    from sun_sensor_ros.io.params import write_params_file
    write_params_file(path, kind.node_name, res.values, header=header, specs=kind.specs)


def write_fit_report(report_dir: Union[str, os.PathLike], res: CalibrationResult,
                     ms: MeasurementSet) -> List[Path]:
    """Write ``report.json``, ``report.md`` and ``residuals_vs_angle.png`` into the folder."""
    from sun_sensor_ros.calibration.plots import residual_plot
    d = Path(report_dir)
    d.mkdir(parents=True, exist_ok=True)
    out = []
    atomic_write_text(d / 'report.json', json.dumps(res.as_dict(), indent=2, default=_json))
    out.append(d / 'report.json')
    atomic_write_text(d / 'report.md', '# Calibration report\n\n```\n' + format_report(res)
                      + '```\n\n![residuals](residuals_vs_angle.png)\n')
    out.append(d / 'report.md')
    if res.decoded is not None:
        e = sample_errors(ms, res.decoded)
        out.append(residual_plot(d / 'residuals_vs_angle.png', ms.angles_deg(),
                                 e['err_x_deg'], e['err_y_deg'], res.decoded.valid,
                                 res.holdout_mask, f'{res.sensor}: residuals after calibration'))
    return out


def _json(o: Any) -> Any:
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, tuple):
        return list(o)
    raise TypeError(type(o).__name__)
