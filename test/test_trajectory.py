"""The simulated controller: JointTrajectory in, as JointTrajectoryController takes it; joint states out."""

from __future__ import annotations

import time

import numpy as np
import pytest
from builtin_interfaces.msg import Duration
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from graph_helpers import probe_node
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from scara_cpa_ros.config import config_file
from scara_cpa_ros.errors import TrajectoryError
from scara_cpa_ros.nodes.messages import joint_trajectory
from scara_cpa_ros.nodes.qos import RELIABLE
from scara_cpa_ros.robot import read_robot
from scara_cpa_ros.robot.trajectory import approach_directions, correct_trajectory, rest_to_rest, trajectory_points
from scara_cpa_ros.sequencing import StandstillDetector
from scara_cpa_ros.sim.motion import JointMove, MotionLimits
from scara_cpa_ros.stamps import stamp_ns
from scara_cpa_ros.topics import JOINT_STATES, SCARA_STATUS, joint_trajectory_topic

ROBOT = read_robot(config_file("paper_robot.yaml"))


def _trajectory(names, points) -> JointTrajectory:
    trajectory = JointTrajectory(joint_names=list(names))
    for seconds, positions, *velocities in points:
        point = JointTrajectoryPoint(positions=[float(v) for v in positions])
        if velocities:
            point.velocities = [float(v) for v in velocities[0]]
        point.time_from_start = Duration(sec=int(seconds), nanosec=round(seconds % 1 * 1e9))
        trajectory.points.append(point)
    return trajectory


def test_each_point_is_corrected_for_the_lost_motion_of_the_way_each_joint_comes_to_it():
    """The sign of a point's velocity; at rest there, unknown (the mean of both, no lost motion taken off:
    a settling that goes back takes it back), or with rest_keeps_approach the sign of its move from the point
    before (or from where the robot is), a joint that does not move unknown."""
    q = np.deg2rad([[10.0, -40.0], [30.0, -40.0], [20.0, -40.0]])
    points = [(1.0, q[0], None, None), (2.0, q[1], np.array([0.1, 0.0]), None), (3.0, q[2], np.zeros(2), None)]
    q_from = np.deg2rad([20.0, -50.0])
    np.testing.assert_array_equal(approach_directions(points, q_from), [[0, 0], [1, 0], [0, 0]])
    np.testing.assert_array_equal(approach_directions(points, None, True), [[0, 0], [1, 0], [-1, 0]])
    np.testing.assert_array_equal(approach_directions(points, q_from, True), [[-1, 1], [1, 0], [-1, 0]])
    identified = ROBOT.nominal_model().with_joint_errors(0, lost_motion=True).with_parameters(lm1=7e-5, lm2=-3e-5)
    corrected = np.array([c[1] for c in correct_trajectory(points, identified, ROBOT, q_from)])
    np.testing.assert_allclose(corrected - q, [[0.0, 0.0], [-7e-5, 0.0], [0.0, 0.0]], atol=1e-12)
    corrected = np.array([c[1] for c in correct_trajectory(points, identified, ROBOT, q_from, True)])
    np.testing.assert_allclose(corrected - q, [[7e-5, 3e-5], [-7e-5, 0.0], [7e-5, 0.0]], atol=1e-12)


def test_a_joint_that_reverses_after_a_long_leg_has_its_lost_motion_taken_off_as_far_as_its_travel_took_it_up():
    """A calibration's take_up<k>: joint 1 up 2 deg, then back 0.05 and 0.5 deg, moving there (velocities):
    1 - 2 exp(-s / w) of its lost motion each; the first point, before any reversal, its whole lost motion."""
    q = np.deg2rad([[20.0, -40.0], [19.95, -40.0], [19.5, -40.0]])
    v = np.array([[0.1, 0.0], [-0.1, 0.0], [-0.1, 0.0]])
    points = [(1.0 + i, q[i], v[i], None) for i in range(3)]
    identified = ROBOT.nominal_model().with_joint_errors(0, True, (1,)).with_parameters(lm1=7e-5, take_up1=2e-3)
    q_from = np.deg2rad([18.0, -40.0])
    travel = np.deg2rad([0.05, 0.5])
    expected = [-7e-5, *(7e-5 * (1 - 2 * np.exp(-travel / 2e-3)))]
    corrected = np.array([c[1] for c in correct_trajectory(points, identified, ROBOT, q_from)])
    np.testing.assert_allclose(corrected[:, 0] - q[:, 0], expected, atol=1e-12)
    np.testing.assert_allclose(corrected[:, 1], q[:, 1], atol=1e-12)
    # Not knowing where the robot comes from, the reversal at the second point follows a leg of unknown length.
    corrected = np.array([c[1] for c in correct_trajectory(points, identified, ROBOT)])
    np.testing.assert_allclose(corrected[:, 0] - q[:, 0], [-7e-5, 7e-5, 7e-5], atol=1e-12)


def test_a_trajectory_is_read_in_the_robots_joint_order():
    points = trajectory_points(_trajectory(["joint2", "joint1"], [(0.5, [0.2, 0.1]), (1.5, [-0.3, 0.4], [0, 0])]),
                               ROBOT)  # fmt: skip
    assert [t for t, *_ in points] == [0.5, 1.5]
    np.testing.assert_array_equal(points[0][1], [0.1, 0.2])
    np.testing.assert_array_equal(points[1][1], [0.4, -0.3])
    assert points[0][2] is None and points[1][2].tolist() == [0.0, 0.0] and points[1][3] is None


@pytest.mark.parametrize(
    ("names", "points", "reason"),
    [
        (["joint1", "wrist"], [(1, [0, 0])], "joints ['joint1', 'wrist']: ['wrist'] are not this robot's"),
        (["joint1"], [(1, [0])], "joints ['joint2'] missing"),
        (["joint1", "joint1"], [(1, [0, 0])], "a name repeated"),
        (["joint1", "joint2"], [], "no points"),
        (["joint1", "joint2"], [(1, [0])], "point 1: 1 positions, 0 velocities, 0 accelerations for 2 joints"),
        (["joint1", "joint2"], [(1, [0, float("nan")])], "point 1: a value is not finite"),
        (["joint1", "joint2"], [(1, [0, 0]), (1, [0.1, 0])], "point 2: time_from_start 1 s does not increase"),
        (["joint1", "joint2"], [(1, [0, 2.6])], "point 1: joint2 at 148.969 deg is beyond its limits"),
    ],
)
def test_a_trajectory_the_controller_cannot_follow_is_refused_saying_why(names, points, reason):
    with pytest.raises(TrajectoryError, match=reason.replace("[", r"\[").replace("]", r"\]")):
        trajectory_points(_trajectory(names, points), ROBOT)


def test_the_motion_passes_each_point_at_its_time_and_never_beyond_the_limits():
    limits = MotionLimits(ROBOT.velocity, ROBOT.acceleration)
    start = np.zeros(2)
    points = [(1.0, np.array([0.3, -0.2]), None), (2.5, np.array([0.5, 0.4]), None)]
    move = JointMove.follow(10.0, start, np.zeros(2), points, start, points[-1][1], limits)
    assert not move.stretched
    np.testing.assert_allclose(move.state(11.0)[0], [0.3, -0.2], atol=1e-12)
    np.testing.assert_allclose(move.state(12.5 - 1e-9)[0], [0.5, 0.4], atol=1e-8)
    np.testing.assert_allclose(move.state(14.0)[0], [0.5, 0.4], atol=1e-8)  # settled
    # Asked to go faster than the limits allow, the controller slows the segment down, and says so.
    fast = JointMove.follow(0.0, start, np.zeros(2), [(0.05, np.array([2.0, 0.0]), None)], start, start, limits)
    assert fast.stretched and fast.duration == pytest.approx(ROBOT.move_duration(start, np.array([2.0, 0.0])))
    speeds = np.abs([fast.state(t)[1] for t in np.linspace(0, fast.duration, 500)])
    assert np.all(speeds <= ROBOT.velocity * (1 + 1e-9))


def test_a_trajectory_timed_at_the_limits_is_followed_without_a_warning():
    """The sequencer times each stop's move at the limits, from the last joint state it saw (rounded to the
    nanosecond); the robot, settling, has moved within its tolerance since: that is at the limit, not beyond."""
    limits = MotionLimits(ROBOT.velocity, ROBOT.acceleration)
    for goal in (np.array([0.7, -0.4]), np.array([0.01, 0.0]), np.array([2.0, 1.5])):
        seen = np.array([1e-5, -2e-5])  # where the planner last saw the joints
        point = rest_to_rest(ROBOT, seen, goal)
        timed = stamp_ns(joint_trajectory(ROBOT.joint_names, [point]).points[0].time_from_start) / 1e9
        now = seen + np.array([-4e-5, 3e-5])  # where they are when the command arrives
        move = JointMove.follow(0.0, now, np.zeros(2), [(timed, goal, None)], now, goal, limits)
        assert not move.stretched, goal


def test_a_robot_that_reports_no_velocities_is_seen_still_from_its_positions():
    detector = StandstillDetector(np.array([1e-3, 1e-3]), np.array([1e-4, 1e-4]), dwell_ns=100_000_000)
    detector.reset(np.array([0.5, 0.5]), 0)
    moving = [detector.update(k * 10_000_000, np.array([0.5 - 0.01 / (k + 1), 0.5]), np.zeros(0)) for k in range(5)]
    still = [detector.update(k * 10_000_000, np.array([0.5, 0.5]), np.zeros(0)) for k in range(5, 25)]
    assert not any(moving) and still[-1] and not still[0]


@pytest.mark.timeout(120)
def test_scara_sim_follows_a_trajectory_in_time_and_refuses_a_bad_one(domain, graph):
    graph.start("scara_sim", {"publish_rate_hz": 200.0})
    with probe_node(domain, "planner") as probe:
        node = probe.node
        states, statuses = [], []
        node.create_subscription(JointState, JOINT_STATES, lambda m: states.append((time.monotonic(), m)), RELIABLE)
        node.create_subscription(DiagnosticArray, SCARA_STATUS, lambda m: statuses.extend(m.status), RELIABLE)
        publisher = node.create_publisher(JointTrajectory, joint_trajectory_topic("scara_controller"), RELIABLE)
        assert probe.spin_until(lambda: publisher.get_subscription_count() > 0 and states, 30)
        publisher.publish(_trajectory(["joint1", "wrist"], [(1.0, [0.1, 0.2])]))
        assert probe.spin_until(lambda: any(s.level == DiagnosticStatus.ERROR for s in statuses), 30)
        assert statuses[-1].message.startswith("trajectory refused: joints ['joint1', 'wrist']: ['wrist'] are not")
        sent = time.monotonic()
        publisher.publish(_trajectory(["joint2", "joint1"], [(0.6, [-0.4, 0.3]), (1.2, [0.2, 0.5])]))
        probe.spin(2.0)
    by_time = [(t - sent, dict(zip(m.name, m.position, strict=True))) for t, m in states if t > sent]
    first = min(by_time, key=lambda s: abs(s[0] - 0.6))[1]
    last = by_time[-1][1]
    assert first["joint1"] == pytest.approx(0.3, abs=0.02) and first["joint2"] == pytest.approx(-0.4, abs=0.02)
    assert last["joint1"] == pytest.approx(0.5, abs=1e-3) and last["joint2"] == pytest.approx(0.2, abs=1e-3)
