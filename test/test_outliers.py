"""Outliers found by the fit itself: the rates at which a clean campaign loses a point, and a 0.2 mm
error on one point is caught (data snooping, outliers.FALSE_ALARM)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.spatial.transform import RigidTransform, Rotation

from scara_cpa_ros.config import config_file
from scara_cpa_ros.data.points import PointSet
from scara_cpa_ros.identification.outliers import largest_outlier
from scara_cpa_ros.identification.quarantine import identify_robustly
from scara_cpa_ros.sequencing.plan_file import four_axis_plan, paper_plan, read_plan
from scara_cpa_ros.sim.campaign import defective, four_axis_truth, paper_truth, simulate_campaign
from scara_cpa_ros.sim.joint_errors import JointErrors, seeded

SIMULATIONS = 120


def _campaign(seed: int, robot, plan) -> tuple[PointSet, np.random.Generator]:
    rng = np.random.default_rng(5000 + seed)
    return simulate_campaign(defective(robot(), rng), plan, rng), rng


@pytest.mark.parametrize(("robot", "plan"), [(paper_truth, paper_plan), (four_axis_truth, four_axis_plan)])
def test_clean_campaigns_keep_their_points_and_a_0_2_mm_error_is_caught(robot, plan):
    plan = plan()
    false_alarms = caught = 0
    for seed in range(SIMULATIONS):
        points, rng = _campaign(seed, robot, plan)
        false_alarms += largest_outlier(points) is not None
        wrong = int(rng.integers(len(points)))
        error = rng.normal(size=3)
        p_tracker = points.p_tracker.copy()
        p_tracker[wrong] += 0.2e-3 * error / np.linalg.norm(error)
        outlier = largest_outlier(PointSet.from_arrays(points.sweep, points.q, p_tracker, points.joint_types))
        caught += outlier is not None and outlier.index == wrong
    print(f"{robot.__name__}: {len(plan)} stops, {SIMULATIONS} simulations: clean ones with a point set aside "
          f"{false_alarms / SIMULATIONS:.1%}, a 0.2 mm error caught {caught / SIMULATIONS:.1%}")  # fmt: skip
    assert false_alarms / SIMULATIONS <= 0.01
    assert caught / SIMULATIONS >= 0.95


def test_an_error_the_sweep_limits_let_through_is_set_aside_and_named(paper_points):
    """0.6 mm on one point: within the sweeps' 1 mm limits, far beyond the noise."""
    p_tracker = paper_points.p_tracker.copy()
    p_tracker[40, 2] += 0.6e-3
    points = PointSet.from_arrays(paper_points.sweep, paper_points.q, p_tracker, paper_points.joint_types,
                                  paper_points.rows)  # fmt: skip
    outcome = identify_robustly(points, "vector")
    assert [s.row for s in outcome.quarantined] == [int(paper_points.rows[40])]
    aside = outcome.quarantined[0]
    assert aside.sweep == 2 and 0.4e-3 < aside.residual_m < 0.7e-3
    assert "times the noise that the fit without it estimates" in aside.reason
    clean = identify_robustly(paper_points, "vector").identification
    for name, value in outcome.identification.model.parameters.items():
        std = clean.std[name]
        assert std == 0 or abs(value - clean.model.parameters[name]) < 2 * std, name


def test_the_papers_points_are_all_kept(paper_points):
    assert identify_robustly(paper_points, "vector").quarantined == ()


def test_repeated_lines_are_merged_once_with_a_warning(scara_cpa, tmp_path, paper_points):
    from scara_cpa_ros.paper import appendix_a_points

    lines = appendix_a_points().read_text().splitlines(keepends=True)
    doubled = tmp_path / "doubled.csv"
    doubled.write_text("".join([lines[0], *lines[1:], *lines[1:]]))
    output = tmp_path / "cal.yaml"
    run = scara_cpa("identify", doubled, "--output", output)
    assert run.code == 0, run.err
    assert run.err.count("exactly: kept once") == len(lines) - 1
    assert "scara-cpa: warning: line 58 repeats line 2 exactly: kept once" in run.err
    single = identify_robustly(paper_points, "vector").identification
    import yaml

    document = yaml.safe_load(output.read_text())
    assert document["fit"]["points"] == len(paper_points)
    for name, entry in document["parameters"].items():
        assert entry["std"] == pytest.approx(single.std[name], rel=1e-9, abs=1e-15), name  # not shrunk


def test_implausible_calibrations_are_warned_about(paper_points):
    from scara_cpa_ros.identification.identify import identify
    from scara_cpa_ros.identification.plausibility import plausibility_warnings
    from scara_cpa_ros.sim.campaign import defective

    paper = plausibility_warnings(identify(paper_points, "vector"))  # the real arm's joint errors: test_lack_of_fit
    assert [w.split("joint ")[1][0] for w in paper] == ["1", "2"] and all("leaves structure" in w for w in paper)
    rng = np.random.default_rng(0)
    truth, plan = defective(paper_truth(), rng), paper_plan()
    exact = PointSet.from_arrays(plan.sweep, plan.q, truth.target_in_tracker(plan.q), plan.joint_types)
    warnings = plausibility_warnings(identify(exact, "vector"))
    assert len(warnings) == 1 and "below a laser tracker's noise floor" in warnings[0]
    base = identify(paper_points, "vector")
    weak = dataclasses.replace(base, std={**base.std, "a2": 2e-3}, condition_number=5e4)
    warnings = plausibility_warnings(weak)
    assert any(w.startswith("a2 is poorly determined (std 0.002 m") and "sweep of joint 2" in w for w in warnings)
    assert any(w.startswith("the fit is ill-conditioned (condition number 5e+04)") for w in warnings)
    upside_down = base.model.T_tracker_base * RigidTransform.from_rotation(Rotation.from_euler("x", np.pi))
    flipped = dataclasses.replace(base, model=base.model.with_base(upside_down))
    assert any(w.startswith("axis 1 points down in the tracker frame") for w in plausibility_warnings(flipped))


SHORT_SWEEPS = """format: scara_cpa_ros/plan
format_version: 1
units: {angle: deg, length: mm}
joints: [{name: joint1, type: revolute}, {name: joint2, type: revolute}]
sweeps:
  - {joint: 1, home: [0, -30], from: 0, to: 12, step: 1}
  - {joint: 2, home: [50, 0], from: -40, to: -28, step: 1}
"""


@pytest.mark.parametrize("method", ["vector", "cpa", "dh1", "dh2"])
def test_every_method_warns_of_sweeps_too_short_to_determine_it(method, tmp_path, scara_cpa):
    """On 12-degree sweeps every method may be millimetres off away from them: each says so, in the
    calibration too."""
    from scara_cpa_ros.data.points_csv import points_csv_text
    from scara_cpa_ros.sequencing.plan_file import read_plan

    (tmp_path / "plan.yaml").write_text(SHORT_SWEEPS)
    plan, _ = read_plan(tmp_path / "plan.yaml")
    rng = np.random.default_rng(18)
    (tmp_path / "points.csv").write_text(points_csv_text(simulate_campaign(defective(paper_truth(), rng), plan, rng)))
    run = scara_cpa("identify", tmp_path / "points.csv", "--method", method, "--output", tmp_path / "cal.yaml")
    assert run.code == 0, run.err
    import yaml

    warnings = yaml.safe_load((tmp_path / "cal.yaml").read_text())["warnings"]
    for k in (1, 2):
        assert any(w.startswith(f"sweep {k} spans 12.0 deg of joint {k}, less than the 45 deg") for w in warnings)
        assert f"sweep {k} spans 12.0 deg" in run.err


def test_bag_from_csv_merges_repeated_lines_as_identify_does(scara_cpa, tmp_path):
    """Both copies in the bag would halve the variance the fit reports: an overconfident calibration."""
    from scara_cpa_ros.paper import appendix_a_points

    lines = appendix_a_points().read_text().splitlines(keepends=True)
    doubled = tmp_path / "doubled.csv"
    doubled.write_text("".join([lines[0], *lines[1:], *lines[1:]]))
    run = scara_cpa("bag", "from-csv", doubled, tmp_path / "bag")
    assert run.code == 0, run.err
    assert run.err.count("exactly: kept once") == len(lines) - 1
    from_bag = scara_cpa("identify", tmp_path / "bag", "--output", tmp_path / "bag.yaml")
    from_csv = scara_cpa("identify", appendix_a_points(), "--output", tmp_path / "csv.yaml")
    assert from_bag.code == from_csv.code == 0, from_bag.err + from_csv.err
    import yaml

    bag, csv = (yaml.safe_load((tmp_path / name).read_text()) for name in ("bag.yaml", "csv.yaml"))
    assert bag["fit"]["points"] == csv["fit"]["points"] == len(lines) - 1
    for name, entry in bag["parameters"].items():
        assert entry["std"] == pytest.approx(csv["parameters"][name]["std"], rel=1e-9, abs=1e-15), name


def test_the_structure_a_model_leaves_along_its_sweeps_is_not_set_aside_a_bad_reading_in_them_is():
    """A geometric fit of an arm with joint errors beyond geometry (one speed, the lost motion unmodelled): its
    residuals stand far above the noise at thousands of readings, as lack of fit, not bad readings (the data
    snooping alone set 20 aside and gave up). A 0.2 mm error on one reading of a sweep is still caught."""
    rng = np.random.default_rng(1)
    truth = defective(paper_truth(), rng)
    errors = JointErrors.drawn(truth.joint_types, np.random.default_rng(1001))
    plan = read_plan(config_file("paper_continuous_plan.yaml"))[0]
    points = simulate_campaign(truth, plan, rng, time_offset_s=3.7e-3, joint_errors=errors)  # the stream's 1 kHz
    geometric = identify_robustly(points, "vector")
    assert geometric.quarantined == () and geometric.identification is not None
    assert {f.joint for f in geometric.identification.lack_of_fit} == {1, 2}
    assert points.dq is not None
    wrong = int(np.flatnonzero(np.any(points.dq != 0, axis=1))[7777])
    p_tracker = points.p_tracker.copy()
    p_tracker[wrong] += 0.2e-3 * np.array([0.6, -0.8, 0.0])
    bad = dataclasses.replace(points, p_tracker=p_tracker)
    assert [q.row for q in identify_robustly(bad, "vector").quarantined] == [int(points.rows[wrong])]


@pytest.mark.parametrize(
    ("robot", "plan", "first_stops"), [(paper_truth, paper_plan, 1), (four_axis_truth, four_axis_plan, 3)]
)
def test_a_stopped_campaign_keeps_the_peaks_of_a_joint_s_error_a_bad_stop_is_caught(robot, plan, first_stops):
    """The shipped arm's harmonic-drive errors leave structure a geometric fit of 56 stops cannot take up, its
    peaks beyond the data snooping's 3.3 (without the neighbours' test: 3 and 9 campaigns of 60 lost a good point).
    A stop must also stand out from its sweep's neighbours. What is left is the lost motion of a sweep's first
    stop, the one approached from the other side (home, below it): it is a step of the robot's own, not smooth."""
    plan = plan()
    set_aside, caught = [], 0
    for seed in range(60):
        rng = np.random.default_rng(7000 + seed)
        truth = defective(robot(), rng)
        errors = seeded(truth.joint_types, seed, (100, 80) + (None,) * (len(truth.joint_types) - 2))  # shipped
        points = simulate_campaign(truth, plan, rng, joint_errors=errors)
        outlier = largest_outlier(points)
        if outlier is not None:
            set_aside.append(outlier.index)
        wrong = int(rng.integers(len(points)))
        error = rng.normal(size=3)
        p_tracker = points.p_tracker.copy()
        p_tracker[wrong] += 0.2e-3 * error / np.linalg.norm(error)
        outlier = largest_outlier(dataclasses.replace(points, p_tracker=p_tracker))
        caught += outlier is not None and outlier.index == wrong
    first = {int(np.flatnonzero(points.sweep == k)[0]) for k in np.unique(points.sweep)}
    assert len(set_aside) <= first_stops and set(set_aside) <= first, set_aside
    assert caught == 60
