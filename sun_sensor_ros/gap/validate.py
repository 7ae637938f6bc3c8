# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Validation of the gap diagnosis on data whose effect is withheld from the model.

Each run simulates a measurement set with the sensor's simulator, the nominal parameters of
its YAML, a random source intensity (a nuisance) and zero, one or two catalogue effects
with random, clearly visible parameters (:meth:`Effect.sample`), then runs
:func:`sun_sensor_ros.gap.diagnose.diagnose` with the *nominal* parameters only. It records
the top-ranked effect (or 'none' when the verdict is "no significant gap") and the held-out
raw-RMS reduction of the selected model beside the oracle's (the true simulator model,
true parameters, evaluated on the same held-out samples).

Runs from another model class (:func:`run_class_case`) simulate the set with a registered
alternative class of the same sample shape (:func:`sun_sensor_ros.core.registry.model_classes`,
random plausible parameters) and the nominal sensor's noise: the verdict must say that the
nominal class does not describe the data, and should name the true class as the best fit.
"""

import math
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from sun_sensor_ros.core.effects import apply_effects, Effect
from sun_sensor_ros.core.frames import angles_to_vector
from sun_sensor_ros.core.measurements import MeasurementSet
from sun_sensor_ros.core.model_class import ModelClass
from sun_sensor_ros.core.parts import GAP, MEASUREMENTS, part, SIMULATION
from sun_sensor_ros.core.reference import perturb_reference, with_reference_sigma
from sun_sensor_ros.core.registry import get_kind, model_classes
from sun_sensor_ros.gap.diagnose import diagnose, evaluate
from sun_sensor_ros.gap.significance import heldout_significance

__all__ = [
    'BARS',
    'default_values',
    'other_classes',
    'format_summary',
    'raster_directions',
    'run_case',
    'run_class_case',
    'simulate_class_case',
    'run_validation',
    'simulate_case',
]

#: Bars of issue 5, per sensor family.
BARS = {'top1': 0.9, 'shrink_vs_oracle': 0.8, 'no_gap_on_clean': 0.9,
        'other_class_flagged': 0.9}
NONE = 'none'


def raster_directions(n: int, half_fov_deg: float, rng: np.random.Generator) -> np.ndarray:
    """Sun vectors (n, 3) of a serpentine raster scan over +-half_fov per axis, jittered.

    Consecutive samples are close (as on a turntable), so the array decoder's jump
    rejection sees a continuous motion and the 'time' split is meaningful.
    """
    rows = max(2, int(round(math.sqrt(n))))
    cols = int(math.ceil(n / rows))
    xs = np.linspace(-half_fov_deg, half_fov_deg, cols)
    ys = np.linspace(-half_fov_deg, half_fov_deg, rows)
    ax, ay = [], []
    for r, y in enumerate(ys):
        row = xs if r % 2 == 0 else xs[::-1]
        ax.append(row)
        ay.append(np.full(cols, y))
    ax = np.concatenate(ax)[:n]
    ay = np.concatenate(ay)[:n]
    step = 2.0 * half_fov_deg / max(cols - 1, 1)
    ax = np.clip(ax + rng.uniform(-0.4, 0.4, n) * step, -half_fov_deg, half_fov_deg)
    ay = np.clip(ay + rng.uniform(-0.4, 0.4, n) * step, -half_fov_deg, half_fov_deg)
    return angles_to_vector(np.radians(ax), np.radians(ay))


def simulate_case(sensor: str, values: Mapping[str, Any], true_effects: Sequence[str],
                  n: int, rng: np.random.Generator, ref_sigma_deg: float = 0.0,
                  state_reference: bool = True
                  ) -> Tuple[MeasurementSet, Any, List[Tuple[Effect, Any]]]:
    """Simulate one validation set; returns (set, true noise-free sim params, effects).

    The source intensity is drawn in [0.85, 1.15] x nominal (a nuisance the diagnosis must
    absorb without calling it an effect); each named effect gets random parameters. With
    ``ref_sigma_deg`` > 0 the set's reference sun vectors are not truth: each is the true
    one turned by an isotropic error of that per-axis sigma, stated in ``sun_sigma_deg``
    unless ``state_reference`` is False (the diagnosis then takes the references as truth).
    """
    kind = get_kind(sensor)
    sim, gap = part(kind, SIMULATION), part(kind, GAP)
    cat = gap.effects()
    base = sim.sim_params(kind.config(values))
    sun = raster_directions(n, gap.validation_fov_deg, rng)
    base = sim.sim_scaled(base, float(rng.uniform(0.85, 1.15)))
    ctx = gap.effect_context(sun, base)
    pairs = [(cat[name], cat[name].sample(rng, base, ctx)) for name in true_effects]
    truth = apply_effects(base, pairs)
    t = np.arange(n) * 0.01
    raw = part(kind, MEASUREMENTS).measurement_raw(sim.simulate(sun, truth, rng))
    ms = MeasurementSet(sensor, t, sun, raw)
    if ref_sigma_deg > 0:
        ms.sun = perturb_reference(sun, math.radians(ref_sigma_deg), rng)
        if state_reference:
            with_reference_sigma(ms, ref_sigma_deg)
    return ms, truth, pairs


def other_classes(sensor: str, values: Mapping[str, Any]) -> List[ModelClass]:
    """Return the registered model classes of the sensor's sample shape but not its kind.

    The sample shape is the nominal simulator's (an array's pixel count is a parameter).
    """
    kind = get_kind(sensor)
    sim = part(kind, SIMULATION)
    sun = np.array([[0.0, 0.0, 1.0]])
    raw = part(kind, MEASUREMENTS).measurement_raw(sim.simulate(
        sun, sim.sim_params(kind.config(values)), np.random.default_rng(0)))
    return [c for c in model_classes(tuple(np.shape(raw)[1:])) if c.kind != sensor]


def simulate_class_case(sensor: str, values: Mapping[str, Any], cls: ModelClass, n: int,
                        rng: np.random.Generator) -> MeasurementSet:
    """Simulate a set of ``sensor``'s sample shape from another model class ``cls``.

    The class's parameters are drawn by :meth:`ModelClass.sample` with the nominal
    sensor's peak signal; the noise is the nominal simulator's own: the difference of two
    noisy nominal simulations over sqrt(2) has its distribution (additive Gaussian noise).
    """
    kind = get_kind(sensor)
    sim, fmt = part(kind, SIMULATION), part(kind, MEASUREMENTS)
    base = sim.sim_params(kind.config(values))
    sun = raster_directions(n, part(kind, GAP).validation_fov_deg, rng)
    a = np.asarray(fmt.measurement_raw(sim.simulate(sun, base, rng)), dtype=np.float64)
    b = np.asarray(fmt.measurement_raw(sim.simulate(sun, base, rng)), dtype=np.float64)
    theta = cls.sample(rng, sun, float(np.max(0.5 * (a + b))))
    raw = cls.predict(theta, sun) + (a - b) / math.sqrt(2.0)
    return MeasurementSet(sensor, np.arange(n) * 0.01, sun, raw, meta={'model_class': cls.name})


def run_class_case(sensor: str, values: Mapping[str, Any], cls: ModelClass, n: int,
                   seed: int, effect_names: Optional[Sequence[str]] = None) -> Dict[str, Any]:
    """Simulate a set from class ``cls`` and diagnose it with the nominal parameters.

    Returns the true class, whether the report flagged the class (``model_class_ok``
    false and a verdict saying so) and the class it named as the best fit.
    """
    ms = simulate_class_case(sensor, values, cls, n, np.random.default_rng(seed))
    rep = diagnose(ms, values, seed=seed, localise_gap=False, effect_names=effect_names)
    flagged = (not rep['model_class_ok']) and 'does not describe' in rep['verdict']
    return {'true_class': cls.name, 'flagged': bool(flagged),
            'best_class': rep['model_class_best'], 'verdict': rep['verdict'],
            'reason': rep['model_class_reason'], 'seed': int(seed)}


def default_values(sensor: str) -> Dict[str, Any]:
    """Return the resolved parameters of the kind's shipped YAML.

    The YAML is looked up in config/ of the source tree, then of the installed share
    folder; the built-in defaults are used when neither is found.
    """
    import sys
    from pathlib import Path
    from sun_sensor_ros.calibration.common import load_sensor_params
    name = get_kind(sensor).params_file
    here = Path(__file__).resolve().parents[2] / 'config' / name
    share = Path(sys.prefix) / 'share' / 'sun_sensor_ros' / 'config' / name
    for path in (here, share):
        if path.is_file():
            return load_sensor_params(path, sensor)[0]
    return load_sensor_params(None, sensor)[0]


def run_case(sensor: str, values: Mapping[str, Any], true_effects: Sequence[str], n: int,
             seed: int, split: str = 'random',
             effect_names: Optional[Sequence[str]] = None,
             ref_sigma_deg: float = 0.0, state_reference: bool = True) -> Dict[str, Any]:
    """Simulate and diagnose one case; returns truth, prediction and shrinks.

    ``effect_names`` restricts the candidates of the diagnosis (default: the catalogue);
    ``ref_sigma_deg`` gives the set references that are not truth (:func:`simulate_case`).
    """
    rng = np.random.default_rng(seed)
    ms, truth, pairs = simulate_case(sensor, values, true_effects, n, rng, ref_sigma_deg,
                                     state_reference)
    rep = diagnose(ms, values, split=split, seed=seed, localise_gap=False,
                   effect_names=effect_names)
    fits = rep['_fits']
    model, test = fits['model'], fits['test']
    # Shrink metric: the held-out raw RMS for the quadrant (volts); for the array the
    # held-out loss (the deviance of the codes), since random readout errors cannot show in
    # the edge RMS of any noise-free model.
    key = model.shrink_metric
    oracle = model.oracle(truth)
    ev = evaluate(model, oracle, model.oracle_nuisance(oracle), test)
    oracle_val = ev['raw_rms'] if key == 'raw_rms' else float(np.mean(ev['loss']))
    # Is the withheld effect observable at all: does the true model beat the baseline on
    # the held-out samples by the diagnosis's own significance test?
    oracle_observable = heldout_significance(fits['baseline_loss'], ev['loss'])[2]
    before = rep['baseline'][key]
    after = rep['selected']['heldout'][key]
    oracle_shrink = 100.0 * (before - oracle_val) / before if before > 0 else 0.0
    shrink = 100.0 * (before - after) / before if before > 0 else 0.0
    top = rep['effects'][0]['name'] if rep['significant_gap'] and rep['effects'] else NONE
    equivalent = list(rep['effects'][0].get('equivalent_to', [])) if top != NONE else []
    if rep['significant_gap'] and not rep['selected']['effects']:
        top = 'unexplained'
    return {'true': list(true_effects), 'predicted': top, 'equivalent': equivalent,
            'selected': rep['selected']['effects'], 'verdict': rep['verdict'],
            'shrink_pct': float(shrink) if rep['selected']['effects'] else 0.0,
            'oracle_shrink_pct': float(oracle_shrink),
            'true_params': {e.name: e.describe(t) for e, t in pairs},
            'fitted_params': rep['selected']['params'], 'seed': int(seed),
            'oracle_observable': bool(oracle_observable)}


def run_validation(sensor: str, runs: int, seed: int = 0, n_samples: int = 1500,
                   pairs: int = 0, values: Optional[Mapping[str, Any]] = None,
                   effect_names: Optional[Sequence[str]] = None,
                   progress: bool = True, classes: int = 0,
                   ref_sigma_deg: float = 0.0, state_reference: bool = True) -> Dict[str, Any]:
    """Run the withheld-effect validation of one sensor family.

    ``runs`` cases per catalogue effect, ``runs`` effect-free cases, ``pairs`` two-effect
    cases and ``classes`` cases per alternative model class of the sensor's sample shape;
    ``ref_sigma_deg`` > 0: references that are not truth (per-axis 1-sigma, deg; stated
    in the sets unless ``state_reference`` is False). Returns the confusion matrix, the
    rates and the per-case records.
    """
    from tqdm import tqdm
    if values is None:
        values = default_values(sensor)
    catalogue = part(get_kind(sensor), GAP).effects()
    names = list(catalogue) if effect_names is None else list(effect_names)
    cases: List[Tuple[List[str], int]] = []
    k = 0
    for r in range(runs):
        for name in [NONE] + names:
            cases.append(([] if name == NONE else [name], seed + 1000 * k))
            k += 1
    prng = np.random.default_rng(seed + 7)
    for _ in range(pairs):
        two = [str(x) for x in prng.choice(names, size=2, replace=False)]
        cases.append((two, seed + 1000 * k))
        k += 1
    class_cases = [(c, seed + 1000 * (k + i)) for i, c in
                   enumerate([c for c in other_classes(sensor, values) for _ in range(classes)])]
    records = []
    for true, s in tqdm(cases, desc=f'validate {sensor}', disable=not progress, leave=False):
        records.append(run_case(sensor, values, true, n_samples, s,
                                effect_names=effect_names, ref_sigma_deg=ref_sigma_deg,
                                state_reference=state_reference))
    class_records = [run_class_case(sensor, values, c, n_samples, s, effect_names)
                     for c, s in tqdm(class_cases, desc=f'validate {sensor} classes',
                                      disable=not progress, leave=False)]
    out = summarise(sensor, names, records, class_records)
    out['ref_sigma_deg'] = float(ref_sigma_deg)
    out['reference_stated'] = bool(state_reference)
    return out


def summarise(sensor: str, names: Sequence[str], records: Sequence[Mapping[str, Any]],
              class_records: Sequence[Mapping[str, Any]] = (),
              bars: Optional[Mapping[str, float]] = None) -> Dict[str, Any]:
    """Confusion matrix (true single effect or 'none' -> predicted top-1) and the rates.

    ``bars`` (default :data:`BARS`) are the rates checked (``bars_met``); a bar left out of
    it, or whose rate has no runs, is not checked.

    ``class_records`` (:func:`run_class_case`) give the rate of runs from another model
    class that the verdict flags, and the rate that names the true class as the best fit.
    """
    labels = [NONE] + list(names)
    cols = labels + ['unexplained']
    conf = {t: dict.fromkeys(cols, 0) for t in labels}
    singles = [r for r in records if len(r['true']) == 1]
    clean = [r for r in records if not r['true']]
    double = [r for r in records if len(r['true']) == 2]
    for r in singles + clean:
        t = r['true'][0] if r['true'] else NONE
        p = r['predicted'] if r['predicted'] in conf[t] else 'unexplained'
        conf[t][p] += 1
    flagged = float(np.mean([r['flagged'] for r in class_records])) if class_records \
        else float('nan')
    top1 = float(np.mean([r['predicted'] == r['true'][0] for r in singles])) if singles \
        else float('nan')
    # Counting a top-1 whose observationally equivalent effects include the truth.
    top1_eq = float(np.mean([r['predicted'] == r['true'][0]
                             or r['true'][0] in r.get('equivalent', []) for r in singles])) \
        if singles else float('nan')
    # The same rate over runs whose withheld effect the true model itself shows to be
    # significant on held-out data (a diagnostic: the bar is the strict rate above).
    obs = [r for r in singles if r.get('oracle_observable', True)]
    top1_obs = float(np.mean([r['predicted'] == r['true'][0] for r in obs])) if obs \
        else float('nan')
    per_effect = {n: float(np.mean([r['predicted'] == n for r in singles if r['true'][0] == n]))
                  for n in names if any(r['true'][0] == n for r in singles)}
    no_gap = float(np.mean([r['predicted'] == NONE for r in clean])) if clean else float('nan')
    shr = np.array([r['shrink_pct'] for r in singles + double])
    orc = np.array([r['oracle_shrink_pct'] for r in singles + double])
    ratio = float(np.sum(shr) / np.sum(orc)) if orc.size and np.sum(orc) > 0 else float('nan')
    per_case = [s / o for s, o in zip(shr, orc) if o > 0]
    pair_top1 = float(np.mean([r['predicted'] in r['true'] for r in double])) if double \
        else float('nan')
    pair_both = float(np.mean([set(r['true']) <= set(r['selected']) for r in double])) \
        if double else float('nan')
    # Exactly the withheld effects selected, nothing more (single and two-effect runs).
    exact = list(singles) + list(double)
    exact_rate = float(np.mean([set(r['selected']) == set(r['true']) for r in exact])) \
        if exact else float('nan')
    bars = BARS if bars is None else bars
    rates = {'top1': top1, 'shrink_vs_oracle': ratio, 'no_gap_on_clean': no_gap,
             'other_class_flagged': flagged}
    return {
        'sensor': sensor, 'labels': labels, 'confusion': conf,
        'top1_rate': top1, 'top1_rate_with_equivalents': top1_eq,
        'top1_rate_observable': top1_obs, 'n_observable': len(obs),
        'per_effect_top1': per_effect, 'no_gap_rate': no_gap,
        'shrink_mean_pct': float(np.mean(shr)) if shr.size else float('nan'),
        'oracle_shrink_mean_pct': float(np.mean(orc)) if orc.size else float('nan'),
        'shrink_vs_oracle': ratio,
        'shrink_vs_oracle_min': float(np.min(per_case)) if per_case else float('nan'),
        'shrink_vs_oracle_frac_ge_0_8': float(np.mean(np.array(per_case) >= 0.8))
        if per_case else float('nan'),
        'pair_top1_in_truth': pair_top1, 'pair_both_selected': pair_both,
        'exact_selection_rate': exact_rate,
        'n_single': len(singles), 'n_clean': len(clean), 'n_pairs': len(double),
        'records': list(records),
        'n_other_class': len(class_records),
        'other_class_flagged_rate': flagged,
        'other_class_named_rate': float(np.mean([r['best_class'] == r['true_class']
                                                 for r in class_records]))
        if class_records else float('nan'),
        'class_records': list(class_records),
        'bars': dict(bars),
        # A rate without runs (effect-free runs only, no class runs) is not checked.
        'bars_met': {k: bool(rates[k] >= v) for k, v in bars.items() if np.isfinite(rates[k])},
    }


def format_summary(s: Mapping[str, Any]) -> str:
    """Text table: confusion matrix, top-1 rate, shrink beside the oracle's, bars."""
    labels, bars = s['labels'], s.get('bars', BARS)
    cols = labels + ['unexplained']
    short = {c: c[:10] for c in cols}
    w = max(len(c) for c in labels) + 2
    ref = (f", reference error {s['ref_sigma_deg']:g} deg per axis "
           + ('(stated: weighed)' if s.get('reference_stated', True) else '(not stated)')
           if s.get('ref_sigma_deg') else '')
    out = [f"== {s['sensor']}{ref}: confusion matrix (rows: true effect, columns: top-1) ==",
           ' ' * w + ' '.join(f'{short[c]:>10}' for c in cols)]
    for t in labels:
        out.append(f'{t:<{w}}' + ' '.join(f"{s['confusion'][t][c]:>10d}" for c in cols))
    out += [
        f"top-1 identification: {100 * s['top1_rate']:.1f}% over {s['n_single']} single-effect "
        f"runs (bar {100 * bars['top1']:.0f}%)",
        'top-1 counting observationally equivalent effects as one: '
        f"{100 * s['top1_rate_with_equivalents']:.1f}%",
        f"top-1 over the {s['n_observable']} runs whose effect the true model shows on "
        f"held-out data: {100 * s['top1_rate_observable']:.1f}%",
        'per effect: ' + ', '.join(f'{k} {100 * v:.0f}%'
                                   for k, v in s['per_effect_top1'].items()),
        f"effect-free data, 'no significant gap': {100 * s['no_gap_rate']:.1f}% of "
        f"{s['n_clean']} runs (bar {100 * bars['no_gap_on_clean']:.0f}%)",
    ]
    if 'shrink_vs_oracle' in bars:
        out.append(
            f"held-out raw RMS reduction: {s['shrink_mean_pct']:.1f}% (diagnosis) vs "
            f"{s['oracle_shrink_mean_pct']:.1f}% (oracle): ratio {s['shrink_vs_oracle']:.3f}, "
            f"worst case {s['shrink_vs_oracle_min']:.3f}, runs >= 0.8: "
            f"{100 * s['shrink_vs_oracle_frac_ge_0_8']:.0f}% (bar ratio "
            f"{bars['shrink_vs_oracle']:.2f})")
    if s['n_pairs']:
        out.append('two-effect runs: top-1 is one of the two in '
                   f"{100 * s['pair_top1_in_truth']:.0f}%, "
                   f"both selected in {100 * s['pair_both_selected']:.0f}% of {s['n_pairs']}")
    if s['n_single'] or s['n_pairs']:
        out.append('selection is exactly the withheld effect(s) in '
                   f"{100 * s['exact_selection_rate']:.0f}% of {s['n_single'] + s['n_pairs']} "
                   'runs with effects')
    if s.get('n_other_class'):
        out.append('runs from another model class: the verdict says the nominal class does '
                   f"not describe the data in {100 * s['other_class_flagged_rate']:.0f}%, "
                   f"names the true class in {100 * s['other_class_named_rate']:.0f}% of "
                   f"{s['n_other_class']} (bar {100 * bars['other_class_flagged']:.0f}%)")
    out.append('bars met: ' + ', '.join(f'{k}: {"yes" if v else "NO"}'
                                        for k, v in s['bars_met'].items()))
    return '\n'.join(out)
