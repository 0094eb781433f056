"""Campaign planning: predicted figures of a plan, a designed plan against the paper's, and the plan command."""

from __future__ import annotations

import json

import numpy as np
import pytest

from scara_cpa_ros.cli.main import main
from scara_cpa_ros.config import config_file
from scara_cpa_ros.data.points_csv import read_points_csv
from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.identification.identify import identify
from scara_cpa_ros.planning.design import (
    REVERSAL_TRAVELS_RAD,
    SWEEPS_PER_RANGE,
    DesignedSweep,
    design,
    designed_plan,
    reversal_test_sweeps,
)
from scara_cpa_ros.planning.observability import PlanEvaluator
from scara_cpa_ros.robot.robot_file import read_robot
from scara_cpa_ros.sequencing.feasibility import check_plan_fits
from scara_cpa_ros.sequencing.plan import Plan
from scara_cpa_ros.sequencing.plan_file import paper_plan, read_plan
from scara_cpa_ros.sequencing.standstill import recorded_at_stops
from scara_cpa_ros.sim.campaign import defective, four_axis_truth, simulate_campaign

PAPER_ROBOT = config_file("paper_robot.yaml")
FOUR_AXIS_ROBOT = config_file("four_axis_robot.yaml")


@pytest.fixture(scope="module")
def designed(tmp_path_factory):
    path = tmp_path_factory.mktemp("plan") / "designed.yaml"
    assert main(["plan", str(PAPER_ROBOT), "-o", str(path), "--stops", "56"]) == 0
    return path


def test_a_designed_56_stop_plan_beats_the_papers_on_the_worst_position_uncertainty(designed):
    evaluator = PlanEvaluator(read_robot(PAPER_ROBOT))
    plan, _ = read_plan(designed)
    ours, papers = evaluator.figures(plan), evaluator.figures(paper_plan())
    assert ours.stops == papers.stops == 56
    assert ours.position_u_max_m < 0.5 * papers.position_u_max_m  # measured: 0.0073 mm against 0.0282 mm
    assert ours.condition_number < papers.condition_number


def test_the_designed_plan_keeps_its_spacing_repeats_and_limits(designed):
    robot = read_robot(PAPER_ROBOT)
    plan, names = read_plan(designed)
    assert names == robot.joint_names and not robot.outside_limits(plan.q).any()
    for joint in (1, 2):
        values = np.unique(plan.q[plan.sweep == joint, joint - 1])
        assert np.diff(values).min() >= np.deg2rad(1.0) - 1e-9
    assert plan.repeated.sum() == 8  # 4 re-seated poses per sweep, as the paper's


def test_predicted_std_matches_what_a_simulated_campaign_of_the_plan_finds(scara_cpa, designed, tmp_path):
    """The plan's predicted std (at 0.01 mm per coordinate) against the std identified from its simulation."""
    points = tmp_path / "designed.csv"
    assert scara_cpa("simulate", points, "--plan", designed, "--no-sim-joint-errors").code == 0
    result = identify(read_points_csv(points), "vector")
    predicted = PlanEvaluator(read_robot(PAPER_ROBOT)).figures(read_plan(designed)[0]).predicted_std
    for name, std in predicted.items():
        assert 0.4 < result.std[name] / std < 2.5, name  # the simulator's tracker is not isotropic


def test_evaluate_prints_the_figures_as_json(scara_cpa):
    run = scara_cpa("plan", PAPER_ROBOT, "--evaluate", config_file("paper_plan.yaml"), "--json")
    assert run.code == 0, run.err
    figures = json.loads(run.out)
    assert {"stops", "predicted_std", "condition_number", "position_u_max_mm", "position_u_mean_mm"} <= set(figures)
    assert figures["stops"] == 56 and 0.01 < figures["position_u_max_mm"] < 0.1
    assert figures["position_u_mean_mm"] < figures["position_u_max_mm"]
    assert set(figures["predicted_std"]) == {"a1", "I2", "J2", "a2", "dtheta2", "d2", "base_rx", "base_ry", "base_rz",
                                             "base_tx", "base_ty"}  # fmt: skip


def test_a_continuous_plan_sweeps_the_designed_ranges_both_ways_within_the_limits(designed, tmp_path):
    path = tmp_path / "continuous.yaml"
    args = ["plan", str(PAPER_ROBOT), "-o", str(path), "--stops", "56", "--continuous", "--speed-deg-s", "30"]
    assert main(args) == 0
    robot = read_robot(PAPER_ROBOT)
    plan, names = read_plan(path)
    check_plan_fits(plan, names, robot, path)  # the ramps within the joint limits too
    stopped, _ = read_plan(designed)
    assert len(plan) == 0 and [s.joint for s in plan.continuous] == [1] * SWEEPS_PER_RANGE + [2] * SWEEPS_PER_RANGE
    for sweep in plan.continuous:
        values = stopped.q[stopped.sweep == sweep.joint, sweep.joint - 1]
        assert values.min() - 1e-6 <= sweep.low < sweep.high <= values.max() + 1e-6  # the same ranges, or narrower
        assert sweep.speed == pytest.approx(np.deg2rad(30.0))
    evaluator = PlanEvaluator(robot)
    figures = evaluator.figures(plan)
    assert "time_offset" in figures.predicted_std
    assert figures.position_u_max_m < evaluator.figures(stopped).position_u_max_m
    assert f"swept continuously both ways, {SWEEPS_PER_RANGE} times each" in path.read_text().splitlines()[0]
    # The readings of a sweep share the rest errors of the joints it holds: one sweep a range predicts less well.
    once = Plan(plan.joint_types, plan.sweep, plan.q, plan.continuous[::SWEEPS_PER_RANGE])
    assert figures.position_u_max_m < 0.6 * evaluator.figures(once).position_u_max_m


def test_how_many_times_a_continuous_plan_sweeps_each_range_is_asked_for_with_continuous_and_in_range(tmp_path, capsys):
    path = tmp_path / "continuous.yaml"
    assert main(["plan", str(PAPER_ROBOT), "-o", str(path), "--continuous", "--sweeps", "2"]) == 0
    assert [s.joint for s in read_plan(path)[0].continuous] == [1, 1, 2, 2]
    capsys.readouterr()
    for args in (["--sweeps", "2"], ["--continuous", "--sweeps", "0"], ["--continuous", "--sweeps", "51"]):
        assert main(["plan", str(PAPER_ROBOT), "-o", str(tmp_path / "other.yaml"), *args]) == 2
        err = capsys.readouterr().err
        assert f"--sweeps {args[-1]}: give 1 to 50 sweeps a range, with --continuous" in err
        assert len(err.splitlines()) == 1


def test_a_plan_for_joint_errors_sweeps_at_two_speeds_and_an_evaluation_says_when_they_are_confounded(
    scara_cpa, tmp_path
):
    """At one speed a joint's lost motion and the clock offset shift its readings alike: --two-speeds sweeps
    half of each range's runs at half the speed, and --evaluate says which a plan is."""
    path = tmp_path / "two_speeds.yaml"
    run = scara_cpa("plan", PAPER_ROBOT, "-o", path, "--continuous", "--two-speeds", "--sweeps", "4")
    assert run.code == 0, run.err
    plan = read_plan(path)[0]
    assert [(s.joint, round(np.rad2deg(s.speed))) for s in plan.continuous] == [
        (1, 60), (1, 60), (1, 30), (1, 30), (2, 60), (2, 60), (2, 30), (2, 30)]  # fmt: skip
    assert "lost motion told from the clock offset" in path.read_text()
    cases = {path: True, config_file("paper_continuous_plan.yaml"): False,
             config_file("paper_joint_errors_plan.yaml"): True, config_file("paper_plan.yaml"): None}  # fmt: skip
    for given, identifiable in cases.items():
        evaluated = scara_cpa("plan", PAPER_ROBOT, "--evaluate", given, "--json")
        assert json.loads(evaluated.out)["lost_motion_identifiable"] is identifiable, given
    text = scara_cpa("plan", PAPER_ROBOT, "--evaluate", config_file("paper_continuous_plan.yaml")).out
    assert "lost motion confounded with the clock offset (every joint swept at one speed)" in text
    # The shipped plan's stops back from two poses a joint test the take-up of both; a designed plan has none.
    shipped = scara_cpa("plan", PAPER_ROBOT, "--evaluate", config_file("paper_joint_errors_plan.yaml"), "--json")
    assert json.loads(shipped.out)["reversal_tested"] == [1, 2]
    assert "joint errors: no reversal test, the lost motion's take-up travel will be a step" in path.read_text()
    text = scara_cpa("plan", PAPER_ROBOT, "--evaluate", config_file("paper_joint_errors_plan.yaml")).out
    assert "a reversal test of joints 1, 2, for the lost motion's take-up travel" in text
    refused = scara_cpa("plan", PAPER_ROBOT, "-o", tmp_path / "other.yaml", "--two-speeds")
    assert refused.code == 2 and "--two-speeds: give it with --continuous" in refused.err


def test_a_plan_for_joint_errors_begins_with_a_reversal_test_of_each_revolute_joint_where_asked(scara_cpa, tmp_path):
    """--reversal-test: each revolute joint at two poses of its range, each approached over 2 deg from below and
    then stopped at the designed travels back from it, the same from above; the evaluation finds the test, the
    sequencer's travels since a reversal are the designed ones. Refused without --continuous, and where a range
    leaves no room for it."""
    path = tmp_path / "reversal.yaml"
    run = scara_cpa("plan", PAPER_ROBOT, "-o", path, "--continuous", "--two-speeds", "--sweeps", "2",
                    "--reversal-test")  # fmt: skip
    assert run.code == 0, run.err
    assert "after a reversal test of each revolute joint (72 stops)" in run.out
    assert "joint errors: a reversal test of joints 1, 2" in path.read_text()
    plan = read_plan(path)[0]
    assert len(plan) == 72 and [s.joint for s in plan.continuous] == [1, 1, 2, 2]
    evaluated = scara_cpa("plan", PAPER_ROBOT, "--evaluate", path, "--json")
    assert json.loads(evaluated.out)["reversal_tested"] == [1, 2]
    approach, travel = recorded_at_stops(plan.q, plan.joint_types)
    for k in (0, 1):
        of_joint = plan.sweep == k + 1
        short = of_joint & (travel[:, k] < np.deg2rad(1.0))
        assert short.sum() == 4 * len(REVERSAL_TRAVELS_RAD)  # two poses, each from both sides
        designed = np.sort(np.tile(REVERSAL_TRAVELS_RAD, 4))
        np.testing.assert_allclose(np.sort(travel[short, k]), designed, atol=2e-8)  # the file's micro-degrees
        assert set(approach[short, k]) == {-1.0, 1.0}
    refused = scara_cpa("plan", PAPER_ROBOT, "-o", tmp_path / "other.yaml", "--reversal-test")
    assert refused.code == 2 and "--reversal-test: give it with --continuous" in refused.err
    robot = read_robot(PAPER_ROBOT)
    lower = robot.joints[0].lower
    narrow = DesignedSweep(1, np.array([lower, 0.0]), np.array([lower, lower + 0.02]), np.zeros(0))
    with pytest.raises(ScaraCpaError, match="joint 1's range leaves no room for a reversal test"):
        reversal_test_sweeps(robot, [narrow])


def test_a_four_axis_plan_is_designed_and_identifies():
    robot = read_robot(FOUR_AXIS_ROBOT)
    evaluator = PlanEvaluator(robot)
    plan = designed_plan(robot.joint_types, design(robot, evaluator, 100))
    shipped = read_plan(config_file("four_axis_plan.yaml"))[0]
    assert evaluator.figures(plan).position_u_max_m < evaluator.figures(shipped).position_u_max_m
    rng = np.random.default_rng(3)
    assert identify(simulate_campaign(defective(four_axis_truth(), rng), plan, rng), "vector").sigma_m < 3e-5


@pytest.mark.parametrize(
    ("args", "says"),
    [
        (["--stops", "10"], "needs at least"),
        (["--noise-mm", "0"], "--noise-mm"),
        (["--noise-mm", "nan"], "--noise-mm"),
        (["--min-spacing-deg", "-1"], "must be positive"),
        (["--stops", "2000", "--min-spacing-deg", "1"], "cannot hold"),
        (["--continuous", "--speed-deg-s", "500"], "within joint1's limit"),
        (["--continuous", "--speed-deg-s", "0"], "give a positive speed"),
    ],
)
def test_bad_plan_requests_are_refused_in_one_line(scara_cpa, tmp_path, args, says):
    out = tmp_path / "plan.yaml"
    run = scara_cpa("plan", PAPER_ROBOT, "-o", out, *args)
    assert run.code == 2 and says in run.err and len(run.err.splitlines()) == 1
    assert not out.exists()


def test_evaluating_another_robots_plan_is_refused(scara_cpa):
    run = scara_cpa("plan", PAPER_ROBOT, "--evaluate", config_file("four_axis_plan.yaml"))
    assert run.code == 2 and "not those of the robot" in run.err


def test_simulating_a_plan_of_no_simulated_robot_is_refused(scara_cpa, tmp_path):
    plan = tmp_path / "rp.yaml"
    plan.write_text(
        "format: scara_cpa_ros/plan\nformat_version: 1\nunits: {angle: deg, length: mm}\n"
        "joints: [{name: j1, type: revolute}, {name: j2, type: prismatic}]\n"
        "sweeps: [{joint: 1, home: [0, 0], values: [0, 10, 20, 30, 40]}]\n"
    )
    run = scara_cpa("simulate", tmp_path / "out.csv", "--plan", plan)
    assert run.code == 2 and "a RP plan" in run.err and not (tmp_path / "out.csv").exists()
