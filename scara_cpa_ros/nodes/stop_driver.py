"""The node side of measuring stops, for the sequencer and the verifier alike: the tracker's measure
service, the joint states in the robot's order, and the commands their state machines ask for."""

from __future__ import annotations

from collections.abc import Callable
from functools import partial
from typing import Any, Generic, Protocol, TypeVar

import numpy as np
from rclpy.node import Node
from rclpy.task import Future
from sensor_msgs.msg import JointState
from std_srvs.srv import SetBool, Trigger
from trajectory_msgs.msg import JointTrajectory

from scara_cpa_ros.nodes.diagnostics import log_line
from scara_cpa_ros.nodes.drained import DrainedSubscriptions
from scara_cpa_ros.nodes.messages import joint_trajectory
from scara_cpa_ros.nodes.qos import STREAMED
from scara_cpa_ros.robot.description import RobotDescription, in_joint_order
from scara_cpa_ros.robot.trajectory import rest_to_rest
from scara_cpa_ros.sequencing.sequencer import RequestMeasurement, SwitchContinuous
from scara_cpa_ros.stamps import stamp_ns
from scara_cpa_ros.status import Log
from scara_cpa_ros.topics import JOINT_STATES, TRACKER_CONTINUOUS, TRACKER_MEASURE, measured_stamp_ns

TICK_S = 0.05
"""How often the core is told the time: its timeouts, resends and statuses are of half a second and more
(everything else it answers as it comes)."""

JOINT_STATE_PERIOD_S = 0.02
"""How often the joint states that came are fed to the core, if no other event fed them first: a standstill is
seen within 20 ms, and the executor wakes 50 times a second, not once a state (1200 a second at time scale 12,
each wake-up dearer than the state: nodes.drained)."""


A = TypeVar("A")
"""The actions of a core (its module's Action union)."""


class StopCore(Protocol[A]):
    """A state machine that measures stops (sequencing.Sequencer, verification.PoseTestRun)."""

    def tick(self, now_ns: int, robot_ready: bool, tracker_ready: bool) -> list[A]: ...

    def joint_state(self, now_ns: int, stamp_ns: int, position: np.ndarray, velocity: np.ndarray) -> list[A]: ...

    def measure_reply(self, now_ns: int, request: int, reading_stamp_ns: int | None, reason: str) -> list[A]: ...

    def continuous_reply(self, now_ns: int, request: int, success: bool, message: str) -> list[A]: ...


class StopDriver(Generic[A]):
    """Feeds the core the joint states (in the robot's order), the tracker's replies as they come and the
    passing of time; performs its measurement requests, its switches of the tracker's continuous mode (asked
    once the tracker's service is there) and its log lines, and hands every other action to `handle` (the
    node's), whose answer it returns."""

    def __init__(
        self, node: Node, robot: RobotDescription, core: StopCore[A], handle: Callable[[list[A]], Any]
    ) -> None:
        self.node = node
        self.robot = robot
        self.core = core
        self._handle = handle
        self.tracker = node.create_client(Trigger, TRACKER_MEASURE)
        self.continuous = node.create_client(SetBool, TRACKER_CONTINUOUS)
        self._switch: SwitchContinuous | None = None
        """The switch of the continuous mode to ask for once the tracker's service is there."""
        self.position: np.ndarray | None = None
        """The joints' last reported positions, in the robot's order (where a commanded move starts)."""
        self._states = DrainedSubscriptions(node, self._joint_state, self._drained, JOINT_STATE_PERIOD_S)
        self._states.add(JointState, JOINT_STATES, STREAMED)
        self._states_wanted = True

    def now(self) -> int:
        """The time, once the joint states that came before now are fed to the core: it hears every event in
        the order they came, each joint state at its reception time."""
        self._states.drain()
        return int(self.node.get_clock().now().nanoseconds)

    def end_joint_states(self) -> None:
        """No more joint states: the core has nothing more to measure (each would only cost its taking). Ended
        after the drain under way, if any: the core may say so while it takes one."""
        self._states_wanted = False

    def _drained(self) -> None:
        if not self._states_wanted:
            self._states.end()

    def perform(self, actions: list[A]) -> Any:
        """Asks the tracker to measure, switches its continuous mode, logs lines; hands the other actions, in
        order, to `handle`."""
        rest: list[A] = []
        for action in actions:
            match action:
                case RequestMeasurement(request=request):
                    self.tracker.call_async(Trigger.Request()).add_done_callback(partial(self._replied, request))
                case SwitchContinuous():
                    self._switch = action
                    self._ask_switch()
                case Log(level=level, text=text):
                    log_line(self.node, level, text)
                case _:
                    rest.append(action)
        return self._handle(rest)

    def _ask_switch(self) -> None:
        switch = self._switch
        if switch is not None and self.continuous.service_is_ready():
            self._switch = None
            future = self.continuous.call_async(SetBool.Request(data=switch.on))
            future.add_done_callback(partial(self._switched, switch.request))

    def _switched(self, request: int, future: Future) -> None:
        result = future.result()
        success, message = (result.success, result.message) if result is not None else (False, "no answer")
        self.perform(self.core.continuous_reply(self.now(), request, success, message))

    def _replied(self, request: int, future: Future) -> None:
        result = future.result()
        stamp = measured_stamp_ns(result.message) if result is not None and result.success else None
        reason = result.message if result is not None else "the tracker gave no answer"
        self.perform(self.core.measure_reply(self.now(), request, stamp, reason))

    def trajectory_to(self, q: tuple[float, ...]) -> JointTrajectory:
        """The rest-to-rest move to `q`, timed from where the joints are: a command re-sent mid-move is
        timed from there. Only once a joint state is in (tick holds the core until then)."""
        assert self.position is not None, "a move commanded before any joint state"
        return joint_trajectory(self.robot.joint_names, [rest_to_rest(self.robot, self.position, np.array(q))])

    def tick(self, robot_ready: bool, tracker_ready: bool = True) -> None:
        """`robot_ready`: the robot listens to commands; it is ready to the core once its joints are known too
        (a move timed from nowhere would ask the controller for its whole way in an instant). `tracker_ready`:
        what else of the tracker's the core needs is there (its measure service is checked here)."""
        now = self.now()
        known = robot_ready and self.position is not None
        self._ask_switch()
        self.perform(self.core.tick(now, known, tracker_ready and self.tracker.service_is_ready()))

    def _joint_state(self, _topic: str, state: JointState, received_ns: int) -> None:
        """A joint state with every one of the robot's joints (others are ignored)."""
        ordered = in_joint_order(self.robot.joint_names, state.name, state.position, state.velocity)
        if ordered is not None:
            self.position, velocity = ordered
            self.perform(self.core.joint_state(received_ns, stamp_ns(state.header.stamp), self.position, velocity))
