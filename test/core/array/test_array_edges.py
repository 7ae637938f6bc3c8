# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Readout preprocessing and edge detection against hand-built frames."""

import numpy as np
import pytest

from sun_sensor_ros.core.array.edges import (codes_to_values, find_edges, subpixel_positions,
                                             threshold_lit)
from sun_sensor_ros.core.array.mask import AxisGeometry

GEOM = AxisGeometry()
X = GEOM.pixel_centres_mm()


def _frame(lit_ranges, p=144):
    row = np.zeros(p, np.uint8)
    for a, b in lit_ranges:
        row[a:b + 1] = 1
    return row


def test_pixel_centres_follow_the_contract():
    assert X[0] == pytest.approx(-3.575) and X[-1] == pytest.approx(3.575)
    assert np.diff(X) == pytest.approx(np.full(143, 0.05))


def test_codes_to_values_averages_reads():
    reads = np.zeros((1, 10, 144), np.uint8)
    reads[0, :7, 5] = 1            # 7 of 10 reads lit
    reads[0, :3, 6] = 1
    v, bad, r = codes_to_values(reads, 144, 1)
    assert r == 10 and not bad[0]
    assert v[0, 5] == pytest.approx(0.7) and v[0, 6] == pytest.approx(0.3)
    lit = threshold_lit(v, 0.5, remove_single=False)
    assert lit[0, 5] and not lit[0, 6]


@pytest.mark.parametrize('codes, bits', [
    (np.full((2, 144), 2), 1),                    # code out of range for 1 bit
    (np.full((2, 144), 256.0), 8),
    (np.full((2, 144), np.nan), 8),
    (np.full((2, 144), 0.5), 8),                  # not an integer code
    (np.full((2, 144), -1), 4),
])
def test_bad_codes_flag_rows(codes, bits):
    codes = codes.copy()
    codes[1] = 0
    _, bad, _ = codes_to_values(codes, 144, (1 << bits) - 1)
    assert bad.tolist() == [True, False]


@pytest.mark.parametrize('codes', [np.zeros((3, 100)), np.zeros((3, 2, 2, 144)),
                                   np.zeros(144), 'garbage', np.zeros((3, 0, 144))])
def test_wrong_shapes_make_all_rows_bad(codes):
    v, bad, _ = codes_to_values(codes, 144, 1)
    assert bad.all() and v.shape == (bad.size, 144)


def test_single_pixel_anomalies_removed():
    row = _frame([(10, 20), (40, 40), (60, 70)]).astype(float)
    row[15] = 0.0                                   # dark pixel inside a lit run
    row[0] = 1.0                                    # lit end pixel before two dark ones
    lit = threshold_lit(row[None, :], 0.5)[0]
    assert lit.tolist() == _frame([(10, 20), (60, 70)]).astype(bool).tolist()
    kept = threshold_lit(row[None, :], 0.5, remove_single=False)[0]
    assert kept[40] and not kept[15]


def test_dead_pixels_take_their_live_neighbour():
    row = _frame([(10, 20)]).astype(float)
    row[20] = 0.0                    # dead pixel at the falling edge
    lit = threshold_lit(row[None, :], 0.5, dead=(20,), remove_single=False)[0]
    assert lit[20]                   # copied from pixel 19
    lit0 = threshold_lit(np.ones((1, 144)), 0.5, dead=(0, 1))[0]
    assert lit0.all()


def test_edges_and_1bit_intervals_hand_computed():
    lit = _frame([(54, 69)]).astype(bool)[None, :]
    es = find_edges(lit, GEOM, 14)
    assert es.count.tolist() == [2]
    assert es.kind[0].tolist() == [1, -1]
    assert es.col[0].tolist() == [53, 69]
    assert es.lo_mm[0] == pytest.approx([X[53], X[69]])
    assert es.hi_mm[0] == pytest.approx([X[54], X[70]])
    assert es.est_mm[0] == pytest.approx([0.5 * (X[53] + X[54]), 0.5 * (X[69] + X[70])])
    assert not es.subpix.any() and not es.near_dead.any()


def test_dead_pixel_widens_the_edge_interval():
    lit = _frame([(54, 69)]).astype(bool)[None, :]
    es = find_edges(lit, GEOM, 14, dead=(70,))
    assert es.near_dead[0].tolist() == [False, True]
    assert es.lo_mm[0, 1] == pytest.approx(X[69]) and es.hi_mm[0, 1] == pytest.approx(X[71])


def test_too_many_edges_are_counted():
    lit = np.zeros((1, 144), bool)
    lit[0, ::4] = True
    lit[0, 1::4] = True
    es = find_edges(lit, GEOM, 14)
    assert es.count[0] > 14 and es.kind.shape == (1, 14)


def _analog(edges_mm, geom=GEOM):
    """Lit fraction of each pixel's active width for lit intervals [(lo, hi), ...]."""
    x = geom.pixel_centres_mm()
    w = geom.pixel_width_mm
    out = np.zeros(x.size)
    for lo, hi in edges_mm:
        out += np.clip(np.minimum(hi, x + w / 2) - np.maximum(lo, x - w / 2), 0, None) / w
    return out


@pytest.mark.parametrize('u_lo, u_hi', [(X[50] + 0.01, X[80] - 0.017),
                                        (X[50] - 0.02, X[80] + 0.002),
                                        (X[30] + 0.0, X[33] + 0.01)])
def test_subpixel_edges_exact_for_sharp_edges_in_the_active_area(u_lo, u_hi):
    v = _analog([(u_lo, u_hi)])[None, :]
    lit = v >= 0.5
    es = find_edges(lit, GEOM, 14, values=v)
    assert es.subpix[0, :2].all()
    assert es.est_mm[0, :2] == pytest.approx([u_lo, u_hi], abs=1e-9)


def test_subpixel_insensitive_to_levels():
    u = (X[50] + 0.012, X[90] - 0.004)
    v = 0.1 + 0.7 * _analog([u])[None, :]            # stray light 0.1, lit level 0.8
    kind = np.array([[1, -1]])
    col = np.array([[49, 89]])
    pos, ok = subpixel_positions(v, kind, col, np.array([2]), GEOM)
    assert ok.all() and pos[0] == pytest.approx(u, abs=1e-9)


def test_run_of_dead_pixels_widens_to_the_live_neighbours():
    row = _frame([(54, 69)]).astype(float)[None, :]
    lit = threshold_lit(row, 0.5, dead=(70, 71))
    es = find_edges(lit, GEOM, 14, dead=(70, 71))
    assert es.col[0, 1] == 71 and es.near_dead[0].tolist() == [False, True]
    assert es.lo_mm[0, 1] == pytest.approx(X[69]) and es.hi_mm[0, 1] == pytest.approx(X[72])
