# Copyright 2026 sun_sensor_ros contributors
# SPDX-License-Identifier: Apache-2.0
"""Running a node process: executor choice, spinning, the Jazzy init/shutdown idiom."""

import os
import sys
from typing import Any, Callable, List, Optional

import rclpy
from rclpy._rclpy_pybind11 import RCLError
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node

from sun_sensor_ros.errors import ParameterError

__all__ = ['make_executor', 'run_node', 'spin_node']


def make_executor(kind: str, context: Any = None) -> Any:
    """Return an EventsExecutor ('events') or SingleThreadedExecutor ('single_threaded').

    The environment variable ``SUN_SENSOR_EXECUTOR`` overrides ``kind``. ``context`` is the
    rclpy Context (None: the default one).
    """
    env = os.environ.get('SUN_SENSOR_EXECUTOR', '').strip()
    kind = env or kind
    if kind == 'events':
        from rclpy.experimental import EventsExecutor
        return EventsExecutor(context=context)
    if kind == 'single_threaded':
        return SingleThreadedExecutor(context=context)
    raise ParameterError('executor', f"'{kind}' (from SUN_SENSOR_EXECUTOR) is not one of "
                         'events, single_threaded')


def spin_node(node: Node) -> None:
    """Spin ``node`` until shutdown, or until the node sets its ``finished`` attribute.

    SIGINT/SIGTERM shut the context down. ``EventsExecutor.spin()`` was seen to busy-loop
    and ignore SIGTERM; a loop of ``spin_once`` with a timeout checks ``rclpy.ok()`` ten
    times a second instead. A node with a planned end (the simulator's ``duration_s``) sets
    ``finished = True``.
    """
    executor = make_executor(getattr(node, 'executor_kind', 'events'), node.context)
    executor.add_node(node)
    try:
        while rclpy.ok() and not getattr(node, 'finished', False):
            executor.spin_once(timeout_sec=0.1)
    finally:
        executor.remove_node(node)


def run_node(factory: Callable[[], Node], args: Optional[List[str]] = None,
             prog: str = 'sun_sensor_node') -> int:
    """Run a node process: the Jazzy init / spin / shutdown idiom; returns the exit code.

    0 after SIGINT or SIGTERM; 1 for a bad parameter (the message names it); 2 when rcl
    cannot start (for example an unreadable ``--params-file``).
    """
    try:
        rclpy.init(args=args)
    except RCLError as exc:
        print(f'{prog}: error: cannot start: {exc}', file=sys.stderr)
        return 2
    node = None
    code = 0
    try:
        node = factory()
        spin_node(node)
        if getattr(node, 'finished', False) and hasattr(node, 'on_finished'):
            node.on_finished()  # a planned end: let the node flush before it is destroyed
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ParameterError as exc:
        print(f'{prog}: error: {exc}', file=sys.stderr)
        code = 1
    except RCLError as exc:
        if rclpy.ok():
            print(f'{prog}: error: {exc}', file=sys.stderr)
            code = 2
        # else: SIGINT/SIGTERM shut the context down while the node was starting; a clean
        # stop, not an error.
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return code
