"""The base of the package's nodes, and the spin that every node's main() runs."""

from __future__ import annotations

import sys
from collections.abc import Callable, Mapping
from typing import Any, ClassVar, TypeVar

import rclpy
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node

from scara_cpa_ros.errors import ScaraCpaError

T = TypeVar("T")


class ScaraCpaNode(Node):
    """A node with its parameters declared from a table of defaults, a flag to stop, and a close."""

    NODE_NAME: ClassVar[str]

    def __init__(self) -> None:
        super().__init__(self.NODE_NAME)
        self.finished = False
        """Set by the node when its work is done: run() then returns."""

    def declare_defaults(
        self, defaults: Mapping[str, Any], ranges: Mapping[str, tuple[float, float]] | None = None
    ) -> dict[str, Any]:
        """Declares each parameter with its default and, where `ranges` gives one, its range (inclusive:
        a value outside it stops the node with one line, and `ros2 param describe` shows it); returns
        the values given (or the defaults)."""
        ranges = ranges or {}
        values = {}
        for name, value in defaults.items():
            descriptor = ParameterDescriptor()
            if name in ranges:
                low, high = ranges[name]
                if isinstance(value, int) and not isinstance(value, bool):
                    descriptor.integer_range = [IntegerRange(from_value=int(low), to_value=int(high), step=1)]
                else:
                    descriptor.floating_point_range = [FloatingPointRange(from_value=float(low), to_value=float(high))]
            values[name] = self.declare_parameter(name, value, descriptor).value
        return values

    def close(self) -> None:
        """Called once when the node stops, before it is destroyed; the ROS context may be gone."""


def run(node_class: type[ScaraCpaNode], args: list[str] | None = None) -> int:
    """Spins a node until Ctrl-C, SIGTERM or its own `finished`; always closes it.

    A node that cannot start (a bad parameter) says why in one line on stderr and exits with 2.
    """
    rclpy.init(args=args)
    node: ScaraCpaNode | None = None
    executor = SingleThreadedExecutor()
    try:
        try:
            node = node_class()
        except (ScaraCpaError, ParameterException) as error:
            sys.stderr.write(f"{node_class.NODE_NAME}: error: {error}; see msg_docs/topics.md for its parameters\n")
            return 2
        executor.add_node(node)
        while rclpy.ok() and not node.finished:
            executor.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        executor.shutdown()
        if node is not None:
            node.close()
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


def in_this_process(make: Callable[[], Node], work: Callable[[Node, SingleThreadedExecutor], T]) -> T:
    """Runs `work(node, executor)` on a node made by `make` in this process (a command's probe), then
    ends the node and the ROS context whatever happens."""
    rclpy.init()
    node = make()
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        return work(node, executor)
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
