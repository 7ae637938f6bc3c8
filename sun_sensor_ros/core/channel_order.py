# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Which raw column is which model channel, read from a measurement set (ROS-free).

A lab wires its channels in its own order, and a sensor mounted rotated by 90 deg steps or
mirrored permutes them too (for a symmetric sensor the two cannot be told apart, and the
decoder needs only the permutation: ``signal.channel_map``). Each channel's share of the
total light, ``L_k / sum L``, moves with the sun direction in a way the model predicts for
its position; the permutation whose raw columns move as the model's channels do is the
wiring. Shares do not see the lamp's intensity or a common gain, so a nominal model is
enough to read the order.
"""

import itertools
from typing import Optional, Sequence, Tuple

import numpy as np

__all__ = ['ORDER_MARGIN', 'channel_order', 'in_model_order']

#: The order is settled when its mean correlation beats the next permutation's by this.
ORDER_MARGIN = 0.05


def _shares(light: np.ndarray) -> np.ndarray:
    total = light.sum(axis=1, keepdims=True)
    with np.errstate(divide='ignore', invalid='ignore'):
        f = light / total
    return f


def _corr(a: np.ndarray, b: np.ndarray) -> float:
    """Return the correlation of two series (0 where either is constant)."""
    a = a - a.mean()
    b = b - b.mean()
    den = float(np.sqrt(np.dot(a, a) * np.dot(b, b)))
    return float(np.dot(a, b) / den) if den > 0.0 else 0.0


def channel_order(light: np.ndarray, nominal: np.ndarray
                  ) -> Tuple[Optional[Tuple[int, ...]], str]:
    """Return (channel map or None, how) matching raw columns to model channels.

    ``light`` (N, C): the light of each raw column (reference removed, polarity applied);
    ``nominal`` (N, C): the model's light of each model channel for the same suns. The map
    ``m`` says that model channel ``k`` reads raw column ``m[k]`` (as
    ``signal.channel_map``). None when the data do not tell the best permutation from the
    next by :data:`ORDER_MARGIN` (a sweep along one axis cannot tell the channels on
    either side of it apart), or when too few samples have light.
    """
    x = np.asarray(light, dtype=np.float64)
    y = np.asarray(nominal, dtype=np.float64)
    ok = np.all(np.isfinite(x), axis=1) & np.all(np.isfinite(y), axis=1) \
        & (x.sum(axis=1) > 0.0) & (y.sum(axis=1) > 0.0)
    if int(ok.sum()) < 10:
        return None, f'channel order not read: {int(ok.sum())} samples with light'
    fx, fy = _shares(x[ok]), _shares(y[ok])
    c = x.shape[1]
    corr = np.array([[_corr(fy[:, k], fx[:, j]) for j in range(c)] for k in range(c)])
    scored = sorted(((float(np.mean([corr[k, m[k]] for k in range(c)])), m)
                    for m in itertools.permutations(range(c))), reverse=True)
    (best, order), (second, _) = scored[0], scored[1]
    if best - second < ORDER_MARGIN:
        return None, (f'channel order not settled by the data (best {best:.3f} against '
                      f'{second:.3f} of the next permutation)')
    return tuple(int(i) for i in order), (
        f"channel order {list(order)} read from how each channel's share of the light "
        f'moves with the sun (mean correlation {best:.3f} with the model, next '
        f'permutation {second:.3f})')


def in_model_order(values: Sequence, order: Sequence[int]) -> list:
    """Return per-raw-column ``values`` rearranged into model order by ``order``."""
    return [values[i] for i in order]
