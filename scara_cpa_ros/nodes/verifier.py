"""verifier: the ISO 9283 pose test after a calibration, commanded without and then through the
compensator; its logic is scara_cpa_ros.verification.PoseTestRun."""

from __future__ import annotations

import json
from pathlib import Path
from typing import assert_never

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped
from sensor_msgs.msg import JointState, PointCloud2
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory

from scara_cpa_ros import topics
from scara_cpa_ros.errors import ScaraCpaError, StreamError
from scara_cpa_ros.files import check_output, write_atomically
from scara_cpa_ros.graph.parameters import VerifierParameters
from scara_cpa_ros.identification.calibration_decoder import decode_calibration
from scara_cpa_ros.identification.calibration_file import read_calibration
from scara_cpa_ros.model.vector_model import VectorModel
from scara_cpa_ros.nodes.base import ScaraCpaNode, run
from scara_cpa_ros.nodes.diagnostics import diagnostic
from scara_cpa_ros.nodes.messages import reading_of, to_stamp
from scara_cpa_ros.nodes.qos import LATCHED, RELIABLE, TIED
from scara_cpa_ros.nodes.stop_driver import TICK_S, StopDriver
from scara_cpa_ros.robot import robot_for_joints
from scara_cpa_ros.sequencing import CommandPose, RequestMeasurement, SwitchContinuous
from scara_cpa_ros.stamps import stamp_ns
from scara_cpa_ros.status import Level, Log
from scara_cpa_ros.verification import (
    PASSES,
    Finished,
    PoseTestRun,
    PublishStop,
    RunSettings,
    VerificationDocument,
    VerifierStatus,
)
from scara_cpa_ros.verification.run import Action


class VerifierNode(ScaraCpaNode):
    """Waits for a calibration, then measures P1-P5 for `cycles` cycles twice, each stop as the sequencer
    measures one; publishes and writes the ISO 9283 figures of both passes."""

    NODE_NAME = "verifier"

    def __init__(self) -> None:
        super().__init__()
        p = self.p = self.declare(VerifierParameters())
        self.output = Path(p.output) if p.output else None
        if self.output is not None:
            check_output(self.output, force=True)  # refused at start, not once the test is measured
        self.run = PoseTestRun(p, RunSettings(p.cycles, p.band_m, p.time_scale), self._write)
        self.driver: StopDriver[Action] | None = None
        self.status_pub = self.create_publisher(DiagnosticArray, topics.VERIFICATION_STATUS, LATCHED)
        self.result_pub = self.create_publisher(String, topics.VERIFICATION_RESULT, LATCHED)
        self.pose_pubs = {name: self.create_publisher(JointState, topics.verification_pose_topic(name), TIED)
                          for name in PASSES}  # fmt: skip
        self.command_pubs = {
            "nominal": self.create_publisher(JointTrajectory, topics.joint_trajectory_topic(p.controller), RELIABLE),
            "compensated": self.create_publisher(JointTrajectory, topics.COMPENSATOR_TRAJECTORY, RELIABLE),
        }
        self.create_subscription(PointStamped, topics.TRACKER_POINT, self._on_reading, RELIABLE)
        self.create_subscription(PointCloud2, topics.TRACKER_STREAM, self._on_stream, RELIABLE)
        if p.calibration:
            self._start(read_calibration(Path(p.calibration)), p.calibration)  # a bad one: exit 2
        else:
            self.create_subscription(String, topics.CALIBRATION_RESULT, self._on_calibration, LATCHED)
            self._perform(self.run.waiting(topics.CALIBRATION_RESULT))
        self.create_timer(TICK_S, self._tick)

    def _now(self) -> int:
        return self.driver.now() if self.driver is not None else int(self.get_clock().now().nanoseconds)

    def _write(self, document: VerificationDocument) -> str | None:
        if self.output is None:
            return None
        try:
            write_atomically(self.output, json.dumps(document.encode(), indent=1) + "\n")
        except OSError as error:
            return f"{self.output} cannot be written: {error.strerror}"
        return None

    def _start(self, model: VectorModel, source: str) -> None:
        robot, _ = robot_for_joints(model.joint_types, Path(self.p.robot) if self.p.robot else None,
                                    f"the calibration {source}")  # fmt: skip
        actions = self.run.start(self._now(), model, robot)
        self.driver = StopDriver(self, robot, self.run, self._handle)
        self.driver.perform(actions)

    def _on_calibration(self, message: String) -> None:
        if self.driver is not None:
            return  # one verification per node: a later calibration is for another run
        try:
            self._start(decode_calibration(json.loads(message.data), topics.CALIBRATION_RESULT).model,
                        topics.CALIBRATION_RESULT)  # fmt: skip
        except (ScaraCpaError, ValueError) as error:
            self._perform(self.run.refused(str(error)))

    def _perform(self, actions: list[Action]) -> None:
        if self.driver is not None:
            self.driver.perform(actions)
        else:
            self._handle(actions)

    def _handle(self, actions: list[Action]) -> None:
        for action in actions:
            match action:
                case CommandPose(q=q):
                    assert self.driver is not None
                    self.command_pubs[self.run.pass_name].publish(self.driver.trajectory_to(q))
                case PublishStop(pass_name=pass_name, stamp_ns=stamp, q=q, approach=approach, travel=travel):
                    assert self.driver is not None
                    names = list(self.driver.robot.joint_names)
                    # velocity and effort: each joint's side and travel since its last reversal (topics.md)
                    pose = JointState(name=names, position=list(q), velocity=list(approach), effort=list(travel))
                    pose.header.stamp = to_stamp(stamp)
                    self.pose_pubs[pass_name].publish(pose)
                case VerifierStatus():
                    self.status_pub.publish(diagnostic(self, "verifier", action.report()))
                    if action.level == Level.ERROR:
                        self.get_logger().error(action.message)
                case Finished(document=document):
                    self.result_pub.publish(String(data=json.dumps(document.encode(), indent=1)))
                case RequestMeasurement() | SwitchContinuous() | Log():
                    raise AssertionError(f"{action} is the stop driver's to perform")
                case _:
                    assert_never(action)

    def _tick(self) -> None:
        if self.driver is None:
            return
        self.driver.tick(self.command_pubs[self.run.pass_name].get_subscription_count() > 0)

    def _on_stream(self, batch: PointCloud2) -> None:
        try:
            self.run.stream(self._now(), *topics.stream_points(stamp_ns(batch.header.stamp), bytes(batch.data)))
        except StreamError as error:
            self.get_logger().warn(f"{error}: set aside")

    def _on_reading(self, reading: PointStamped) -> None:
        self._perform(self.run.reading(self._now(), *reading_of(reading)))


def main(args: list[str] | None = None) -> int:
    return run(VerifierNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
