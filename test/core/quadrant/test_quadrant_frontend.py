# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The quadrant front end: the shipped YAML decodes bit for bit as before, any polarity/unit."""

import hashlib
from pathlib import Path

import numpy as np
import pytest

from sun_sensor_ros.calibration.common import load_sensor_params, make_config
from sun_sensor_ros.core.errors import ParameterError
from sun_sensor_ros.core.flags import Flag
from sun_sensor_ros.core.frames import angles_to_vector, angular_error_deg
from sun_sensor_ros.core.quadrant.config import QuadrantConfig
from sun_sensor_ros.core.quadrant.decode import decode_quadrant
from sun_sensor_ros.core.quadrant.sim import QuadrantSimParams, simulate_quadrant

ROOT = Path(__file__).resolve().parents[3]
# Raw samples and the sha256 of every decoder output, made by decoding them with the code of
# commit e5ac716 (before the front end existed): the shipped YAML with the forward,
# polynomial_gaps and polynomial (plain-ratio refit, its calibration stored) decoders, and the
# paper and censored saturation methods (U_sat 1.4 V, k 0.2). The raw rows are the nominal
# simulator within +-7 deg, 200 clipped rows and 100 uniform junk rows. The polynomial_gaps
# digest was remade when its sigma_deg became the derivative of the gap-corrected spot
# (vectors, flags and extras unchanged; test/core/quadrant/test_quadrant_sigma.py).
GOLDEN = np.load(Path(__file__).parent / 'data' / 'horyu4_decode_golden.npz')


def _as_before(flags: np.ndarray) -> np.ndarray:
    # The one deliberate change since: a spot that fails the intensity check alone is
    # INTENSITY_MISMATCH (it was OUT_OF_FINE_FOV); every other bit, row and value is as before.
    f = flags.astype(np.uint32)
    mismatch = (f & np.uint32(Flag.INTENSITY_MISMATCH)) != 0
    f[mismatch] = (f[mismatch] & ~np.uint32(Flag.INTENSITY_MISMATCH)) | np.uint32(
        Flag.OUT_OF_FINE_FOV)
    return f


def _digest(res) -> str:
    h = hashlib.sha256()
    for arr in (res.vector, _as_before(res.flags), res.sigma_deg) + tuple(
            res.extras[k] for k in sorted(res.extras)):
        h.update(np.ascontiguousarray(arr).tobytes())
    return h.hexdigest()


def _shipped() -> QuadrantConfig:
    values, _ = load_sensor_params(ROOT / 'config' / 'horyu4_quadrant.yaml', 'quadrant')
    return make_config('quadrant', values)


@pytest.mark.parametrize('variant', ['forward', 'polynomial_gaps', 'polynomial', 'paper',
                                     'censored'])
def test_shipped_yaml_decodes_bit_for_bit_as_before(variant):
    cfg = _shipped()
    cfg = {'forward': cfg, 'polynomial_gaps': cfg.replace(decoder_method='polynomial_gaps'),
           'polynomial': cfg.replace(decoder_method='polynomial', poly_ratio='plain',
                                     poly_x=tuple(GOLDEN['poly_x_plain']),
                                     poly_y=tuple(GOLDEN['poly_y_plain']),
                                     k_g=float(GOLDEN['k_g_plain']),
                                     u_max_v=float(GOLDEN['u_max_plain'])),
           'paper': cfg.replace(saturation_method='paper', crosstalk_k=0.2, u_sat_v=1.4),
           'censored': cfg.replace(crosstalk_k=0.2, u_sat_v=1.4)}[variant]
    res = decode_quadrant(GOLDEN['raw'], cfg)
    assert _digest(res) == str(GOLDEN[f'sha256_{variant}'])


def _sun(n, seed):
    a = np.radians(np.random.default_rng(seed).uniform(-4.0, 4.0, (n, 2)))
    return angles_to_vector(a[:, 0], a[:, 1])


@pytest.mark.parametrize('scale, unit', [(1.0, 'V'), (1000.0, 'mV'), (4095 / 3.3, 'counts')])
def test_inverting_front_end_in_any_unit_decodes_like_the_plain_one(scale, unit):
    # V = V_ref - g I in mV or counts: the same light, the same vectors (to rounding).
    plain = _shipped().replace(adc_bits=0, noise_sigma_v=0.0)
    sun = _sun(300, 1)
    sim = QuadrantSimParams.from_config(plain)
    light = simulate_quadrant(sun, sim)
    ref = np.array([3.0, 2.9, 3.1, 3.05]) * scale
    raw = ref[None, :] - light * scale
    inv = plain.replace(signal_unit=unit, full_scale_v=3.3 * scale, polarity=(-1, -1, -1, -1),
                        dark_offset_v=tuple(ref),
                        u_sat_v=plain.u_sat_v * scale, u_max_v=plain.u_max_v * scale,
                        sun_presence_v=plain.sun_presence_v * scale,
                        noise_sigma_v=plain.noise_sigma_v * scale)
    a, b = decode_quadrant(light, plain), decode_quadrant(raw, inv)
    assert a.valid.mean() > 0.95
    assert np.array_equal(a.valid, b.valid)
    assert angular_error_deg(a.vector[a.valid], b.vector[b.valid]).max() < 1e-6


def test_simulator_front_end_is_what_the_decoder_undoes():
    cfg = _shipped().replace(adc_bits=0, noise_sigma_v=0.0, polarity=(1, -1, 1, -1),
                             dark_offset_v=(0.1, 3.0, 0.2, 3.1))
    sun = _sun(200, 2)
    raw = simulate_quadrant(sun, QuadrantSimParams.from_config(cfg))
    assert (raw[:, 1] <= 3.0).all() and (raw[:, 0] >= 0.1).all()
    res = decode_quadrant(raw, cfg)
    assert res.valid.mean() > 0.95
    assert angular_error_deg(res.vector[res.valid], sun[res.valid]).max() < 0.01


def test_level_parameters_are_bounded_relative_to_the_full_scale():
    QuadrantConfig.from_params({'saturation.u_sat_v': 736.77, 'signal.full_scale_v': 1000.0,
                                'signal.unit': 'arb'})
    with pytest.raises(ParameterError, match=r'saturation.u_sat_v.*signal.full_scale_v'):
        QuadrantConfig.from_params({'saturation.u_sat_v': 736.77})
    with pytest.raises(ParameterError, match=r'signal.dark_offset_v\[2\]'):
        QuadrantConfig.from_params({'signal.dark_offset_v': [0.0, 0.0, 5.0, 0.0]})
    with pytest.raises(ParameterError, match='signal.polarity'):
        QuadrantConfig.from_params({'signal.polarity': [1, 0, 1, 1]})


def test_channel_map_rewires_the_model_channels():
    # A sensor mounted rotated by 90 deg: its columns are the model's in another order.
    cfg = _shipped().replace(adc_bits=0, noise_sigma_v=0.0)
    turned = cfg.replace(channel_map=(1, 2, 3, 0))
    sun = _sun(200, 3)
    raw = simulate_quadrant(sun, QuadrantSimParams.from_config(turned))
    plain = simulate_quadrant(sun, QuadrantSimParams.from_config(cfg))
    assert np.array_equal(raw[:, [1, 2, 3, 0]], plain)
    res = decode_quadrant(raw, turned)
    assert res.valid.mean() > 0.95
    assert angular_error_deg(res.vector[res.valid], sun[res.valid]).max() < 0.01
    with pytest.raises(ParameterError, match='signal.channel_map'):
        cfg.replace(channel_map=(0, 0, 1, 2))
