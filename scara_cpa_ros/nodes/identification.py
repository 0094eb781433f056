"""identification: identifies the model from tied points, live or from a bag, and latches the result."""

from __future__ import annotations

import json
import sys
from collections import deque
from pathlib import Path

import numpy as np
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Point, PointStamped, Pose, PoseArray, TransformStamped
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from std_srvs.srv import Trigger
from visualization_msgs.msg import Marker, MarkerArray

from scara_cpa_ros.bag.campaign import read_campaign
from scara_cpa_ros.data.calibration_file import calibration_document, write_calibration
from scara_cpa_ros.data.plan_file import plan_from_document
from scara_cpa_ros.data.tied_points import TiedPoints
from scara_cpa_ros.errors import ScaraCpaError, SweepError
from scara_cpa_ros.identification.identify import METHODS, Identification, identify
from scara_cpa_ros.identification.sweeps import RevoluteSweep
from scara_cpa_ros.nodes.common import ERROR, LATCHED, OK, TIED, WARN, diagnostic, run, stamp_ns
from scara_cpa_ros.topics import (
    BASE_FRAME,
    CALIBRATION_AXES,
    CALIBRATION_BASE,
    CALIBRATION_IDENTIFY,
    CALIBRATION_MARKERS,
    CALIBRATION_RESULT,
    CALIBRATION_STATUS,
    PLAN,
    TRACKER_FRAME,
    TRACKER_POINT,
    sweep_pose_topic,
)


def _pose(p: np.ndarray, R: np.ndarray) -> Pose:
    pose = Pose()
    pose.position.x, pose.position.y, pose.position.z = (float(c) for c in p)
    x, y, z, w = Rotation.from_matrix(R).as_quat()
    pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w = (
        float(x),
        float(y),
        float(z),
        float(w),
    )
    return pose


_MAX_QUARANTINE_ROUNDS = 20
_READINGS_QOS = QoSProfile(
    depth=20_000, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)


class IdentificationNode(Node):
    """Live: pairs /laser_tracker/point with /calibration/sweep_<k>/pose; from a bag: reads them."""

    def __init__(self) -> None:
        super().__init__("identification")
        defaults = {
            "bag": "",
            "model": "vector",
            "output": "",
            "overwrite": False,
            "identify_when_complete": True,
            "recover_from": "",
        }
        p = {name: self.declare_parameter(name, value).value for name, value in defaults.items()}
        if p["model"] not in METHODS:
            raise ScaraCpaError(f"parameter model: {p['model']!r} is not one of {', '.join(METHODS)}")
        self.method = str(p["model"])
        self.output = Path(p["output"]) if p["output"] else None
        self.overwrite = bool(p["overwrite"])
        self.when_complete = bool(p["identify_when_complete"])
        self.recover_from = Path(p["recover_from"]) if p["recover_from"] else None
        self.plan = None
        self.tied: TiedPoints | None = None
        self.early_readings: deque[PointStamped] = deque(maxlen=10_000)
        self.readings_received = 0
        self.repeats_received = 0
        self.last_collecting_ns = 0
        self.last_status: tuple[bytes, str] = (OK, "starting")
        self.done = False
        self.result_pub = self.create_publisher(String, CALIBRATION_RESULT, LATCHED)
        self.base_pub = self.create_publisher(TransformStamped, CALIBRATION_BASE, LATCHED)
        self.axes_pub = self.create_publisher(PoseArray, CALIBRATION_AXES, LATCHED)
        self.status_pub = self.create_publisher(DiagnosticArray, CALIBRATION_STATUS, LATCHED)
        self.markers_pub = self.create_publisher(MarkerArray, CALIBRATION_MARKERS, LATCHED)
        self.create_service(Trigger, CALIBRATION_IDENTIFY, self._on_identify)
        self.create_timer(1.0, lambda: self._status(*self.last_status))
        if p["bag"]:
            self.source = str(p["bag"])
            self._from_bag(Path(p["bag"]))
        else:
            self.source = "live campaign"
            self.create_subscription(String, PLAN, self._on_plan, LATCHED)
            # A deep queue: a tracker streaming at 1 kHz must not overrun it while a fit runs.
            self.create_subscription(PointStamped, TRACKER_POINT, self._on_reading, _READINGS_QOS)
            self._status(OK, "waiting for the campaign's plan and points")

    def _status(self, level: bytes, message: str, **values: object) -> None:
        if level == ERROR:
            self.get_logger().error(message)
        if level != WARN:
            self.last_status = (level, message)
        values = {"model": self.method, "readings_received": self.readings_received, **values}
        self.status_pub.publish(diagnostic(self, "identification", level, message, values))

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
        self.plan = campaign.plan
        self.tied = campaign.tied
        self._identify(campaign.tied)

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
        for k in sorted(set(int(s) for s in self.plan.sweep)):
            self.create_subscription(JointState, sweep_pose_topic(k), lambda m, k=k: self._on_pose(k, m), TIED)
        for reading in self.early_readings:
            self._on_reading(reading)
        self.early_readings.clear()
        self._status(OK, f"collecting: 0 of {len(self.plan)} points")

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
            self._status(WARN, f"{self.recover_from} is from another campaign (its plan differs): not used")
            return
        self.tied.merge(recorded.tied)
        self._status(OK, f"recovered {len(self.tied)} points from {self.recover_from}", points=len(self.tied))
        self.get_logger().info(f"recovered {len(self.tied)} tied points from {self.recover_from}")
        self._check_complete()

    def _on_reading(self, reading: PointStamped) -> None:
        self.readings_received += 1
        if self.tied is None:
            # Before the plan: keep the last ones only (a streaming tracker must not fill memory).
            self.early_readings.append(reading)
            return
        p = reading.point
        stamp = stamp_ns(reading.header.stamp)
        if self.tied.has_reading(stamp):
            self.repeats_received += 1  # DDS may deliver a latched history again: counted apart
        reason = self.tied.add_reading(stamp, reading.header.frame_id, (p.x, p.y, p.z))
        if reason:
            self._status(WARN, reason)
        elif self.tied.is_paired(stamp):  # its pose came first
            self._check_complete()

    def _on_pose(self, sweep: int, pose: JointState) -> None:
        assert self.tied is not None
        reason = self.tied.add_pose(stamp_ns(pose.header.stamp), sweep, pose.position)
        if reason:
            self._status(WARN, reason)
        self._check_complete()

    def _check_complete(self) -> None:
        if self.tied is None or self.plan is None or self.done:
            return
        count = len(self.tied)
        if count + len(self.tied.quarantined) >= len(self.plan) and self.when_complete:
            self._identify(self.tied)
        elif count and self.get_clock().now().nanoseconds - self.last_collecting_ns > 500_000_000:
            self.last_collecting_ns = self.get_clock().now().nanoseconds
            self._status(OK, f"collecting: {count} of {len(self.plan)} points", points=count)

    def _on_identify(self, _request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        if self.tied is None or not len(self.tied):
            response.success, response.message = False, "no tied points yet: nothing to identify"
            return response
        response.success = self._identify(self.tied)
        response.message = "identified" if response.success else "identification failed: see /calibration/status"
        return response

    def _identify(self, tied: TiedPoints) -> bool:
        """Identifies from the good points: those a sweep check names are quarantined, with the reason."""
        for _ in range(_MAX_QUARANTINE_ROUNDS):
            points = tied.point_set()
            try:
                result = identify(points, self.method)
                break
            except SweepError as error:
                if not error.rows:
                    self._status(ERROR, f"no calibration published: {error}")
                    return False
                tied.quarantine(error.rows, str(error))
                self._status(WARN, f"quarantined {len(error.rows)} points: {error}")
            except ScaraCpaError as error:
                self._status(ERROR, f"no calibration published: {error}")
                return False
        else:
            self._status(ERROR, f"no calibration published: more than {_MAX_QUARANTINE_ROUNDS} rounds of bad points")
            return False
        document = calibration_document(result, self.source)
        document["quarantined"] = list(tied.quarantined.values())
        self.done = True
        not_written = ""
        if self.output is not None:
            # Written before it is published: whoever receives the result finds the file too.
            try:
                write_calibration(self.output, document, overwrite=self.overwrite)
            except ScaraCpaError as error:
                not_written = f"; the calibration file was not written: {error}"
                self.get_logger().error(not_written.removeprefix("; "))
        self._publish(result, document)
        overall = result.residuals.overall
        unused = len(tied.readings_without_pose)
        note = f"; {unused} readings without a pose not used" if unused else ""
        self._status(
            WARN if not_written else OK, f"calibrated from {overall.count} points{note}{not_written}",
            points=overall.count, quarantined=len(tied.quarantined),
            mean_residual_mm=f"{overall.mean_m * 1e3:.4f}", max_residual_mm=f"{overall.max_m * 1e3:.4f}",
        )  # fmt: skip
        self.get_logger().info(f"calibration published ({self.method}, {overall.count} points)")
        return True

    def _publish(self, result: Identification, document: dict) -> None:
        stamp = self.get_clock().now().to_msg()
        self.result_pub.publish(String(data=json.dumps(document)))
        model = result.model
        base = TransformStamped()
        base.header.stamp, base.header.frame_id, base.child_frame_id = stamp, TRACKER_FRAME, BASE_FRAME
        t, q = model.T_tracker_base.translation, model.T_tracker_base.rotation.as_quat()
        base.transform.translation.x, base.transform.translation.y, base.transform.translation.z = (float(c) for c in t)
        r = base.transform.rotation
        r.x, r.y, r.z, r.w = (float(c) for c in q)
        self.base_pub.publish(base)
        frames = model.frames(np.zeros((1, model.n_joints)))
        R_tracker_base = model.T_tracker_base.rotation.as_matrix()
        axes = PoseArray()
        axes.header.stamp, axes.header.frame_id = stamp, TRACKER_FRAME
        axes.poses = [
            _pose(model.T_tracker_base.apply(p[0]), R_tracker_base @ R[0])
            for p, R in zip(frames.p_base_joint, frames.R_base_joint, strict=True)
        ]
        self.axes_pub.publish(axes)
        self.markers_pub.publish(self._markers(result, axes, stamp))

    def _markers(self, result: Identification, axes: PoseArray, stamp: object) -> MarkerArray:
        markers = MarkerArray()
        for joint, sweep in result.sweeps.items():
            feature = Marker(ns="fitted_features", id=joint, action=Marker.ADD)
            feature.header.stamp, feature.header.frame_id = stamp, TRACKER_FRAME
            feature.scale.x = 0.002
            feature.color.r, feature.color.g, feature.color.b, feature.color.a = 0.1, 0.6, 1.0, 1.0
            feature.pose.orientation.w = 1.0
            if isinstance(sweep, RevoluteSweep):
                c = sweep.circle
                v = np.cross(c.normal, c.u)
                angles = np.linspace(0, 2 * np.pi, 97)
                ring = c.centre + c.radius * (np.outer(np.cos(angles), c.u) + np.outer(np.sin(angles), v))
                feature.type = Marker.LINE_STRIP
                feature.points = [Point(x=float(a), y=float(b), z=float(z)) for a, b, z in ring]
            else:
                line = sweep.line
                ends = [line.point + s * line.direction for s in (line.positions.min(), line.positions.max())]
                feature.type = Marker.LINE_LIST
                feature.points = [Point(x=float(a), y=float(b), z=float(z)) for a, b, z in ends]
            markers.markers.append(feature)
        for joint, pose in enumerate(axes.poses, start=1):
            arrow = Marker(ns="joint_axes", id=joint, action=Marker.ADD, type=Marker.ARROW)
            arrow.header.stamp, arrow.header.frame_id = stamp, TRACKER_FRAME
            z = Rotation.from_quat([pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w])
            tip = np.array([pose.position.x, pose.position.y, pose.position.z]) + 0.3 * z.apply([0.0, 0.0, 1.0])
            arrow.points = [pose.position, Point(x=float(tip[0]), y=float(tip[1]), z=float(tip[2]))]
            arrow.scale.x, arrow.scale.y, arrow.scale.z = 0.005, 0.01, 0.02
            arrow.color.r, arrow.color.g, arrow.color.b, arrow.color.a = 1.0, 0.4, 0.1, 1.0
            markers.markers.append(arrow)
        return markers


def main(args: list[str] | None = None) -> int:
    return run(IdentificationNode, "identification", args)


if __name__ == "__main__":
    raise SystemExit(main())
