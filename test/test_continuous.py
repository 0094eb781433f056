"""Continuous acquisition, offline: sweeps measured while the joint moves, the tracker's clock offset
identified with the vector model (simulated campaigns, points CSVs with joint speeds, plan files)."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.spatial import cKDTree

from scara_cpa_ros.config import config_file
from scara_cpa_ros.data.points_csv import points_csv_text, read_points_csv
from scara_cpa_ros.errors import IdentifiabilityError, PointsFileError
from scara_cpa_ros.identification.identify import identify
from scara_cpa_ros.identification.quarantine import identify_robustly
from scara_cpa_ros.identification.shared_errors import held_joint_groups
from scara_cpa_ros.sequencing.plan import ContinuousSweep, Plan
from scara_cpa_ros.sequencing.plan_file import paper_plan, read_plan
from scara_cpa_ros.sim.campaign import defective, paper_truth, simulate_campaign, validation_plan
from scara_cpa_ros.sim.continuous import simulate_continuous

OFFSET_S = 3.7e-3
CONTINUOUS_PLAN = config_file("paper_continuous_plan.yaml").read_text()
"""The paper's joint ranges and homes, swept at 60 deg/s both ways, each range twelve times."""


def _plan(tmp_path, text: str = CONTINUOUS_PLAN) -> Plan:
    (tmp_path / "plan.yaml").write_text(text)
    return read_plan(tmp_path / "plan.yaml")[0]


def _error_mm(model, truth, q) -> float:
    return float(np.linalg.norm(model.target_in_tracker(q) - truth.target_in_tracker(q), axis=1).max() * 1e3)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_clock_offset_is_identified_and_the_robot_predicted_at_least_as_well_as_stopped(seed, tmp_path):
    truth = defective(paper_truth(), np.random.default_rng(seed))
    points = simulate_campaign(truth, _plan(tmp_path), np.random.default_rng(seed), time_offset_s=OFFSET_S,
                               rate_hz=200.0)  # fmt: skip
    fit = identify_robustly(points, "vector").required()
    assert fit.time_offset_s is not None and fit.time_offset_std_s is not None
    print(f"seed {seed}: offset {fit.time_offset_s * 1e3:.5f} ms, std {fit.time_offset_std_s * 1e3:.5f} ms")
    assert abs(fit.time_offset_s - OFFSET_S) <= max(1e-4, 3 * fit.time_offset_std_s)
    stopped = identify(simulate_campaign(truth, paper_plan(), np.random.default_rng(seed)), "vector")
    check = validation_plan(paper_plan(), 500, np.random.default_rng(100 + seed)).q
    assert _error_mm(fit.model, truth, check) <= _error_mm(stopped.model, truth, check)
    for method in ("cpa", "dh1", "dh2"):
        assert identify(points, method).time_offset_s == pytest.approx(OFFSET_S, abs=1e-4), method


def test_a_sweep_measured_one_way_is_refused_as_unidentifiable(tmp_path):
    rng = np.random.default_rng(4)
    points = simulate_campaign(defective(paper_truth(), rng), _plan(tmp_path), rng, time_offset_s=OFFSET_S,
                               rate_hz=100.0)  # fmt: skip
    assert points.dq is not None
    one_way = points.select(~((points.sweep == 2) & (points.dq[:, 1] < 0)))
    with pytest.raises(IdentifiabilityError, match=r"sweep 2 moved joint 2 one way only: .* measure the sweep both"):
        identify(one_way, "vector")


def test_points_with_speed_columns_read_back_as_written_and_identify_with_the_offset(tmp_path, scara_cpa):
    rng = np.random.default_rng(5)
    points = simulate_campaign(defective(paper_truth(), rng), _plan(tmp_path), rng, time_offset_s=OFFSET_S,
                               rate_hz=100.0)  # fmt: skip
    (tmp_path / "points.csv").write_text(points_csv_text(points))
    header = (tmp_path / "points.csv").read_text().splitlines()[0]
    assert header == "sweep,q1_deg,q2_deg,dq1_deg_s,dq2_deg_s,x_mm,y_mm,z_mm"
    read = read_points_csv(tmp_path / "points.csv")
    assert read.dq is not None and points.dq is not None
    np.testing.assert_allclose(read.dq, points.dq, atol=1e-8)
    run = scara_cpa("identify", tmp_path / "points.csv", "--output", tmp_path / "cal.yaml")
    assert run.code == 0, run.err
    offset = re.search(r"time offset \(tracker clock minus robot clock\): (\S+) ms", run.out)
    assert offset and float(offset.group(1)) == pytest.approx(OFFSET_S * 1e3, abs=1e-3)
    document = yaml.safe_load((tmp_path / "cal.yaml").read_text())
    assert document["time_offset"]["unit"] == "s"
    assert document["time_offset"]["value"] == pytest.approx(OFFSET_S, abs=1e-4)
    assert "time_offset" not in document["covariance"]["names"]
    predicted = scara_cpa("predict", tmp_path / "cal.yaml", tmp_path / "points.csv")
    assert predicted.code == 0, predicted.err


def test_a_stopped_robot_s_points_identify_as_before(paper_points, scara_cpa, tmp_path):
    assert paper_points.dq is None
    assert identify(paper_points, "vector").time_offset_s is None
    from scara_cpa_ros.paper import appendix_a_points

    assert scara_cpa("identify", appendix_a_points(), "--output", tmp_path / "cal.yaml").code == 0
    assert "time_offset" not in yaml.safe_load((tmp_path / "cal.yaml").read_text())


@pytest.mark.parametrize(
    ("header", "message"),
    [
        ("sweep,q1_deg,q2_deg,dq1_deg_s,x_mm,y_mm,z_mm", "joint speeds are given for some joints but not joint 2"),
        ("sweep,q1_deg,q2_deg,dq1_deg_s,dq2_mm_s,x_mm,y_mm,z_mm", "is a prismatic speed, joint 2 is revolute"),
        ("sweep,q1_deg,q2_deg,dq1_deg_s,dq1_rad_s,dq2_deg_s,x_mm,y_mm,z_mm", "joint 1 has two columns of speed"),
        ("sweep,q1_deg,q2_deg,dq1_deg_s,dq2_deg_s,dq3_deg_s,x_mm,y_mm,z_mm", "speed column of joint 3, which has no"),
    ],
)
def test_speed_columns_of_other_joints_are_refused(header, message, tmp_path):
    columns = header.count(",") + 1
    (tmp_path / "points.csv").write_text(header + "\n" + ",".join(["1"] * columns) + "\n")
    with pytest.raises(PointsFileError, match=message):
        read_points_csv(tmp_path / "points.csv")


def test_a_continuous_sweep_is_read_in_si_and_checked_against_the_robot(tmp_path, scara_cpa):
    plan = _plan(tmp_path)
    assert len(plan) == 0 and [s.joint for s in plan.continuous] == [1] * 12 + [2] * 12  # each range twelve times
    first = plan.continuous[0]
    assert (first.joint, first.low, first.high, first.speed) == pytest.approx(
        (1, np.deg2rad(-15), np.deg2rad(90), np.deg2rad(60))
    )
    robot = "scara_cpa_ros/config/paper_robot.yaml"
    bad = {
        "a step with it": ("speed: 60}", "speed: 60, step: 5}", "unknown field 'step'"),
        "no speed": (", speed: 60}", "}", "needs from, to and speed"),
        "a mode of its own": ("mode: continuous", "mode: sweeping", "mode is 'sweeping'"),
        "faster than the joint": ("speed: 60}", "speed: 200}", "faster than its limit"),
        "its ramp beyond the limit": ("to: 90, speed: 60}", "to: 149, speed: 170}", "to reach its speed"),
    }
    for name, (old, new, message) in bad.items():
        (tmp_path / "bad.yaml").write_text(CONTINUOUS_PLAN.replace(old, new, 1))
        run = scara_cpa("plan", robot, "--evaluate", tmp_path / "bad.yaml")
        assert run.code == 2 and message in run.err and len(run.err.splitlines()) == 1, (name, run.err)
    run = scara_cpa("plan", robot, "--evaluate", tmp_path / "plan.yaml", "--json")
    assert run.code == 0, run.err
    import json

    figures = json.loads(run.out)
    assert figures["stops"] == plan.readings() > 5_000
    assert 0 < figures["predicted_std"]["time_offset"] < 1e-5
    run = scara_cpa("campaign", "--check", "--plan", tmp_path / "plan.yaml")
    assert run.code == 0 and "continuous sweep 1 (joint1)" in run.out, run.err


def test_simulate_writes_a_continuous_campaign_with_its_clock_offset(tmp_path, scara_cpa):
    _plan(tmp_path)
    run = scara_cpa("simulate", tmp_path / "points.csv", "--plan", tmp_path / "plan.yaml", "--time-offset-ms", "3.7",
                    "--rate-hz", "100", "--no-sim-joint-errors")  # fmt: skip
    assert run.code == 0, run.err
    assert "without joint errors beyond geometry" in run.out and "the tracker's clock 3.7 ms ahead" in run.out
    fit = identify(read_points_csv(tmp_path / "points.csv"), "vector")
    assert fit.time_offset_s == pytest.approx(OFFSET_S, abs=1e-4)
    once = (Path(__file__).resolve().parent / "data" / "once_continuous_plan.yaml").read_text()
    (tmp_path / "slow.yaml").write_text(once.replace("speed: 60", "speed: 1"))
    too_many = scara_cpa("simulate", tmp_path / "more.csv", "--plan", tmp_path / "slow.yaml", "--rate-hz", "10000")
    assert too_many.code == 2 and "more than a points CSV holds" in too_many.err


def test_simulated_readings_are_of_the_pose_the_offset_gives():
    truth = paper_truth()
    sweep = ContinuousSweep(1, np.array([0.0, -0.5]), 0.0, 1.0, 0.5)
    from scara_cpa_ros.sim.instruments import RobotRepeatability, TrackerNoise

    quiet = TrackerNoise(0.0, 0.0, 0.0, 0.0)
    points = simulate_continuous(truth, [sweep], np.random.default_rng(0), 10.0, 0.01, quiet,
                                 RobotRepeatability(0.0, 0.0))  # fmt: skip
    assert points.dq is not None
    np.testing.assert_allclose(points.p_tracker, truth.target_in_tracker(points.q - 0.01 * points.dq), atol=1e-12)
    assert set(np.sign(points.dq[:, 0])) == {-1.0, 1.0} and not points.dq[:, 1].any()


def test_an_instrument_clock_offsets_drifts_and_jitters_its_stamps():
    from scara_cpa_ros.sim.instruments import InstrumentClock

    true_ns = np.arange(0, 10_000_000_000, 1_000_000, dtype=np.int64)  # 10 s at 1 kHz
    rng = np.random.default_rng(0)
    assert np.array_equal(InstrumentClock().stamps(true_ns, 0, rng), true_ns)
    lag = (InstrumentClock(3.7e-3, 50.0).stamps(true_ns, 0, rng) - true_ns) / 1e9
    assert lag[0] == pytest.approx(3.7e-3) and lag[-1] == pytest.approx(3.7e-3 + 50e-6 * 10, rel=1e-4)
    jitter = (InstrumentClock(jitter_s=1e-5).stamps(true_ns, 0, rng) - true_ns) / 1e9
    assert np.std(jitter) == pytest.approx(1e-5, rel=0.05) and abs(np.mean(jitter)) < 1e-6


def test_an_out_and_a_back_reading_that_coincide_by_chance_are_no_copied_point(tmp_path):
    """Out and back through one place, the readings' joint values are 2 x offset x speed apart (4.6 mm along
    the path): two of them within a micrometre of each other (a few campaigns in a hundred) are kept."""
    rng = np.random.default_rng(8)
    points = simulate_campaign(defective(paper_truth(), rng), _plan(tmp_path), rng, time_offset_s=OFFSET_S)
    assert points.dq is not None
    rows = np.flatnonzero(points.sweep == 1)
    out, back = rows[points.dq[rows, 0] > 0], rows[points.dq[rows, 0] < 0]
    distances, nearest = cKDTree(points.p_tracker[back]).query(points.p_tracker[out])
    i = int(np.argmin(distances))
    j = int(nearest[i])
    p = points.p_tracker.copy()
    p[back[j]] = p[out[i]] + 3e-7
    fit = identify(dataclasses.replace(points, p_tracker=p), "vector")
    assert abs(fit.time_offset_s - OFFSET_S) <= max(1e-4, 3 * fit.time_offset_std_s)


def test_each_sweep_of_a_range_shares_its_own_held_joint_rest_errors_not_the_other_sweeps(tmp_path):
    """Sweeps of the same range at the same home are told apart by their order (out, back, out, back): the
    covariance counts one draw of each held joint's rest error per sweep, so sweeping again averages them."""
    plan = _plan(tmp_path)
    rng = np.random.default_rng(2)
    points = simulate_campaign(defective(paper_truth(), rng), plan, rng, time_offset_s=OFFSET_S, rate_hz=100.0)
    groups = held_joint_groups(points)
    assert len(groups) == len(plan.continuous) == 24
    assert points.dq is not None
    for (rows, held), sweep in zip(groups, plan.continuous, strict=True):
        speeds = points.dq[rows, sweep.joint - 1]
        assert held == [2 - sweep.joint] and speeds[0] > 0 and speeds[-1] < 0
        assert np.count_nonzero(np.diff(np.sign(speeds))) == 1  # one out, one back
