# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Can the nominal model class describe the data at all? The check and its alternatives.

A catalogue effect is a change *within* the nominal class (the kind's simulator). Real
sensors are sometimes of another class altogether (tilted diodes instead of a pinhole, a
position-sensitive detector instead of a quadrant): then every effect explains a little,
parameters run to their bounds and the diagnosis must say that the class is wrong instead
of naming the effect that happened to explain most. :func:`model_class_check` decides:

* the class is **not** ok when, after the best combination of effects, a large part of the
  held-out gap is left (``unexplained > MAX_UNEXPLAINED`` while the remaining residual is
  itself above the noise, goodness-of-fit ``z > z_gof``); when the held-out loss after
  that combination stays more than :data:`MAX_LOSS_RATIO` times what the noise alone
  gives (a Gaussian residual twice the noise estimated from the data: three quarters of
  it is structure the class with its effects does not model, however much of the gap the
  effects explained; ``z > z_gof`` too, so a small set does not trip it); when a selected
  effect's
  parameter or a hard nuisance (not a prior) ended at its bound; or when another
  registered model class of the same sample shape
  (:func:`sun_sensor_ros.core.registry.model_classes`) describes the held-out samples
  significantly better than the nominal class with its selected effects;
* then the report names the class that fits best (the lowest held-out loss among the
  nominal one and the alternatives), with every candidate's held-out figures, and what it
  takes to calibrate data of that class (:func:`class_advice`).

Alternatives are fitted by least squares on the training samples with the gap model's own
noise weighting (``raw_whitened``) and scored with its loss (``raw_loss``), so their
held-out losses are comparable with the nominal class's; a gap model without those (the
array's 1-bit likelihood) has no alternatives.
"""

from typing import Any, Dict, List, Optional, Sequence

import numpy as np

from sun_sensor_ros.core.model_class import ModelClass
from sun_sensor_ros.core.registry import model_classes

__all__ = ['MAX_LOSS_RATIO', 'MAX_UNEXPLAINED', 'alternative_classes', 'class_advice',
           'fit_class', 'model_class_check']

#: Fraction of the held-out gap left after the best combination beyond which the nominal
#: class does not describe the data.
MAX_UNEXPLAINED = 0.5
#: Held-out loss over its noise-only expectation beyond which the class does not describe
#: the data (module docstring).
MAX_LOSS_RATIO = 4.0


def class_advice(best: str, nominal: str, kind: str) -> str:
    """Return what it takes to calibrate data whose best class is ``best``.

    ``kind``: the kind whose physics ``best`` is ('' for a class without a kind);
    ``nominal``: the kind diagnosed.
    """
    if kind and kind != nominal:
        return (f'calibrate it as that kind (sun_sensor_calibrate fit --sensor {kind}), or '
                'let the default fit choose among the classes')
    return (f"no kind of the package decodes {best} by its physics: the default fit's "
            'geometry-free regression (sun_sensor_calibrate fit --model regression) decodes '
            'it within its calibrated field')


def alternative_classes(model: Any) -> List[ModelClass]:
    """Return the registered classes of the model's sample shape, other than its own kind."""
    if not (hasattr(model, 'raw_whitened') and hasattr(model, 'raw_loss')):
        return []
    shape = tuple(model.ms.sample_shape)
    return [c for c in model_classes(shape) if c.kind != model.sensor]


def fit_class(model: Any, cls: ModelClass, fit_idx: np.ndarray, test: np.ndarray
              ) -> Dict[str, Any]:
    """Fit class ``cls`` on samples ``fit_idx`` and score it on ``test`` (held out).

    Returns a report entry: name, title, fitted params, ``at_bound``, held-out
    ``loss_mean`` and ``raw_rms``; the per-sample held-out loss under ``_loss``.
    """
    sun = np.asarray(model.sun, dtype=np.float64)
    raw = np.asarray(model.ms.raw, dtype=np.float64)
    theta = cls.fit(sun[fit_idx], raw[fit_idx],
                    lambda pred: model.raw_whitened(pred, fit_idx), 200)
    if theta is None:
        theta = cls.wrap(cls.starts(sun, raw)[0])
    pred = cls.predict(theta, sun[test])
    loss = model.raw_loss(pred, test)
    res = raw[test] - pred
    return {'name': cls.name, 'title': cls.title, 'kind': cls.kind,
            'params': cls.describe(theta),
            'at_bound': cls.at_bound(theta),
            'heldout': {'loss_mean': float(np.mean(loss)),
                        'raw_rms': float(np.sqrt(np.mean(res * res)))},
            '_loss': loss}


def _nuisance_at_bound(model: Any, fit: Any) -> List[str]:
    """Names of the hard (not prior) nuisances of ``fit`` that ended at a bound."""
    lo, hi = model.nuisance_bounds()
    priors = set(getattr(model, 'nuisance_priors', ()))
    out = []
    for name, v, a, b in zip(model.nuisance_names, fit.nuisance, lo, hi):
        tol = 1e-3 * (b - a)
        if name not in priors and (abs(v - a) <= tol or abs(v - b) <= tol):
            out.append(name)
    return out


def model_class_check(model: Any, significant: bool, unexplained: float, z_final: float,
                      loss_ratio: float, z_gof: float, sel_fit: Optional[Any], base_fit: Any,
                      alternatives: Sequence[Dict[str, Any]], sel_loss: np.ndarray,
                      better: Any) -> Dict[str, Any]:
    """Decide whether the nominal class describes the data (see the module docstring).

    ``z_final``, ``loss_ratio``: held-out goodness of fit of the selected model (its z and
    its loss over the noise-only expectation); ``alternatives``: entries of
    :func:`fit_class`; ``sel_loss``: the selected model's held-out losses; ``better(a, b)``
    returns True when losses ``b`` are significantly lower than ``a`` (the diagnosis's own
    test, effect size included). Returns ``model_class_ok``, ``model_class_reason``,
    ``model_class_best`` and the candidate table ``model_classes``.
    """
    own = f'the nominal {model.sensor} class'
    table = [{'name': model.sensor, 'title': own + ' with the selected effects',
              'heldout': {'loss_mean': float(np.mean(sel_loss))}, 'nominal': True}]
    table += [{k: v for k, v in a.items() if not k.startswith('_')} for a in alternatives]
    if not significant:
        return {'model_class_ok': True, 'model_class_best': model.sensor, 'model_classes': table,
                'model_class_reason': f'no significant gap: {own} describes the data to the '
                                      'noise level'}
    reasons = []
    if unexplained > MAX_UNEXPLAINED and z_final > z_gof:
        reasons.append(f'{100 * unexplained:.0f}% of the held-out gap is left after the best '
                       f'combination of effects (goodness of fit z = {z_final:.1f})')
    if loss_ratio > MAX_LOSS_RATIO and z_final > z_gof:
        reasons.append(f'the held-out residual after the best combination of effects is '
                       f'{loss_ratio:.3g}x the loss of the noise alone (at most '
                       f'{MAX_LOSS_RATIO:g}x for a class that describes the data; goodness '
                       f'of fit z = {z_final:.1f})')
    fits = [('selected', sel_fit)] if sel_fit is not None else []
    for label, fit in fits + [('baseline', base_fit)]:
        bounds = {k: v for k, v in fit.at_bound().items() if v}
        for eff, names in bounds.items():
            reasons.append(f"{eff}: {', '.join(names)} fitted at the bound of its range")
        hard = _nuisance_at_bound(model, fit)
        if hard:
            reasons.append(f"{label} nuisance {', '.join(hard)} at the bound of its range")
    for a in alternatives:
        if better(sel_loss, a['_loss']):
            reasons.append(f"class {a['name']} describes the held-out samples better (loss "
                           f"{a['heldout']['loss_mean']:.4g} against "
                           f'{float(np.mean(sel_loss)):.4g})')
    reasons = list(dict.fromkeys(reasons))
    best = min(table, key=lambda e: e['heldout']['loss_mean'])
    if not reasons:
        return {'model_class_ok': True, 'model_class_best': model.sensor, 'model_classes': table,
                'model_class_reason': f'{own} with the selected effects describes the data'}
    if best.get('nominal'):
        tail = ('no registered alternative class of this sample shape fits better' if
                alternatives else 'no alternative model class of this sample shape is '
                'registered')
    else:
        tail = (f"best fitting class: {best['name']} ({best['title']}): "
                + class_advice(best['name'], model.sensor, best.get('kind', '')))
    return {'model_class_ok': False, 'model_class_best': best['name'], 'model_classes': table,
            'model_class_reason': f'{own} does not describe the data: '
                                  + '; '.join(reasons) + f'; {tail}'}
