"""Plan files and the simulated joint motion."""

import numpy as np
import pytest

from scara_cpa_ros.config import config_file
from scara_cpa_ros.errors import PlanFileError
from scara_cpa_ros.robot import read_robot, shipped_robot_file
from scara_cpa_ros.sequencing.continuous import start_pose, sweep_trajectory
from scara_cpa_ros.sequencing.plan_file import four_axis_plan, paper_plan, read_plan
from scara_cpa_ros.sim.motion import TAKE_UP_RAD, JointMove, MotionLimits


def test_paper_plan_is_appendix_a(paper_points):
    plan = paper_plan()
    assert len(plan) == 56 and plan.repeated.sum() == 8
    np.testing.assert_array_equal(plan.sweep, paper_points.sweep)
    np.testing.assert_allclose(plan.q, paper_points.q, atol=1e-12)


def test_four_axis_plan():
    plan = four_axis_plan()
    assert plan.joint_types == ("revolute", "revolute", "prismatic", "revolute")
    assert set(plan.sweep) == {1, 2, 3, 4}
    assert plan.q[plan.sweep == 3, 2].max() == pytest.approx(0.15)


HEAD = "format: scara_cpa_ros/plan\nformat_version: 1\n"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("format: other\n", "not a plan file"),
        (
            HEAD + "units: {angle: grad, length: mm}\n",
            "units must say angle: deg or rad",
        ),
        (
            HEAD + "units: {angle: deg, length: mm}\njoints: []\n",
            "joints must list",
        ),
        (
            HEAD + "units: {angle: deg, length: mm}\njoints: [{name: j, type: revolute}]\n"
            "sweeps: [{joint: 2, home: [0]}]\n",
            "sweep 1 needs joint: a joint number from 1 to 1",
        ),
        (
            HEAD + "units: {angle: deg, length: mm}\njoints: [{name: j, type: revolute}]\n"
            "sweeps: [{joint: 1, home: [0], from: 0, to: 10}]\n",
            "sweep 1 needs values, or from, to and step",
        ),
        (
            HEAD + "units: {angle: deg, length: mm}\njoints: [{name: j, type: revolute}]\n"
            "sweeps: [{joint: 1, home: [0, 1], values: [1, 2]}]\n",
            "sweep 1 home needs 1 values",
        ),
        ("a: [", "cannot be read as YAML"),
        # Read otherwise than written (issue 26): YAML's true is 1, and PyYAML keeps a key's last value.
        (
            HEAD + "units: {angle: deg, length: mm}\njoints: [{name: j, type: revolute}]\n"
            "sweeps: [{joint: true, home: [0], values: [1, 2]}]\n",
            "sweep 1 needs joint: a joint number from 1 to 1",
        ),
        (
            HEAD + "units: {angle: deg, length: mm}\njoints: [{name: j, type: revolute}]\n"
            "stops: [{sweep: true, q: [1]}]\n",
            "stop 1 needs sweep: a joint number from 1 to 1",
        ),
        (
            HEAD + "units: {angle: deg, length: mm}\njoints: [{name: j, type: revolute}]\n"
            "sweeps:\n  - joint: 1\n    home: [0]\n    from: 0\n    to: 90\n    step: 5\n    step: 50\n",
            r"cannot be read as YAML \(the key 'step' is given twice \(which one is meant\?\) at line 11\)",
        ),
    ],
)
def test_plan_file_errors(text, message, tmp_path):
    path = tmp_path / "plan.yaml"
    path.write_text(text)
    with pytest.raises(PlanFileError, match=message):
        read_plan(path)


def test_a_swept_joint_carries_no_rest_error_at_speed_and_a_held_one_keeps_its_own():
    """The rest errors are where each joint stopped against its transmission's play: the swept joint takes
    its old one up as it leaves and settles into its new one as it arrives; in between it is where its
    encoder says (before, it carried a blend of both through the whole sweep, one error shared by every
    reading: the continuous campaign's bias on the graph, issue 25)."""
    robot = read_robot(shipped_robot_file(("revolute", "revolute")))
    sweep = read_plan(config_file("paper_continuous_plan.yaml"))[0].continuous[-1]
    joint = robot.joints[1]
    start = start_pose(sweep, joint)
    before, after = np.array([1e-5, -2e-5]), np.array([3e-5, 1e-5])
    points = [(t, q, v) for t, q, v, _ in sweep_trajectory(sweep, joint)]
    limits = MotionLimits(robot.velocity, robot.acceleration)
    move = JointMove.follow(0.0, start, np.zeros(2), points, start + before, start + after, limits)
    t = np.linspace(0.0, move.duration, 4001)
    seen = np.array([move.state(s)[0] for s in t])
    error = move.true_positions(t) - seen
    at_speed = (seen[:, 1] > sweep.low) & (seen[:, 1] < sweep.high)
    assert at_speed.sum() > 1000
    np.testing.assert_allclose(error[at_speed, 1], 0.0, atol=1e-15)
    assert np.all((error[at_speed, 0] >= before[0] - 1e-15) & (error[at_speed, 0] <= after[0] + 1e-15))
    np.testing.assert_allclose(error[0], before, atol=1e-15)
    np.testing.assert_allclose(error[-1], after, atol=1e-15)
    # The take-up is a travel: the swept joint is free of both errors from TAKE_UP_RAD after its start.
    leaving = np.flatnonzero(np.abs(seen[:, 1] - start[1]) > TAKE_UP_RAD)[0]
    assert abs(error[leaving + 1, 1]) < 1e-12


def test_motion_reaches_rest_and_settles():
    limits = MotionLimits(np.array([3.0, 3.0]), np.array([20.0, 20.0]))
    goal = np.array([0.0873, -0.5])
    move = JointMove.plan(1.0, np.zeros(2), goal, np.zeros(2), goal + 1e-5, limits)
    q, v = move.state(1.0)
    np.testing.assert_allclose(q, 0.0)
    times = np.linspace(1.0, 1.0 + move.duration, 200)
    speeds = np.array([np.abs(move.state(t)[1]) for t in times])
    assert np.all(speeds.max(axis=0) <= limits.max_velocity + 1e-9)
    q, v = move.state(3.0)
    np.testing.assert_allclose(q, goal, atol=1e-12)
    assert np.abs(v).max() < 1e-12
    q_true, _ = move.true_state(3.0)
    np.testing.assert_allclose(q_true - q, 1e-5, atol=1e-12)
    # Right after the move the joints still oscillate: moving, not stopped.
    assert np.abs(move.state(1.0 + move.duration + 0.01)[1]).max() > 1e-4
