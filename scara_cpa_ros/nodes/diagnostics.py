"""Statuses as diagnostic_msgs/DiagnosticArray, and the core's log lines in a node's log."""

from __future__ import annotations

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node

from scara_cpa_ros.status import Level, StatusReport


def diagnostic(node: Node, name: str, report: StatusReport) -> DiagnosticArray:
    """One status of the node, named `name`, stamped now."""
    status = DiagnosticStatus(
        level=bytes([report.level]),
        name=name,
        message=report.message,
        hardware_id=node.get_fully_qualified_name(),
        values=[KeyValue(key=k, value=v) for k, v in report.values.items()],
    )
    array = DiagnosticArray(status=[status])
    array.header.stamp = node.get_clock().now().to_msg()
    return array


def status_report(status: DiagnosticStatus) -> StatusReport:
    """The level, text and values of a received status (a level diagnostic_msgs does not define counts as ERROR)."""
    values = {kv.key: kv.value for kv in status.values}
    try:
        level = Level(status.level[0]) if len(status.level) == 1 else Level.ERROR
    except ValueError:
        level = Level.ERROR
    return StatusReport(level, status.message, values)


def log_line(node: Node, level: Level, text: str) -> None:
    """A line in the node's log at its level (rclpy wants one severity per call site)."""
    if level == Level.ERROR:
        node.get_logger().error(text)
    elif level == Level.WARN:
        node.get_logger().warning(text)
    else:
        node.get_logger().info(text)
