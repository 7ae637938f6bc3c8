# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""What the fusion reads from each sensor and what its status says, without rclpy.

A sensor node publishes two messages per sample with one stamp: ``sun_vector`` (NaN when
invalid) and ``status`` (``sigma_deg`` and ``flag_names`` among its values).
:class:`SamplePairs` joins them by stamp whichever comes first. :func:`fused_status` is
the ``body/status`` of a fused sample: the level, the state as its message, and the
values ``state``, ``sigma_deg``, ``contributors``, ``excluded``, ``suspects``,
``propagated`` (comma separated names), ``residual_deg.<name>`` per sensor with a sample
and ``covariance_rad2`` (the 3 x 3 row by row).
"""

import math
from typing import Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from sun_sensor_ros.core.fusion.fuse import FusedSample

__all__ = ['Paired', 'SamplePairs', 'fused_status']

#: One sensor sample ready for :meth:`FusionCore.add_sample`: (name, stamp, vector, sigma,
#: no_sun).
Paired = Tuple[str, int, np.ndarray, float, bool]

# Unpaired halves older than this many samples of the sensor are dropped (a lost message).
_MAX_PENDING = 64


def _float(text: Optional[str]) -> float:
    try:
        return float(text) if text is not None else math.nan
    except ValueError:
        return math.nan


class SamplePairs:
    """Join each sensor's ``sun_vector`` and ``status`` of one stamp into one sample."""

    def __init__(self) -> None:
        """Start with nothing pending."""
        self._vectors: Dict[Tuple[str, int], np.ndarray] = {}
        self._status: Dict[Tuple[str, int], Tuple[float, bool]] = {}
        self.dropped = 0

    def vector(self, name: str, stamp_ns: int, xyz: Sequence[float]) -> Optional[Paired]:
        """Record a sun_vector; return the sample when its status is already there."""
        key = (name, int(stamp_ns))
        st = self._status.pop(key, None)
        v = np.asarray(xyz, dtype=np.float64).reshape(3)
        if st is None:
            self._vectors[key] = v
            self._trim(self._vectors, name)
            return None
        return name, int(stamp_ns), v, st[0], st[1]

    def status(self, name: str, stamp_ns: int, values: Mapping[str, str]) -> Optional[Paired]:
        """Record a status's key/values; return the sample when its vector is there."""
        key = (name, int(stamp_ns))
        sigma = _float(values.get('sigma_deg'))
        no_sun = 'NO_SUN' in str(values.get('flag_names', '')).split(',')
        v = self._vectors.pop(key, None)
        if v is None:
            self._status[key] = (sigma, no_sun)
            self._trim(self._status, name)
            return None
        return name, int(stamp_ns), v, sigma, no_sun

    def _trim(self, pending: dict, name: str) -> None:
        mine = [k for k in pending if k[0] == name]
        if len(mine) > _MAX_PENDING:
            for k in sorted(mine)[:len(mine) - _MAX_PENDING]:
                del pending[k]
                self.dropped += 1


def _names(names: Sequence[str]) -> str:
    return ','.join(names)


def fused_status(sample: FusedSample) -> Tuple[int, str, List[Tuple[str, str]]]:
    """Return ``(level, message, values)`` of ``body/status`` for ``sample``."""
    cov = ' '.join(f'{c:.6g}' for c in np.asarray(sample.covariance).ravel())
    values = [('state', sample.state), ('sigma_deg', f'{sample.sigma_deg:.6g}'),
              ('contributors', _names(sample.contributors)),
              ('excluded', _names(sample.excluded)), ('suspects', _names(sample.suspects)),
              ('propagated', _names(sample.propagated))]
    values += [(f'residual_deg.{n}', f'{r:.6g}') for n, r in sample.residuals_deg.items()]
    values.append(('covariance_rad2', cov))
    message = sample.state
    if sample.excluded:
        message += f' (excluded: {_names(sample.excluded)})'
    return sample.level, message, values
