# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The quadrant kind's part of the tracking: per-axis sample errors, the fine-field edge.

**Sample errors.** The forward decoder's ``sigma_deg`` is an angle; near the fine-field
edge its error is not isotropic (the axis at the edge is much worse), so the tracker gets
per-axis 1-sigma from the Fisher information of the signal model at the decoded spot
(:meth:`QuadrantTrack.axis_errors`, the same model and noise the decoder fits with).

**The fine-field edge.** Near ``r - g/2`` the dim side of a gap is in the noise: the
memoryless decoder cannot tell a spot at the edge from one beyond it and rejects the sample
(OUT_OF_FINE_FOV, or TOO_FEW_LIT when the dim elements read below the lit threshold). With
a tight prediction the alternative beyond the edge is excluded by the prior, not by the
sample, so :meth:`QuadrantTrack.resolve` first requires the predicted spot to lie inside
the fine region by the gate's number of its (unwidened) 1-sigma on each axis. (Without
this a prediction that lags a sun leaving the field is confirmed by samples that cannot
contradict it: the likelihood of a dark dim side is flat beyond the edge.) It then fits
spot and intensity to the four signals by maximum a posteriori, the prediction widened by
``inflation`` as a Gaussian prior on the spot, and keeps the result when

* the signals fit (the chi-square of the residual, with the decoder's model tolerance,
  below ``thresholds.max_chi2``),
* the intensity is that of the whole spot (within ``thresholds.intensity_tolerance`` of
  U_max: a spot beyond the edge or partly off the detector holds less light),
* the fitted spot lies inside the widened prior's gate (the sample does not contradict
  the prediction),
* the fitted spot lies in the fine region (``|p_x|, |p_y| <= r - g/2``): there the dim
  side of each gap is still lit, so the sample measures both axes itself. Beyond it the
  sample says nothing of the axis whose dim side is dark; its "decode" would be the
  prediction, not a measurement, and is not published as one.

The result's covariance is the posterior's; the tracker takes out the prior's share before
it updates (:func:`~sun_sensor_ros.core.tracking.update.tracked_update`).
"""

import math
from typing import Tuple

import numpy as np

from sun_sensor_ros.core.flags import Flag
from sun_sensor_ros.core.frames import spot_to_vector
from sun_sensor_ros.core.kernels.frontend import light4
from sun_sensor_ros.core.quadrant.config import QuadrantConfig
from sun_sensor_ros.core.quadrant.kernels import layout as lay
from sun_sensor_ros.core.quadrant.kernels.track import map_fit, spot_sigma_batch
from sun_sensor_ros.core.quadrant.packed import packed
from sun_sensor_ros.core.quadrant.validity import unit_model
from sun_sensor_ros.core.result import DecodeResult
from sun_sensor_ros.core.tracking.model import Prediction, Resolved, TrackModel, UNRESOLVED

__all__ = ['QuadrantTrack', 'TRACK']

#: Gauss-Newton steps of the MAP fit, started at the prediction (it converges in 2-3).
MAP_ITERATIONS = 6
# Ridge on the information matrix (relative to its trace).
_RIDGE = 1e-12


def _spot_scale(angles_rad: np.ndarray, h_mm: float) -> np.ndarray:
    """Return d(spot mm)/d(angle rad) per axis (2,): ``spot = -h tan(alpha)``."""
    return -h_mm / np.cos(angles_rad) ** 2


class QuadrantTrack(TrackModel):
    """Per-axis errors from the model's Fisher information; the fine-field edge resolved."""

    resolvable = int(Flag.OUT_OF_FINE_FOV | Flag.TOO_FEW_LIT)

    def axis_errors(self, result: DecodeResult, cfg: QuadrantConfig
                    ) -> Tuple[np.ndarray, np.ndarray]:
        """Return per-axis 1-sigma (n, 2) rad from the Fisher information, no cells.

        The intensity is the one U_max implies (the decoder's trust check keeps valid rows
        within ``thresholds.intensity_tolerance`` of it). Rows without a decoded spot, or
        all rows when U_max is undefined, get the default split of ``sigma_deg`` (NaN for
        invalid rows, which the tracker does not use).
        """
        sig, half = super().axis_errors(result, cfg)
        spot = np.column_stack([result.extras['spot_x_mm'], result.extras['spot_y_mm']])
        ok = result.valid & np.isfinite(spot).all(axis=1)
        fp = packed(cfg).fp
        if not (ok.any() and math.isfinite(fp[lay.F_I_REF_V])):
            return sig, half
        sp = np.ascontiguousarray(spot[ok])
        inten = np.full(len(sp), fp[lay.F_I_REF_V])
        sd_mm = spot_sigma_batch(sp, inten, float(fp[lay.F_SIGMA_V]) ** 2,
                                 float(fp[lay.F_MODEL_TOL]), float(cfg.u_sat_v), fp,
                                 packed(cfg).src)
        rel = sp - np.array([fp[lay.F_OFFSET_X_MM], fp[lay.F_OFFSET_Y_MM]])
        h = fp[lay.F_HEIGHT_MM]
        # alpha = atan(-p / h): d alpha / d p = -h / (h^2 + p^2)
        dadp = h / (h * h + rel ** 2)
        sd = sd_mm * dadp
        sig[ok] = sd
        return sig, half

    def resolve(self, raw: np.ndarray, prediction: Prediction, cfg: QuadrantConfig
                ) -> Resolved:
        """Decode one rejected sample against ``prediction`` (module docstring)."""
        p = packed(cfg)
        fp = p.fp
        r = np.asarray(raw, dtype=np.float64).reshape(-1)
        if r.shape != (4,) or not np.isfinite(r).all():
            return UNRESOLVED
        u = np.array(light4((r[0], r[1], r[2], r[3]), fp, lay.F_MAP4, lay.F_DARK4_V,
                            lay.F_POLARITY4))
        h = fp[lay.F_HEIGHT_MM]
        off = np.array([fp[lay.F_OFFSET_X_MM], fp[lay.F_OFFSET_Y_MM]])
        ang0 = np.asarray(prediction.angles_rad, dtype=np.float64)
        scale = _spot_scale(ang0, h)
        spot0 = off - h * np.tan(ang0)
        # the prediction itself must exclude a spot beyond the fine region's edge: the
        # sample cannot (that is why it was rejected)
        sd0 = np.abs(scale) * np.sqrt(np.diag(prediction.cov_rad2))
        if np.any(np.abs(spot0) + math.sqrt(prediction.gate_chi2) * sd0
                  > fp[lay.F_FINE_HALF_MM]):
            return UNRESOLVED
        prior = (prediction.inflation ** 2) * (scale[:, None] * prediction.cov_rad2
                                               * scale[None, :])
        try:
            lam = np.linalg.inv(prior)
        except np.linalg.LinAlgError:
            return UNRESOLVED
        i_ref = fp[lay.F_I_REF_V]
        unit = unit_model(spot0[None], cfg)[0]
        tot = float(unit.sum())
        inten = float(u.sum()) / tot if tot > 0.0 else i_ref
        if not (math.isfinite(inten) and inten > 0.0):
            return UNRESOLVED
        x, y, i_fit, c00, c01, c11, chi2 = map_fit(
            u, float(spot0[0]), float(spot0[1]), inten, float(lam[0, 0]), float(lam[0, 1]),
            float(lam[1, 1]), MAP_ITERATIONS, float(cfg.u_sat_v), float(fp[lay.F_SIGMA_V]) ** 2,
            float(fp[lay.F_MODEL_TOL]), fp, p.src)
        theta = np.array([x, y, i_fit])
        cov = np.array([[c00, c01], [c01, c11]])
        d = theta[:2] - spot0
        nis = float(d @ lam @ d)
        i_ok = (math.isfinite(i_ref)
                and abs(theta[2] / i_ref - 1.0) <= fp[lay.F_INTENSITY_TOL])
        fine = bool(np.all(np.abs(theta[:2]) <= fp[lay.F_FINE_HALF_MM]))
        if not (chi2 <= fp[lay.F_MAX_CHI2] and nis <= prediction.gate_chi2 and i_ok and fine
                and np.isfinite(theta).all() and np.isfinite(cov).all()):
            return UNRESOLVED
        vec = spot_to_vector(theta[:2] - off, h)
        ang = np.arctan2(vec[:2], vec[2])
        s = _spot_scale(ang, h)
        cov_ang = cov / (s[:, None] * s[None, :])
        sigma_deg = math.degrees(math.sqrt(max(cov_ang[0, 0] + cov_ang[1, 1], 0.0)))
        return Resolved(vec, sigma_deg, True, cov_ang)


#: The quadrant kind's track model (:func:`sun_sensor_ros.core.tracking.model.track_model`).
TRACK = QuadrantTrack()
