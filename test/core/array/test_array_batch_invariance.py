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
