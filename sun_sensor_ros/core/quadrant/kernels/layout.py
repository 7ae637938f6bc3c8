# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Index constants of the packed kernel parameters, and the integer codes the kernels use.

A :class:`~sun_sensor_ros.core.quadrant.config.QuadrantConfig` is packed once
(:func:`sun_sensor_ros.core.quadrant.packed.packed`) into a float64 array ``fp`` (indices
``F_*``), an int64 array ``ip`` (indices ``I_*``) and the source-disc points ``src`` (M, 3)
``[q_x mm, q_y mm, weight]``. A ``4`` before the unit (``F_GAIN4``, ``F_DARK4_V``) starts four
values, channels [A, B, C, D].
The kernels read these module globals as compile-time constants.
"""

from sun_sensor_ros.core.flags import Flag, INVALID
from sun_sensor_ros.core.kernels.regression import N_R

# ---- fp: geometry (mm) -------------------------------------------------------------------
F_RADIUS_MM = 0           # spot radius r = d / 2
F_HALF_GAP_MM = 1         # g / 2
F_ELEMENT_MM = 2          # element side L
F_INNER_LIM_MM = 3        # g/2 + L - r: inside |x|, |y| <= this no outer element edge is hit
F_FINE_HALF_MM = 4        # r - g/2: half-width of the fine region (check 1)
F_START_HALF_MM = 5       # the forward fit's start is clamped to +-this
F_HEIGHT_MM = 6           # pinhole height h
F_OFFSET_X_MM = 7         # pinhole offset over the detector centre
F_OFFSET_Y_MM = 8
F_EDGE_MM = 9             # r + g/2: a spot centre just beyond the fine region (check 6)
# ---- fp: signal chain ----------------------------------------------------------------------
F_GAIN4 = 10              # channel gains
F_UNIT_GAIN4 = 14         # gain / (pi r^2): signal per mm^2 of spot at unit intensity
F_DARK4_V = 18            # dark offsets
F_SIGMA_V = 22            # per-channel 1-sigma including the ADC rounding
F_NEG_LIMIT_V = 23        # a dark-subtracted channel below this is impossible (BAD_INPUT)
F_HIGH_LIMIT_V = 24       # a raw channel above this is impossible (inf: analog input)
F_SUN_PRESENCE_V = 25
F_LIT_FRACTION = 26
F_SAT_LEVEL_V = 27        # a channel at or above this counts as clipped
F_U_SAT_V = 28
F_PLAIN_U_SAT_V = 29      # U_sat of the unclipped rows' forward fit (inf after eq. 23-26)
F_CROSSTALK_K = 30
F_U_MAX_V = 31
F_I_REF_V = 32            # model intensity implied by U_max (nan when undefined)
# ---- fp: calibration and decoder constants -------------------------------------------------
F_POLY_X4 = 33
F_POLY_Y4 = 37
F_K_G = 41
F_GAP_RELAXATION = 42
F_MAX_STEP_MM = 43
# ---- fp: validity thresholds ----------------------------------------------------------------
F_MODEL_TOL = 44          # the decoder's systematic signal error, fraction of the intensity
F_DARK_SIDE_T2 = 45       # dark_side_sigma^2
F_MAX_CHI2 = 46
F_INTENSITY_TOL = 47
F_MAX_SIGMA_DEG = 48
F_LEAK_UNCERTAINTY = 49
F_FAR_TOLERANCE = 50
F_CORNER_LIGHT4_V = 51    # light of a spot wholly on element A, B, C, D just beyond the edges
F_POLARITY4 = 55          # front-end signs: light = polarity * (raw[map] - dark)
F_MAP4 = 59               # front-end channel map: channel k reads raw column map[k]
F_REGRESSION = 63         # the regression block (core.kernels.regression, N_R values)
N_F = F_REGRESSION + N_R

# ---- ip --------------------------------------------------------------------------------------
I_METHOD = 0              # METHOD_* below
I_SATURATION = 1          # SAT_* below
I_MAX_CLIPPED = 2         # clipped channels the saturation method corrects (0, 1, 2)
I_ITER_PLAIN = 3          # Gauss-Newton steps of an unclipped row
I_POINT_PLAIN = 4         # ... of which the first ones on the point-source model
I_ITER_CENSORED = 5       # the same for a censored (clipped) row
I_POINT_CENSORED = 6
I_GAP_ITERATIONS = 7      # passes of the gap-corrected polynomial (eq. 3-14)
I_MIN_LIT = 8
I_NOT_CALIBRATED = 9      # 1: the polynomial rows get NOT_CALIBRATED
I_CHECK6 = 10             # CHECK6_* below
N_I = 11

METHOD_POLYNOMIAL = 0
METHOD_POLYNOMIAL_GAPS = 1
METHOD_FORWARD = 2
METHOD_REGRESSION = 3
SAT_NONE = 0
SAT_PAPER = 1
SAT_CENSORED = 2
CHECK6_OFF = 0            # no crosstalk or no U_max: a lit dim side is light (check 2)
CHECK6_REJECT = 1         # no spot beyond the edge fits on one element: clipped rows fail
CHECK6_TEST = 2           # test the beyond-the-edge alternatives

# saturated_channel code of a row with two or more clipped channels.
SEVERAL = 4

# Flag bits as plain ints (numba freezes them into the compiled code).
BAD_INPUT = int(Flag.BAD_INPUT)
NO_SUN = int(Flag.NO_SUN)
TOO_FEW_LIT = int(Flag.TOO_FEW_LIT)
SATURATED_UNCORRECTABLE = int(Flag.SATURATED_UNCORRECTABLE)
SATURATED_COMPENSATED = int(Flag.SATURATED_COMPENSATED)
OUT_OF_FINE_FOV = int(Flag.OUT_OF_FINE_FOV)
INTENSITY_MISMATCH = int(Flag.INTENSITY_MISMATCH)
NOT_CALIBRATED = int(Flag.NOT_CALIBRATED)
INVALID_BITS = int(INVALID)
