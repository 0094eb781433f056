"""recorder: writes topics to a rosbag2 directory with MCAP storage, passing serialized messages through."""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from scara_cpa_ros.bag.writer import FLUSH_PERIOD_S, BagWriter
from scara_cpa_ros.errors import BagError, ScaraCpaError
from scara_cpa_ros.nodes.common import ERROR, LATCHED, diagnostic, message_class, run
from scara_cpa_ros.topics import (
    CALIBRATION_AXES,
    CALIBRATION_BASE,
    CALIBRATION_RESULT,
    CALIBRATION_STATUS,
    JOINT_COMMAND,
    JOINT_STATES,
    PLAN,
    SEQUENCER_STATUS,
    TRACKER_POINT,
    TRACKER_STATUS,
    sweep_pose_topic,
)

RECORDER_STATUS = "/recorder/status"

DEFAULT_TOPICS = [
    PLAN, JOINT_COMMAND, JOINT_STATES, TRACKER_POINT, TRACKER_STATUS, SEQUENCER_STATUS,
    *(sweep_pose_topic(k) for k in range(1, 5)),
    CALIBRATION_RESULT, CALIBRATION_BASE, CALIBRATION_AXES, CALIBRATION_STATUS,
]  # fmt: skip


def _duration(value: Any) -> dict[str, int]:
    ns = int(value.nanoseconds)
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


def qos_v9(profile: QoSProfile) -> dict[str, Any]:
    """A publisher's offered QoS as rosbag2's metadata version 9 writes it."""
    return {
        "history": profile.history.name.lower(),
        "depth": int(profile.depth),
        "reliability": profile.reliability.name.lower(),
        "durability": profile.durability.name.lower(),
        "deadline": _duration(profile.deadline),
        "lifespan": _duration(profile.lifespan),
        "liveliness": profile.liveliness.name.lower(),
        "liveliness_lease_duration": _duration(profile.liveliness_lease_duration),
        "avoid_ros_namespace_conventions": bool(profile.avoid_ros_namespace_conventions),
    }


class Recorder(Node):
    """Subscribes to each requested topic once a publisher offers it, with a QoS that matches them all."""

    def __init__(self) -> None:
        super().__init__("recorder")
        defaults = {
            "bag_directory": "bags",
            "bag_name": "",
            "topics": DEFAULT_TOPICS,
            "discovery_period_s": 0.2,
            "resume": False,
        }
        p = {name: self.declare_parameter(name, value).value for name, value in defaults.items()}
        name = p["bag_name"] or time.strftime("campaign_%Y%m%d_%H%M%S")
        self.path = Path(p["bag_directory"]) / name
        try:
            self.writer = BagWriter(self.path, {"recorded_by": "scara_cpa_ros recorder"}, resume=bool(p["resume"]))
        except BagError as error:
            raise ScaraCpaError(str(error)) from None
        self.wanted = list(p["topics"])
        self.subscriptions_by_topic: dict[str, Any] = {}
        self.received = 0
        self.failure: str | None = None
        self.dropped = 0
        self.status_pub = self.create_publisher(DiagnosticArray, RECORDER_STATUS, LATCHED)
        self.create_timer(float(p["discovery_period_s"]), self._discover)
        self.create_timer(FLUSH_PERIOD_S, self._flush)
        self.get_logger().info(f"recording {len(self.wanted)} topics into {self.path}")

    def _discover(self) -> None:
        types = dict(self.get_topic_names_and_types())
        for topic in self.wanted:
            if topic in self.subscriptions_by_topic or topic not in types:
                continue
            publishers = self.get_publishers_info_by_topic(topic)
            if not publishers:
                continue
            type_name = types[topic][0]
            offered = [qos_v9(info.qos_profile) for info in publishers]
            # Like rosbag2: reliable and transient-local only when every publisher offers them.
            reliable = all(i.qos_profile.reliability == ReliabilityPolicy.RELIABLE for i in publishers)
            latched = all(i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for i in publishers)
            qos = QoSProfile(
                depth=1000,
                reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
                durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
            )
            try:
                message_type = message_class(type_name)
                self.writer.add_topic(topic, type_name, offered)
            except ScaraCpaError as error:
                self.get_logger().error(f"{topic}: {error}; not recorded")
                self.subscriptions_by_topic[topic] = None
                continue
            self.subscriptions_by_topic[topic] = self.create_subscription(
                message_type, topic, lambda data, t=topic: self._write(t, data), qos, raw=True
            )
            self.get_logger().info(f"recording {topic} ({type_name})")

    def _write(self, topic: str, data: bytes) -> None:
        if self.failure:
            self.dropped += 1
            return
        try:
            self.writer.write(topic, self.get_clock().now().nanoseconds, data)
        except OSError as error:
            self._fail(error)
            return
        self.received += 1

    def _flush(self) -> None:
        if self.failure:
            return
        try:
            self.writer.flush()
        except OSError as error:
            self._fail(error)

    def _fail(self, error: OSError) -> None:
        """The disk refused a write: stop recording, say so, keep what is on disk readable."""
        self.failure = (
            f"recording stopped: cannot write {self.path} ({error.strerror}): free space; what was written is "
            f"kept: scara-cpa bag recover {self.path}"
        )
        self.get_logger().error(self.failure)
        self.status_pub.publish(diagnostic(self, "recorder", ERROR, self.failure, {"messages": self.received}))

    def close(self) -> None:
        # The ROS context may be gone by now (Ctrl-C): say it on stderr, not through rosout.
        if self.failure:
            sys.stderr.write(f"recorder: {self.failure} ({self.received} messages kept, {self.dropped} dropped)\n")
            return
        try:
            self.writer.close()
        except BagError as error:
            sys.stderr.write(f"recorder: {error}\n")
            return
        sys.stderr.write(f"recorder: bag closed: {self.path} ({self.received} messages)\n")


def main(args: list[str] | None = None) -> int:
    return run(Recorder, "recorder", args)


if __name__ == "__main__":
    raise SystemExit(main())
