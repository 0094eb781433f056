"""The stop driver on real DDS: the core hears the joint states in the order they came, before any later
event, and none once it has nothing more to measure."""

from __future__ import annotations

import time

import numpy as np
import pytest
from graph_helpers import probe_node

from scara_cpa_ros.robot import read_robot, shipped_robot_file


class HeardCore:
    """A stop core that only notes what it is told, and when."""

    def __init__(self) -> None:
        self.heard: list[tuple[str, int]] = []
        self.ready: list[bool] = []
        """What each tick said of the robot."""

    def tick(self, now_ns: int, robot_ready: bool, _tracker_ready: bool) -> list[object]:
        self.heard.append(("tick", now_ns))
        self.ready.append(robot_ready)
        return []

    def joint_state(self, now_ns: int, *_: object) -> list[object]:
        self.heard.append(("state", now_ns))
        return []

    def measure_reply(self, *_: object) -> list[object]:
        return []

    def continuous_reply(self, *_: object) -> list[object]:
        return []


@pytest.mark.timeout(120)
def test_the_core_hears_every_joint_state_before_a_later_event_and_none_once_ended(domain):
    from sensor_msgs.msg import JointState

    from scara_cpa_ros.nodes.qos import STREAMED
    from scara_cpa_ros.nodes.stop_driver import JOINT_STATE_PERIOD_S, StopDriver
    from scara_cpa_ros.topics import JOINT_STATES

    robot = read_robot(shipped_robot_file(("revolute", "revolute")))
    core = HeardCore()
    with probe_node(domain, "stop_driver_test") as probe:
        driver = StopDriver(probe.node, robot, core, lambda _: None)
        publisher = probe.node.create_publisher(JointState, JOINT_STATES, STREAMED)
        assert probe.spin_until(lambda: publisher.get_subscription_count() == 1, 30)

        def publish(count: int) -> None:
            for k in range(count):
                publisher.publish(JointState(name=list(robot.joint_names), position=[0.1 * k, 0.0], velocity=[]))

        publish(30)
        time.sleep(0.3)  # not spun: the states wait in the queue, none taken by the driver's timer
        driver.tick(robot_ready=True)  # a later event: every state before it heard first, in order of arrival
        states = [at for what, at in core.heard if what == "state"]
        assert len(states) == 30 and states == sorted(states)
        assert core.heard[-1][0] == "tick" and core.heard[-1][1] >= states[-1]
        assert driver.position is not None and driver.position[0] == pytest.approx(2.9)
        publish(10)
        assert probe.spin_until(lambda: sum(what == "state" for what, _ in core.heard) == 40, 10)  # its own timer
        driver.end_joint_states()
        probe.spin(3 * JOINT_STATE_PERIOD_S)
        heard = len(core.heard)
        publish(10)
        probe.spin(0.5)
        driver.now()
        assert len(core.heard) == heard  # nothing more to measure: no state taken


@pytest.mark.timeout(120)
def test_the_stop_driver_holds_its_core_until_the_joints_are_known(domain):
    """A controller listening is not enough: a move commanded before the first joint state would be timed
    from nowhere (the whole way in an instant)."""
    from sensor_msgs.msg import JointState

    from scara_cpa_ros.nodes.qos import STREAMED
    from scara_cpa_ros.nodes.stop_driver import StopDriver
    from scara_cpa_ros.topics import JOINT_STATES

    robot = read_robot(shipped_robot_file(("revolute", "revolute")))
    core, start, goal = HeardCore(), np.array([0.1, -0.5]), np.array([0.1, -0.5 + np.deg2rad(30)])
    with probe_node(domain, "driver") as probe:
        driver = StopDriver(probe.node, robot, core, lambda _: None)
        publisher = probe.node.create_publisher(JointState, JOINT_STATES, STREAMED)
        assert probe.spin_until(lambda: publisher.get_subscription_count() == 1, 30)
        driver.tick(True)
        publisher.publish(JointState(name=list(robot.joint_names), position=start.tolist(), velocity=[0.0, 0.0]))
        time.sleep(0.3)  # not spun: the state waits in the queue until the tick takes it, first
        driver.tick(True)
        driver.tick(False)
        duration = driver.trajectory_to(tuple(goal)).points[-1].time_from_start
    assert core.ready == [False, True, False]
    assert duration.sec + duration.nanosec * 1e-9 == pytest.approx(robot.move_duration(start, goal), abs=1e-9)
