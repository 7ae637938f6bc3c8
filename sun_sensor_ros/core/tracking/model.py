# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""A kind's part of the tracking: its samples' error model and what a prediction resolves.

The tracker needs two things of a kind, both optional: how each decoded sample's error is
distributed per axis (Gaussian with ``sigma_deg``, or the array's 1-bit quantisation cell),
and a decoder of the samples the memoryless decoder rejects as ambiguous, run against the
prediction. A kind provides them in a module ``track.py`` in its folder exporting
``TRACK``, a :class:`TrackModel`; :func:`track_model` looks it up (the kind's descriptor
does not name it), and a kind without one gets the default: Gaussian samples, nothing
resolved.

:meth:`TrackModel.resolve` has one signature for every kind: a raw sample, the
:class:`Prediction` (per-axis angles, their covariance, how far to widen it as a prior,
the gate) and the kind's configuration, to a :class:`Resolved` ``(vector, sigma_deg, ok,
cov_rad2)``.
"""

from importlib import import_module
from importlib.util import find_spec
import math
from typing import Any, NamedTuple, Tuple

import numpy as np

from sun_sensor_ros.core.kind import SensorKind
from sun_sensor_ros.core.result import DecodeResult

__all__ = ['Prediction', 'Resolved', 'TrackModel', 'UNRESOLVED', 'track_model']


class Prediction(NamedTuple):
    """The tracker's prediction for one sample, as a kind's resolver gets it.

    ``angles_rad`` (2,) the per-axis angles ``(alpha_x, alpha_y)``; ``cov_rad2`` (2, 2)
    their covariance; ``inflation`` the factor on the 1-sigma of the prior the resolver
    decodes with; ``gate_chi2`` the innovation bound (2 dof) of the tracker.
    """

    angles_rad: np.ndarray
    cov_rad2: np.ndarray
    inflation: float
    gate_chi2: float


class Resolved(NamedTuple):
    """A sample decoded against a prediction.

    ``vector`` (3,) the sun unit vector, ``sigma_deg`` its 1-sigma angle error, ``ok``
    False when the prediction could not tell the alternatives apart or the sample does not
    fit (then the rest is meaningless); ``cov_rad2`` (2, 2) the covariance of its per-axis
    angles (the posterior of the sample and the widened prior).
    """

    vector: np.ndarray
    sigma_deg: float
    ok: bool
    cov_rad2: np.ndarray


UNRESOLVED = Resolved(np.full(3, math.nan), math.nan, False, np.full((2, 2), math.nan))


class TrackModel:
    """The default part of a kind: Gaussian samples, isotropic, nothing to resolve.

    Subclasses (a kind's ``track.py``) override :attr:`resolvable`, :meth:`axis_errors`
    and :meth:`resolve`.
    """

    #: Flag bits of rejected samples a prediction may resolve (0: none). A sample is
    #: handed to :meth:`resolve` only when these are all its invalid bits.
    resolvable: int = 0

    def axis_errors(self, result: DecodeResult, cfg: Any) -> Tuple[np.ndarray, np.ndarray]:
        """Return per-axis Gaussian 1-sigma and quantisation half-widths (n, 2) each, rad.

        The default splits ``sigma_deg`` (the angle's 1-sigma) evenly over the two axes;
        no quantisation.
        """
        sig = np.radians(result.sigma_deg) * math.sqrt(0.5)
        return np.stack([sig, sig], axis=-1), np.zeros((len(result), 2))

    def resolve(self, raw: np.ndarray, prediction: Prediction, cfg: Any) -> Resolved:
        """Decode one rejected raw sample against ``prediction``; the default cannot."""
        return UNRESOLVED


def track_model(kind: SensorKind) -> TrackModel:
    """Return ``kind``'s :class:`TrackModel`: ``TRACK`` of its ``track`` module, or the default.

    The module sits in the kind's folder: the package of its descriptor's class, else
    ``sun_sensor_ros.core.<kind.name>`` (a descriptor class defined in a shared module).
    """
    package = type(kind).__module__.rpartition('.')[0]
    names = ([f'{package}.track'] if package else []) + [f'sun_sensor_ros.core.{kind.name}.track']
    for name in names:
        try:
            found = find_spec(name) is not None
        except ModuleNotFoundError:  # the parent package does not exist
            found = False
        if found:
            return import_module(name).TRACK
    return TrackModel()
