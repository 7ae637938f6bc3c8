# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""What ``spacecraft.launch.py`` starts, decided without ROS (as :mod:`launch_plan`).

The fusion YAML (``fusion_params``, default ``config/spacecraft_fusion.yaml``) names the
spacecraft's sensors; each is a registered kind, run as ``sun_sensor_node <kind>`` in its
namespace from that file with ``<kind>_params`` (default the kind's shipped file), then
``sun_sensor_fusion`` with the fusion YAML. ``sim:=true`` adds ``sun_sensor_sim`` with
``body_frame_file`` the fusion YAML (each kind sees the tumbling body's sun through its
mounting there) and the CSS lit by a 30 % Earth albedo. Every file must exist and every
sensor's namespace must be ``/<kind>`` when simulated (the simulator publishes
``<kind>/raw``); a bad value is a :class:`~sun_sensor_ros.launch_plan.LaunchError` naming
the argument before anything starts.
"""

import os
from typing import Any, Dict, List, Mapping, Tuple

from sun_sensor_ros.core.errors import SunSensorError
from sun_sensor_ros.core.fusion import FusionConfig
from sun_sensor_ros.core.fusion.config import NODE_NAME
from sun_sensor_ros.core.registry import get_kind, kind_names, kinds
from sun_sensor_ros.io.params import load_params_file
from sun_sensor_ros.launch_plan import BOOLEAN_VALUES, LaunchArgument, LaunchError, NodePlan

__all__ = ['plan_spacecraft', 'spacecraft_arguments']

FUSION_FILE = 'spacecraft_fusion.yaml'


def spacecraft_arguments(config_dir: str) -> Tuple[LaunchArgument, ...]:
    """Return the launch file's arguments; file defaults are in ``config_dir``."""
    return (
        LaunchArgument('sim', 'false', 'also start sun_sensor_sim: a tumbling spacecraft '
                       '(true or false, any case, or 1 / 0)', boolean=True),
        LaunchArgument('fusion_params', os.path.join(config_dir, FUSION_FILE),
                       'fusion YAML: the sensors, their namespaces and mountings'),
        LaunchArgument('sim_params', os.path.join(config_dir, 'sun_sensor_sim.yaml'),
                       'parameter YAML of the simulator (with sim:=true)'),
    ) + tuple(LaunchArgument(f'{k.name}_params', os.path.join(config_dir, k.params_file),
                             f'parameter YAML of the {k.node_name} node') for k in kinds())


def _file(args: Mapping[str, str], arg: LaunchArgument) -> str:
    path = str(args.get(arg.name, arg.default)).strip()
    if not path or not os.path.isfile(path):
        raise LaunchError(arg.name, f"parameter file '{path}' does not exist")
    return os.path.abspath(path)


def plan_spacecraft(args: Mapping[str, str], config_dir: str) -> List[NodePlan]:
    """Validate the argument values and return the nodes to start, in order."""
    declared = {a.name: a for a in spacecraft_arguments(config_dir)}
    unknown = sorted(set(args) - set(declared))
    if unknown:
        raise LaunchError(unknown[0], f"unknown (known: {', '.join(declared)})")
    sim_text = str(args.get('sim', declared['sim'].default)).strip()
    if sim_text.lower() not in BOOLEAN_VALUES:
        raise LaunchError('sim', f"'{sim_text}' is not a boolean (true or false in any case, "
                          'or 1 or 0, as launch conditions take)')
    sim = BOOLEAN_VALUES[sim_text.lower()]
    fusion_file = _file(args, declared['fusion_params'])
    try:
        cfg = FusionConfig.from_params(load_params_file(fusion_file, NODE_NAME))
    except SunSensorError as exc:
        raise LaunchError('fusion_params', f"'{fusion_file}': {exc}") from None
    bad = [n for n in cfg.names if n not in kind_names()]
    if bad:
        raise LaunchError('fusion_params', f"sensor '{bad[0]}' is not a kind "
                          f"({', '.join(kind_names())})")
    files = {n: _file(args, declared[f'{n}_params']) for n in cfg.names}
    nodes = [NodePlan('sun_sensor_node', get_kind(m.name).node_name, m.namespace.strip('/'),
                      (files[m.name],), {}, (m.name,)) for m in cfg.sensors]
    if sim:
        wrong = [m.name for m in cfg.sensors if m.namespace.strip('/') != m.name]
        if wrong:
            raise LaunchError('fusion_params', f"simulated sensor '{wrong[0]}' must be in "
                              f'namespace /{wrong[0]} (the simulator publishes {wrong[0]}/raw)')
        params: Dict[str, Any] = {f'{n}.params_file': p for n, p in files.items()}
        params.update({'sensors': list(cfg.names), 'body_frame_file': fusion_file,
                       'motion.kind': 'tumble', 'motion.tumble_rate_deg_s': 6.0})
        if 'css' in cfg.names:
            params['css.earth_albedo'] = 0.3
        nodes.append(NodePlan('sun_sensor_sim', 'sun_sensor_sim', '',
                              (_file(args, declared['sim_params']),), params))
    nodes.append(NodePlan('sun_sensor_fusion', NODE_NAME, '', (fusion_file,), {}))
    return nodes
