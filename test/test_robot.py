"""Robot descriptions: the shipped ones, what a plan must fit, and the campaign's time before it runs."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from graph_helpers import ros_environment

from scara_cpa_ros.cli.main import main
from scara_cpa_ros.config import config_file
from scara_cpa_ros.errors import PlanFileError
from scara_cpa_ros.robot import read_robot, shipped_robot_file
from scara_cpa_ros.sequencing import StopTiming, campaign_duration_s, check_plan_fits, read_plan_for_robot
from scara_cpa_ros.sequencing.plan_file import four_axis_plan, paper_plan
from scara_cpa_ros.sim.campaign import four_axis_truth, paper_truth
from scara_cpa_ros.sim.motion import JointMove, MotionLimits

PLAN = """format: scara_cpa_ros/plan
format_version: 1
units: {angle: deg, length: mm}
joints: [{name: joint1, type: revolute}, {name: joint2, type: revolute}]
"""


@pytest.mark.parametrize(("plan", "truth"), [(paper_plan, paper_truth), (four_axis_plan, four_axis_truth)])
def test_the_shipped_robots_carry_their_plans_and_their_nominal_geometry(plan, truth):
    robot = read_robot(shipped_robot_file(plan().joint_types))
    assert robot.joint_types == plan().joint_types
    check_plan_fits(plan(), robot.joint_names, robot, Path("shipped plan"))
    # The nominal geometry is the drawing's: the simulated arm departs from it by less than a millimetre.
    nominal, measured = robot.nominal_model(truth().T_tracker_base), truth()
    q = plan().q
    gap = np.linalg.norm(nominal.target_in_tracker(q) - measured.target_in_tracker(q), axis=1)
    assert 0 < gap.max() < 1.5e-3
    assert set(robot.nominal) == set(measured.parameters)


def test_a_stop_beyond_a_joint_limit_is_refused_naming_it(tmp_path):
    path = tmp_path / "plan.yaml"
    path.write_text(PLAN + "stops: [{sweep: 1, q: [10, 0]}, {sweep: 2, q: [10, 146]}, {sweep: 2, q: [10, -150]}]\n")
    with pytest.raises(PlanFileError) as error:
        read_plan_for_robot(path)
    assert str(error.value) == (
        f"{path}: stop 2 puts joint2 at 146.000 deg, outside its limits -145.000 deg to 145.000 deg "
        "(robot paper_scara; 2 stops outside): change the plan"
    )


def test_a_stop_at_a_limit_written_in_degrees_is_within_it(tmp_path):
    path = tmp_path / "plan.yaml"
    path.write_text(PLAN + "stops: [{sweep: 1, q: [150, -145]}, {sweep: 2, q: [-150, 145]}]\n")
    assert len(read_plan_for_robot(path)[0]) == 2


def test_a_plan_is_checked_against_the_robot_it_is_given(tmp_path):
    robot = tmp_path / "robot.yaml"
    robot.write_text(
        config_file("paper_robot.yaml").read_text().replace("upper: 2.5307274154", "upper: 0.5")  # joint 2 to 28.6 deg
    )
    with pytest.raises(PlanFileError, match=r"stop 56 puts joint2 at 30\.000 deg, outside its limits"):
        read_plan_for_robot(config_file("paper_plan.yaml"), robot)


def test_the_planned_move_time_is_the_simulators():
    robot = read_robot(shipped_robot_file(four_axis_plan().joint_types))
    start, goal = np.array([0.0, 0.0, 0.0, 0.0]), np.array([0.2, -1.0, 0.15, 3.0])
    move = JointMove.plan(0.0, start, goal, start, goal, MotionLimits(robot.velocity, robot.acceleration))
    assert robot.move_duration(start, goal) == pytest.approx(move.duration)
    times = np.linspace(0.0, move.duration, 400)
    speeds = np.abs([move.state(t)[1] for t in times])
    assert np.all(speeds <= robot.velocity * (1 + 1e-9))


def test_the_campaign_time_grows_with_the_stops_and_shrinks_with_the_time_scale():
    plan = paper_plan()
    robot = read_robot(shipped_robot_file(plan.joint_types))
    timing = StopTiming()
    at_1, at_4 = campaign_duration_s(plan, robot, timing), campaign_duration_s(plan, robot, timing, 4.0)
    # The paper's 56 stops take 23 s at time scale 1 (measured, README) and 56 tracker fast points of 0.5 s;
    # the graph's latency runs on wall time.
    assert 46 < at_1 < 56
    assert len(plan) * timing.latency_s < at_4 < at_1


def test_campaign_check_prints_the_plan_and_its_time_and_starts_nothing(capsys, tmp_path):
    code = main(["campaign", "--check", "--bag-directory", str(tmp_path), "--time-scale", "2"])
    out = capsys.readouterr().out.splitlines()
    assert code in (0, None)
    assert out[0].startswith(f"plan {config_file('paper_plan.yaml')}: 56 stops for the robot paper_scara")
    assert out[1] == "  sweep 1 (joint1): 26 stops from -15.000 deg to 90.000 deg, 4 measured twice"
    assert out[2] == "  sweep 2 (joint2): 30 stops from -100.000 deg to 30.000 deg, 4 measured twice"
    assert out[3] == (
        "  verification: ISO 9283 pose test at P1-P5 (360 mm across), 30 cycles, nominal then compensated: 302 stops"
    )
    assert out[4].startswith("estimated wall time at time scale 2: ")
    assert out[-1] == "check passed; no graph started"
    code = main(["campaign", "--check", "--bag-directory", str(tmp_path), "--no-verify"])
    out = capsys.readouterr().out.splitlines()
    assert out[3].startswith("estimated wall time at time scale 12: ") and "verification" not in "".join(out)
    assert list(tmp_path.iterdir()) == []


def test_the_sequencer_node_refuses_a_plan_beyond_the_joint_limits(domain, tmp_path):
    plan = tmp_path / "plan.yaml"
    plan.write_text(PLAN + "sweeps: [{joint: 2, home: [0, 0], from: 100, to: 170, step: 10}]\n")
    run = subprocess.run(
        [sys.executable, "-m", "scara_cpa_ros.nodes.sequencer", "--ros-args", "-p", f"plan_file:={plan}"],
        env=ros_environment(domain), capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert run.returncode == 2
    assert run.stderr.strip().splitlines() == [
        f"sequencer: error: {plan}: stop 6 puts joint2 at 150.000 deg, outside its limits -145.000 deg to "
        "145.000 deg (robot paper_scara; 3 stops outside): change the plan; see msg_docs/topics.md for its parameters"
    ]


def test_angles_are_turned_into_the_limits_by_whole_turns_and_the_rest_flagged():
    robot = read_robot(shipped_robot_file(four_axis_plan().joint_types))
    q = np.array([[2.5, -2.5, 0.1, 7.0], [-2.7 + 2 * np.pi, 0.0, 0.25, -20.0]])
    turned, outside = robot.into_limits(q)
    np.testing.assert_allclose(turned[0], [2.5, -2.5, 0.1, 7.0 - 2 * np.pi])
    # -2.7 rad is beyond joint 1's -150 deg either way; a quill at 0.25 m beyond its 0.2 m; -20 rad is
    # turned by the fewest turns into the roll's two: -20 + 6 pi.
    assert outside.tolist() == [[False, False, False, False], [True, False, True, False]]
    assert turned[1, 3] == pytest.approx(-20.0 + 6 * np.pi)
