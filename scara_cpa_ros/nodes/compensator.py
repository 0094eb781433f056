"""compensator: between a planner and the controller, corrects each trajectory made with the robot's
nominal geometry so that the identified robot does what it asks (scara_cpa_ros.robot.correct_trajectory)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.qos import QoSProfile
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory

from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.graph.parameters import CompensatorParameters
from scara_cpa_ros.identification.calibration_decoder import decode_calibration
from scara_cpa_ros.identification.calibration_file import read_calibration
from scara_cpa_ros.model.vector_model import VectorModel
from scara_cpa_ros.nodes.base import ScaraCpaNode, run
from scara_cpa_ros.nodes.diagnostics import diagnostic, log_line
from scara_cpa_ros.nodes.drained import DrainedSubscriptions
from scara_cpa_ros.nodes.messages import joint_trajectory
from scara_cpa_ros.nodes.qos import LATCHED, RELIABLE
from scara_cpa_ros.robot import RobotDescription, in_joint_order, robot_for_joints
from scara_cpa_ros.robot.trajectory import correct_trajectory, trajectory_points
from scara_cpa_ros.status import Level, StatusReport
from scara_cpa_ros.topics import (
    CALIBRATION_RESULT,
    COMPENSATOR_STATUS,
    COMPENSATOR_TRAJECTORY,
    JOINT_STATES,
    joint_trajectory_topic,
)


class CompensatorNode(ScaraCpaNode):
    """Takes trajectories on /compensator/joint_trajectory, forwards each corrected one whole to the
    controller, or none of it with an ERROR on /compensator/status."""

    NODE_NAME = "compensator"

    def __init__(self) -> None:
        super().__init__()
        p = self.declare(CompensatorParameters())
        self.robot_path = Path(p.robot) if p.robot else None
        self.rest_keeps_approach = p.rest_keeps_approach
        self.model: VectorModel | None = None
        self.robot: RobotDescription | None = None
        self.joint_state: JointState | None = None
        """The robot's last: where a trajectory starts from, which tells the way its first point is approached
        (with rest_keeps_approach; else not subscribed)."""
        self.status_pub = self.create_publisher(DiagnosticArray, COMPENSATOR_STATUS, LATCHED)
        self.controller_pub = self.create_publisher(JointTrajectory, joint_trajectory_topic(p.controller), RELIABLE)
        if p.calibration:
            self._use(read_calibration(Path(p.calibration)), p.calibration)  # a bad file: exit 2
        else:
            self.create_subscription(String, CALIBRATION_RESULT, self._on_calibration, LATCHED)
            self._status(Level.OK, f"waiting for a calibration on {CALIBRATION_RESULT}")
        self.create_subscription(JointTrajectory, COMPENSATOR_TRAJECTORY, self._on_trajectory, RELIABLE)
        self.joint_states: DrainedSubscriptions | None = None
        if self.rest_keeps_approach:
            # Taken only when a trajectory comes: only the last one counts, and a wake-up a state would cost more.
            self.joint_states = DrainedSubscriptions(self, self._on_joint_state, period_s=None)
            self.joint_states.add(JointState, JOINT_STATES, QoSProfile(depth=1))

    def _status(self, level: Level, message: str) -> None:
        self.status_pub.publish(diagnostic(self, "compensator", StatusReport(level, message)))
        log_line(self, level, message)

    def _use(self, model: VectorModel, source: str) -> None:
        self.robot, _ = robot_for_joints(model.joint_types, self.robot_path, f"the calibration {source}")
        self.model = model
        self._status(Level.OK, f"compensating with the calibration {source} (robot {self.robot.name})")

    def _on_calibration(self, message: String) -> None:
        try:
            document = decode_calibration(json.loads(message.data), CALIBRATION_RESULT)
            self._use(document.model, CALIBRATION_RESULT)
        except (ScaraCpaError, ValueError) as error:
            self._status(Level.ERROR, f"calibration refused, trajectories are not forwarded: {error}")

    def _on_joint_state(self, _topic: str, state: JointState, _received_ns: int) -> None:
        self.joint_state = state

    def _joints_now(self, robot: RobotDescription) -> np.ndarray | None:
        if self.joint_states is None:
            return None
        self.joint_states.drain()
        state = self.joint_state
        ordered = None if state is None else in_joint_order(robot.joint_names, state.name, state.position, ())
        return None if ordered is None or not np.all(np.isfinite(ordered[0])) else ordered[0]

    def _on_trajectory(self, trajectory: JointTrajectory) -> None:
        if self.model is None or self.robot is None:
            self._status(
                Level.ERROR, "trajectory refused: no calibration yet (parameter calibration, or /calibration/result)"
            )
            return
        try:
            points = trajectory_points(trajectory, self.robot)
            q_from = self._joints_now(self.robot)
            corrected = correct_trajectory(points, self.model, self.robot, q_from, self.rest_keeps_approach)
        except ScaraCpaError as error:
            self._status(Level.ERROR, f"trajectory refused: {error}")
            return
        out = joint_trajectory(self.robot.joint_names, corrected)
        out.header = trajectory.header
        for point, given in zip(out.points, trajectory.points, strict=True):
            point.time_from_start = given.time_from_start  # as given, not rounded through seconds
        self.controller_pub.publish(out)
        largest = max(float(np.max(np.abs(c[1] - p[1]))) for c, p in zip(corrected, points, strict=True))
        self._status(Level.OK, f"forwarded a trajectory of {len(out.points)} points; largest correction {largest:.3e}")


def main(args: list[str] | None = None) -> int:
    return run(CompensatorNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
