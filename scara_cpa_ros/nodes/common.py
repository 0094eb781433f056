"""What the nodes share: QoS profiles, stamps as messages, diagnostics, message classes by name."""

from __future__ import annotations

import importlib
from typing import Any

import numpy as np
from builtin_interfaces.msg import Duration, Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from scara_cpa_ros.bag.qos import offered_qos
from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.robot.description import RobotDescription
from scara_cpa_ros.stamps import NS_PER_S, stamp_parts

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


def to_stamp(ns: int) -> Time:
    sec, nanosec = stamp_parts(ns)
    return Time(sec=sec, nanosec=nanosec)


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


def offered_qos_of(profile: QoSProfile) -> dict[str, Any]:
    """A publisher's QoS (from the graph) as rosbag2's metadata version 9 records it."""
    return offered_qos(
        depth=profile.depth,
        reliability=profile.reliability.name.lower(),
        durability=profile.durability.name.lower(),
        history=profile.history.name.lower(),
        deadline_ns=profile.deadline.nanoseconds,
        lifespan_ns=profile.lifespan.nanoseconds,
        liveliness=profile.liveliness.name.lower(),
        liveliness_lease_duration_ns=profile.liveliness_lease_duration.nanoseconds,
        avoid_ros_namespace_conventions=profile.avoid_ros_namespace_conventions,
    )


def subscription_qos(reliable: bool, transient_local: bool, depth: int = 1000) -> QoSProfile:
    """A subscription's (or replaying publisher's) QoS from bag.qos.matching_policies."""
    return QoSProfile(
        depth=depth,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if transient_local else DurabilityPolicy.VOLATILE,
    )


MIN_MOVE_S = 0.05
"""The shortest time_from_start commanded: a controller takes a point due now as a jump."""


def rest_to_rest_trajectory(
    robot: RobotDescription, joint_names: list[str], start: np.ndarray, goal: np.ndarray
) -> tuple[JointTrajectory, float]:
    """One point, at rest, reached in the time the joint limits allow from `start` (at least MIN_MOVE_S;
    header stamp 0: start on receipt, as JointTrajectoryController reads it); and that time, s."""
    seconds = max(robot.move_duration(start, goal), MIN_MOVE_S)
    point = JointTrajectoryPoint(positions=goal.tolist(), velocities=[0.0] * len(goal))
    sec, nanosec = stamp_parts(round(seconds * NS_PER_S))
    point.time_from_start = Duration(sec=sec, nanosec=nanosec)
    return JointTrajectory(joint_names=list(joint_names), points=[point]), seconds
