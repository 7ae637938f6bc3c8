# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The runs of a truthless validation: counts, seeds and motions (no diagnosis run here)."""

from sun_sensor_ros.gap.truthless_validate import (FAILED, run_truthless_case,
                                                   TRUTHLESS_BARS, truthless_cases)
from sun_sensor_ros.gap.validate import default_values, format_summary, NONE, summarise

NAMES = ['dark_offset', 'albedo', 'rotation', 'channel_gain_mismatch']


def test_effect_free_and_effect_runs_are_counted_separately():
    cases = truthless_cases(NAMES, runs=3, clean_runs=10)
    clean = [c for c in cases if not c[0]]
    assert len(clean) == 10 and len(cases) == 10 + 3 * len(NAMES)
    for name in NAMES:
        assert sum(c[0] == [name] for c in cases) == 3


def test_every_effect_gets_constant_and_varying_rates_from_two_rounds():
    cases = truthless_cases(NAMES, runs=2, clean_runs=2)
    for name in NAMES:
        assert {c[2] for c in cases if c[0] == [name]} == {False, True}
    assert {c[2] for c in cases if not c[0]} == {False, True}


def test_seeds_are_distinct_and_a_split_validation_draws_the_same_runs():
    cases = truthless_cases(NAMES, runs=3, clean_runs=10, seed=7)
    seeds = [c[1] for c in cases]
    assert len(set(seeds)) == len(seeds)
    # Effect-free runs alone and effect runs alone are the runs of the whole validation.
    split = truthless_cases(NAMES, 0, 10, seed=7) + truthless_cases(NAMES, 3, 0, seed=7)
    assert split == cases


def test_a_set_the_diagnosis_refuses_is_a_failed_run_not_the_end():
    # A sun-presence threshold no spot reaches: no sample sees the sun, no start direction.
    blind = dict(default_values('quadrant'), **{'thresholds.sun_presence_v': 13.0})
    rec = run_truthless_case('quadrant', blind, ['dark_offset'], 200, seed=3)
    assert rec['predicted'] == FAILED and rec['true'] == ['dark_offset']
    assert 'segment 0' in rec['verdict'] and 'sun seen' in rec['verdict']


def _record(true, predicted):
    return {'true': true, 'predicted': predicted, 'equivalent': [], 'selected': [],
            'shrink_pct': 0.0, 'oracle_shrink_pct': 0.0}


def test_truthless_bars_are_the_issue_s_and_carry_no_shrink_bar():
    # 4 of 5 effect runs and 9 of 10 effect-free runs right: the truthless bars (80 %,
    # 90 %) are met, the general top-1 bar (90 %) would not be.
    names = ['dark_offset', 'albedo']
    recs = [_record(['dark_offset'], 'dark_offset')] * 3
    recs += [_record(['albedo'], 'albedo'), _record(['albedo'], 'dark_offset')]
    recs += [_record([], NONE)] * 9 + [_record([], 'albedo')]
    s = summarise('quadrant', names, recs, bars=TRUTHLESS_BARS)
    assert s['bars_met'] == {'top1': True, 'no_gap_on_clean': True}
    assert summarise('quadrant', names, recs)['bars_met']['top1'] is False
    text = format_summary(s)
    assert '(bar 80%)' in text and 'held-out raw RMS reduction' not in text
    # Effect-free runs alone (a split validation): no top-1 rate, nothing to check on it.
    clean = summarise('quadrant', names, recs[5:], bars=TRUTHLESS_BARS)
    assert clean['bars_met'] == {'no_gap_on_clean': True}
    recs[3] = _record(['albedo'], NONE)         # 3 of 5: below 80 %
    assert summarise('quadrant', names, recs, bars=TRUTHLESS_BARS)['bars_met']['top1'] is False
