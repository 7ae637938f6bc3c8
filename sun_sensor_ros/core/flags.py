# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Validity flags shared by both sensor families.

Each decoded sample carries a ``uint32`` bitmask of :class:`Flag`. A sample is *invalid*
when any bit of :data:`INVALID` is set (its vector is NaN, status level ERROR); it is
*degraded* when it is valid but a bit of :data:`DEGRADED` is set (status level WARN).
The bit values are part of the output contract: never renumber them, only append.
"""

from enum import IntFlag
from typing import List

import numpy as np

__all__ = [
    'DEGRADED',
    'Flag',
    'INVALID',
    'LEVEL_ERROR',
    'LEVEL_OK',
    'LEVEL_WARN',
    'flag_names',
    'is_valid',
    'status_level',
]


class Flag(IntFlag):
    """Bits of the per-sample validity mask."""

    NONE = 0
    NO_SUN = 1 << 0                   # signal below the sun-presence threshold
    TOO_FEW_LIT = 1 << 1              # quadrant: fewer lit quadrants than required
    OUT_OF_FINE_FOV = 1 << 2          # quadrant: spot outside the fine (3-4 lit) region
    OUT_OF_FOV = 1 << 3               # array: angle outside the decodable field of view
    SATURATED_COMPENSATED = 1 << 4    # quadrant: clipped channel(s) recovered
    SATURATED_UNCORRECTABLE = 1 << 5  # quadrant: clipping that cannot be undone
    BAD_INPUT = 1 << 6                # malformed, non-finite or impossible raw data
    AMBIGUOUS = 1 << 7                # array: edge pattern matches more than one shift
    READOUT_ERROR = 1 << 8            # array: corrupted readout (pattern inconsistent)
    OUTLIER_REJECTED = 1 << 9         # array: jump > limit against previous readouts
    DEAD_PIXELS_MASKED = 1 << 10      # array: dead/stuck pixels masked before decoding
    EDGES_REJECTED = 1 << 11          # array: some edges dropped as disagreeing
    EDGES_DISAGREE = 1 << 12          # array: the edges do not agree on one angle
    STAMP_ANOMALY = 1 << 13           # stamp zero, repeated or going backwards
    NOT_CALIBRATED = 1 << 14          # decoder running on uncalibrated defaults
    TRACKED = 1 << 15                 # decoded against the tracker's prediction (core/tracking)
    INTENSITY_MISMATCH = 1 << 16      # quadrant: fitted light far from the one U_max implies


INVALID = (Flag.NO_SUN | Flag.TOO_FEW_LIT | Flag.OUT_OF_FINE_FOV | Flag.OUT_OF_FOV
           | Flag.SATURATED_UNCORRECTABLE | Flag.BAD_INPUT | Flag.AMBIGUOUS
           | Flag.READOUT_ERROR | Flag.OUTLIER_REJECTED | Flag.EDGES_DISAGREE
           | Flag.INTENSITY_MISMATCH)
# A TRACKED sample is valid, but it is not independent of the samples before it (the
# prediction chose its alternative and bounds what the sample alone leaves open): WARN.
DEGRADED = (Flag.SATURATED_COMPENSATED | Flag.DEAD_PIXELS_MASKED | Flag.EDGES_REJECTED
            | Flag.STAMP_ANOMALY | Flag.NOT_CALIBRATED | Flag.TRACKED)

# diagnostic_msgs/DiagnosticStatus levels (bytes 0, 1, 2), repeated here to stay ROS-free.
LEVEL_OK = 0
LEVEL_WARN = 1
LEVEL_ERROR = 2


def is_valid(flags: np.ndarray) -> np.ndarray:
    """Return a boolean array, True where no INVALID bit is set. Shape follows ``flags``."""
    return (np.asarray(flags, dtype=np.uint32) & np.uint32(int(INVALID))) == 0


def status_level(flags: int) -> int:
    """Map one sample's flags to a DiagnosticStatus level (OK, WARN or ERROR)."""
    flags = int(flags)
    if flags & int(INVALID):
        return LEVEL_ERROR
    if flags & int(DEGRADED):
        return LEVEL_WARN
    return LEVEL_OK


def flag_names(flags: int) -> List[str]:
    """Return the names of the bits set in ``flags``, lowest bit first."""
    flags = int(flags)
    return [f.name for f in Flag if f.value and flags & f.value and f.name]
