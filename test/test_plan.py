"""Plan files and the simulated joint motion."""

import numpy as np
import pytest

from scara_cpa_ros.errors import PlanFileError
from scara_cpa_ros.sequencing.plan_file import four_axis_plan, paper_plan, read_plan
from scara_cpa_ros.sim.motion import JointMove, MotionLimits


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
    ],
)
def test_plan_file_errors(text, message, tmp_path):
    path = tmp_path / "plan.yaml"
    path.write_text(text)
    with pytest.raises(PlanFileError, match=message):
        read_plan(path)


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
