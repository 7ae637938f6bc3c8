# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""A frame decodes to the same bits alone (the node) as inside a batch (bags, tools)."""

import numpy as np
import pytest

from sun_sensor_ros.core.array import ARRAY_PARAMS, ArrayConfig, ArrayDecoder, decode_array
from sun_sensor_ros.core.frames import angles_to_vector
from sun_sensor_ros.io.params import resolve_params
from sun_sensor_ros.sim.array import ArraySimParams, simulate_array


def _same(a, b, what):
    assert np.array_equal(a.flags, b.flags), what
    assert np.array_equal(a.vector, b.vector, equal_nan=True), what
    assert np.array_equal(a.sigma_deg, b.sigma_deg, equal_nan=True), what
    assert list(a.extras) == list(b.extras)
    for k in a.extras:
        assert np.array_equal(a.extras[k], b.extras[k], equal_nan=True), (what, k)


@pytest.mark.parametrize('overrides', [
    {},
    {'readout.bits': 8},
    {'decoder.method': 'average'},
    {'dead_pixels.x': [30, 31, 90]},                 # axes differ: decoded separately
    {'decoder.method': 'center_slit', 'readout.bits': 4},
])
def test_single_frames_equal_the_batch_bit_for_bit(overrides):
    cfg = ArrayConfig.from_params(resolve_params(ARRAY_PARAMS, overrides)[0])
    rng = np.random.default_rng(11)
    n = 150
    # a slow sweep (no jump rejection) plus a few random jumps and readout errors
    t = np.linspace(-50.0, 50.0, n)
    ang = np.stack([t, 0.6 * t[::-1]], axis=1)
    ang[::37] = rng.uniform(-50.0, 50.0, size=ang[::37].shape)
    sun = angles_to_vector(np.radians(ang[:, 0]), np.radians(ang[:, 1]))
    cx, cy = simulate_array(sun, ArraySimParams.from_config(cfg, readout_error_rate=0.01), rng)
    batch, _ = decode_array(cx, cy, cfg)
    dec = ArrayDecoder(cfg)
    rows = [dec.decode(cx[i:i + 1], cy[i:i + 1]) for i in range(n)]
    assert batch.valid.sum() > n // 2
    for i, r in enumerate(rows):
        _same(r, batch.row(i), f'frame {i}')
    # chunks of any size (a node's backlog, a bag chunk) too
    dec = ArrayDecoder(cfg)
    parts = [dec.decode(cx[s:s + 7], cy[s:s + 7]) for s in range(0, n, 7)]
    for s, p in zip(range(0, n, 7), parts):
        for k in range(len(p)):
            _same(p.row(k), batch.row(s + k), f'chunk frame {s + k}')


# ---------------------------------------------------------------------------------------
# The plain-Python single-frame path (core/array/single.py) against the batch path.

def _seeded_frames(cfg, seed, n, **effects):
    """Frames over the FOV: slow sweeps, random jumps, effects, plus bad and dark frames."""
    rng = np.random.default_rng(seed)
    t = np.linspace(-1.0, 1.0, n)
    ang = np.stack([56.0 * t, 40.0 * np.sin(3.0 * t)], axis=1)
    jumps = rng.random(n) < 0.08
    ang[jumps] = rng.uniform(-58.0, 58.0, size=(int(jumps.sum()), 2))
    sun = angles_to_vector(np.radians(ang[:, 0]), np.radians(ang[:, 1]))
    cx, cy = simulate_array(sun, ArraySimParams.from_config(cfg, **effects), rng)
    cx, cy = cx.copy(), cy.copy()
    p = cx.shape[-1]
    k = rng.choice(n, size=12, replace=False)
    cx[k[0]] = 0                                  # X dark only: OUT_OF_FOV
    cx[k[1]] = 0
    cy[k[1]] = 0                                  # both dark: NO_SUN
    cy[k[2]] = cfg.max_code                       # Y fully lit (no edges)
    cx[k[3], ..., p // 2] = min(cfg.max_code + 1, 255)   # out-of-range code: BAD_INPUT
    cx[k[4], ..., :p // 3] = cfg.max_code         # a wide spurious lit block
    cy[k[5], ..., ::7] = cfg.max_code             # comb of single lit pixels
    cx[k[6], ..., ::2] = cfg.max_code             # alternating pattern: too many edges
    cy[k[7], ..., 40:42] = cfg.max_code           # a stray two-pixel edge pair
    return cx, cy


def _fast_only_calls(cfg, cx, cy):
    """How many single-frame calls the plain-Python path answers (no batch fallback)."""
    from sun_sensor_ros.core.array.single import FastPath
    fp = FastPath(cfg)
    return sum(fp.decode(cx[i:i + 1], cy[i:i + 1], None, ()) is not None
               for i in range(cx.shape[0]))


FAST_CASES = [
    ({}, {}),
    ({'decoder.method': 'intersect'}, {'noise_sigma': 0.05, 'readout_error_rate': 0.05}),
    ({'calibration.x.alpha_neg': 1.01, 'calibration.x.beta_neg_deg': 0.02,
      'calibration.x.alpha_pos': 0.99, 'calibration.y.beta_pos_deg': -0.03,
      'calibration.status': 'uncalibrated'}, {'stray_light': 0.05, 'reflection': 0.1}),
    ({'decoder.jump_limit_deg': 0.0, 'decoder.remove_single_pixel': False},
     {'readout_error_rate': 0.1}),
    ({'decoder.jump_confirm': 1, 'readout.threshold': 0.3}, {'n_reads': 3,
                                                             'noise_sigma': 0.05}),
    ({'decoder.match_tolerance_mm': 0.3, 'thresholds.min_edges': 3},
     {'mask_offset_mm': (0.05, -0.04), 'mask_rotation_deg': 0.5}),
    ({'geometry.y.mask_height_mm': 2.2}, {'hot_pixels_x': (10, 77)}),
    ({'dead_pixels.x': [30, 31, 90], 'dead_pixels.y': [5]}, {'dead_pixels_x': (30, 31, 90)}),
    ({'dead_pixels.x': [0, 1, 70, 143], 'dead_pixels.y': [60, 61, 62, 142, 143]},
     {'dead_pixels_y': (61,), 'n_reads': 2, 'noise_sigma': 0.03}),
    # configurations the fast path hands back to the batch path (must still be equal)
    ({'readout.bits': 8}, {'noise_sigma': 0.01}),
    ({'readout.bits': 2, 'decoder.method': 'average'}, {}),
    ({'readout.bits': 4, 'decoder.method': 'center_slit'}, {}),
]


@pytest.mark.parametrize('overrides, effects', FAST_CASES)
def test_fast_single_frames_equal_the_batch_bit_for_bit(overrides, effects):
    from sun_sensor_ros.core.array.single import FastPath, ROW_MAX
    cfg = ArrayConfig.from_params(resolve_params(ARRAY_PARAMS, overrides)[0])
    n = 400
    cx, cy = _seeded_frames(cfg, 5 + len(overrides), n, **effects)
    batch, hist = decode_array(cx, cy, cfg)
    assert 0 < batch.valid.sum() < n
    dec = ArrayDecoder(cfg)
    for i in range(n):
        _same(dec.decode(cx[i:i + 1], cy[i:i + 1]), batch.row(i), f'frame {i}')
    assert dec.history == hist
    # calls of 2..ROW_MAX frames (a node's backlog) and a 2-D / 3-D mix of the same codes
    for size in range(2, ROW_MAX + 1):
        dec = ArrayDecoder(cfg)
        for s in range(0, n, size):
            part = dec.decode(cx[s:s + size], cy[s:s + size])
            for k in range(len(part)):
                _same(part.row(k), batch.row(s + k), f'{size}-frame call, frame {s + k}')
        assert dec.history == hist
    if FastPath.supported(cfg):
        # the plain-Python path really answers most calls (not everything falling back)
        assert _fast_only_calls(cfg, cx, cy) > 0.6 * n
    else:
        assert dec._fast is None


def test_fast_path_bad_inputs_fall_back_or_flag():
    cfg = ArrayConfig.from_params(resolve_params(ARRAY_PARAMS, {})[0])
    p = cfg.pixel_count
    good_x, good_y = simulate_array(angles_to_vector(np.radians([3.0]), np.radians([-7.0])),
                                    ArraySimParams.from_config(cfg), np.random.default_rng(2))
    cases = [
        (good_x.astype(np.float64), good_y),           # float codes: batch path
        (good_x.astype(np.int64), good_y.astype(np.int64)),
        (good_x[:, :p - 1], good_y[:, :p - 1]),        # wrong width: BAD_INPUT
        (good_x[:, None, :], good_y),                  # (N, 1, P) beside (N, P)
        (np.full((1, p), 2, np.uint8), good_y),        # out of range for 1 bit
        (np.zeros((1, 0, p), np.uint8), np.zeros((1, 0, p), np.uint8)),
        (np.tile(good_x, (5, 1)), np.tile(good_y, (5, 1))),   # more than ROW_MAX frames
        ([list(good_x[0])], [list(good_y[0])]),        # lists
    ]
    for cx, cy in cases:
        ref, _ = decode_array(cx, cy, cfg)
        _same(ArrayDecoder(cfg).decode(cx, cy), ref, str(np.shape(cx)))
    with pytest.raises(Exception):
        ArrayDecoder(cfg).decode(good_x, np.tile(good_y, (2, 1)))
