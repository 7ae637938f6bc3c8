# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""What ``sun_sensors.launch.py`` starts, decided without ROS (no ``launch`` import).

The launch file declares :func:`launch_arguments` (with their choices) and, in an
OpaqueFunction, turns the values it was given into node actions with :func:`plan_launch`;
:meth:`sun_sensor_ros.launching.Launcher.start_plan` starts the same plan where ``launch``
is not installed (tests, the PyPI rclpy wheels). So both paths share every decision:

* ``sim`` and ``use_sim_time`` are booleans spelt as launch's conditions read them
  (:data:`BOOLEAN_VALUES`: ``true``, ``True``, ``1``, ``false``, ``0``, any case);
  :func:`plan_launch` rejects anything else naming the argument, before any node starts;
* every parameter file must exist: a missing one stops the launch with an error naming
  the argument and the file, instead of a node silently running on built-in defaults;
* ``use_sim_time:=true sim:=true``: nodes on sim time only advance with a ``/clock``, so
  the simulator publishes it (``publish_clock``) and stamps with it; the simulator itself
  stays on wall time (its timer drives the clock). ``use_sim_time:=true`` without the
  simulator expects a clock from elsewhere (``sun_sensor_bag play --clock``);
* every kind named in ``sensors`` (default: every registered kind) runs as
  ``sun_sensor_node <kind>`` named after the kind's node in the namespace ``<kind>``, with
  ``<kind>_params`` (default: the kind's shipped file); the simulator is built from the
  same parameter files as the nodes.
"""

from dataclasses import dataclass, field
import os
from typing import Any, Dict, List, Mapping, Tuple

from sun_sensor_ros.core.errors import SunSensorError
from sun_sensor_ros.core.registry import get_kind, kind_names, kinds

__all__ = [
    'BOOLEAN_VALUES',
    'LaunchArgument',
    'LaunchError',
    'NodePlan',
    'launch_arguments',
    'plan_launch',
]

#: A boolean argument's spellings and values: what launch's conditions accept (``IfCondition``
#: lowercases the text and takes true / 1 or false / 0), so ``sim:=True`` means what
#: ``IfCondition('True')`` does.
BOOLEAN_VALUES: Mapping[str, bool] = {'true': True, '1': True, 'false': False, '0': False}


class LaunchError(SunSensorError, ValueError):
    """A launch argument is invalid (the message names the argument and the reason)."""

    def __init__(self, argument: str, reason: str) -> None:
        super().__init__(f"launch argument '{argument}': {reason}")
        self.argument = argument


@dataclass(frozen=True)
class LaunchArgument:
    """One ``DeclareLaunchArgument``: name, default, description, allowed values.

    A ``boolean`` argument declares no ``choices`` (launch would compare the text exactly);
    :func:`plan_launch` reads it with :data:`BOOLEAN_VALUES`.
    """

    name: str
    default: str
    description: str
    choices: Tuple[str, ...] = ()
    boolean: bool = False


@dataclass(frozen=True)
class NodePlan:
    """One node to start: ``launch_ros.actions.Node`` / :meth:`Launcher.start` arguments.

    ``params_files`` come first, ``params`` override them (as ``parameters=[file, dict]``).
    """

    executable: str
    name: str
    namespace: str = ''
    params_files: Tuple[str, ...] = ()
    params: Dict[str, Any] = field(default_factory=dict)
    arguments: Tuple[str, ...] = ()


def launch_arguments(config_dir: str) -> Tuple[LaunchArgument, ...]:
    """Return the launch file's arguments; parameter-file defaults are in ``config_dir``."""
    return (
        LaunchArgument('sim', 'false', 'also start the sun_sensor_sim telemetry simulator '
                       '(true or false, any case, or 1 / 0)', boolean=True),
        LaunchArgument('use_sim_time', 'false', 'nodes follow /clock (bag replay with '
                       '--clock; with sim:=true the simulator publishes it; true or false, '
                       'any case, or 1 / 0)', boolean=True),
        LaunchArgument('sensors', ','.join(kind_names()), 'comma-separated sensor kinds to '
                       'start (' + ', '.join(kind_names()) + ')'),
        LaunchArgument('tracking', 'false', 'the sensor nodes run the tracking estimator '
                       '(tracking.enabled; the gyro on <kind>/imu, which the simulator '
                       'publishes; true or false, any case, or 1 / 0)', boolean=True),
    ) + tuple(
        LaunchArgument(f'{k.name}_params', os.path.join(config_dir, k.params_file),
                       f'parameter YAML of the {k.node_name} node (must exist)')
        for k in kinds()
    ) + (
        LaunchArgument('sim_params', os.path.join(config_dir, 'sun_sensor_sim.yaml'),
                       'parameter YAML of the simulator (must exist when sim:=true)'),
    )


def _boolean(args: Mapping[str, str], arg: LaunchArgument) -> bool:
    value = str(args.get(arg.name, arg.default)).strip()
    if value.lower() not in BOOLEAN_VALUES:
        raise LaunchError(arg.name, f"'{value}' is not a boolean (true or false in any case, "
                          'or 1 or 0, as launch conditions take)')
    return BOOLEAN_VALUES[value.lower()]


def _existing_file(args: Mapping[str, str], arg: LaunchArgument) -> str:
    path = str(args.get(arg.name, arg.default)).strip()
    if not path:
        raise LaunchError(arg.name, 'no parameter file given')
    if not os.path.isfile(path):
        raise LaunchError(arg.name, f"parameter file '{path}' does not exist")
    return os.path.abspath(path)


def plan_launch(args: Mapping[str, str], config_dir: str) -> List[NodePlan]:
    """Validate the launch argument values and return the nodes to start, in order.

    ``args`` maps argument names to their string values (missing ones take their
    defaults). Raises :class:`LaunchError` naming the first bad argument; nothing is
    planned then. Unknown names are an error too (a misspelt argument would be ignored).
    """
    declared = {a.name: a for a in launch_arguments(config_dir)}
    unknown = sorted(set(args) - set(declared))
    if unknown:
        raise LaunchError(unknown[0], f"unknown (known: {', '.join(declared)})")
    sim = _boolean(args, declared['sim'])
    sim_time = _boolean(args, declared['use_sim_time'])
    names = [n.strip() for n in str(args.get('sensors', declared['sensors'].default)).split(',')
             if n.strip()]
    bad = [n for n in names if n not in kind_names()]
    if bad or not names:
        raise LaunchError('sensors', f"'{','.join(bad) or ''}' is not a list of "
                          f"{', '.join(kind_names())}")
    files = {n: _existing_file(args, declared[f'{n}_params']) for n in dict.fromkeys(names)}
    node_params: Dict[str, Any] = {'use_sim_time': sim_time}
    if _boolean(args, declared['tracking']):
        node_params['tracking.enabled'] = True
    nodes = [NodePlan('sun_sensor_node', get_kind(n).node_name, n, (path,),
                      dict(node_params), (n,)) for n, path in files.items()]
    if sim:
        sim_file = _existing_file(args, declared['sim_params'])
        params: Dict[str, Any] = {f'{n}.params_file': path for n, path in files.items()}
        params['sensors'] = list(files)
        if sim_time:
            # The simulator is the clock: on wall time itself, publishing /clock for the rest.
            params.update({'publish_clock': True, 'use_sim_time': False})
        nodes.append(NodePlan('sun_sensor_sim', 'sun_sensor_sim', '', (sim_file,), params))
    return nodes
