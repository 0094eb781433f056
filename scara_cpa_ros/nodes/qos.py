"""The QoS profiles of the graph, and a publisher's QoS as rosbag2 records it (msg_docs/topics.md)."""

from __future__ import annotations

from typing import Any

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from scara_cpa_ros.bag.qos import offered_qos

# Reliable and volatile: data and commands.
RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
# Reliable and volatile with a deep history: the streams (joint states, the tracker's continuous mode, the true
# target), a batch every 20 ms. A reader that a loaded machine keeps from taking some is sent them again only
# while the publisher still holds them: 60 s of batches rather than 2 s.
STREAMED = QoSProfile(depth=3000, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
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
