# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Model classes: parametric descriptions of a sensor's raw samples as a function of the sun.

The gap diagnosis asks whether the *nominal* model class (the kind's simulator plus its
catalogue of effects) can describe a measurement set at all. When it cannot (a large
unexplained fraction, parameters at their bounds), it fits the other classes that describe
raw samples of the same shape and names the one that fits the held-out samples best.

A :class:`ModelClass` is such a description, free of any parameter file: its parameters
(:class:`~sun_sensor_ros.core.effects.EffectParam`: bounds, scales, periodic angles), data-
driven start values, the prediction of raw samples ``(n, *sample_shape)`` for sun vectors
``(n, 3)`` and a sampler of plausible parameters (the validation simulates data from a class
other than the nominal one). Classes come from two places, both listed by
:func:`sun_sensor_ros.core.registry.model_classes`: a kind's own physics
(its gap part's ``model_classes``) and classes of parts without a kind of their own, one
registry line each (for example :mod:`sun_sensor_ros.core.cosine_diodes`).
"""

from abc import ABC, abstractmethod
from typing import Any, Callable, Dict, List, Optional, Tuple

import numpy as np

from sun_sensor_ros.core.effects import EffectParam

__all__ = ['ModelClass']


class ModelClass(ABC):
    """A parametric model of raw samples of one shape (see the module docstring)."""

    #: Registry key, named in reports.
    name: str = ''
    #: One-line description.
    title: str = ''
    #: Shape of one raw sample, e.g. (4,) for four channels.
    sample_shape: Tuple[int, ...] = ()
    #: The kind whose physics this is ('' for a class without a kind).
    kind: str = ''

    @property
    @abstractmethod
    def params(self) -> Tuple[EffectParam, ...]:
        """Return the parameters (bounds, scales; ``period`` for angles on a circle)."""

    @abstractmethod
    def predict(self, theta: np.ndarray, sun: np.ndarray) -> np.ndarray:
        """Return noise-free raw samples ``(n, *sample_shape)`` for sun vectors (n, 3)."""

    @abstractmethod
    def starts(self, sun: np.ndarray, raw: np.ndarray) -> List[np.ndarray]:
        """Return start vectors (P,) for a fit to raw samples of sun vectors, best first."""

    @abstractmethod
    def sample(self, rng: np.random.Generator, sun: np.ndarray, peak: float) -> np.ndarray:
        """Draw plausible parameters (P,) whose largest signal over ``sun`` is near ``peak``."""

    # -- shared helpers ---------------------------------------------------------------

    @property
    def param_names(self) -> List[str]:
        """Return the parameter names."""
        return [p.name for p in self.params]

    def bounds(self) -> Tuple[np.ndarray, np.ndarray]:
        """Return the parameters' lower and upper bounds, each (P,)."""
        return (np.array([p.lower for p in self.params], dtype=np.float64),
                np.array([p.upper for p in self.params], dtype=np.float64))

    def scale(self) -> np.ndarray:
        """Return the typical magnitudes (P,) of the parameters."""
        return np.array([p.scale for p in self.params], dtype=np.float64)

    def wrap(self, theta: np.ndarray) -> np.ndarray:
        """Return ``theta`` with its periodic parameters wrapped."""
        return np.array([p.wrap(v) for p, v in zip(self.params, theta)], dtype=np.float64)

    def at_bound(self, theta: np.ndarray) -> List[str]:
        """Return the names of the parameters of ``theta`` that ended at a bound."""
        return [p.name for p, v in zip(self.params, np.asarray(theta, dtype=np.float64))
                if p.at_bound(float(v))]

    def fit(self, sun: np.ndarray, raw: np.ndarray,
            whitened: Callable[[np.ndarray], np.ndarray], max_nfev: int
            ) -> Optional[np.ndarray]:
        """Fit the class to raw samples of sun vectors (n, 3); return theta (P,) or None.

        Bounded least squares of ``whitened(prediction)`` (the residuals in units of the
        noise, any shape; non-finite ones count as 1e3) from each of the first three
        :meth:`starts`; the best is returned wrapped, None when every start failed.
        """
        from scipy.optimize import least_squares   # (the tools' dependency, not the node's)
        lo, hi = self.bounds()

        def fun(th: np.ndarray) -> np.ndarray:
            r = np.ravel(whitened(self.predict(th, sun)))
            return np.where(np.isfinite(r), r, 1e3)
        best = None
        for start in self.starts(sun, raw)[:3]:
            try:
                sol = least_squares(fun, np.clip(start, lo, hi), bounds=(lo, hi),
                                    x_scale='jac', method='trf', max_nfev=max_nfev)
            except (ValueError, np.linalg.LinAlgError):
                continue
            if best is None or sol.cost < best.cost:
                best = sol
        return None if best is None else self.wrap(best.x)

    def describe(self, theta: np.ndarray) -> Dict[str, Any]:
        """Return the parameter values as a JSON-friendly dict."""
        return {p.name: float(v) for p, v in zip(self.params, self.wrap(theta))}
