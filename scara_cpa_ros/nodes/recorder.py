"""recorder: writes topics to a rosbag2 directory with MCAP storage, passing serialized messages through."""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.validate_full_topic_name import validate_full_topic_name

from scara_cpa_ros.bag.qos import matching_policies
from scara_cpa_ros.bag.status import RecorderStatus
from scara_cpa_ros.bag.writer import FLUSH_PERIOD_S, BagWriter
from scara_cpa_ros.errors import BagError, ScaraCpaError
from scara_cpa_ros.files import output_directory, plain_name
from scara_cpa_ros.graph.parameters import RecorderParameters
from scara_cpa_ros.nodes.base import ScaraCpaNode, run
from scara_cpa_ros.nodes.diagnostics import diagnostic
from scara_cpa_ros.nodes.drained import DrainedSubscriptions
from scara_cpa_ros.nodes.messages import message_class
from scara_cpa_ros.nodes.qos import LATCHED, offered_qos_of, subscription_qos
from scara_cpa_ros.status import Level
from scara_cpa_ros.topics import RECORDER_STATUS


class Recorder(ScaraCpaNode):
    """Subscribes to each requested topic once a publisher offers it, with a QoS that matches them all."""

    NODE_NAME = "recorder"

    def __init__(self) -> None:
        super().__init__()
        p = self.declare(RecorderParameters())
        for topic in p.topics:
            if not topic.startswith("/"):
                raise ScaraCpaError(f"parameter topics: {topic!r} is not a full topic name: begin it with '/'")
            validate_full_topic_name(topic)  # an invalid one: one line (base.start_problem), not a silent wait
        name = plain_name(p.bag_name, "parameter bag_name") if p.bag_name else time.strftime("campaign_%Y%m%d_%H%M%S")
        self.path = output_directory(Path(p.bag_directory), "parameter bag_directory") / name
        try:
            self.writer = BagWriter(self.path, {"recorded_by": "scara_cpa_ros recorder"}, resume=p.resume)
        except BagError as error:
            raise ScaraCpaError(str(error)) from None
        if self.writer.dropped_on_resume:
            self.get_logger().warning(
                f"{self.path}: {self.writer.dropped_on_resume} messages of corrupt chunks left out of the earlier files"
            )
        self.wanted = list(p.topics)
        self.recorded: dict[str, bool] = {}
        """Per topic discovered: whether it is recorded (False: its type could not be)."""
        self.received = 0
        self.failure: str | None = None
        self.dropped = 0
        self.status_pub = self.create_publisher(DiagnosticArray, RECORDER_STATUS, LATCHED)
        # Serialized messages pass into the bag as they come, stamped with their reception time.
        self.drained = DrainedSubscriptions(self, self._write)
        self.create_timer(p.discovery_period_s, self._discover)
        self.create_timer(FLUSH_PERIOD_S, self._flush)
        self.get_logger().info(f"recording {len(self.wanted)} topics into {self.path}")

    def _discover(self) -> None:
        types = dict(self.get_topic_names_and_types())
        for topic in self.wanted:
            if topic in self.recorded or topic not in types:
                continue
            publishers = self.get_publishers_info_by_topic(topic)
            if not publishers:
                continue
            type_name = types[topic][0]
            offered = [offered_qos_of(info.qos_profile) for info in publishers]
            qos = subscription_qos(*matching_policies(offered))
            try:
                message_type = message_class(type_name)
                self.writer.add_topic(topic, type_name, offered)
            except ScaraCpaError as error:
                self.get_logger().error(f"{topic}: {error}; not recorded")
                self.recorded[topic] = False
                continue
            self.drained.add(message_type, topic, qos, raw=True)
            self.recorded[topic] = True
            self.get_logger().info(f"recording {topic} ({type_name})")
            self._status()

    def _status(self) -> None:
        recorded = tuple(t for t, kept in self.recorded.items() if kept)
        level = Level.ERROR if self.failure else Level.OK
        status = RecorderStatus(level, recorded, self.received, os.getpid(), self.failure or "")
        self.status_pub.publish(diagnostic(self, "recorder", status.report()))

    def _write(self, topic: str, data: bytes, log_time_ns: int) -> None:
        if self.failure:
            self.dropped += 1
            return
        try:
            self.writer.write(topic, log_time_ns, data)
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
        self._status()

    def close(self) -> None:
        # The ROS context may be gone by now (Ctrl-C): say it on stderr, not through rosout.
        self.drained.close()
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
    return run(Recorder, args)


if __name__ == "__main__":
    raise SystemExit(main())
