"""The uncertainty of predictions: the identification's covariance, carried to positions, against the truth."""

from __future__ import annotations

import csv
import dataclasses
import io

import numpy as np
import pytest
import yaml

from scara_cpa_ros.config import config_file
from scara_cpa_ros.data.points_csv import points_csv_text
from scara_cpa_ros.identification.adjustment import express_in_gauge_of
from scara_cpa_ros.identification.identify import identify
from scara_cpa_ros.identification.uncertainty import position_std
from scara_cpa_ros.sequencing import Plan, read_plan
from scara_cpa_ros.sequencing.plan_file import four_axis_plan, paper_plan
from scara_cpa_ros.sim.campaign import defective, four_axis_truth, paper_truth, simulate_campaign, validation_plan

ROBOTS = 20


def _continuous_plan() -> Plan:
    """The shipped continuous plan's ranges, each swept six times (the figures below were measured so; the
    shipped plan's twelve take twice the time to the same end)."""
    shipped = read_plan(config_file("paper_continuous_plan.yaml"))[0]
    by_joint = [[s for s in shipped.continuous if s.joint == k] for k in (1, 2)]
    return dataclasses.replace(shipped, continuous=tuple(s for sweeps in by_joint for s in sweeps[:6]))


@pytest.mark.parametrize(
    ("truth_of", "plan_of"),
    [(paper_truth, paper_plan), (four_axis_truth, four_axis_plan), (paper_truth, _continuous_plan)],
)
def test_predicted_positions_cover_the_truth_and_parameter_errors_match_their_std(truth_of, plan_of):
    """Over 20 simulated robots: |predicted - true| <= 2u for about 95 % of the coordinates at random poses,
    and the parameters' errors over their std have an RMS near 1 (measured: 94.0 % and 1.02 for the paper's
    arm, 95.0 % and 1.01 for the four-axis robot). For the paper's ranges swept continuously six times
    each, whose thousands of readings share the rest errors of the joints each sweep holds still, the stds
    count a held joint's mean error over a sweep as a whole draw of its repeatability (a real joint held still
    keeps the error it came to rest with), where the simulator's goes from one draw to the next over the sweep:
    so they may be wider than the simulator's by up to 1.4 in that part (measured: 97.4 % and 0.80 over these
    20 robots, 96.8 % and 0.93 over 80; the clock offset's error over its std an RMS of 1.5)."""
    inside, total, ratios, offsets = 0, 0, [], []
    for seed in range(ROBOTS):
        rng = np.random.default_rng(seed)
        truth, plan = defective(truth_of(), rng), plan_of()
        result = identify(simulate_campaign(truth, plan, rng, time_offset_s=3.7e-3), "vector")
        q = validation_plan(plan, 100, rng).q
        error = np.abs(result.model.target_in_tracker(q) - truth.target_in_tracker(q))
        inside += int((error <= 2 * position_std(result.model, result.covariance, q)).sum())
        total += error.size
        true_here = express_in_gauge_of(truth, result.model, q)
        for name, std in result.covariance.std().items():
            if name in truth.parameters:
                ratios.append((result.model.parameters[name] - true_here.parameters[name]) / std)
        if result.time_offset_s is not None and result.time_offset_std_s:
            offsets.append((result.time_offset_s - 3.7e-3) / result.time_offset_std_s)
    coverage = inside / total
    rms = float(np.sqrt(np.mean(np.square(ratios))))
    print(f"coverage {coverage:.3f}, RMS of error/std {rms:.3f}")
    assert 0.92 <= coverage <= 0.98, f"coverage {coverage:.3f}"
    least = 0.75 if plan.continuous else 0.85
    assert least <= rms <= 1.15, f"RMS of error/std {rms:.3f} over {len(ratios)} parameters"
    offset_rms = float(np.sqrt(np.mean(np.square(offsets)))) if offsets else 0.0
    assert offset_rms <= 2.0, f"the clock offset's RMS of error/std {offset_rms:.2f}"


def _rows(text: str) -> list[dict[str, str]]:
    return list(csv.DictReader(io.StringIO(text)))


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    folder = tmp_path_factory.mktemp("uncertainty")
    rng = np.random.default_rng(7)
    truth = defective(paper_truth(), rng)
    points = folder / "points.csv"
    points.write_text(points_csv_text(simulate_campaign(truth, paper_plan(), rng)))
    joints = folder / "joints.csv"
    joints.write_text("q1_deg,q2_deg\n10,-40\n80,-100\n-120,60\n")
    return folder, points, joints


def test_predict_gives_each_coordinate_its_uncertainty(scara_cpa, campaign):
    folder, points, joints = campaign
    calibration = folder / "vector.yaml"
    assert scara_cpa("identify", points, "--output", calibration, "--force").code == 0
    run = scara_cpa("predict", calibration, joints)
    assert run.code == 0 and run.err == ""
    rows = _rows(run.out)
    assert list(rows[0]) == ["x_mm", "y_mm", "z_mm", "u_x_mm", "u_y_mm", "u_z_mm"]
    u = np.array([[float(r[f"u_{a}_mm"]) for a in "xyz"] for r in rows])
    assert np.all((u > 1e-4) & (u < 0.05))  # micrometres: 56 points of a tracker with 10 um noise


def test_a_calibration_without_covariance_predicts_with_a_warning_and_no_uncertainty(scara_cpa, campaign):
    folder, points, joints = campaign
    calibration = folder / "cpa.yaml"
    assert scara_cpa("identify", points, "--method", "cpa", "--output", calibration, "--force").code == 0
    run = scara_cpa("predict", calibration, joints)
    assert run.code == 0 and "carries no covariance" in run.err and len(run.err.splitlines()) == 1
    assert list(_rows(run.out)[0]) == ["x_mm", "y_mm", "z_mm"]


def test_compensate_and_correct_joints_give_the_uncertainty_of_the_position_reached(scara_cpa, campaign):
    folder, points, joints = campaign
    calibration = folder / "vector.yaml"
    assert scara_cpa("identify", points, "--output", calibration, "--force").code == 0
    predicted = _rows(scara_cpa("predict", calibration, joints).out)
    targets = folder / "targets.csv"
    targets.write_text("x_mm,y_mm,z_mm\n" + "".join(f"{r['x_mm']},{r['y_mm']},{r['z_mm']}\n" for r in predicted))
    run = scara_cpa("compensate", calibration, targets, "--elbow", "negative")
    assert run.code == 0, run.err
    reached = _rows(run.out)
    # The targets are the predictions at joints.csv's poses: the elbow-down ones are reached there again,
    # with the same uncertainty.
    for given, back in zip(predicted[:2], reached[:2], strict=True):
        for axis in "xyz":
            assert float(back[f"u_{axis}_mm"]) == pytest.approx(float(given[f"u_{axis}_mm"]), abs=2e-6)
    run = scara_cpa("correct-joints", calibration, joints)
    assert run.code == 0, run.err
    rows = _rows(run.out)
    assert {"u_x_mm", "u_y_mm", "u_z_mm"} <= set(rows[0])
    assert all(0 < float(r["u_x_mm"]) < 0.05 for r in rows)


def test_monte_carlo_agrees_with_the_linearised_std_and_is_in_the_calibration(scara_cpa, campaign):
    folder, points, _ = campaign
    calibration = folder / "mc.yaml"
    run = scara_cpa("identify", points, "--monte-carlo", "300", "--output", calibration, "--force")
    assert run.code == 0, run.err
    assert "Monte Carlo: 300 re-identifications, tracker noise 0.015 mm + 0.006 mm/m" in run.out
    document = yaml.safe_load(calibration.read_text())
    field = document["monte_carlo"]
    assert field["runs"] == 300 and field["noise"] == {"mpe_m": 1.5e-5, "mpe_per_m": 6e-6, "confidence": 0.95}
    assert set(field["std"]) == set(document["covariance"]["names"])
    for name, std in field["std"].items():
        # 300 runs: the std of a std is about 4 %; the model is close to linear at these defects.
        assert 0.8 < std["monte_carlo"] / std["linearised"] < 1.2, name


@pytest.mark.parametrize(
    "args",
    [["--monte-carlo", "1"], ["--monte-carlo", "10", "--method", "cpa"], ["--monte-carlo", "10", "--mpe-mm", "0"],
     ["--monte-carlo", "10", "--mpe-mm-per-m", "nan"], ["--monte-carlo", "10", "--seed", "-1"]],
)  # fmt: skip
def test_bad_monte_carlo_requests_are_refused_in_one_line(scara_cpa, campaign, args):
    _, points, _ = campaign
    run = scara_cpa("identify", points, *args)
    assert run.code == 2 and len(run.err.splitlines()) == 1 and run.out == ""


def _far(truth, metres: float):
    """The same robot with the tracker `metres` away along the paper's line of sight."""
    from scipy.spatial.transform import RigidTransform

    base = truth.T_tracker_base
    return truth.with_base(RigidTransform.from_components(base.translation / np.linalg.norm(base.translation) * metres,
                                                          base.rotation))  # fmt: skip


def test_a_far_tracker_s_stated_covariances_weight_the_fit_and_its_uncertainty_still_covers_the_truth():
    """At 7 m a tracker's angle noise is 7 times its range noise across the beam: weighting each reading by its
    stated covariance (generalized least squares) predicts better (measured over 20 robots: 0.0226 against
    0.0251 mm, mean at 200 poses), and 2u still covers about 95 % of the coordinates (95.7 %)."""
    from dataclasses import replace

    from scara_cpa_ros.sim.instruments import TrackerNoise

    tracker, plan = TrackerNoise(angle_std_rad=1e-5), paper_plan()
    errors = {False: [], True: []}
    inside, total = 0, 0
    for seed in range(ROBOTS):
        rng = np.random.default_rng(seed)
        truth = _far(defective(paper_truth(), rng), 7.0)
        points = simulate_campaign(truth, plan, rng, tracker=tracker)
        q = validation_plan(plan, 200, rng).q
        for weighted in (False, True):
            given = replace(points, covariance=tracker.covariance(points.p_tracker)) if weighted else points
            result = identify(given, "vector")
            error = np.abs(result.model.target_in_tracker(q) - truth.target_in_tracker(q))
            errors[weighted].append(float(np.linalg.norm(error, axis=1).mean()))
            if weighted:
                inside += int((error <= 2 * position_std(result.model, result.covariance, q)).sum())
                total += error.size
                assert 5e-6 < result.sigma_m < 1e-4  # still a length: metres of residual per coordinate
    assert np.mean(errors[True]) < 0.95 * np.mean(errors[False]), errors
    assert 0.92 <= inside / total <= 0.98, inside / total


def test_stated_covariances_go_through_a_points_csv_and_weight_it_alike(tmp_path):
    from dataclasses import replace

    from scara_cpa_ros.data.points_csv import read_points_csv
    from scara_cpa_ros.sim.instruments import TrackerNoise

    rng = np.random.default_rng(2)
    tracker = TrackerNoise(angle_std_rad=1e-5)
    truth = _far(defective(paper_truth(), rng), 7.0)
    points = simulate_campaign(truth, paper_plan(), rng, tracker=tracker)
    points = replace(points, covariance=tracker.covariance(points.p_tracker))
    path = tmp_path / "stated.csv"
    path.write_text(points_csv_text(points))
    read = read_points_csv(path)
    assert read.covariance is not None and np.allclose(read.covariance, points.covariance, rtol=1e-8, atol=0)
    direct, through = identify(points, "vector"), identify(read, "vector")
    assert any("weighted by the covariance" in note for note in through.notes)
    stds = direct.covariance.std()
    for name, value in direct.model.parameters.items():
        assert through.model.parameters[name] == pytest.approx(value, abs=1e-3 * stds.get(name, 1e-6))
