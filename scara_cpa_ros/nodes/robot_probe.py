"""robot_probe: reads a robot's joint states and moves each joint a little and back (for check-robot)."""

from __future__ import annotations

import time

import numpy as np
from rclpy.executors import Executor
from rclpy.node import Node
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory

from scara_cpa_ros.checks.robot_check import JointSample, Move, RobotObservation
from scara_cpa_ros.model.vector_model import REVOLUTE
from scara_cpa_ros.nodes.messages import joint_trajectory
from scara_cpa_ros.nodes.qos import RELIABLE
from scara_cpa_ros.robot import RobotDescription, in_joint_order
from scara_cpa_ros.robot.trajectory import rest_to_rest
from scara_cpa_ros.sequencing import DEFAULT_DWELL_S, StandstillDetector
from scara_cpa_ros.stamps import NS_PER_S
from scara_cpa_ros.topics import JOINT_STATES, joint_trajectory_topic

STATES_WAIT_S = 10.0
STEP = {REVOLUTE: np.deg2rad(2.0), "prismatic": 0.005}
"""How far each joint is moved, rad or m: small, and well within any SCARA's limits."""
SPEED_THRESHOLD = {REVOLUTE: 2e-3, "prismatic": 1e-3}
POSITION_TOLERANCE = 1e-4


class RobotProbe(Node):
    """Subscribes to /joint_states and commands /<controller>/joint_trajectory."""

    def __init__(self, robot: RobotDescription, controller: str, settle_timeout_s: float) -> None:
        super().__init__("robot_probe")
        self.robot = robot
        self.observation = RobotObservation(
            tolerance=np.full(len(robot.joints), POSITION_TOLERANCE),
            dwell_ns=int(DEFAULT_DWELL_S * NS_PER_S),
            settle_timeout_s=settle_timeout_s,
        )
        self.detector = StandstillDetector(
            np.array([SPEED_THRESHOLD[j.type] for j in robot.joints]),
            self.observation.tolerance,
            self.observation.dwell_ns,
        )
        self.move: Move | None = None
        self.create_subscription(JointState, JOINT_STATES, self._on_state, RELIABLE)
        self.command = self.create_publisher(JointTrajectory, joint_trajectory_topic(controller), RELIABLE)

    def _now(self) -> int:
        return self.get_clock().now().nanoseconds

    def _ordered(self, sample: JointSample) -> tuple[np.ndarray, np.ndarray] | None:
        return in_joint_order(self.robot.joint_names, sample.names, sample.q, sample.v)

    def _on_state(self, state: JointState) -> None:
        sample = JointSample(self._now(), list(state.name), np.array(state.position), np.array(state.velocity))
        self.observation.samples.append(sample)
        ordered = self._ordered(sample)
        if self.move is None or ordered is None:
            return
        q, v = ordered
        others = np.delete(np.abs(q - self.move.start), self.move.joint)
        self.move.others_moved = max(self.move.others_moved, float(others.max(initial=0.0)))
        if self.detector.update(sample.received_ns, q, v) and self.move.stopped_ns is None:
            self.move.stopped_ns, self.move.reached = sample.received_ns, q

    def probe(self, executor: Executor) -> RobotObservation:
        """Waits for joint states, watches them for a second, then moves each joint by a step and back."""
        deadline = time.monotonic() + STATES_WAIT_S
        while not self.observation.samples and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        if not self.observation.samples:
            return self.observation
        _spin(executor, 1.0)
        start = self._ordered(self.observation.samples[-1])
        if start is None or self.command.get_subscription_count() == 0:
            return self.observation
        home = start[0]
        if not np.all(np.isfinite(home)) or self.robot.outside_limits(home).any():
            return self.observation
        for k, joint in enumerate(self.robot.joints):
            step = STEP[joint.type] if home[k] + STEP[joint.type] <= joint.upper else -STEP[joint.type]
            away = home.copy()
            away[k] += step
            for goal, origin in ((away, home), (home, away)):
                self._move(executor, k, origin, goal)
        return self.observation

    def _move(self, executor: Executor, joint: int, start: np.ndarray, goal: np.ndarray) -> None:
        point = rest_to_rest(self.robot, start, goal)
        trajectory, planned = joint_trajectory(self.robot.joint_names, [point]), point[0]
        self.move = Move(joint, start, goal, self._now(), planned)
        self.observation.moves.append(self.move)
        self.detector.reset(goal, self.move.sent_ns)
        self.command.publish(trajectory)
        end = time.monotonic() + planned + self.observation.settle_timeout_s
        while self.move.stopped_ns is None and time.monotonic() < end:
            executor.spin_once(timeout_sec=0.01)
        self.move = None


def _spin(executor: Executor, seconds: float) -> None:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        executor.spin_once(timeout_sec=0.01)
