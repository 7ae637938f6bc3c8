# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""The DESCENT array sun-sensor node (``array_sun_sensor``).

Input ``raw``: sensor_msgs/Image mono8, width = pixel count, height 2 (row 0 the X array,
row 1 the Y array) or 2R for R consecutive reads (rows 2r, 2r + 1); each value a readout
code 0 .. 2**readout_bits - 1, pixel 0 at -X (resp. -Y). Outputs as every sensor node
(:mod:`sun_sensor_ros.nodes.base`); status extras ``edges_x`` and ``edges_y`` (edges used
per axis) and the per-axis angles and sigmas of the decoder. The decoder keeps the
jump-rejection history between messages; it restarts when a runtime parameter change
rebuilds the decoder.

Run: ``ros2 run sun_sensor_ros array_sun_sensor --ros-args --params-file
config/descent_array.yaml``.
"""

import math
from typing import Any, Callable, List, Optional, Tuple

import numpy as np

from sun_sensor_ros.core.result import DecodeResult
from sun_sensor_ros.io.image import array_codes_from_image
from sun_sensor_ros.nodes.base import run_node, SensorAdapter, SensorNode

__all__ = ['ArraySunSensorNode', 'NODE_NAME', 'array_adapter', 'main']

NODE_NAME = 'array_sun_sensor'


def _make_decoder(cfg: Any) -> Callable[[Tuple[np.ndarray, np.ndarray]], DecodeResult]:
    from sun_sensor_ros.core.array import ArrayDecoder
    decoder = ArrayDecoder(cfg)
    return lambda codes: decoder.decode(codes[0], codes[1])


def array_adapter() -> SensorAdapter:
    """Return the adapter that plugs the array core into :class:`SensorNode`."""
    from sun_sensor_ros.core.array import ARRAY_PARAMS, ArrayConfig
    return SensorAdapter(
        sensor='array', node_name=NODE_NAME, specs=tuple(ARRAY_PARAMS),
        build_config=ArrayConfig.from_params, convert=array_codes_from_image,
        make_decoder=_make_decoder, invalid_extras={
            'edges_x': 0, 'edges_y': 0, 'angle_x_deg': math.nan, 'angle_y_deg': math.nan,
            'raw_angle_x_deg': math.nan, 'raw_angle_y_deg': math.nan,
            'sigma_x_deg': math.nan, 'sigma_y_deg': math.nan},
        stack=_stack)


def _stack(codes: List[Tuple[np.ndarray, np.ndarray]]
           ) -> Optional[Tuple[np.ndarray, np.ndarray]]:
    """Stack single frames into one batch, or None when their read counts differ."""
    shape = codes[0][0].shape
    if any(cx.shape != shape or cy.shape != shape for cx, cy in codes):
        return None
    return (np.concatenate([cx for cx, _ in codes], axis=0),
            np.concatenate([cy for _, cy in codes], axis=0))


class ArraySunSensorNode(SensorNode):
    """The array sun-sensor node (raw -> sun_vector, status, /diagnostics)."""

    def __init__(self, node_name: str = NODE_NAME, **node_kwargs: Any) -> None:
        """Create the node; raises ParameterError naming a bad parameter."""
        super().__init__(array_adapter(), node_name, **node_kwargs)


def main(args: Optional[List[str]] = None) -> int:
    """Entry point of ``array_sun_sensor``; returns the process exit code."""
    return run_node(ArraySunSensorNode, args, prog=NODE_NAME)


if __name__ == '__main__':
    raise SystemExit(main())
