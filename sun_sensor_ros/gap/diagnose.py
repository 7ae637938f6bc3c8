# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Sim-to-real gap diagnosis: where the gap lies, which effect causes it, how far it shrinks.

:func:`diagnose` runs the method of issue 5 on one measurement set:

1. simulate the truth directions with the nominal model of the parameter file and compare
   in raw space and in decoded-angle space (the nominal, as-is, and the *baseline*: nominal
   with the nuisance parameters - source intensity, noise - estimated from the data);
2. localise the baseline gap (:mod:`sun_sensor_ros.gap.regions`);
3. for every catalogue effect (the kind's gap part's :meth:`effects`), fit its parameters and
   the nuisances on the training part, score it on the held-out part (raw and angle RMS
   before / after, percent reduction, a paired t statistic of the per-sample losses), rank
   by a held-out score with a parameter-count penalty, then select combinations greedily;
4. decide: the gap is significant when the baseline residual exceeds the noise level
   (goodness-of-fit z) or an effect lowers the held-out loss significantly: a paired t
   *and* an effect size (it removes at least ``MIN_SHRINK`` of the held-out gap);
5. check the model class (:mod:`sun_sensor_ros.gap.classes`): can the nominal class with
   the selected effects describe the data at all, and if not, which class fits best.

The result is a JSON-friendly dict (see :mod:`sun_sensor_ros.gap.report`).
"""

from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from sun_sensor_ros.core.effects import Effect, pick_effects
from sun_sensor_ros.core.errors import CalibrationError, MeasurementSetError
from sun_sensor_ros.core.measurements import MeasurementSet
from sun_sensor_ros.core.parts import GAP, part
from sun_sensor_ros.core.reference import reference_sigma_rad
from sun_sensor_ros.core.registry import get_kind
from sun_sensor_ros.gap.classes import (alternative_classes, fit_class, MAX_LOSS_RATIO,
                                        MAX_UNEXPLAINED, model_class_check)
from sun_sensor_ros.gap.fitting import fit_combination, FitResult, make_split
from sun_sensor_ros.gap.regions import localise
from sun_sensor_ros.gap.significance import (effect_significance, GAIN_SIGNIFICANT,
                                             heldout_significance, MIN_SHRINK, paired_t,
                                             score, T_SIGNIFICANT, Z_GOF)

__all__ = [
    'MIN_SAMPLES',
    'diagnose',
    'evaluate',
    'make_model',
]

#: Fewest samples a diagnosis accepts.
MIN_SAMPLES = 50


def make_model(ms: MeasurementSet, values: Mapping[str, Any]) -> Any:
    """Build the kind's gap model of ``ms`` from resolved parameter ``values``."""
    return part(get_kind(ms.sensor), GAP).gap_model(ms, values)


def _check_input(ms: MeasurementSet) -> None:
    if len(ms) < MIN_SAMPLES:
        raise MeasurementSetError(f'too few samples: {len(ms)}, the diagnosis needs at least '
                                  f'{MIN_SAMPLES}')
    ang = ms.angles_deg()
    if float(np.max(np.ptp(ang, axis=0))) < 0.1:
        raise CalibrationError('coverage: all samples lie within 0.1 deg of one direction; '
                               'the gap cannot be localised or attributed (sweep the angles)')
    reference_sigma_rad(ms)        # a bad sun_sigma_deg is named before any fit


#: How a gap model weighs a stated reference error unless it says (``reference_method``).
REFERENCE_WHITENED = ('errors in variables: each residual is whitened by the noise plus the '
                      'reference error carried through the nominal model')


def _reference(ms: MeasurementSet, model: Any) -> Dict[str, Any]:
    """Return how the references were taken: truth, or with a stated error (weighed?)."""
    s = reference_sigma_rad(ms)
    if s is None:
        return {'stated': False, 'weighed': False}
    weighed = getattr(model, 'sigma_ref_rad', None) is not None
    note = (getattr(model, 'reference_method', REFERENCE_WHITENED) if weighed else
            f'the {ms.sensor} gap model does not weigh reference errors yet: they count as '
            'part of the gap')
    return {'stated': True, 'sigma_deg_median': float(np.degrees(np.median(s))), 'note': note,
            'sigma_deg_max': float(np.degrees(np.max(s))), 'weighed': bool(weighed)}


def _rms(a: np.ndarray) -> float:
    a = np.asarray(a, dtype=np.float64)
    a = a[np.isfinite(a)]
    return float(np.sqrt(np.mean(a * a))) if a.size else float('nan')


def _reduction(before: float, after: float) -> float:
    if not (np.isfinite(before) and np.isfinite(after)) or before <= 0:
        return float('nan')
    return 100.0 * (before - after) / before


def evaluate(model: Any, params: Any, nu: np.ndarray, idx: np.ndarray) -> Dict[str, Any]:
    """Held-out metrics of one parameter set on samples ``idx``.

    Returns 'loss' (n,) per-sample loss, 'raw_rms' (model's raw unit), 'raw_rms_per_channel',
    'angle_rms_deg' (decoded measured vs decoded simulated, over samples valid in both),
    'valid_agreement' (fraction of samples whose validity agrees).
    """
    loss = model.sample_loss(params, nu, idx)
    rr = model.raw_residual(params, idx)
    ang = model.angle_residual(params, idx)
    return {
        'loss': loss,
        'raw_rms': _rms(rr),
        'raw_rms_per_channel': [_rms(rr[:, c]) for c in range(rr.shape[1])]
        if rr.ndim == 2 else [],
        'angle_rms_deg': _rms(ang['err_deg']),
        'valid_agreement': float(np.mean(ang['valid_meas'] == ang['valid_sim'])),
    }


def _baseline(model: Any, fit_idx: np.ndarray, continuations: int = 3) -> FitResult:
    """Fit the nominal model's nuisances; continue a fit that spent its budget unconverged.

    With many nuisances (a truthless set's suns and bias) the budget can end before the
    optimum, and every effect's fit would then be credited with finishing it.
    """
    fit = fit_combination(model, [], fit_idx)
    for _ in range(continuations):
        if fit.success:
            break
        more = fit_combination(model, [], fit_idx, nu_start=fit.nuisance)
        if more.train_cost >= fit.train_cost:
            break
        fit = more
    return fit


def _entry(fit: FitResult, ev: Dict[str, Any], base_ev: Dict[str, Any], n_total: int,
           model: Any, excess: float) -> Dict[str, Any]:
    t, gain, _ = heldout_significance(base_ev['loss'], ev['loss'])
    _, shrink, sig = effect_significance(base_ev['loss'], ev['loss'], excess)
    return {
        'name': '+'.join(fit.names),
        'effects': fit.names,
        'params': fit.described(),
        'at_bound': sorted({n for names in fit.at_bound().values() for n in names}),
        'n_params': int(fit.n_free),
        'nuisance': {n: float(v) for n, v in zip(model.nuisance_names, fit.nuisance)},
        'fit_success': bool(fit.success),
        'heldout': {
            'raw_rms_before': base_ev['raw_rms'], 'raw_rms_after': ev['raw_rms'],
            'raw_reduction_pct': _reduction(base_ev['raw_rms'], ev['raw_rms']),
            'angle_rms_before_deg': base_ev['angle_rms_deg'],
            'angle_rms_after_deg': ev['angle_rms_deg'],
            'angle_reduction_pct': _reduction(base_ev['angle_rms_deg'], ev['angle_rms_deg']),
            'loss_before': float(np.mean(base_ev['loss'])),
            'loss_after': float(np.mean(ev['loss'])),
            'loss_t': t,
            'loss_gain': gain,
            'gap_shrink_pct': 100.0 * shrink,
        },
        'significant': sig,
        'score': score(ev['loss'], n_total, fit.n_free),
    }


def _gof(model: Any, fit: FitResult, idx: np.ndarray, loss: np.ndarray) -> Dict[str, float]:
    """Test the goodness of fit on held-out samples: is the residual at the noise level.

    ``z = (sum loss - sum E) / sqrt(sum Var + (sum E)^2 r)`` with E, Var the per-sample
    expectation and variance of the loss if the model were true, and r the relative
    variance of the noise estimate (quadrant: the noise comes from the data itself, by
    nearest-neighbour differences, and its own uncertainty widens the null distribution).
    """
    e, v = model.expected_loss_stats(fit.params, fit.nuisance, idx)
    se = float(np.sum(e))
    var = float(np.sum(v)) + se * se * float(getattr(model, 'noise_rel_var', 0.0))
    ratio = float(np.sum(loss) / se) if se > 0 else float('nan')
    z = float((np.sum(loss) - se) / np.sqrt(var)) if var > 0 else 0.0
    return {'loss_ratio': ratio, 'z': z, 'n': int(len(idx))}


def _progress(total: int, enabled: bool) -> Any:
    from tqdm import tqdm
    return tqdm(total=total, desc='fitting effects', unit='fit', disable=not enabled,
                leave=False)


def diagnose(ms: MeasurementSet, values: Mapping[str, Any], split: str = 'random',
             seed: int = 0, test_fraction: float = 0.3,
             effect_names: Optional[Sequence[str]] = None, max_combination: int = 3,
             progress: bool = False, localise_gap: bool = True,
             on_fit: Optional[Callable[[str], None]] = None,
             rates_frame: str = 'sensor') -> Dict[str, Any]:
    """Diagnose the sim-to-real gap of measurement set ``ms`` against its nominal model.

    ``values``: resolved parameters (full dotted names) of the sensor, as the node gets
    them. ``split``: 'random', 'fov' or 'time'. Returns the report dict; the internal fit
    objects are kept under the private key ``'_fits'`` (dropped by the JSON writer).
    Raises MeasurementSetError / CalibrationError for unusable input. A truthless set (body
    rates, no reference sun vectors) is diagnosed with the sun direction and the gyro bias
    as nuisances (:mod:`sun_sensor_ros.gap.truthless`); effects those absorb are left out.
    ``rates_frame`` is the frame of its rates (:data:`sun_sensor_ros.core.rates.RATES_FRAMES`).
    """
    truthless = None
    if ms.truthless:
        from sun_sensor_ros.gap.truthless import truthless_model
        truthless = model = truthless_model(ms, values, rates_frame)
        ms = model.ms               # the set with the start estimate of its sun vectors
        _check_input(ms)
    else:
        _check_input(ms)
        model = make_model(ms, values)
    catalogue = part(get_kind(ms.sensor), GAP).effects()
    effects: List[Effect] = pick_effects(
        catalogue, catalogue if effect_names is None else effect_names, ms.sensor)
    train, test = make_split(split, ms.t, ms.angles_deg(), seed, test_fraction)
    rng = np.random.default_rng(seed + 1)
    cap_test = model.eval_subsample
    n_test_all = len(test)
    if len(test) > cap_test:   # held-out scoring of the costly array model on a subsample
        test = np.sort(rng.choice(test, size=cap_test, replace=False))
    cap = model.fit_subsample
    fit_idx = np.sort(rng.choice(train, size=cap, replace=False)) if len(train) > cap \
        else train
    n_total = len(ms)

    n_greedy = sum(max(len(effects) - k, 0) for k in range(1, max(max_combination, 1)))
    bar = _progress(len(effects) + 1 + n_greedy, progress)
    nominal_ev = evaluate(model, model.base, np.zeros(len(model.nuisance_names)), test)
    base_fit = _baseline(model, fit_idx)
    if truthless is not None:
        truthless.start_at(base_fit.nuisance)
        hidden = truthless.unobservable(effects, base_fit, fit_idx)
        effects = [e for e in effects if e.name not in hidden]
    base_ev = evaluate(model, base_fit.params, base_fit.nuisance, test)
    bar.update(1)
    gof = _gof(model, base_fit, test, base_ev['loss'])
    e0, _ = model.expected_loss_stats(base_fit.params, base_fit.nuisance, test)
    excess = float(np.sum(base_ev['loss']) - np.sum(e0))

    fits: Dict[str, FitResult] = {}
    entries: List[Dict[str, Any]] = []
    for eff in effects:
        if on_fit:
            on_fit(eff.name)
        fit = fit_combination(model, [eff], fit_idx)
        if fit.absent():
            fit = fit.as_baseline(base_fit)
        ev = evaluate(model, fit.params, fit.nuisance, test)
        fits[eff.name] = fit
        e = _entry(fit, ev, base_ev, n_total, model, excess)
        e['_loss'] = ev['loss']
        entries.append(e)
        bar.update(1)
    base_score = score(base_ev['loss'], n_total, 0)
    entries.sort(key=lambda e: e['score'])
    for r, e in enumerate(entries):
        e['rank'] = r + 1
        e['score_gain'] = base_score - e['score']
    _mark_equivalents(entries, base_ev['loss'])

    # Greedy combination: add the effect that lowers the held-out score most, while the
    # addition is itself significant on the held-out samples.
    selected: List[Effect] = []
    sel_fit: Optional[FitResult] = None
    sel_ev = base_ev
    sel_entry: Optional[Dict[str, Any]] = None
    steps: List[Dict[str, Any]] = []
    if entries and entries[0]['significant']:
        first = entries[0]
        selected = [catalogue[first['effects'][0]]]
        sel_fit = fits[first['name']]
        sel_ev = {'loss': first['_loss'], **dict(first['heldout'])}
        sel_entry = first
        steps.append({'added': first['name'], 'loss_t': first['heldout']['loss_t'],
                      'score': first['score']})
        # Every other effect is a candidate, also one not significant on its own: a
        # dominant effect can hide a second one until it is modelled (a dead pixel under a
        # displaced mask, a threshold offset under a height error).
        pool = [e['name'] for e in entries[1:]]
        while len(selected) < max_combination and pool:
            best = None
            for name in pool:
                combo = selected + [catalogue[name]]
                warm = {e.name: t for e, t in zip(sel_fit.effects, sel_fit.thetas)}
                fit = fit_combination(model, combo, fit_idx, warm=warm)
                bar.update(1)
                if fit.absent():
                    continue            # adds nothing (see FitResult.as_baseline)
                ev = evaluate(model, fit.params, fit.nuisance, test)
                ent = _entry(fit, ev, base_ev, n_total, model, excess)
                t_add, _, sig_add = effect_significance(sel_ev['loss'], ev['loss'], excess)
                if best is None or ent['score'] < best[2]['score']:
                    best = (name, fit, ent, ev, t_add, sig_add)
            if best is None:
                break
            name, fit, ent, ev, t_add, sig_add = best
            if not sig_add or ent['score'] >= sel_entry['score']:
                break
            selected.append(catalogue[name])
            sel_fit, sel_ev, sel_entry = fit, ev, ent
            steps.append({'added': name, 'loss_t': t_add, 'score': ent['score']})
            pool.remove(name)
        if len(selected) > 1:
            selected, sel_fit, sel_ev, sel_entry = _prune(
                model, selected, sel_fit, sel_ev, sel_entry, fit_idx, test, base_ev, n_total,
                steps, excess)
    bar.close()

    z_gof = float(getattr(model, 'z_gof', Z_GOF))
    significant = bool((entries and entries[0]['significant']) or gof['z'] > z_gof)
    final_ev = evaluate(model, sel_fit.params, sel_fit.nuisance, test) if sel_fit else base_ev
    unexplained = _unexplained(model, base_fit, base_ev, sel_fit, final_ev, test) \
        if significant else 0.0
    gof_final = _gof(model, sel_fit, test, final_ev['loss']) if sel_fit else gof
    z_final = gof_final['z']
    alternatives = [fit_class(model, c, fit_idx, test) for c in alternative_classes(model)] \
        if significant else []
    check = model_class_check(
        model, significant, unexplained, z_final, gof_final['loss_ratio'], z_gof, sel_fit,
        base_fit, alternatives,
        final_ev['loss'], lambda a, b: effect_significance(a, b, excess)[2])
    if not significant:
        verdict = 'no significant gap'
        unexplained = 0.0
    elif not check['model_class_ok']:
        verdict = f'the {ms.sensor} model class does not describe the data' + (
            f" (best fitting class: {check['model_class_best']})"
            if check['model_class_best'] != ms.sensor else '')
    elif not selected:
        verdict = 'gap not explained by the catalogue'
    else:
        verdict = 'gap explained by ' + ' + '.join(e.name for e in selected)
        if unexplained > 0.5:
            verdict = 'gap partly explained by ' + ' + '.join(e.name for e in selected)

    report: Dict[str, Any] = {
        'sensor': ms.sensor,
        'n_samples': n_total,
        'split': {'kind': split, 'seed': int(seed), 'test_fraction': float(test_fraction),
                  'n_train': int(len(train)), 'n_test': int(len(test)),
                  'n_held_out': int(n_test_all),
                  'n_fit': int(len(fit_idx))},
        'raw_unit': model.raw_unit,
        'decoding': getattr(model, 'decoding', 'decoded sample by sample'),
        'noise': model.noise_summary(),
        'reference': _reference(ms, model),
        'nominal': _metrics(nominal_ev),
        'baseline': {**_metrics(base_ev),
                     'nuisance': {n: float(v) for n, v in
                                  zip(model.nuisance_names, base_fit.nuisance)},
                     'goodness_of_fit': gof},
        'effects': [{k: v for k, v in e.items() if not k.startswith('_')} for e in entries],
        'selected': {
            'effects': [e.name for e in selected],
            'params': sel_fit.described() if sel_fit else {},
            'at_bound': sel_fit.at_bound() if sel_fit else {},
            'goodness_of_fit_z': float(z_final),
            'loss_ratio': float(gof_final['loss_ratio']),
            'steps': steps,
            'heldout': _metrics(final_ev),
            'raw_reduction_pct': _reduction(base_ev['raw_rms'], final_ev['raw_rms']),
            'angle_reduction_pct': _reduction(base_ev['angle_rms_deg'],
                                              final_ev['angle_rms_deg']),
        },
        'unexplained_fraction': float(unexplained),
        'significant_gap': significant,
        'model_class_ok': bool(check['model_class_ok']),
        'model_class_reason': check['model_class_reason'],
        'model_class_best': check['model_class_best'],
        'model_classes': check['model_classes'],
        'verdict': verdict,
        'thresholds': {'t_significant': T_SIGNIFICANT, 'gain_significant': GAIN_SIGNIFICANT,
                       'z_gof': z_gof, 'min_gap_shrink': MIN_SHRINK,
                       'max_unexplained': MAX_UNEXPLAINED, 'max_loss_ratio': MAX_LOSS_RATIO},
    }
    if truthless is not None:
        report['truthless'] = truthless.summary()
    if localise_gap:
        report['where'] = _where(model, base_fit, sel_fit)
    report['_fits'] = {'baseline': base_fit, 'selected': sel_fit, 'single': fits,
                       'model': model, 'train': train, 'test': test,
                       'baseline_loss': base_ev['loss']}
    return report


def _prune(model: Any, selected: List[Effect], sel_fit: FitResult, sel_ev: Dict[str, Any],
           sel_entry: Dict[str, Any], fit_idx: np.ndarray, test: np.ndarray,
           base_ev: Dict[str, Any], n_total: int, steps: List[Dict[str, Any]],
           excess: float) -> Tuple:
    """Drop later additions the held-out data does not need (backward elimination).

    An effect added late can win only because fitting it refined the earlier ones (the
    array's geometry fits are coarse). Each addition after the first is removed in turn,
    the rest refitted from the combination's values, and kept only when its removal makes
    the held-out loss significantly worse; removals are recorded in ``steps``.
    """
    changed = True
    while changed and len(selected) > 1:
        changed = False
        warm = {e.name: t for e, t in zip(sel_fit.effects, sel_fit.thetas)}
        for eff in selected[1:][::-1]:
            rest = [e for e in selected if e is not eff]
            fit = fit_combination(model, rest, fit_idx, warm=warm)
            ev = evaluate(model, fit.params, fit.nuisance, test)
            t_keep, _, needed = effect_significance(ev['loss'], sel_ev['loss'], excess)
            if not needed:
                selected = rest
                sel_fit, sel_ev = fit, ev
                sel_entry = _entry(fit, ev, base_ev, n_total, model, excess)
                steps.append({'removed': eff.name, 'loss_t': t_keep,
                              'score': sel_entry['score']})
                changed = True
                break
    return selected, sel_fit, sel_ev, sel_entry


def _mark_equivalents(entries: List[Dict[str, Any]], base_loss: np.ndarray) -> None:
    """List, for each significant effect, the others the held-out data cannot tell apart.

    Two effects are observationally equivalent here when their held-out losses differ by
    less than 2 % of the improvement they bring and the per-sample difference is not
    significant (|t| < 3): for example two effects that shift every edge of a 1-bit readout
    in the same way over the sampled directions.
    """
    total0 = float(np.sum(base_loss))
    for e in entries:
        e['equivalent_to'] = []
        if not e['significant']:
            continue
        gain = total0 - float(np.sum(e['_loss']))
        for o in entries:
            if o is e or not o['significant']:
                continue
            diff = abs(float(np.sum(o['_loss'])) - float(np.sum(e['_loss'])))
            if diff < 0.02 * max(gain, 1e-12) and abs(paired_t(e['_loss'], o['_loss'])) < 3.0:
                e['equivalent_to'].append(o['name'])


def _metrics(ev: Mapping[str, Any]) -> Dict[str, Any]:
    return {'raw_rms': ev['raw_rms'], 'raw_rms_per_channel': ev['raw_rms_per_channel'],
            'angle_rms_deg': ev['angle_rms_deg'], 'valid_agreement': ev['valid_agreement'],
            'loss_mean': float(np.mean(ev['loss']))}


def _unexplained(model: Any, base_fit: FitResult, base_ev: Mapping[str, Any],
                 sel_fit: Optional[FitResult], final_ev: Mapping[str, Any],
                 idx: np.ndarray) -> float:
    """Fraction of the baseline's excess held-out loss (over its noise expectation) left."""
    e0, _ = model.expected_loss_stats(base_fit.params, base_fit.nuisance, idx)
    b = float(np.mean(base_ev['loss']) - np.mean(e0))
    if sel_fit is None:
        return 1.0 if b > 0 else 0.0
    e1, _ = model.expected_loss_stats(sel_fit.params, sel_fit.nuisance, idx)
    f = float(np.mean(final_ev['loss']) - np.mean(e1))
    if b <= 0:
        return 0.0
    return float(np.clip(f / b, 0.0, 1.0))


def _where(model: Any, base_fit: FitResult, sel_fit: Optional[FitResult]) -> Dict[str, Any]:
    idx = np.arange(model.n_samples)
    power, expected, per_ch, ch_exp = model.gap_power(base_fit.params, base_fit.nuisance, idx)
    ms = model.ms
    out = localise(model.angles_deg, power, expected, ms.t, model.signal_level(), ms.extra,
                   per_ch, model.channel_names(), ch_exp)
    if sel_fit is not None:
        p2, e2, _, _ = model.gap_power(sel_fit.params, sel_fit.nuisance, idx)
        after = localise(model.angles_deg, p2, e2, ms.t, model.signal_level(), {}, None)
        out['fov_map_after'] = after['fov_map']
    return out
