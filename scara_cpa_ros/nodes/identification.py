"""identification: identifies the calibration from tied points, live or from a bag, and latches the result; its
logic is scara_cpa_ros.identification.Collector."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any, assert_never

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped, PoseArray, PoseWithCovarianceStamped, TransformStamped
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState, PointCloud2
from std_msgs.msg import String
from std_srvs.srv import Trigger
from visualization_msgs.msg import MarkerArray

from scara_cpa_ros import topics
from scara_cpa_ros.bag.campaign import read_campaign
from scara_cpa_ros.errors import NoCampaignYetError, ScaraCpaError, StreamError
from scara_cpa_ros.files import check_output
from scara_cpa_ros.graph.parameters import IdentificationParameters
from scara_cpa_ros.identification import METHODS, CalibrationDocument, write_calibration
from scara_cpa_ros.identification.collector import (
    Action,
    Collector,
    Identify,
    PublishCalibration,
    ReadBag,
    Recovery,
)
from scara_cpa_ros.identification.quarantine import joint_error_order
from scara_cpa_ros.identification.status import CalibrationStatus
from scara_cpa_ros.nodes import stop_requests
from scara_cpa_ros.nodes.base import ScaraCpaNode, run
from scara_cpa_ros.nodes.calibration_messages import axis_poses, base_transform, calibration_markers
from scara_cpa_ros.nodes.diagnostics import diagnostic, log_line
from scara_cpa_ros.nodes.drained import DrainedSubscriptions
from scara_cpa_ros.nodes.messages import reading_from_cdr
from scara_cpa_ros.nodes.qos import LATCHED, TIED
from scara_cpa_ros.robot import read_robot, robot_for_joints
from scara_cpa_ros.stamps import stamp_ns
from scara_cpa_ros.status import Answer, Level, Log
from scara_cpa_ros.topics import stream_points
from scara_cpa_ros.urdf import urdf_text

# A deep queue: a tracker streaming at 1 kHz must not overrun it while a fit runs.
_READINGS_QOS = QoSProfile(
    depth=20_000, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)
# The stream and the joint states are published volatile: a transient-local subscription would not match.
_STREAM_QOS = QoSProfile(depth=20_000, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)


class IdentificationNode(ScaraCpaNode):
    """Live: pairs /laser_tracker/point with /calibration/sweep_<k>/pose, and a continuous sweep's
    /laser_tracker/stream with /joint_states; from a bag: reads them."""

    NODE_NAME = "identification"

    def __init__(self) -> None:
        super().__init__()
        p = self.declare(IdentificationParameters())
        if p.method not in METHODS:
            raise ScaraCpaError(f"parameter method: {p.method!r} is not one of {', '.join(METHODS)}")
        self.output = Path(p.output) if p.output else None
        self.overwrite = p.overwrite
        if self.output is not None:
            check_output(self.output, force=p.overwrite)  # refused at start, not once the campaign is measured
        self.recover_from = Path(p.recover_from) if p.recover_from else None
        self.robot_path = Path(p.robot) if p.robot else None
        if self.robot_path is not None:
            read_robot(self.robot_path)  # a bad description is refused at start, not after the campaign
        order = joint_error_order(p.joint_errors, "parameter joint_errors:")
        self.collector = Collector(p.method, p.bag or "live campaign", p.identify_when_complete, self._write, order,
                                   bag_given=self.recover_from is not None)  # fmt: skip
        self.result_pub = self.create_publisher(String, topics.CALIBRATION_RESULT, LATCHED)
        self.base_pub = self.create_publisher(TransformStamped, topics.CALIBRATION_BASE, LATCHED)
        self.axes_pub = self.create_publisher(PoseArray, topics.CALIBRATION_AXES, LATCHED)
        self.status_pub = self.create_publisher(DiagnosticArray, topics.CALIBRATION_STATUS, LATCHED)
        self.markers_pub = self.create_publisher(MarkerArray, topics.CALIBRATION_MARKERS, LATCHED)
        self.description_pub = self.create_publisher(String, topics.CALIBRATION_ROBOT_DESCRIPTION, LATCHED)
        self.create_service(Trigger, topics.CALIBRATION_IDENTIFY, self._on_identify)
        self.create_timer(1.0, lambda: self._perform(self.collector.tick(self._now())))
        self.readings: DrainedSubscriptions | None = None
        if p.bag:
            campaign = read_campaign(Path(p.bag))  # an unusable bag: exit 2 at start
            self._perform(self.collector.recorded(campaign.plan, campaign.tied, campaign.stream, campaign.campaign_id))
            return
        # Every topic it needs from the start: a replay that waits for its subscribers starts at once.
        self.create_subscription(String, topics.PLAN, self._on_plan, LATCHED)
        # At 1 kHz and more, the readings are taken in batches (nodes.drained), not a wake-up each. The poses
        # first in each batch: a reading is forgotten once readings 30 s newer came and no pose claimed it, and a
        # pose taken apart (by the executor) could lag a fast replay's readings by that much.
        self.readings = DrainedSubscriptions(self, self._taken, self._drained)
        self.poses = {topics.sweep_pose_topic(k): k for k in range(1, topics.MAX_JOINTS + 1)}
        for topic in self.poses:
            self.readings.add(JointState, topic, TIED)
        self.readings.add(PointStamped, topics.TRACKER_POINT, _READINGS_QOS, raw=True)
        self.readings.add(PoseWithCovarianceStamped, topics.TRACKER_POINT_COVARIANCE, _READINGS_QOS)
        self.readings.add(PointCloud2, topics.TRACKER_STREAM, _STREAM_QOS)
        self.readings.add(JointState, topics.JOINT_STATES, _STREAM_QOS)
        self.create_subscription(String, topics.SEQUENCER_SWEEP, self._on_sweep, TIED)
        self._perform(self.collector.waiting())

    def _now(self) -> int:
        return int(self.get_clock().now().nanoseconds)

    def _write(self, document: CalibrationDocument) -> str | None:
        if self.output is None:
            return None
        try:
            write_calibration(self.output, document, overwrite=self.overwrite)
        except ScaraCpaError as error:
            return str(error)
        return None

    def _perform(self, actions: list[Action]) -> Answer | None:
        if stop_requests.received or not self.context.ok():
            return None  # stopping: what the last drain took is counted, nothing more is published
        answer = None
        for action in actions:
            match action:
                case CalibrationStatus():
                    self.status_pub.publish(diagnostic(self, "identification", action.report()))
                case Log(level=level, text=text):
                    log_line(self, level, text)
                case ReadBag():
                    self._perform(self.collector.top_up(self._now(), self._recovery()))
                case Identify():
                    self._perform(self.collector.identify())
                case PublishCalibration(identification=result, document=document):
                    self._publish(result, document)
                case Answer():
                    answer = action
                case _:
                    assert_never(action)
        return answer

    def _publish(self, result: Any, document: CalibrationDocument) -> None:
        stamp = self.get_clock().now().to_msg()
        self.result_pub.publish(String(data=json.dumps(document.encode())))
        self.base_pub.publish(base_transform(result.model, stamp))
        self.axes_pub.publish(axis_poses(result.model, stamp))
        self.markers_pub.publish(calibration_markers(result, stamp))
        try:
            robot, _ = robot_for_joints(result.model.joint_types, self.robot_path, "the calibration")
        except ScaraCpaError as error:
            self._perform([self.collector.notice(Level.WARN, f"no robot_description published: {error}")])
            return
        self.description_pub.publish(String(data=urdf_text(result.model, robot, self.collector.source)))

    def _recovery(self) -> Recovery:
        """What the campaign's bag holds so far (the collector checks it is this campaign's)."""
        assert self.recover_from is not None
        try:
            recorded = read_campaign(self.recover_from, in_progress=True)
        except NoCampaignYetError:
            return Recovery(str(self.recover_from))  # a campaign just begun: nothing to recover, and nothing wrong
        except ScaraCpaError as error:
            return Recovery(str(self.recover_from), problem=str(error))
        recording = not (self.recover_from / "metadata.yaml").exists()
        return Recovery(str(self.recover_from), recorded.plan_text, recorded.tied, stream=recorded.stream,
                        recording=recording)  # fmt: skip

    def _on_plan(self, message: String) -> None:
        recovery = None
        if self.collector.plan is None and self.recover_from is not None and self.recover_from.exists():
            recovery = self._recovery()  # after a restart
        self._perform(self.collector.plan_received(self._now(), message.data, recovery))

    def _taken(self, topic: str, message: Any, received_ns: int) -> None:
        if topic in self.poses:
            self._on_pose(self.poses[topic], message)
        elif topic == topics.TRACKER_POINT:
            try:
                stamp, frame_id, position = reading_from_cdr(message)
            except ScaraCpaError as error:
                self._perform([self.collector.notice(Level.WARN, f"{error}: set aside")])
                return
            self._perform(self.collector.reading(self._now(), stamp, frame_id, position))
        elif topic == topics.TRACKER_POINT_COVARIANCE:
            covariance = np.asarray(message.pose.covariance, dtype=float).reshape(6, 6)[:3, :3]
            self._perform(self.collector.covariance(self._now(), stamp_ns(message.header.stamp), covariance))
        elif topic == topics.TRACKER_STREAM:
            try:
                stamps, p = stream_points(stamp_ns(message.header.stamp), bytes(message.data))
            except StreamError as error:
                self._perform([self.collector.notice(Level.WARN, f"{error}: set aside")])
                return
            self._perform(self.collector.stream_batch(received_ns, stamps, p, message.header.frame_id))
        else:
            self._perform(self.collector.joint_state(message.name, stamp_ns(message.header.stamp), message.position))

    def _drained(self) -> None:
        self._perform(self.collector.after_sweeps(self._now()))

    def _on_sweep(self, message: String) -> None:
        self._perform(self.collector.sweep_event(self._now(), message.data))

    def _on_pose(self, sweep: int, pose: JointState) -> None:
        self._perform(self.collector.pose(self._now(), sweep, stamp_ns(pose.header.stamp), pose.position,
                                          pose.velocity, pose.effort))  # fmt: skip

    def _on_identify(self, _request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        answer = self._perform(self.collector.identify_request())
        assert answer is not None
        response.success, response.message = answer.success, answer.message
        return response

    def close(self) -> None:
        if self.readings is not None:
            self.readings.close()
        collector = self.collector
        distinct = collector.readings_received - collector.repeats_received
        sys.stderr.write(f"identification: received {distinct} readings ({collector.repeats_received} more were "
                         "repeats)\n")  # fmt: skip


def main(args: list[str] | None = None) -> int:
    return run(IdentificationNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
