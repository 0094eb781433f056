"""What every node shares: QoS profiles, stamps, the spin of main(), parameter helpers."""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable
from typing import Any

import rclpy
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from scara_cpa_ros.errors import ScaraCpaError

# Reliable and volatile: data and commands.
RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
# Reliable and transient-local ("latched"): a subscriber that starts later still gets the last message.
LATCHED = QoSProfile(
    depth=1,
    history=HistoryPolicy.KEEP_LAST,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)

# The campaign's data (readings, tied poses): latched with a history, so that a subscriber that
# matches late, or starts again, still receives every point of the campaign so far.
TIED = QoSProfile(
    depth=1000,
    history=HistoryPolicy.KEEP_LAST,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)

OK, WARN, ERROR = DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR


def stamp_ns(stamp: Time) -> int:
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def to_stamp(ns: int) -> Time:
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def diagnostic(node: Node, name: str, level: bytes, message: str, values: dict[str, Any]) -> DiagnosticArray:
    status = DiagnosticStatus(
        level=level,
        name=name,
        message=message,
        hardware_id=node.get_fully_qualified_name(),
        values=[KeyValue(key=k, value=str(v)) for k, v in values.items()],
    )
    array = DiagnosticArray(status=[status])
    array.header.stamp = node.get_clock().now().to_msg()
    return array


def message_class(type_name: str) -> type:
    """The Python class of a type such as geometry_msgs/msg/PointStamped; a ScaraCpaError if absent."""
    try:
        package, kind, name = type_name.split("/")
        return getattr(importlib.import_module(f"{package}.{kind}"), name)
    except (ValueError, ImportError, AttributeError):
        raise ScaraCpaError(f"message type {type_name} is not installed here: leave its topic out") from None


def run(make_node: Callable[[], Node], name: str, args: list[str] | None = None) -> int:
    """Spins a node until Ctrl-C, SIGTERM or its own request to stop; always cleans up.

    A node that cannot start (a bad parameter) says why in one line on stderr and exits with 2.
    """
    rclpy.init(args=args)
    node = None
    executor = SingleThreadedExecutor()
    try:
        try:
            node = make_node()
        except (ScaraCpaError, ParameterException) as error:
            sys.stderr.write(f"{name}: error: {error}; see msg_docs/topics.md for its parameters\n")
            return 2
        executor.add_node(node)
        while rclpy.ok() and not getattr(node, "finished", False):
            executor.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        executor.shutdown()
        if node is not None:
            close = getattr(node, "close", None)
            if close is not None:
                close()
            node.destroy_node()
        rclpy.try_shutdown()
    return int(getattr(node, "exit_code", 0))
