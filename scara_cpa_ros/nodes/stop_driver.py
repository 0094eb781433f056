"""The node side of measuring stops, for the sequencer and the verifier alike: the tracker's measure
service, the joint states in the robot's order, and the commands their state machines ask for."""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np
from rclpy.node import Node
from rclpy.task import Future
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory

from scara_cpa_ros.nodes.diagnostics import log_line
from scara_cpa_ros.nodes.messages import joint_trajectory
from scara_cpa_ros.robot.description import RobotDescription, in_joint_order
from scara_cpa_ros.robot.trajectory import rest_to_rest
from scara_cpa_ros.sequencing.sequencer import RequestMeasurement
from scara_cpa_ros.stamps import stamp_ns
from scara_cpa_ros.status import Log
from scara_cpa_ros.topics import TRACKER_MEASURE, measured_stamp_ns


class StopCore(Protocol):
    """A state machine that measures stops (sequencing.Sequencer, verification.PoseTestRun)."""

    def tick(self, now_ns: int, robot_ready: bool, tracker_ready: bool) -> list[Any]: ...

    def joint_state(self, now_ns: int, stamp_ns: int, position: np.ndarray, velocity: np.ndarray) -> list[Any]: ...

    def measure_reply(self, now_ns: int, request: int, reading_stamp_ns: int | None, reason: str) -> list[Any]: ...


class StopDriver:
    """Owns the node's client of /laser_tracker/measure and the joints' last position; performs the
    measurement requests and log lines of its core, and hands every other action back."""

    def __init__(self, node: Node, robot: RobotDescription) -> None:
        self.node = node
        self.robot = robot
        self.tracker = node.create_client(Trigger, TRACKER_MEASURE)
        self.position: np.ndarray | None = None
        """The joints' last reported positions, in the robot's order (where a commanded move starts)."""
        self._pending: tuple[int, Future] | None = None

    def _now(self) -> int:
        return int(self.node.get_clock().now().nanoseconds)

    def perform(self, actions: list[Any]) -> list[Any]:
        """Asks the tracker to measure and logs lines; returns the other actions, in order."""
        rest = []
        for action in actions:
            match action:
                case RequestMeasurement(request=request):
                    self._pending = (request, self.tracker.call_async(Trigger.Request()))
                case Log(level=level, text=text):
                    log_line(self.node, level, text)
                case _:
                    rest.append(action)
        return rest

    def trajectory_to(self, q: tuple[float, ...]) -> JointTrajectory:
        """The rest-to-rest move to `q`, timed from where the joints are: a command re-sent mid-move is
        timed from there."""
        goal = np.array(q)
        start = self.position if self.position is not None else goal
        return joint_trajectory(self.robot.joint_names, [rest_to_rest(self.robot, start, goal)])

    def tick(self, core: StopCore, robot_ready: bool) -> list[Any]:
        """The tracker's reply, if it came, then the passing of time."""
        out = []
        if self._pending is not None and self._pending[1].done():
            request, future = self._pending
            self._pending = None
            result = future.result()
            stamp = measured_stamp_ns(result.message) if result is not None and result.success else None
            reason = result.message if result is not None else "the tracker gave no answer"
            out += self.perform(core.measure_reply(self._now(), request, stamp, reason))
        return out + self.perform(core.tick(self._now(), robot_ready, self.tracker.service_is_ready()))

    def joint_state(self, core: StopCore, state: JointState) -> list[Any]:
        """A joint state with every one of the robot's joints (others are ignored)."""
        ordered = in_joint_order(self.robot.joint_names, state.name, state.position, state.velocity)
        if ordered is None:
            return []
        self.position, velocity = ordered
        return self.perform(core.joint_state(self._now(), stamp_ns(state.header.stamp), self.position, velocity))
