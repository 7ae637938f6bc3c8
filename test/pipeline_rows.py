# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Test helpers over the message path: one message's outputs as a row, the path on Images.

The package's one entry is :meth:`sun_sensor_ros.pipeline.serialized.SensorPipeline.run`
(CDR in, CDR out); these run the same steps on Image-like messages and read one message
out of the column-wise :class:`~sun_sensor_ros.pipeline.path.Outputs`, for tests that
compare messages one by one.
"""

from typing import Any, List, NamedTuple, Sequence, Tuple

from sun_sensor_ros.pipeline.path import (convert, decode, Outputs, outputs, SensorState,
                                          StampChecker, stamps_ns)


class OutputRow(NamedTuple):
    """What the outputs of one message carry (besides the input's stamp).

    ``flags`` (with STAMP_ANOMALY), ``anomaly`` ('' or the stamp problem), the vector
    ``x, y, z`` (NaN when invalid), the status ``level`` (0 OK, 1 WARN, 2 ERROR),
    ``message`` and ``values`` [(key, value)], and for a rejected message ``problem`` (the
    warning key) and ``error`` (why).
    """

    flags: int
    anomaly: str
    x: float
    y: float
    z: float
    level: int
    message: str
    values: List[Tuple[str, str]]
    problem: str
    error: str


def output_row(out: Outputs, i: int) -> OutputRow:
    """Return the outputs of message ``i`` of ``out``."""
    x, y, z = out.vectors[i]
    st = out.status
    return OutputRow(out.flags[i], out.anomalies[i], x, y, z, st.levels[i], st.messages[i],
                     st.values(i), out.problems[i], out.errors[i])


def run_path(images: Sequence[Any], state: SensorState, checker: StampChecker) -> Outputs:
    """Run the message path on Image-like messages: convert, decode, outputs."""
    stamps = [(int(m.header.stamp.sec), int(m.header.stamp.nanosec)) for m in images]
    conv = convert(images, state)
    return outputs(decode(conv, stamps_ns(stamps), state), conv, stamps, checker)
