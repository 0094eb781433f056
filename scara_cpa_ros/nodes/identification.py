"""identification: identifies the model from tied points, live or from a bag, and latches the result."""

from __future__ import annotations

import json
import sys
from collections import deque
from itertools import groupby
from pathlib import Path

import numpy as np
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Point, PointStamped, Pose, PoseArray, TransformStamped
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from std_srvs.srv import Trigger
from visualization_msgs.msg import Marker, MarkerArray

from scara_cpa_ros.bag.campaign import read_campaign
from scara_cpa_ros.data.tied_points import TiedPoints
from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.frames import BASE_FRAME, TRACKER_FRAME
from scara_cpa_ros.identification import (
    METHODS,
    Identification,
    calibration_document,
    identify_robustly,
    write_calibration,
)
from scara_cpa_ros.identification.markers import feature_polyline, joint_axes
from scara_cpa_ros.identification.sweeps import RevoluteSweep
from scara_cpa_ros.model.vector_model import VectorModel
from scara_cpa_ros.nodes.base import ScaraCpaNode, run
from scara_cpa_ros.nodes.common import ERROR, LATCHED, OK, TIED, WARN, diagnostic
from scara_cpa_ros.robot import read_robot, robot_for_joints
from scara_cpa_ros.sequencing import campaign_id_of, plan_from_document
from scara_cpa_ros.stamps import stamp_ns
from scara_cpa_ros.topics import (
    CALIBRATION_AXES,
    CALIBRATION_BASE,
    CALIBRATION_IDENTIFY,
    CALIBRATION_MARKERS,
    CALIBRATION_RESULT,
    CALIBRATION_ROBOT_DESCRIPTION,
    CALIBRATION_STATUS,
    MAX_JOINTS,
    PLAN,
    TRACKER_POINT,
    sweep_pose_topic,
)
from scara_cpa_ros.urdf import urdf_text

DEFAULTS = {
    "bag": "",
    "model": "vector",
    "output": "",
    "overwrite": False,
    "identify_when_complete": True,
    "recover_from": "",
    "robot": "",
}
# A deep queue: a tracker streaming at 1 kHz must not overrun it while a fit runs.
_READINGS_QOS = QoSProfile(
    depth=20_000, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)
_EARLY = 10_000
"""Readings and poses kept from before the plan arrives (a streaming tracker must not fill memory)."""


def _point(p: np.ndarray) -> Point:
    return Point(x=float(p[0]), y=float(p[1]), z=float(p[2]))


def _pose(p: np.ndarray, rotation: Rotation) -> Pose:
    x, y, z, w = (float(c) for c in rotation.as_quat())
    pose = Pose(position=_point(p))
    pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w = x, y, z, w
    return pose


class IdentificationNode(ScaraCpaNode):
    """Live: pairs /laser_tracker/point with /calibration/sweep_<k>/pose; from a bag: reads them."""

    NODE_NAME = "identification"

    def __init__(self) -> None:
        super().__init__()
        p = self.declare_defaults(DEFAULTS)
        if p["model"] not in METHODS:
            raise ScaraCpaError(f"parameter model: {p['model']!r} is not one of {', '.join(METHODS)}")
        self.method = str(p["model"])
        self.output = Path(p["output"]) if p["output"] else None
        self.overwrite = bool(p["overwrite"])
        self.when_complete = bool(p["identify_when_complete"])
        self.recover_from = Path(p["recover_from"]) if p["recover_from"] else None
        self.robot_path = Path(p["robot"]) if p["robot"] else None
        if self.robot_path is not None:
            read_robot(self.robot_path)  # a bad description is refused at start, not after the campaign
        self.plan = None
        self.tied: TiedPoints | None = None
        self.identification: Identification | None = None
        self.set_aside: dict[int, dict[str, object]] = {}
        """Stamp -> the calibration document's entry of each point quarantined."""
        self.early_readings: deque[PointStamped] = deque(maxlen=_EARLY)
        self.early_poses: deque[tuple[int, JointState]] = deque(maxlen=_EARLY)
        self.readings_received = 0
        self.repeats_received = 0
        self.last_collecting_ns = 0
        self.last_status: tuple[bytes, str] = (OK, "starting")
        self.result_pub = self.create_publisher(String, CALIBRATION_RESULT, LATCHED)
        self.base_pub = self.create_publisher(TransformStamped, CALIBRATION_BASE, LATCHED)
        self.axes_pub = self.create_publisher(PoseArray, CALIBRATION_AXES, LATCHED)
        self.status_pub = self.create_publisher(DiagnosticArray, CALIBRATION_STATUS, LATCHED)
        self.markers_pub = self.create_publisher(MarkerArray, CALIBRATION_MARKERS, LATCHED)
        self.description_pub = self.create_publisher(String, CALIBRATION_ROBOT_DESCRIPTION, LATCHED)
        self.create_service(Trigger, CALIBRATION_IDENTIFY, self._on_identify)
        self.create_timer(1.0, lambda: self._status(*self.last_status))
        self.sweeps_subscribed: set[int] = set()
        if p["bag"]:
            self.source = str(p["bag"])
            self._from_bag(Path(p["bag"]))
            return
        self.source = "live campaign"
        # Every topic it needs from the start: a replay that waits for its subscribers starts at once.
        self.create_subscription(String, PLAN, self._on_plan, LATCHED)
        self.create_subscription(PointStamped, TRACKER_POINT, self._on_reading, _READINGS_QOS)
        self._subscribe_sweeps(range(1, MAX_JOINTS + 1))
        self._status(OK, "waiting for the campaign's plan and points")

    def _subscribe_sweeps(self, sweeps: range | list[int]) -> None:
        for k in sorted(set(sweeps) - self.sweeps_subscribed):
            self.create_subscription(JointState, sweep_pose_topic(k), lambda m, k=k: self._on_pose(k, m), TIED)
            self.sweeps_subscribed.add(k)

    def _values(self) -> dict[str, object]:
        """The status's values, the same keys in every message (a late subscriber gets them all)."""
        overall = self.identification.residuals.overall if self.identification else None
        return {
            "model": self.method,
            "points": overall.count if overall else len(self.tied or ()),
            "quarantined": len(self.tied.quarantined) if self.tied else 0,
            "readings_received": self.readings_received,
            "mean_residual_mm": f"{overall.mean_m * 1e3:.4f}" if overall else "",
            "max_residual_mm": f"{overall.max_m * 1e3:.4f}" if overall else "",
        }

    def _status(self, level: bytes, message: str) -> None:
        if level == ERROR:
            self.get_logger().error(message)
        if level != WARN:
            self.last_status = (level, message)
        self.status_pub.publish(diagnostic(self, "identification", level, message, self._values()))

    def close(self) -> None:
        distinct = self.readings_received - self.repeats_received
        sys.stderr.write(f"identification: received {distinct} readings ({self.repeats_received} more were repeats)\n")

    def _from_bag(self, path: Path) -> None:
        try:
            campaign = read_campaign(path)
        except ScaraCpaError as error:
            self._status(ERROR, str(error))
            return
        for reason in campaign.rejected:
            self._status(WARN, reason)
        self.plan, self.tied = campaign.plan, campaign.tied
        self._identify()

    def _on_plan(self, message: String) -> None:
        if self.plan is not None:
            return
        try:
            self.plan, _ = plan_from_document(yaml.safe_load(message.data), Path(PLAN))
        except (ScaraCpaError, yaml.YAMLError) as error:
            self._status(ERROR, f"the campaign's plan is unusable: {error}")
            return
        self.tied = TiedPoints(self.plan.joint_types)
        self._recover(message.data)
        self._subscribe_sweeps(sorted(set(int(s) for s in self.plan.sweep)))
        while self.early_poses:
            self._on_pose(*self.early_poses.popleft())
        while self.early_readings:
            self._add_reading(self.early_readings.popleft())
        self._status(OK, f"collecting: {len(self.tied)} of {len(self.plan)} points")
        self._check_complete()

    def _recover(self, plan_text: str) -> None:
        """After a restart: what the campaign's bag holds so far, if it is this campaign's."""
        if self.recover_from is None or self.tied is None or not self.recover_from.exists():
            return
        try:
            recorded = read_campaign(self.recover_from, in_progress=True)
        except ScaraCpaError as error:
            self._status(WARN, f"nothing recovered from {self.recover_from}: {error}")
            return
        if recorded.plan_text != plan_text:
            ids = f"campaign {recorded.campaign_id}, not {campaign_id_of(plan_text)}"
            self._status(WARN, f"{self.recover_from} is from another campaign (its plan differs; {ids}): not used")
            return
        self.tied.merge(recorded.tied)
        self._status(OK, f"recovered {len(self.tied)} points from {self.recover_from}")
        self.get_logger().info(f"recovered {len(self.tied)} tied points from {self.recover_from}")

    def _on_reading(self, reading: PointStamped) -> None:
        self.readings_received += 1
        if self.tied is None:
            self.early_readings.append(reading)
        else:
            self._add_reading(reading)

    def _add_reading(self, reading: PointStamped) -> None:
        assert self.tied is not None
        p, stamp = reading.point, stamp_ns(reading.header.stamp)
        if self.tied.has_reading(stamp):
            self.repeats_received += 1  # DDS may deliver a latched history again: counted apart
        reason = self.tied.add_reading(stamp, reading.header.frame_id, (p.x, p.y, p.z))
        if reason:
            self._status(WARN, reason)
        elif self.tied.is_paired(stamp):  # its pose came first
            self._check_complete()

    def _on_pose(self, sweep: int, pose: JointState) -> None:
        if self.tied is None:
            self.early_poses.append((sweep, pose))
            return
        reason = self.tied.add_pose(stamp_ns(pose.header.stamp), sweep, pose.position)
        if reason:
            self._status(WARN, reason)
        self._check_complete()

    def _check_complete(self) -> None:
        if self.tied is None or self.plan is None or self.identification is not None:
            return
        count = len(self.tied)
        if count + len(self.tied.quarantined) >= len(self.plan) and self.when_complete:
            self._identify()
        elif count and self.get_clock().now().nanoseconds - self.last_collecting_ns > 500_000_000:
            self.last_collecting_ns = self.get_clock().now().nanoseconds
            self._status(OK, f"collecting: {count} of {len(self.plan)} points")

    def _on_identify(self, _request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        if self.tied is None or not len(self.tied):
            response.success, response.message = False, "no tied points yet: nothing to identify"
            return response
        response.success = self._identify()
        response.message = "identified" if response.success else "identification failed: see /calibration/status"
        return response

    def _identify(self) -> bool:
        """Identifies from the good points: those a sweep check names, and the outliers the fit finds,
        are quarantined with the reason."""
        assert self.tied is not None
        stamps = self.tied.paired_stamps  # row k of the point set is stamps[k - 1]
        outcome = identify_robustly(self.tied.point_set(), self.method)
        for reason, group in groupby(outcome.set_aside, key=lambda s: s.reason):
            aside = list(group)
            self.tied.quarantine_stamps([stamps[s.row - 1] for s in aside], reason)
            self._status(WARN, f"quarantined {len(aside)} points: {reason}")
            for s in aside:
                self.set_aside[stamps[s.row - 1]] = {
                    "stamp_ns": stamps[s.row - 1], "sweep": s.sweep, "residual_m": s.residual_m, "reason": reason,
                }  # fmt: skip
        if outcome.identification is None:
            self._status(ERROR, f"no calibration published: {outcome.failure}")
            return False
        self.identification = result = outcome.identification
        document = calibration_document(result, self.source, list(self.set_aside.values()))
        not_written = ""
        if self.output is not None:
            # Written before it is published: whoever receives the result finds the file too.
            try:
                write_calibration(self.output, document, overwrite=self.overwrite)
            except ScaraCpaError as error:
                not_written = f"; the calibration file was not written: {error}"
                self.get_logger().error(not_written.removeprefix("; "))
        self._publish(result, document)
        self._publish_robot_description(result.model)
        for warning in document["warnings"]:
            self._status(WARN, warning)
        unused = len(self.tied.readings_without_pose)
        note = f"; {unused} readings without a pose not used" if unused else ""
        count = result.residuals.overall.count
        self._status(WARN if not_written else OK, f"calibrated from {count} points{note}{not_written}")
        self.get_logger().info(f"calibration published ({self.method}, {count} points)")
        return True

    def _publish(self, result: Identification, document: dict) -> None:
        stamp = self.get_clock().now().to_msg()
        self.result_pub.publish(String(data=json.dumps(document)))
        T_tracker_base = result.model.T_tracker_base
        base = TransformStamped()
        base.header.stamp, base.header.frame_id, base.child_frame_id = stamp, TRACKER_FRAME, BASE_FRAME
        base.transform.translation.x, base.transform.translation.y, base.transform.translation.z = (
            float(c) for c in T_tracker_base.translation
        )
        r = base.transform.rotation
        r.x, r.y, r.z, r.w = (float(c) for c in T_tracker_base.rotation.as_quat())
        self.base_pub.publish(base)
        axes = joint_axes(result.model)
        poses = PoseArray(poses=[_pose(axis.p_tracker, axis.R_tracker_joint) for axis in axes])
        poses.header.stamp, poses.header.frame_id = stamp, TRACKER_FRAME
        self.axes_pub.publish(poses)
        markers = MarkerArray()
        for joint, sweep in result.sweeps.items():
            kind = Marker.LINE_STRIP if isinstance(sweep, RevoluteSweep) else Marker.LINE_LIST
            feature = Marker(ns="fitted_features", id=joint, action=Marker.ADD, type=kind)
            feature.points = [_point(p) for p in feature_polyline(sweep)]
            feature.scale.x = 0.002
            feature.color.r, feature.color.g, feature.color.b, feature.color.a = 0.1, 0.6, 1.0, 1.0
            markers.markers.append(feature)
        for joint, axis in enumerate(axes, start=1):
            arrow = Marker(ns="joint_axes", id=joint, action=Marker.ADD, type=Marker.ARROW)
            arrow.points = [_point(axis.p_tracker), _point(axis.arrow_tip_tracker)]
            arrow.scale.x, arrow.scale.y, arrow.scale.z = 0.005, 0.01, 0.02
            arrow.color.r, arrow.color.g, arrow.color.b, arrow.color.a = 1.0, 0.4, 0.1, 1.0
            markers.markers.append(arrow)
        for marker in markers.markers:
            marker.header.stamp, marker.header.frame_id = stamp, TRACKER_FRAME
            marker.pose.orientation.w = 1.0
        self.markers_pub.publish(markers)

    def _publish_robot_description(self, model: VectorModel) -> None:
        try:
            robot, _ = robot_for_joints(model.joint_types, self.robot_path, "the calibration")
        except ScaraCpaError as error:
            self._status(WARN, f"no robot_description published: {error}")
            return
        self.description_pub.publish(String(data=urdf_text(model, robot, self.source)))


def main(args: list[str] | None = None) -> int:
    return run(IdentificationNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
