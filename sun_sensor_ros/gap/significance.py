# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Held-out significance rules of the gap diagnosis: paired t, gain, effect size, score.

Every decision of :func:`sun_sensor_ros.gap.diagnose.diagnose` on whether a model beats
another is one of these, on per-sample held-out losses (twice the negative
log-likelihood): an effect against the baseline, an addition against the selection, a
removal in the pruning, and (in :mod:`sun_sensor_ros.gap.validate`) the oracle's.
"""

from typing import Tuple

import numpy as np

__all__ = [
    'GAIN_SIGNIFICANT',
    'MIN_SHRINK',
    'T_SIGNIFICANT',
    'Z_GOF',
    'effect_significance',
    'gap_shrink',
    'heldout_significance',
    'paired_t',
    'score',
]

#: Paired t (held-out loss, baseline minus candidate) above which an effect is significant.
T_SIGNIFICANT = 4.0
#: Total held-out loss gain that, with t > 2, also makes an effect significant.
GAIN_SIGNIFICANT = 25.0
#: Goodness-of-fit z of the baseline above which the residual exceeds the noise level.
Z_GOF = 5.0
#: Effect size: the fewest of the held-out gap (the baseline's excess loss over its noise
#: expectation) an effect or an addition must remove to be significant.
MIN_SHRINK = 0.05


def paired_t(loss_a: np.ndarray, loss_b: np.ndarray) -> float:
    """One-sided paired t statistic that model b has a lower per-sample loss than model a."""
    d = np.asarray(loss_a, dtype=np.float64) - np.asarray(loss_b, dtype=np.float64)
    d = d[np.isfinite(d)]
    if d.size < 3:
        return 0.0
    sd = float(np.std(d, ddof=1))
    if sd <= 0.0:
        return 0.0 if float(np.mean(d)) <= 0 else float('inf')
    return float(np.mean(d) / (sd / np.sqrt(d.size)))


def score(loss_test: np.ndarray, n_total: int, n_free: int) -> float:
    """Return the held-out loss scaled to the whole set plus a per-parameter penalty.

    The penalty is BIC-like (log N per free parameter), so a 4-parameter effect must beat
    a 1-parameter one by more than overfitting noise.
    """
    return float(np.sum(loss_test) * n_total / max(len(loss_test), 1)
                 + n_free * np.log(max(n_total, 2)))


def heldout_significance(loss_before: np.ndarray, loss_after: np.ndarray
                         ) -> Tuple[float, float, bool]:
    """Held-out evidence that the second model is better: (t, total gain, significant).

    Significant when the paired t of the per-sample losses exceeds T_SIGNIFICANT, or when
    the total held-out gain (twice a log-likelihood ratio on unseen data) exceeds
    GAIN_SIGNIFICANT with t > 2: sparse effects (a few corrupted readouts) give a large
    gain on few samples, which a t statistic under-rates.
    """
    t = paired_t(loss_before, loss_after)
    gain = float(np.sum(loss_before) - np.sum(loss_after))
    return t, gain, bool(t > T_SIGNIFICANT or (gain > GAIN_SIGNIFICANT and t > 2.0))


def gap_shrink(loss_before: np.ndarray, loss_after: np.ndarray, excess: float) -> float:
    """Return the fraction (<= 1) of the held-out gap ``excess`` that the second model removes.

    ``excess`` is the baseline's summed held-out loss over its noise expectation; the
    denominator is never below the gain itself (an estimated excess can fall short of what
    an effect removes when the noise estimate is a little high).
    """
    gain = float(np.sum(loss_before) - np.sum(loss_after))
    return gain / max(float(excess), gain, 1e-12)


def effect_significance(loss_before: np.ndarray, loss_after: np.ndarray, excess: float
                        ) -> Tuple[float, float, bool]:
    """Return :func:`heldout_significance` with the effect size: (t, shrink, significant).

    Losses (n,) of the held-out samples before and after; significant needs the t test
    *and* a shrink of at least ``MIN_SHRINK`` of the held-out gap ``excess``.
    """
    t, _, sig = heldout_significance(loss_before, loss_after)
    shrink = gap_shrink(loss_before, loss_after, excess)
    return t, shrink, bool(sig and shrink >= MIN_SHRINK)
